/* test_accel_wt.c - the watertight triangle test (Woop, Benthin, Wald 2013).
 *
 * A jittered triangulated square (every interior edge shared by two
 * triangles) is shot with rays aimed exactly at points of shared edges and
 * at shared vertices: the watertight test must never let one through, where
 * Möller-Trumbore may (its count is printed, not asserted). Away from edges
 * it must agree with Möller-Trumbore (geom_tri). Leaks are counted apart for
 * rays at shared vertices and at points of shared edges. The same rays go
 * through accel_intersect / packets / streams: built with
 * -DGLINT_WATERTIGHT=1 the kernels use the watertight test and must leak
 * none; otherwise their (Möller-Trumbore) count is printed. */
#include "test_accel_util.h"

#ifndef GLINT_WATERTIGHT
#define GLINT_WATERTIGHT 0
#endif

#define G 12

static void grid(struct tscene *t, struct rng *g)
{
	ts_init(t, (G + 1) * (G + 1), 2 * G * G);
	for (int j = 0; j <= G; j++)
		for (int i = 0; i <= G; i++) {
			float x = -1.0f + 2.0f * (float)i / G, y = -1.0f + 2.0f * (float)j / G;
			if (i > 0 && i < G && j > 0 && j < G) {   /* jitter the interior */
				x += rng_range(g, -0.3f, 0.3f) / G;
				y += rng_range(g, -0.3f, 0.3f) / G;
			}
			/* a tilted plane so that no coordinate is trivially exact */
			ts_v(t, v3_make(x, y, 0.3f * x - 0.2f * y + 0.05f));
		}
	for (int j = 0; j < G; j++)
		for (int i = 0; i < G; i++) {
			uint32_t a = (uint32_t)(j * (G + 1) + i);
			if ((i + j) & 1) {
				ts_tri(t, a, a + 1, a + G + 2);
				ts_tri(t, a, a + G + 2, a + G + 1);
			} else {
				ts_tri(t, a, a + 1, a + G + 1);
				ts_tri(t, a + 1, a + G + 2, a + G + 1);
			}
		}
}

static int brute_wt(const struct scene *s, const struct ray *r)
{
	for (uint32_t k = 0; k < s->ntris; k++) {
		const uint32_t *i = s->tri + 3 * k;
		float t, u, v;
		if (accel_tri_watertight(r, s->pos[i[0]], s->pos[i[1]], s->pos[i[2]], &t, &u, &v))
			return 1;
	}
	return 0;
}

static int brute_mt(const struct scene *s, const struct ray *r)
{
	struct hit h;
	return geom_brute_intersect(s, r, &h);
}

