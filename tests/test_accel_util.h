/* test_accel_util.h - scenes and rays for the BVH / traversal tests.
 *
 * Synthetic scenes are always available; the shared meshes are read by a
 * small private OBJ reader (v and f lines, fan triangulation, as the scene
 * loader does) so these tests do not depend on the scene module. Rays come
 * in families that stress the edge cases: random, zero direction components
 * (both signs of zero), origins inside node boxes, tmax exactly at a hit and
 * just before it, and rays lying in axis planes of the geometry. */
#ifndef TEST_ACCEL_UTIL_H
#define TEST_ACCEL_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "t.h"
#include "../src/accel.h"
#include "../src/accel_leaf.h"
#include "../src/bvh.h"
#include "../src/geom.h"
#include "tws.h"

/* ---- random numbers (PCG32, O'Neill 2014) ---- */
struct rng { uint64_t s; };
static inline uint32_t rng_u32(struct rng *r)
{
	uint64_t old = r->s;
	r->s = old * 6364136223846793005ULL + 1442695040888963407ULL;
	uint32_t x = (uint32_t)(((old >> 18) ^ old) >> 27), rot = (uint32_t)(old >> 59);
	return (x >> rot) | (x << ((-rot) & 31));
}
static inline float rng_f(struct rng *r) { return (float)(rng_u32(r) >> 8) * (1.0f / 16777216.0f); }
static inline float rng_range(struct rng *r, float a, float b) { return a + (b - a) * rng_f(r); }
static inline v3 rng_dir(struct rng *r)
{
	for (;;) {
		v3 d = v3_make(rng_range(r, -1, 1), rng_range(r, -1, 1), rng_range(r, -1, 1));
		float l = v3_dot(d, d);
		if (l > 1e-4f && l <= 1.0f)
			return v3_scale(d, 1.0f / sqrtf(l));
	}
}

/* ---- scenes (malloc'd: tests may) ---- */
struct tscene {
	struct scene s;
	uint32_t cap_pos, cap_tri;
};

static inline void ts_init(struct tscene *t, uint32_t cap_pos, uint32_t cap_tri)
{
	memset(t, 0, sizeof *t);
	t->cap_pos = cap_pos ? cap_pos : 1;
	t->cap_tri = cap_tri ? cap_tri : 1;
	t->s.pos = calloc(t->cap_pos, sizeof(v3));
	t->s.tri = calloc(3 * (size_t)t->cap_tri, sizeof(uint32_t));
	t->s.tri_mat = calloc(t->cap_tri, sizeof(uint16_t));
	t->s.shapes = calloc(32, sizeof(struct shape));
	t->s.bounds = box3_empty();
}

static inline void ts_free(struct tscene *t)
{
	free(t->s.pos); free(t->s.tri); free(t->s.tri_mat); free(t->s.shapes);
	memset(t, 0, sizeof *t);
}

static inline uint32_t ts_v(struct tscene *t, v3 p)
{
	if (t->s.npos >= t->cap_pos) {
		t->cap_pos *= 2;
		t->s.pos = realloc(t->s.pos, t->cap_pos * sizeof(v3));
	}
	t->s.bounds = box3_grow(t->s.bounds, p);
	t->s.pos[t->s.npos] = p;
	return t->s.npos++;
}

static inline void ts_tri(struct tscene *t, uint32_t a, uint32_t b, uint32_t c)
{
	if (t->s.ntris >= t->cap_tri) {
		t->cap_tri *= 2;
		t->s.tri = realloc(t->s.tri, 3 * (size_t)t->cap_tri * sizeof(uint32_t));
		t->s.tri_mat = realloc(t->s.tri_mat, t->cap_tri * sizeof(uint16_t));
	}
	uint32_t *p = t->s.tri + 3 * t->s.ntris;
	p[0] = a; p[1] = b; p[2] = c;
	t->s.tri_mat[t->s.ntris++] = 0;
}

static inline void ts_sphere(struct tscene *t, v3 c, float r, v3 vel)
{
	struct shape *sh = &t->s.shapes[t->s.nshapes++];
	memset(sh, 0, sizeof *sh);
	sh->kind = SHAPE_SPHERE; sh->c = c; sh->r = r; sh->vel = vel;
}

static inline void ts_disk(struct tscene *t, v3 c, float r, v3 n)
{
	struct shape *sh = &t->s.shapes[t->s.nshapes++];
	memset(sh, 0, sizeof *sh);
	sh->kind = SHAPE_DISK; sh->c = c; sh->r = r; sh->n = v3_norm(n);
}

