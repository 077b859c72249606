/* test_geom.c - vectors, boxes, the arena and the reference intersections. */
#include "t.h"
#include "../src/vec.h"
#include "../src/geom.h"
#include "../src/arena.h"
#include "../src/smp.h"
#include "../src/load.h"
#include <stdlib.h>
#include <string.h>

static void vectors(void)
{
	v3 a = v3_make(1, 2, 3), b = v3_make(-4, 5, 0.5f);
	T_CHECK(v3_dot(a, b) == 1 * -4 + 2 * 5 + 3 * 0.5f, "dot");
	v3 c = v3_cross(a, b);
	T_NEAR(v3_dot(c, a), 0.0, 1e-5, "cross is orthogonal to a");
	T_NEAR(v3_dot(c, b), 0.0, 1e-5, "cross is orthogonal to b");
	T_CHECK(v3_cross(v3_make(1, 0, 0), v3_make(0, 1, 0)).z == 1.0f, "x cross y = z (right-handed)");
	T_NEAR(v3_len(v3_norm(b)), 1.0, 1e-6, "normalize");
	/* Duff et al. basis: orthonormal for normals all over the sphere, including the poles */
	int bad = 0;
	for (int i = 0; i < 2000; i++) {
		float u = smp_to_float(smp_hash(2 * i)), v = smp_to_float(smp_hash(2 * i + 1));
		float z = 1 - 2 * u, r = sqrtf(fmaxf(0, 1 - z * z)), phi = 2 * GL_PI * v;
		v3 n = v3_make(r * cosf(phi), r * sinf(phi), z);
		if (i == 0) n = v3_make(0, 0, 1);
		if (i == 1) n = v3_make(0, 0, -1);
		v3 t, s;
		v3_basis(n, &t, &s);
		if (fabsf(v3_dot(t, n)) > 1e-5f || fabsf(v3_dot(s, n)) > 1e-5f || fabsf(v3_dot(t, s)) > 1e-5f ||
		    fabsf(v3_len(t) - 1) > 1e-5f || fabsf(v3_len(s) - 1) > 1e-5f ||
		    v3_dot(v3_cross(t, s), n) < 0.999f)
			bad++;
	}
	T_CHECK(bad == 0, "orthonormal right-handed basis: %d of 2000 bad", bad);
	box3 bx = box3_grow(box3_grow(box3_empty(), v3_make(0, 0, 0)), v3_make(1, 2, 3));
	T_NEAR(box3_area(bx), 2 * (2 + 6 + 3), 0, "box surface area");
	T_CHECK(box3_area(box3_empty()) == 0.0f, "empty box has no area");
}

static void arena(void)
{
	static unsigned char mem[256];
	struct arena a;
	arena_init(&a, mem, sizeof mem);
	void *p = arena_alloc(&a, 10, 1);
	void *q = arena_alloc(&a, 16, 64);
	T_CHECK(p && q && ((uintptr_t)q & 63) == 0, "aligned allocation");
	size_t m = arena_mark(&a);
	T_CHECK(arena_alloc(&a, 1000, 8) == NULL, "an allocation larger than the block fails");
	T_CHECK(arena_mark(&a) == m, "a failed allocation takes nothing");
	void *r = arena_alloc(&a, 8, 8);
	arena_reset(&a, m);
	T_CHECK(arena_alloc(&a, 8, 8) == r, "reset gives the scratch back");
	T_CHECK(a.peak >= a.used && a.peak <= a.size, "peak is tracked");
	/* arena_need bounds the worst case */
	arena_init(&a, mem + 1, 200);
	int ok = 1;
	for (size_t al = 1; al <= 64; al *= 2) {
		size_t before = a.used;
		if (!arena_alloc(&a, 3, al) || a.used - before > arena_need(3, al))
			ok = 0;
	}
	T_CHECK(ok, "arena_need(size, align) bounds what arena_alloc takes");
}

static void triangle(void)
{
	v3 p0 = v3_make(0, 0, 0), p1 = v3_make(1, 0, 0), p2 = v3_make(0, 1, 0);
	struct ray r = { v3_make(0.25f, 0.5f, 2), 0, v3_make(0, 0, -1), GL_INF, 0 };
	float t, u, v;
	T_CHECK(geom_tri(&r, p0, p1, p2, &t, &u, &v) == 1, "hit from the front");
	T_CHECK(t == 2.0f && u == 0.25f && v == 0.5f, "t=2 u=.25 v=.5: got %g %g %g", t, u, v);
	r.d = v3_make(0, 0, 1);
	T_CHECK(geom_tri(&r, p0, p1, p2, &t, &u, &v) == 0, "behind the origin: no hit");
	r.o = v3_make(0.25f, 0.5f, -2);
	T_CHECK(geom_tri(&r, p0, p1, p2, &t, &u, &v) == 1, "two-sided: hit from the back");
	r.tmax = 1.5f;
	T_CHECK(geom_tri(&r, p0, p1, p2, &t, &u, &v) == 0, "tmax excludes the hit");
	r.tmax = GL_INF;
	r.o = v3_make(0.75f, 0.5f, -2);
	T_CHECK(geom_tri(&r, p0, p1, p2, &t, &u, &v) == 0, "outside the edge u+v>1");
	r.o = v3_make(0, 0, 1), r.d = v3_make(1, 0, 0);
	T_CHECK(geom_tri(&r, p0, p1, p2, &t, &u, &v) == 0, "parallel ray misses");
}

