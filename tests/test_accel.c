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
/* Lanes where got (nonzero: occluded) and want disagree. */
static int occ_differ(const uint8_t *got, const uint8_t *want, int n)
{
	int bad = 0;
	for (int i = 0; i < n; i++)
		bad += (got[i] != 0) != (want[i] != 0);
	return bad;
}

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
		/* 8 rays a call, and 16 (a whole packet where vf16 is one register) */
		for (int w = 8; w <= 16; w += 8) {
			memset(got, 0xAB, sizeof got);
			for (int i = 0; i < N; i += w)
				accel_occluded_packet(&ta.acc, tws(), &rays[i], w, &got[i]);
			int bad = occ_differ(got, want, N);
			T_CHECK(bad == 0, "odd rays, %s packets of %d: %d of %d lanes differ from accel_occluded",
				accel_layout_name(lay[l]), w, bad, N);
		}
		int bad;
		memset(got, 0xAB, sizeof got);
		accel_occluded_stream_mode(&ta.acc, tws(), rays, got, N, ACCEL_MODE_PACKET);
		bad = occ_differ(got, want, N);
		T_CHECK(bad == 0, "odd rays, %s stream packets: %d of %d differ from accel_occluded",
			accel_layout_name(lay[l]), bad, N);
		memset(got, 0xAB, sizeof got);
		accel_occluded_stream_mode(&ta.acc, tws(), rays, got, N, ACCEL_MODE_BLOCK);
		bad = occ_differ(got, want, N);
		T_CHECK(bad == 0, "odd rays, %s block traversal, any hit: %d of %d differ from accel_occluded",
			accel_layout_name(lay[l]), bad, N);
		static struct hit hw[N], hg[N];
		for (int i = 0; i < N; i++)
			accel_intersect(&ta.acc, &rays[i], &hw[i]);
		accel_intersect_stream_mode(&ta.acc, tws(), rays, hg, N, ACCEL_MODE_BLOCK);
		bad = 0;
		for (int i = 0; i < N; i++)
			bad += !hit_same(&hw[i], &hg[i]);
		T_CHECK(bad == 0, "odd rays, %s block traversal, closest hit: %d of %d differ from accel_intersect",
			accel_layout_name(lay[l]), bad, N);
		ta_free(&ta);
	}
}

/* The any-hit packets' shadow cache (accel_packet.c: the thread's last
 * occluding triangle, tested before the traversal) must never change an
 * answer. After a packet that the front sheet occludes (so that one of its
 * triangles is cached), packets whose rays stop short of it, start past it,
 * start behind it, point away from it or skip it by tmin agree with brute
 * force lane by lane; so do packets of a scene with fewer triangles than
 * the cached id (the id is not read past its triangles: ASan builds would
 * see it). */
static void shadow_cache_case(const struct accel *acc, const char *what, v3 o0, v3 d, float tmin, float tmax,
			      const char *layout)
{
	struct rng g = { 91 };
	struct ray prime[8], r[8];
	uint8_t po[8], got[8];
	for (int i = 0; i < 8; i++) {
		v3 jit = v3_make(rng_f(&g) - 0.5f, rng_f(&g) - 0.5f, 0.0f);
		prime[i].o = v3_add(v3_make(0, 0, 0), jit);
		prime[i].d = v3_make(0, 0, 1);
		prime[i].tmin = 0.0f;
		prime[i].tmax = 10.0f;
		r[i].o = v3_add(o0, jit);
		r[i].d = d;
		r[i].tmin = tmin;
		r[i].tmax = (i & 1) ? tmax : 10.0f * tmax;   /* two lengths in one packet */
	}
	accel_occluded_packet(acc, tws(), prime, 8, po);
	int bad = 0;
	for (int i = 0; i < 8; i++)
		bad += (po[i] != 0) != (geom_brute_occluded(acc->scene, &prime[i]) != 0);
	accel_occluded_packet(acc, tws(), r, 8, got);
	for (int i = 0; i < 8; i++)
		bad += (got[i] != 0) != (geom_brute_occluded(acc->scene, &r[i]) != 0);
	T_CHECK(bad == 0, "shadow cache, %s, %s: %d of 16 lanes differ from brute force", layout, what, bad);
}