/* Random triangles of varied sizes in [-1,1]^3, some exact duplicates (equal
 * t: the lower id must win), an axis-aligned grid of quads sharing edges (flat
 * boxes, rays in their plane), a few long thin slivers, and shapes. */
static inline void ts_synthetic(struct tscene *t, uint32_t seed, uint32_t nrand, int with_shapes)
{
	struct rng r = { 0x9E3779B97F4A7C15ULL ^ seed };
	ts_init(t, 4 * nrand + 256, 2 * nrand + 256);
	for (uint32_t i = 0; i < nrand; i++) {
		v3 c = v3_make(rng_range(&r, -1, 1), rng_range(&r, -1, 1), rng_range(&r, -1, 1));
		float sz = (i % 7 == 0) ? 0.5f : 0.08f;
		uint32_t a = ts_v(t, v3_add(c, v3_scale(rng_dir(&r), sz * rng_f(&r))));
		uint32_t b = ts_v(t, v3_add(c, v3_scale(rng_dir(&r), sz * rng_f(&r))));
		uint32_t d = ts_v(t, v3_add(c, v3_scale(rng_dir(&r), sz * rng_f(&r))));
		ts_tri(t, a, b, d);
		if (i % 50 == 0)
			ts_tri(t, a, b, d);                 /* exact duplicate */
		if (i % 97 == 0)
			ts_tri(t, d, a, b);                 /* same triangle, rotated */
	}
	/* 6x6 grid in the plane y = -0.25 and a wall x = 0.5 */
	uint32_t g0 = t->s.npos;
	for (int j = 0; j <= 6; j++)
		for (int i = 0; i <= 6; i++)
			ts_v(t, v3_make(-0.75f + 0.25f * (float)i, -0.25f, -0.75f + 0.25f * (float)j));
	for (int j = 0; j < 6; j++)
		for (int i = 0; i < 6; i++) {
			uint32_t a = g0 + (uint32_t)(j * 7 + i);
			ts_tri(t, a, a + 1, a + 8);
			ts_tri(t, a, a + 8, a + 7);
		}
	uint32_t w0 = ts_v(t, v3_make(0.5f, -1, -1)), w1 = ts_v(t, v3_make(0.5f, 1, -1));
	uint32_t w2 = ts_v(t, v3_make(0.5f, 1, 1)), w3 = ts_v(t, v3_make(0.5f, -1, 1));
	ts_tri(t, w0, w1, w2);
	ts_tri(t, w0, w2, w3);
	for (int i = 0; i < 8; i++) {   /* slivers */
		float y = -0.9f + 0.2f * (float)i;
		uint32_t a = ts_v(t, v3_make(-1, y, -0.9f)), b = ts_v(t, v3_make(1, y + 1e-3f, -0.9f));
		uint32_t c = ts_v(t, v3_make(1, y, -0.9f + 1e-4f));
		ts_tri(t, a, b, c);
	}
	if (with_shapes) {
		ts_sphere(t, v3_make(0.2f, 0.3f, 0.1f), 0.2f, v3_make(0, 0, 0));
		ts_sphere(t, v3_make(-0.5f, 0.5f, -0.2f), 0.15f, v3_make(0.3f, 0, 0));  /* moving */
		ts_disk(t, v3_make(0, 0.8f, 0), 0.3f, v3_make(0, -1, 0));
	}
}

/* ts_synthetic's scene with nlong more triangles a little wider than a
 * hair, each across the whole box in its own direction, through a point
 * within spread of the centre: what spatial splits are for. */
static inline void ts_slivers(struct tscene *t, uint32_t seed, uint32_t nrand, uint32_t nlong, float spread)
{
	ts_synthetic(t, seed, nrand, 0);
	struct rng r = { 0x51u ^ seed };
	for (uint32_t i = 0; i < nlong; i++) {
		v3 d = rng_dir(&r), o = v3_scale(v3_make(rng_range(&r, -1, 1), rng_range(&r, -1, 1), rng_range(&r, -1, 1)), spread);
		v3 side = v3_scale(rng_dir(&r), 0.01f);
		uint32_t a = ts_v(t, v3_sub(o, v3_scale(d, 1.6f))), b = ts_v(t, v3_add(o, v3_scale(d, 1.6f)));
		uint32_t c = ts_v(t, v3_add(v3_add(o, v3_scale(d, 1.5f)), side));
		ts_tri(t, a, b, c);
	}
}

