/* test_accel_stream.c - the block traversal (src/accel_block.c, built
 * into this test) in blocks of 16 rays with room for only a few pending lists and no list too
 * thin for it, so that its spill path (lists traced singly for want of
 * room) and its leaf and node code run on every list: all kernels against
 * the reference and brute force as in test_accel.c (test_accel_run.h). */
#define ACCEL_STREAM_BLOCK 16
#define STREAM_IDS 40
#define STREAM_THIN 1
#define STREAM_COUNT_SPILLS 1
#include "../src/accel_block.c"
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	struct tscene ts;
	ts_synthetic(&ts, 1, em ? 400 : 3000, 1);
	run_scene("synthetic", &ts.s, em ? 3000 : 30000, em ? 16 : 48, em ? 200 : 1000, 31);
	ts_free(&ts);
	if (WATERTIGHT)
		T_SKIP("spill path: a watertight build traces streams as single rays");
	else
		T_CHECK(stream_spills > 0, "no list went on singly for want of room");
	run_mesh("meshes/teapot.obj", em ? 2000 : 30000, em ? 16 : 48, em ? 100 : 500, 32);
	return t_done();
}