static void shapes(void)
{
	struct shape sp = { SHAPE_SPHERE, 0, { 0, 0, 2 }, 1.0f, { 0, 0, 0 }, { 0, 0, 0 } };
	struct ray r = { v3_make(0, 0, 0), 0, v3_make(0, 0, 1), GL_INF, 0 };
	float t;
	T_CHECK(geom_shape(&r, &sp, &t) && t == 1.0f, "sphere front at t=1: %g", t);
	r.o = v3_make(0, 0, 2);
	T_CHECK(geom_shape(&r, &sp, &t) && t == 1.0f, "from the centre: exit at t=1: %g", t);
	r.o = v3_make(0, 1.0001f, -5);
	T_CHECK(!geom_shape(&r, &sp, &t), "passes just outside");
	/* far away: the careful form keeps precision where the naive quadratic loses it */
	struct shape small = { SHAPE_SPHERE, 0, { 0, 0, 1e4f }, 0.01f, { 0, 0, 0 }, { 0, 0, 0 } };
	r.o = v3_make(0, 0, 0), r.d = v3_make(0, 0, 1);
	T_CHECK(geom_shape(&r, &small, &t) && fabsf(t - (1e4f - 0.01f)) < 1e-3f,
		"small far sphere: t=%.6f want %.6f", t, 1e4 - 0.01);
	/* motion: the centre moves by vel over the shutter */
	struct shape mv = sp;
	mv.vel = v3_make(10, 0, 0);
	r.o = v3_make(5, 0, 0);
	r.time = 0.5f;
	T_CHECK(geom_shape(&r, &mv, &t) && t == 1.0f, "moving sphere at time 0.5");
	r.time = 0.0f;
	T_CHECK(!geom_shape(&r, &mv, &t), "not there at time 0");
	struct shape dk = { SHAPE_DISK, 0, { 0, 0, 1 }, 0.5f, { 0, 0, -1 }, { 0, 0, 0 } };
	r.o = v3_make(0.3f, 0.3f, 0), r.d = v3_make(0, 0, 1);
	T_CHECK(geom_shape(&r, &dk, &t) && t == 1.0f, "disk hit");
	r.o = v3_make(0.4f, 0.4f, 0);
	T_CHECK(!geom_shape(&r, &dk, &t), "outside the disk radius");
}

/* The loader's per-triangle error bounds (scene.tri_err) are what
 * geom_surface computes without them, bit for bit: the same surface record
 * for hits all over every triangle of the scenes, with the cache and with it
 * cleared (a hand-built scene's NULL). */
static void tri_err_cache(void)
{
	static const char *paths[] = { "scenes/cornell.scn", "scenes/veach-mis.scn", "scenes/glossy.scn" };
	for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++) {
		struct scene_counts c;
		struct rt_err e;
		struct scene s;
		struct arena a;
		if (load_count(paths[i], NULL, &c, &e)) {
			T_SKIP("%s: %s", paths[i], e.msg);
			continue;
		}
		size_t bytes = load_bytes(&c);
		void *block = malloc(bytes ? bytes : 1);
		arena_init(&a, block, bytes);
		if (load_store(paths[i], NULL, &c, &a, &s, &e)) {
			T_CHECK(0, "%s loads: %s", paths[i], e.msg);
			free(block);
			continue;
		}
		T_CHECK(s.ntris == 0 || s.tri_err, "%s: the loader keeps %u triangles' error bounds", paths[i], s.ntris);
		uint32_t bad = 0, n = 0, state = 12345u;
		for (uint32_t k = 0; k < s.ntris; k++) {
			const uint32_t *t = s.tri + 3 * k;
			if (s.tri_err[k] != geom_err(geom_tri_scale(s.pos[t[0]], s.pos[t[1]], s.pos[t[2]])))
				bad++;
			for (int j = 0; j < 16; j++, n++) {
				state = state * 1664525u + 1013904223u;
				float u = (float)(state >> 8) * 0x1p-24f;
				state = state * 1664525u + 1013904223u;
				float v = (float)(state >> 8) * 0x1p-24f * (1.0f - u);
				/* the inset's edge cases too: hits on and near the edges */
				if (j < 4)
					u = j & 1 ? 0.0f : 1e-7f, v = j & 2 ? 1.0f - u : 0.5f;
				struct hit h = { 1.0f, k, u, v };
				struct ray r = { v3_make(0, 0, 0), 0, v3_make(0.3f, -0.5f, 0.81f), GL_INF, 0 };
				struct surf a1, a2;
				geom_surface(&s, &r, &h, &a1);
				float *keep = s.tri_err;
				s.tri_err = NULL;
				geom_surface(&s, &r, &h, &a2);
				s.tri_err = keep;
				if (memcmp(&a1.p, &a2.p, sizeof a1.p) || a1.err != a2.err || memcmp(&a1.ng, &a2.ng, sizeof a1.ng) ||
				    memcmp(&a1.ns, &a2.ns, sizeof a1.ns) || a1.front != a2.front)
					bad++;
			}
		}
		T_CHECK(bad == 0, "%s: cached and computed error bounds give the same surface (%u of %u hits and "
			"bounds differ)", paths[i], bad, n + s.ntris);
		free(block);
	}
}

int main(void)
{
	vectors();
	arena();
	triangle();
	shapes();
	tri_err_cache();
	return t_done();
}