/* Private OBJ reader: v and f (v, v/t, v//n, v/t/n, negative indices), fans. */
static inline int ts_obj(struct tscene *t, const char *path)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return -1;
	ts_init(t, 1 << 16, 1 << 16);
	char line[4096];
	uint32_t idx[256];
	while (fgets(line, sizeof line, f)) {
		if (line[0] == 'v' && line[1] == ' ') {
			float x, y, z;
			if (sscanf(line + 2, "%f %f %f", &x, &y, &z) == 3)
				ts_v(t, v3_make(x, y, z));
		} else if (line[0] == 'f' && line[1] == ' ') {
			int n = 0;
			char *p = line + 2;
			for (;;) {
				while (*p == ' ' || *p == '\t') p++;
				if (*p == 0 || *p == '\n' || *p == '\r') break;
				long k = strtol(p, &p, 10);
				while (*p && *p != ' ' && *p != '\t' && *p != '\n') p++;
				if (n < 256)
					idx[n++] = (uint32_t)(k < 0 ? (long)t->s.npos + k : k - 1);
			}
			for (int i = 1; i + 1 < n; i++)
				ts_tri(t, idx[0], idx[i], idx[i + 1]);
		}
	}
	fclose(f);
	return 0;
}

/* Arena sized by the memory plan. */
struct tacc {
	struct accel acc;
	struct arena ar;
	void *block;
};

static inline int ta_build_q(struct tacc *ta, const struct scene *s, int layout, int quality, struct rt_err *e)
{
	struct scene_counts c;
	memset(&c, 0, sizeof c);
	c.ntris = s->ntris;
	size_t need = accel_bytes(&c, (enum accel_quality)quality) + accel_scratch_bytes(&c, (enum accel_quality)quality);
	ta->block = malloc(need);
	arena_init(&ta->ar, ta->block, need);
	return accel_build_layout(&ta->acc, s, (enum accel_layout)layout, (enum accel_quality)quality, &ta->ar, e);
}

static inline int ta_build(struct tacc *ta, const struct scene *s, int layout, struct rt_err *e)
{
	return ta_build_q(ta, s, layout, ACCEL_QUALITY_HIGH, e);
}

static inline void ta_free(struct tacc *ta) { free(ta->block); ta->block = NULL; }

/* ---- rays ---- */
static inline int hit_same(const struct hit *a, const struct hit *b)
{
	if (a->prim != b->prim)
		return 0;
	if (a->prim == PRIM_NONE)
		return 1;
	return memcmp(&a->t, &b->t, 4) == 0 && memcmp(&a->u, &b->u, 4) == 0 &&
	       memcmp(&a->v, &b->v, 4) == 0;
}

/* A triangle hit that Möller-Trumbore reports although the hit point is
 * off the triangle (beyond the BVH padding): the ray lies (nearly) in the
 * triangle's plane, det ~ 0 and t is noise. No bounding-box hierarchy can
 * find these; the comparisons below accept a different answer only then. */
static inline int hit_ghost(const struct scene *s, const struct ray *r, const struct hit *h)
{
	if (h->prim == PRIM_NONE || (h->prim & PRIM_SHAPE))
		return 0;
	const uint32_t *t = s->tri + 3 * h->prim;
	box3 b = box3_empty();
	for (int c = 0; c < 3; c++)
		b = box3_grow(b, s->pos[t[c]]);
	v3 pad = v3_splat(bvh_pad(s));
	b.lo = v3_sub(b.lo, pad);
	b.hi = v3_add(b.hi, pad);
	v3 p = v3_madd(r->o, r->d, h->t);
	return p.x < b.lo.x || p.y < b.lo.y || p.z < b.lo.z || p.x > b.hi.x || p.y > b.hi.y || p.z > b.hi.z;
}

/* got differs from the brute-force want only because want is a ghost hit,
 * and got is itself a hit brute force would accept, not nearer. */
static inline int hit_ghost_ok(const struct scene *s, const struct ray *r, const struct hit *got,
			       const struct hit *want)
{
	if (!hit_ghost(s, r, want))
		return 0;
	if (got->prim == PRIM_NONE)
		return 1;
	if (!(got->t >= want->t))
		return 0;
	if (got->prim & PRIM_SHAPE)
		return 1;
	float t, u, v;
	return accel_tri_ref(s, r, got->prim, &t, &u, &v) && t == got->t;
}

/* Hits agree within rel (ties between coincident triangles allowed: the same
 * t with another prim that the brute force also hits at that t). */
static inline int hit_close(const struct scene *s, const struct ray *r, const struct hit *a,
		     const struct hit *b, float rel)
{
	if ((a->prim == PRIM_NONE) != (b->prim == PRIM_NONE))
		return 0;
	if (a->prim == PRIM_NONE)
		return 1;
	if (!(fabsf(a->t - b->t) <= rel * fmaxf(fabsf(b->t), 1e-30f)))
		return 0;
	if (a->prim == b->prim)
		return 1;
	/* a different prim at (nearly) the same t: it must really be hit there */
	if (a->prim & PRIM_SHAPE)
		return 0;
	float t, u, v;
	struct ray rr = *r;
	return accel_tri_ref(s, &rr, a->prim, &t, &u, &v) && fabsf(t - b->t) <= rel * fabsf(b->t);
}

