/* test_accel.c - the 4-wide kernels on synthetic scenes and the Cornell box
 * (test_accel_run.h says what is compared; the teapot, bunny and sponza have
 * a program each). */
#include "test_accel_run.h"

/* Rays the any-hit packet kernel sends to the single-ray kernel (its node
 * test relies on slab values that are not NaN on every axis at once):
 * NaN or infinite origins and directions, directions so short that 1/d or
 * o * (1/d) is infinite on every axis, the zero direction; mixed into packets of
 * ordinary rays at every lane. Each lane must answer as accel_occluded
 * does, in packets and in streams. */
static void odd_rays(const struct scene *s)
{
	static const int lay[2] = { ACCEL_FAST, ACCEL_COMPACT };
	const float nan = NAN, inf = GL_INF;
	const v3 odd_o[4] = { { nan, 0, 0 }, { 0, inf, 0 }, { 0, 0, -inf }, { 0, 0, 0 } };
	const v3 odd_d[6] = { { 0, nan, 1 }, { inf, 0, 0 }, { 1e-40f, -1e-40f, 1e-40f }, { 0, 0, 0 },
			      { 0, 0, 1 }, { 1e-35f, -1e-35f, 1e-35f } };   /* the last from far: o * (1/d) overflows */
	enum { N = 8 * 64 };
	struct ray rays[N];
	uint8_t want[N], got[N];
	struct rng g = { 77 };
	v3 c = box3_centre(s->bounds);
	for (int l = 0; l < 2; l++) {
		struct tacc ta;
		struct rt_err e;
		int ok = ta_build(&ta, s, lay[l], &e) == 0;
		T_CHECK(ok, "odd rays: %s build: %s", accel_layout_name(lay[l]), ok ? "" : e.msg);
		if (!ok)
			continue;
		for (int i = 0; i < N; i++) {
			struct ray *r = &rays[i];
			r->o = v3_add(c, v3_scale(rng_dir(&g), 2.0f));
			r->d = v3_norm(v3_sub(v3_add(c, v3_scale(rng_dir(&g), 0.3f)), r->o));
			r->tmin = 0.0f;
			r->tmax = 1e30f;
			int k = (i * 7 + i / 8) % 13;   /* lane i % 8 of packet i / 8 */
			if (k < 4)
				r->o = odd_o[k];
			else if (k < 10)
				r->d = odd_d[k - 4];
			if (k == 9)
				r->o = v3_make(1e5f, -1e5f, 1e5f);
			want[i] = (uint8_t)(accel_occluded(&ta.acc, r) != 0);
		}
		for (int i = 0; i < N; i += 8)
			accel_occluded_packet(&ta.acc, &rays[i], 8, &got[i]);
		int bad = 0;
		for (int i = 0; i < N; i++)
			bad += (got[i] != 0) != want[i];
		T_CHECK(bad == 0, "odd rays, %s packets: %d of %d lanes differ from accel_occluded",
			accel_layout_name(lay[l]), bad, N);
		memset(got, 0xAB, sizeof got);
		accel_occluded_stream_mode(&ta.acc, rays, got, N, ACCEL_MODE_PACKET);
		bad = 0;
		for (int i = 0; i < N; i++)
			bad += (got[i] != 0) != want[i];
		T_CHECK(bad == 0, "odd rays, %s stream packets: %d of %d differ from accel_occluded",
			accel_layout_name(lay[l]), bad, N);
		ta_free(&ta);
	}
}

int main(void)
{
	int em = t_emulated();
	struct tscene ts;
	ts_synthetic(&ts, 1, em ? 400 : 3000, 1);
	odd_rays(&ts.s);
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