static void shadow_cache(void)
{
	static const int lay[2] = { ACCEL_FAST, ACCEL_COMPACT };
	struct tscene big, small;
	struct rng g = { 5 };
	ts_init(&big, 3 * 300 + 8, 304);
	for (int i = 0; i < 300; i++) {   /* ids 0-299 away from the rays, the sheets last */
		v3 c = v3_add(v3_make(0, 0, -20), v3_scale(rng_dir(&g), 5.0f));
		ts_tri(&big, ts_v(&big, c), ts_v(&big, v3_add(c, v3_make(0.3f, 0, 0))),
		       ts_v(&big, v3_add(c, v3_make(0, 0.3f, 0))));
	}
	for (int z = 1; z <= 2; z++) {    /* the front sheet at z = 1, the back one at z = 2 */
		uint32_t a = ts_v(&big, v3_make(-1, -1, (float)z)), b = ts_v(&big, v3_make(1, -1, (float)z));
		uint32_t c = ts_v(&big, v3_make(1, 1, (float)z)), d = ts_v(&big, v3_make(-1, 1, (float)z));
		ts_tri(&big, a, b, c);
		ts_tri(&big, a, c, d);
	}
	ts_init(&small, 3, 1);
	ts_tri(&small, ts_v(&small, v3_make(-1, -1, 1)), ts_v(&small, v3_make(1, -1, 1)),
	       ts_v(&small, v3_make(0, 1, 1)));
	for (int l = 0; l < 2; l++) {
		const char *name = accel_layout_name(lay[l]);
		struct tacc ta, tb;
		struct rt_err e;
		int ok = ta_build(&ta, &big.s, lay[l], &e) == 0;
		T_CHECK(ok, "shadow cache: %s build: %s", name, ok ? "" : e.msg);
		if (!ok)
			continue;
		v3 fwd = v3_make(0, 0, 1), back = v3_make(0, 0, -1);
		shadow_cache_case(&ta.acc, "stopping short of it", v3_make(0, 0, 0), fwd, 0.0f, 0.09f, name);
		shadow_cache_case(&ta.acc, "starting past it", v3_make(0, 0, 1.5f), fwd, 0.0f, 0.03f, name);
		shadow_cache_case(&ta.acc, "starting behind it, reaching the back sheet", v3_make(0, 0, 1.5f), fwd,
				  0.0f, 0.6f, name);
		shadow_cache_case(&ta.acc, "pointing away", v3_make(0, 0, 0.5f), back, 0.0f, 1.0f, name);
		shadow_cache_case(&ta.acc, "past it by tmin", v3_make(0, 0, 0), fwd, 1.5f, 1.8f, name);
		shadow_cache_case(&ta.acc, "past it by tmin, reaching the back sheet", v3_make(0, 0, 0), fwd, 1.5f,
				  2.5f, name);
		ok = ta_build(&tb, &small.s, lay[l], &e) == 0;
		T_CHECK(ok, "shadow cache: %s build of one triangle: %s", name, ok ? "" : e.msg);
		if (ok) {
			shadow_cache_case(&tb.acc, "after a larger scene", v3_make(0, 0, 0), fwd, 0.0f, 0.5f, name);
			ta_free(&tb);
		}
		ta_free(&ta);
	}
	ts_free(&big);
	ts_free(&small);
}

/* Closest hit: packets of 8 rays from one point within a degree, which
 * take the frustum test (accel_packet.c), with one odd lane each (tmax or
 * tmin NaN, an infinite direction, an empty interval) or none: the odd
 * lane must not reach the others through the frustum's shared bounds, so
 * every other lane gets accel_intersect's hit bit for bit. */
