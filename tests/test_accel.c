/* test_accel.c - the 4-wide kernels on synthetic scenes and the Cornell box
 * (test_accel_run.h says what is compared; the teapot, bunny and sponza have
 * a program each). */
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	struct tscene ts;
	ts_synthetic(&ts, 1, em ? 400 : 3000, 1);
	run_scene("synthetic", &ts.s, em ? 3000 : 30000, em ? 16 : 48, em ? 200 : 1000, 21);
	ts_free(&ts);
	ts_synthetic(&ts, 2, 1, 1);
	run_scene("tiny", &ts.s, 2000, 8, 500, 22);
	ts.s.ntris = 1;
	run_scene("one triangle", &ts.s, 2000, 8, 500, 23);
	ts.s.ntris = 0;
	run_scene("shapes only", &ts.s, 2000, 8, 500, 24);
	ts_free(&ts);
	run_mesh("meshes/CornellBox-Original.obj", em ? 3000 : 100000, em ? 16 : 64, em ? 200 : 2000, 26);
	return t_done();
}
