/* fuzz_rays.c - `glint bench`'s ray-file reader (BENCH.md's .rays format:
 * 32-byte records of 8 little-endian float32, org xyz, dir xyz, tnear, tfar)
 * and the kernels on the rays it reads.
 *
 * Byte 0 of the input picks the run: bits 0-1 the mesh (fixtures of
 * tests/data and tests/fuzz/fixtures), bits 2-3 the kernel (--modes single,
 * packet, stream, block), bit 4 --occluded, bits 5-6 the BVH layout (fast,
 * compact, ref, fast); the rest of the input is the .rays file, run as
 *   glint bench MESH --rays in.rays --hits out.hits --threads 1 ... */
#include "fuzz.h"
#include "../../src/bench.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc, (void)argv;
	static const char *const names[] = { "in.rays", NULL };
	fz_init(names);
	fz_writes = 1;
	return 0;
}

static void fz_one(const uint8_t *data, size_t size)
{
	if (size < 1)
		return;
	static const char *const meshes[] = { "tri.obj", "poly.obj", "ball.obj", "mats.obj" };
	static const char *const modes[] = { "single", "packet", "stream", "block" };
	static const char *const layouts[] = { "fast", "compact", "ref", "fast" };
	uint8_t c = data[0];
	fz_put(0, data + 1, size - 1);
	char *argv[16];
	int argc = 0;
	argv[argc++] = "bench";
	argv[argc++] = (char *)meshes[c & 3];
	argv[argc++] = "--rays";
	argv[argc++] = "in.rays";
	argv[argc++] = "--hits";
	argv[argc++] = "out.hits";
	argv[argc++] = "--threads";
	argv[argc++] = "1";
	argv[argc++] = "--modes";
	argv[argc++] = (char *)modes[(c >> 2) & 3];
	argv[argc++] = "--bvh";
	argv[argc++] = (char *)layouts[(c >> 5) & 3];
	if (c & 16)
		argv[argc++] = "--occluded";
	argv[argc] = NULL;
	struct rt_err e = { "", 0 };
	fz_say(argv[1], bench_main(argc, argv, &e), &e);
}
