/* test_accel.c - the 4-wide kernels on synthetic scenes and the Cornell box
 * (test_accel_run.h says what is compared; the teapot, bunny and sponza have
 * a program each). */
#include "test_accel_run.h"

int main(void)
{
	int em = t_emulated();
	struct tscene ts;
	ts_synthetic(&ts, 1, em ? 400 : 3000, 1);
	(void)run_scene("synthetic", &ts.s, em ? 3000 : 30000, em ? 16 : 48, em ? 200 : 1000, 21);
	ts_free(&ts);
	/* far from the origin: padding and quantization are relative */
	ts_synthetic(&ts, 3, em ? 200 : 1000, 0);
	ts.s.bounds = box3_empty();
	for (uint32_t i = 0; i < ts.s.npos; i++) {
		ts.s.pos[i] = v3_add(v3_scale(ts.s.pos[i], 3.0f), v3_make(3000.0f, -1500.0f, 700.0f));
		ts.s.bounds = box3_grow(ts.s.bounds, ts.s.pos[i]);
	}
	(void)run_scene("far", &ts.s, em ? 2000 : 20000, em ? 8 : 32, em ? 100 : 500, 29);
	ts_free(&ts);
	/* long thin triangles across small ones: the high quality must cut
	 * them (more references than triangles), every kernel still agree */
	ts_slivers(&ts, 5, 1100, 64);
	double refs = run_scene("slivers", &ts.s, em ? 2000 : 20000, em ? 8 : 32, em ? 100 : 500, 30);
	T_CHECK(refs > 1.01, "slivers: spatial splits cut the long triangles (%.3f references per triangle)", refs);
	ts_free(&ts);
	/* a stack of 1200 sheets across the whole box, each box overlapping
	 * hundreds of others: every spatial plane would cut every reference;
	 * the references stay within the budget, the kernels agree */
	ts_init(&ts, 4000, 1300);
	for (int i = 0; i < 1200; i++) {
		float z = -0.6f + 0.001f * (float)i;
		uint32_t a = ts_v(&ts, v3_make(-1, -1, z)), b = ts_v(&ts, v3_make(1, -1, z + 0.2f));
		uint32_t c = ts_v(&ts, v3_make(-1, 1, z + 0.1f));
		ts_tri(&ts, a, b, c);
	}
	refs = run_scene("sheets", &ts.s, em ? 2000 : 20000, em ? 8 : 32, em ? 100 : 500, 31);
	T_CHECK(refs >= 1.0 && refs <= 1.25 + 1e-9, "sheets: references within the budget (%.3f per triangle)", refs);
	ts_free(&ts);
	ts_synthetic(&ts, 2, 1, 1);
	(void)run_scene("tiny", &ts.s, 2000, 8, 500, 22);
	ts.s.ntris = 1;
	(void)run_scene("one triangle", &ts.s, 2000, 8, 500, 23);
	ts.s.ntris = 0;
	(void)run_scene("shapes only", &ts.s, 2000, 8, 500, 24);
	ts_free(&ts);
	run_mesh("meshes/CornellBox-Original.obj", em ? 3000 : 100000, em ? 16 : 64, em ? 200 : 2000, 26);
	return t_done();
}
