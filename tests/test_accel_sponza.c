/* test_accel_sponza.c - the 4-wide kernels on meshes/sponza.obj: 10^5 random-family rays, a
 * 64x64 camera and its shadow rays natively (test_accel_run.h). */
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	if (em) {
		T_SKIP("meshes/sponza.obj: loading and tracing it under emulation takes too long; native only");
		return t_done();
	}
	run_mesh("meshes/sponza.obj", 100000, 64, 300, 28);
	return t_done();
}
