/* test_accel_teapot.c - the 4-wide kernels on meshes/teapot.obj: 10^5 random-family rays, a
 * 64x64 camera and its shadow rays natively (test_accel_run.h). */
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	run_mesh("meshes/teapot.obj", em ? 3000 : 100000, em ? 16 : 64, em ? 100 : 1000, 25);
	return t_done();
}
