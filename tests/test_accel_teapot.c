/* test_accel_teapot.c - the 4-wide kernels on meshes/teapot.obj: 12000 random-family rays (1500
 * of each family), a 64x64 camera and its shadow rays natively (test_accel_run.h, which says why
 * 12000). */
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	run_mesh("meshes/teapot.obj", em ? 3000 : MESH_RANDOM, em ? 16 : 64, em ? 100 : 1000, 25);
	return t_done();
}