int main(void)
{
	int em = t_emulated();
	struct rng g = { 77 };
	struct tscene ts;
	grid(&ts, &g);
	const struct scene *s = &ts.s;
	int n = em ? 1500 : 40000;
	struct ray *rays = malloc((size_t)n * sizeof *rays);
	for (int i = 0; i < n; i++) {
		/* an interior edge: both of its endpoints interior or on a row/column
		 * strictly inside; aim at a point on it or at an interior vertex */
		uint32_t k = rng_u32(&g) % s->ntris;
		const uint32_t *tri = s->tri + 3 * k;
		int e = (int)(rng_u32(&g) % 3);
		v3 a = s->pos[tri[e]], b = s->pos[tri[(e + 1) % 3]];
		v3 q;
		if (i % 5 == 0) {
			q = a;
		} else {
			float f = rng_f(&g);
			q = v3_add(a, v3_scale(v3_sub(b, a), f));
		}
		if (fabsf(q.x) > 0.95f || fabsf(q.y) > 0.95f) {   /* keep off the border */
			i--;
			continue;
		}
		struct ray *r = &rays[i];
		memset(r, 0, sizeof *r);
		r->o = v3_add(q, v3_scale(rng_dir(&g), 3.0f));
		r->d = v3_sub(q, r->o);
		r->tmin = 0.0f;
		r->tmax = GL_INF;
		r->time = 0.0f;
	}
	/* leaks by kind: [0] rays at a shared vertex (every 5th), [1] at a point of a shared edge */
	int leak_wt[2] = { 0, 0 }, leak_mt[2] = { 0, 0 }, nkind[2] = { 0, 0 };
	for (int i = 0; i < n; i++) {
		int kind = i % 5 != 0;
		nkind[kind]++;
		leak_wt[kind] += !brute_wt(s, &rays[i]);
		leak_mt[kind] += !brute_mt(s, &rays[i]);
	}
	T_CHECK(leak_wt[0] + leak_wt[1] == 0, "watertight: %d of %d rays at shared edges/vertices pass through",
		leak_wt[0] + leak_wt[1], n);
	printf("# edge rays: watertight leaks %d, Moller-Trumbore leaks %d of %d\n", leak_wt[0] + leak_wt[1],
	       leak_mt[0] + leak_mt[1], n);
	printf("#   at shared vertices: watertight %d, Moller-Trumbore %d of %d; at shared edges: %d, %d of %d\n",
	       leak_wt[0], leak_mt[0], nkind[0], leak_wt[1], leak_mt[1], nkind[1]);
	/* the test must be able to fail: Möller-Trumbore does leak here */
	T_CHECK(leak_mt[0] + leak_mt[1] > 0, "Moller-Trumbore leaks no edge ray: the rays do not aim at edges");

	/* agreement with Möller-Trumbore away from edges */
	int bad = 0, cmp = 0;
	for (int i = 0; i < n; i++) {
		struct ray r = rays[i];
		r.d = v3_add(r.d, v3_scale(rng_dir(&g), 0.3f));
		for (uint32_t k = 0; k < s->ntris; k++) {
			const uint32_t *ti = s->tri + 3 * k;
			float t0, u0, v0, t1, u1, v1;
			int a = geom_tri(&r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t0, &u0, &v0);
			int b = accel_tri_watertight(&r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t1, &u1, &v1);
			if (a && fminf(fminf(u0, v0), 1.0f - u0 - v0) > 1e-3f) {
				cmp++;
				/* both tests lose accuracy as 1/cos of the incidence angle */
				v3 nn = v3_cross(v3_sub(s->pos[ti[1]], s->pos[ti[0]]), v3_sub(s->pos[ti[2]], s->pos[ti[0]]));
				float c = fabsf(v3_dot(nn, r.d)) / (v3_len(nn) * v3_len(r.d));
				float tol = 4e-6f / c;
				if (!b || fabsf(t1 - t0) > tol * fabsf(t0) || fabsf(u1 - u0) > tol || fabsf(v1 - v0) > tol)
					bad++;
			} else if (b && !a && fminf(fminf(u1, v1), 1.0f - u1 - v1) > 1e-3f) {
				bad++;
			}
		}
	}
	T_CHECK(bad == 0 && cmp > n / 2, "watertight vs Moller-Trumbore inside triangles: %d of %d differ", bad, cmp);
	/* tmin / tmax limits */
	{
		struct ray r = rays[1];
		float t, u, v;
		int k0 = -1;
		for (uint32_t k = 0; k < s->ntris && k0 < 0; k++) {
			const uint32_t *ti = s->tri + 3 * k;
			if (accel_tri_watertight(&r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t, &u, &v))
				k0 = (int)k;
		}
		T_CHECK(k0 >= 0, "edge ray hits");
		if (k0 >= 0) {
			const uint32_t *ti = s->tri + 3 * k0;
			float t2;
			r.tmax = nextafterf(t, 0.0f);
			T_CHECK(!accel_tri_watertight(&r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t2, &u, &v),
				"tmax just below t rejects");
			r.tmax = t;
			T_CHECK(accel_tri_watertight(&r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t2, &u, &v) && t2 == t,
				"tmax = t accepts");
		}
	}

	/* The accelerator's kernels with the build's triangle test (watertight
	 * with -DGLINT_WATERTIGHT=1, else Möller-Trumbore): the watertight
	 * build must leak nothing; the other's count is printed. */
	const int layouts[2] = { ACCEL_FAST, ACCEL_COMPACT };
	for (int l = 0; l < 2; l++) {
		struct tacc ta;
		struct rt_err err;
		T_CHECK(ta_build(&ta, s, layouts[l], &err) == 0, "build");
		struct hit *h = malloc((size_t)n * sizeof *h);
		uint8_t *o = malloc((size_t)n);
		/* closest and any hit: single rays, packets (every lane), streams */
		int leaks[6] = { 0, 0, 0, 0, 0, 0 };
		for (int i = 0; i < n; i++) {
			struct hit hh;
			leaks[0] += !accel_intersect(&ta.acc, &rays[i], &hh);
			leaks[1] += !accel_occluded(&ta.acc, &rays[i]);
		}
		int np = n / ACCEL_PACKET * ACCEL_PACKET;
		for (int i = 0; i < np; i += ACCEL_PACKET) {
			accel_intersect_packet(&ta.acc, tws(), &rays[i], ACCEL_PACKET, &h[i]);
			accel_occluded_packet(&ta.acc, tws(), &rays[i], ACCEL_PACKET, &o[i]);
		}
		for (int i = 0; i < np; i++) {
			leaks[2] += h[i].prim == PRIM_NONE;
			leaks[3] += !o[i];
		}
		accel_intersect_stream(&ta.acc, tws(), rays, h, n);
		accel_occluded_stream(&ta.acc, tws(), rays, o, n);
		for (int i = 0; i < n; i++) {
			leaks[4] += h[i].prim == PRIM_NONE;
			leaks[5] += !o[i];
		}
		printf("# %s kernels (%s), closest/any hit: single %d/%d, packet %d/%d, stream %d/%d of %d edge rays leak\n",
		       accel_layout_name(layouts[l]), GLINT_WATERTIGHT ? "watertight" : "Moller-Trumbore", leaks[0],
		       leaks[1], leaks[2], leaks[3], leaks[4], leaks[5], n);
		int all = leaks[0] + leaks[1] + leaks[2] + leaks[3] + leaks[4] + leaks[5];
		if (GLINT_WATERTIGHT)
			T_CHECK(all == 0, "%s: accel kernels leak %d edge rays", accel_layout_name(layouts[l]), all);
		free(h); free(o);
		ta_free(&ta);
	}
	free(rays);
	ts_free(&ts);
	return t_done();
}