static void odd_camera_lanes(const struct scene *s)
{
	static const int lay[2] = { ACCEL_FAST, ACCEL_COMPACT };
	enum { N = 8 * 40 };
	struct ray rays[N];
	struct hit want[N], got[N];
	struct rng g = { 91 };
	v3 c = box3_centre(s->bounds), ext = v3_sub(s->bounds.hi, s->bounds.lo);
	float R = v3_len(ext) * 0.5f;
	for (int l = 0; l < 4; l++) {
		/* from outside the scene, then from its middle (where an odd lane
		 * also meets the scene's box and stays active) */
		v3 eye = l < 2 ? v3_add(c, v3_scale(v3_make(1.1f, 0.9f, 1.3f), 2.0f * R)) : c;
		struct tacc ta;
		struct rt_err e;
		int ok = ta_build(&ta, s, lay[l % 2], &e) == 0;
		T_CHECK(ok, "odd camera lanes: %s build: %s", accel_layout_name(lay[l % 2]), ok ? "" : e.msg);
		if (!ok)
			continue;
		for (int i = 0; i < N; i++) {
			struct ray *r = &rays[i];
			memset(r, 0, sizeof *r);
			r->o = eye;
			v3 aim = v3_add(c, v3_scale(rng_dir(&g), 0.3f * R));
			if (i % 8)   /* within a degree of the packet's first ray */
				aim = v3_add(v3_add(rays[i - i % 8].o, rays[i - i % 8].d), v3_scale(rng_dir(&g), 0.005f));
			r->d = v3_norm(v3_sub(aim, r->o));
			r->tmin = 0.0f;
			r->tmax = GL_INF;
		}
		for (int p = 0; p < N / 8; p++) {
			struct ray *r = &rays[8 * p + p % 8];
			switch (p % 5) {
			case 0: r->tmax = NAN; break;
			case 1: r->tmin = NAN; break;
			case 2: r->d = v3_make(copysignf(GL_INF, r->d.x), r->d.y, r->d.z); break;
			case 3: r->tmax = -1.0f; break;
			default: break;
			}
		}
		for (int i = 0; i < N; i++)
			accel_intersect(&ta.acc, &rays[i], &want[i]);
		for (int i = 0; i < N; i += 8)
			accel_intersect_packet(&ta.acc, tws(), &rays[i], 8, &got[i]);
		int bad = 0, hits = 0;
		for (int i = 0; i < N; i++) {
			int odd = i % 8 == (i / 8) % 8 && (i / 8) % 5 != 4;
			if (odd)
				continue;
			bad += memcmp(&got[i], &want[i], sizeof got[i]) != 0;
			hits += want[i].prim != PRIM_NONE;
		}
		T_CHECK(bad == 0 && hits > N / 4, "odd camera lanes from %s, %s packets: %d lanes differ from accel_intersect (%d hits)",
			l < 2 ? "outside" : "inside", accel_layout_name(lay[l % 2]), bad, hits);
		ta_free(&ta);
	}
}

/* Camera tiles as groups (accel_intersect_packet with more than a packet):
 * 8 packets of rays from one point within a degree of the group's first,
 * traced from outside the scene and from its middle, in calls of 64 rays,
 * short ones (the last packet partial) and past ACCEL_GROUP; some groups
 * graze the scene's silhouette (packets with no lane in its box), some
 * packets carry an odd lane (tmax NaN, an infinite direction: frustum8_make
 * then refuses the packet and the group goes packet by packet). Every
 * other lane must get accel_intersect's hit bit for bit. */
