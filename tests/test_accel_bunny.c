/* test_accel_bunny.c - the 4-wide kernels on meshes/stanford-bunny.obj: 12000 random-family rays
 * (1500 of each family), a 64x64 camera and its shadow rays natively (test_accel_run.h, which
 * says why 12000). */
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	run_mesh("meshes/stanford-bunny.obj", em ? 500 : MESH_RANDOM, em ? 8 : 64, em ? 30 : 300, 27);
	return t_done();
}