/* One of several ray families over box bb; i picks the family. */
static inline struct ray ray_family(struct rng *g, const struct scene *s, box3 bb, uint32_t i)
{
	struct ray r;
	memset(&r, 0, sizeof r);
	v3 c = box3_centre(bb), ext = v3_sub(bb.hi, bb.lo);
	float R = v3_len(ext) * 0.5f + 1e-6f;
	r.tmin = 0.0f;
	r.tmax = GL_INF;
	r.time = rng_f(g);
	switch (i % 8) {
	case 0: /* from outside towards the middle */
		r.o = v3_add(c, v3_scale(rng_dir(g), 2.0f * R));
		r.d = v3_norm(v3_sub(v3_add(c, v3_scale(rng_dir(g), 0.5f * R)), r.o));
		break;
	case 1: /* from inside, any direction */
	case 2:
		r.o = v3_make(rng_range(g, bb.lo.x, bb.hi.x), rng_range(g, bb.lo.y, bb.hi.y),
			      rng_range(g, bb.lo.z, bb.hi.z));
		r.d = rng_dir(g);
		break;
	case 3: { /* axis-parallel: two zero components, signed zeros */
		r.o = v3_make(rng_range(g, bb.lo.x, bb.hi.x), rng_range(g, bb.lo.y, bb.hi.y),
			      rng_range(g, bb.lo.z, bb.hi.z));
		uint32_t k = rng_u32(g);
		float sgn = (k & 8) ? -1.0f : 1.0f;
		float z0 = (k & 16) ? -0.0f : 0.0f, z1 = (k & 32) ? -0.0f : 0.0f;
		switch (k % 3) {
		case 0: r.d = v3_make(sgn, z0, z1); break;
		case 1: r.d = v3_make(z0, sgn, z1); break;
		default: r.d = v3_make(z0, z1, sgn); break;
		}
		break;
	}
	case 4: { /* one zero component, origin on a vertex coordinate plane */
		r.o = v3_make(rng_range(g, bb.lo.x, bb.hi.x), rng_range(g, bb.lo.y, bb.hi.y),
			      rng_range(g, bb.lo.z, bb.hi.z));
		r.d = rng_dir(g);
		uint32_t k = rng_u32(g);
		if (s->npos) {
			v3 p = s->pos[rng_u32(g) % s->npos];
			if (k % 3 == 0) { r.d.x = (k & 4) ? -0.0f : 0.0f; r.o.x = p.x; }
			else if (k % 3 == 1) { r.d.y = (k & 4) ? -0.0f : 0.0f; r.o.y = p.y; }
			else { r.d.z = (k & 4) ? -0.0f : 0.0f; r.o.z = p.z; }
		}
		break;
	}
	case 5: /* towards a point of a random triangle, tmax limited */
	case 6:
		if (s->ntris) {
			const uint32_t *t = s->tri + 3 * (rng_u32(g) % s->ntris);
			float a = rng_f(g), b = rng_f(g);
			if (a + b > 1.0f) { a = 1.0f - a; b = 1.0f - b; }
			v3 p0 = s->pos[t[0]], p1 = s->pos[t[1]], p2 = s->pos[t[2]];
			v3 p = v3_add(p0, v3_add(v3_scale(v3_sub(p1, p0), a), v3_scale(v3_sub(p2, p0), b)));
			r.o = v3_add(c, v3_scale(rng_dir(g), 1.5f * R));
			r.d = v3_sub(p, r.o);          /* unnormalized: t = 1 at p */
			r.tmax = (i % 8 == 5) ? 1.0f : rng_range(g, 0.2f, 1.2f);
			r.tmin = rng_range(g, 0.0f, 0.3f);
			break;
		}
		r.o = c; r.d = rng_dir(g);
		break;
	default: /* grazing: through a vertex along an edge of its triangle */
		if (s->ntris) {
			const uint32_t *t = s->tri + 3 * (rng_u32(g) % s->ntris);
			v3 p0 = s->pos[t[0]], p1 = s->pos[t[1]];
			v3 e = v3_sub(p1, p0);
			if (v3_dot(e, e) > 0.0f) {
				r.o = v3_sub(p0, e);
				r.d = e;
				break;
			}
		}
		r.o = c; r.d = rng_dir(g);
		break;
	}
	return r;
}

#endif
