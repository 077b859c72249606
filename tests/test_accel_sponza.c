/* test_accel_sponza.c - the 4-wide kernels on meshes/sponza.obj: 12000 random-family rays (1500
 * of each family), a 64x64 camera and its shadow rays natively (test_accel_run.h, which says why
 * 12000). */
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	if (em) {
		T_SKIP("meshes/sponza.obj: loading and tracing it under emulation takes too long; native only");
		return t_done();
	}
	run_mesh("meshes/sponza.obj", MESH_RANDOM, 64, 300, 28);
	return t_done();
}
