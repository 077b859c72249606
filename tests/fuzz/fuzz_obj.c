/* fuzz_obj.c - the OBJ and MTL reader alone: the input is in.obj, then
 * (after FZ_SEP, fuzz.h) in.mtl, which the OBJ may name in `mtllib in.mtl`
 * (or a fixture such as mats.mtl). Loaded as glint loads a bare .obj (its
 * automatic camera and light), built and traced (fz_scene_run). */
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc, (void)argv;
	static const char *const names[] = { "in.obj", "in.mtl", NULL };
	fz_init(names);
	return 0;
}

static void fz_one(const uint8_t *data, size_t size)
{
	const uint8_t *part[2];
	size_t len[2];
	int n = fz_split(data, size, part, len, 2);
	fz_put(0, part[0], len[0]);
	fz_put(1, n > 1 ? part[1] : data, n > 1 ? len[1] : 0);
	fz_scene_run("in.obj", fz_hash(data, size));
}
