/* fuzz_scene.c - the scene parser with its OBJ and MTL includes.
 *
 * The input is up to three files cut at FZ_SEP (fuzz.h): in.scn, then
 * in.obj and in.mtl, which the scene may include (`mesh in.obj ...`, and
 * in.obj `mtllib in.mtl`), as it may include any fixture of tests/data by
 * name. The scene is loaded, built and traced (fz_scene_run). */
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc, (void)argv;
	static const char *const names[] = { "in.scn", "in.obj", "in.mtl", NULL };
	fz_init(names);
	return 0;
}

static void fz_one(const uint8_t *data, size_t size)
{
	const uint8_t *part[3];
	size_t len[3];
	int n = fz_split(data, size, part, len, 3);
	for (int k = 0; k < 3; k++)
		fz_put(k, k < n ? part[k] : data, k < n ? len[k] : 0);
	fz_scene_run("in.scn", fz_hash(data, size));
}