static void camera_groups(const struct scene *s)
{
	static const int lay[2] = { ACCEL_FAST, ACCEL_COMPACT };
	static const int calls[4] = { ACCEL_GROUP, 41, 2 * ACCEL_GROUP + 5, 16 };
	enum { N = 64 * 24 };
	static struct ray rays[N];
	static struct hit want[N], got[N];
	struct rng g = { 57 };
	v3 c = box3_centre(s->bounds), ext = v3_sub(s->bounds.hi, s->bounds.lo);
	float R = v3_len(ext) * 0.5f;
	for (int l = 0; l < 4; l++) {
		v3 eye = l < 2 ? v3_add(c, v3_scale(v3_make(-1.2f, 0.8f, 1.1f), 2.0f * R)) : c;
		struct tacc ta;
		struct rt_err e;
		int ok = ta_build(&ta, s, lay[l % 2], &e) == 0;
		T_CHECK(ok, "camera groups: %s build: %s", accel_layout_name(lay[l % 2]), ok ? "" : e.msg);
		if (!ok)
			continue;
		v3 aim0 = c;
		for (int i = 0; i < N; i++) {
			struct ray *r = &rays[i];
			memset(r, 0, sizeof *r);
			r->o = eye;
			if (i % 64 == 0)   /* every third group aimed at the scene's edge */
				aim0 = v3_add(c, v3_scale(rng_dir(&g), (i / 64) % 3 ? 0.3f * R : 0.98f * R));
			r->d = v3_norm(v3_sub(v3_add(aim0, v3_scale(rng_dir(&g), 0.005f * R)), r->o));
			r->tmin = (i / 64) % 4 == 1 ? 0.01f * R : 0.0f;
			r->tmax = i % 7 == 3 ? R : GL_INF;
		}
		for (int p = 0; p < N / 8; p++) {   /* an odd lane in a few packets */
			struct ray *r = &rays[8 * p + p % 8];
			if (p % 11 == 0)
				r->tmax = NAN;
			else if (p % 13 == 0)
				r->d = v3_make(copysignf(GL_INF, r->d.x), r->d.y, r->d.z);
		}
		for (int i = 0; i < N; i++)
			accel_intersect(&ta.acc, &rays[i], &want[i]);
		memset(got, 0xAB, sizeof got);
		for (int i = 0, q = 0; i < N; q++) {
			int n = calls[q % 4] < N - i ? calls[q % 4] : N - i;
			accel_intersect_packet(&ta.acc, tws(), &rays[i], n, &got[i]);
			i += n;
		}
		int bad = 0, hits = 0;
		for (int i = 0; i < N; i++) {
			int p = i / 8;
			if (i % 8 == p % 8 && (p % 11 == 0 || p % 13 == 0))
				continue;
			bad += memcmp(&got[i], &want[i], sizeof got[i]) != 0;
			hits += want[i].prim != PRIM_NONE;
		}
		T_CHECK(bad == 0 && hits > N / 4 && hits < N, "camera groups from %s, %s: %d lanes differ from accel_intersect (%d hits of %d)",
			l < 2 ? "outside" : "inside", accel_layout_name(lay[l % 2]), bad, hits, N);
		ta_free(&ta);
	}
}

int main(void)
{
	int em = t_emulated();
	struct tscene ts;
	ts_synthetic(&ts, 1, em ? 400 : 3000, 1);
	odd_rays(&ts.s);
	odd_camera_lanes(&ts.s);
	camera_groups(&ts.s);
	shadow_cache();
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
	ts_slivers(&ts, 5, 1100, 64, 0.3f);
	double refs = run_scene("slivers", &ts.s, em ? 2000 : 20000, em ? 8 : 32, em ? 100 : 500, 30);
	T_CHECK(refs > 1.01, "slivers: spatial splits cut the long triangles (%.3f references per triangle)", refs);
	ts_free(&ts);
	/* 1500 of them through the centre: a plane there would cut more than
	 * the references left in the budget, so spatial splits are priced but
	 * do not fit (nodes of 1228 and 1212 references), and those nodes
	 * take their object split after all */
	ts_slivers(&ts, 6, 300, 1500, 0.02f);
	refs = run_scene("crowded slivers", &ts.s, em ? 2000 : 20000, em ? 8 : 32, em ? 100 : 500, 32);
	T_CHECK(refs > 1.01, "crowded slivers: spatial splits cut the long triangles (%.3f references per triangle)", refs);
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
