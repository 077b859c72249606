/* accel_leaf.h - leaves and hits, internal to accel*.c: a leaf's triangles
 * in the SoA form the triangle tests take (fast leaves from their vertex
 * table, compact ones gathered from the mesh; bvh.h has both records), the
 * tie rule that keeps a hit, and the analytic shapes every query tests after
 * the triangles. */
#ifndef GLINT_ACCEL_LEAF_H
#define GLINT_ACCEL_LEAF_H

#include "accel_node.h"

/* Keeps (t, prim) when it beats the best so far: smaller t, or equal t and a
 * lower triangle id (geom_brute_intersect's tie rule). */
static inline int accel_better(float t, uint32_t prim, const struct hit *h)
{
	return h->prim == PRIM_NONE || t < h->t || (t == h->t && prim < h->prim);
}

/* The analytic shapes, after the triangles: replaced only by a strictly
 * nearer shape, as in geom_brute_intersect. */
static inline void accel_shapes_intersect(const struct scene *s, const struct ray *r, struct hit *h)
{
	if (!s->nshapes)   /* the ray's copy cost 8-ray packets 5% of their instructions */
		return;
	struct ray rr = *r;
	if (h->prim != PRIM_NONE)
		rr.tmax = h->t;
	for (uint32_t k = 0; k < s->nshapes; k++) {
		float tt;
		if (geom_shape(&rr, &s->shapes[k], &tt) && (h->prim == PRIM_NONE || tt < h->t)) {
			h->t = tt; h->u = h->v = 0.0f; h->prim = PRIM_SHAPE | k;
			rr.tmax = tt;
		}
	}
}

static inline int accel_shapes_occluded(const struct scene *s, const struct ray *r)
{
	for (uint32_t k = 0; k < s->nshapes; k++) {
		float tt;
		if (geom_shape(r, &s->shapes[k], &tt))
			return 1;
	}
	return 0;
}

static inline const struct bvh_fleaf *fleaf(const struct accel *acc, uint32_t ref)
{
	return (const struct bvh_fleaf *)(const void *)(acc->leaf + (ref & ~BVH_LEAF));
}

/* The leaf's triangle range in prim_index: (first, count). */
static inline void leaf_range(const struct accel *acc, uint32_t ref, uint32_t cnt, uint32_t *first, uint32_t *count)
{
	if (acc->leaf) {
		const struct bvh_fleaf *l = fleaf(acc, ref);
		*first = l->first;
		*count = l->count;
	} else {
		*first = ref & ~BVH_LEAF;
		*count = cnt;
	}
}

/* ---- leaves in SoA form, for one ray or many ---------------------------- */

/* Compact leaf: v0, e1, e2 from the indexed mesh (geom_tri's subtractions)
 * into buf as 9 runs of 4 (load them with vf4_loadu); unused lanes repeat triangle 0. */
static inline const float *leaf_gather(const struct accel *acc, uint32_t first, uint32_t c, float buf[36])
{
	const struct scene *s = acc->scene;
	for (uint32_t j = 0; j < 4; j++) {
		const uint32_t *ti = s->tri + 3 * acc->prim_index[first + (j < c ? j : 0)];
		v3 p0 = s->pos[ti[0]], e1 = s->pos[ti[1]], e2 = s->pos[ti[2]];
		if (!WATERTIGHT) {   /* Möller-Trumbore takes edges, the watertight test vertices */
			e1 = v3_sub(e1, p0);
			e2 = v3_sub(e2, p0);
		}
		buf[j] = p0.x; buf[4 + j] = p0.y; buf[8 + j] = p0.z;
		buf[12 + j] = e1.x; buf[16 + j] = e1.y; buf[20 + j] = e1.z;
		buf[24 + j] = e2.x; buf[28 + j] = e2.y; buf[32 + j] = e2.z;
	}
	return buf;
}

/* Group g (4 triangles) of a fast leaf in SoA form, f[0..9) = v0 x y z,
 * e1 x y z, e2 x y z: each lane's v0, v1, v2 as one 16-byte load from the
 * vertex table (the 4th float is the next vertex's x or the record's zero
 * word, and is dropped by the transposes), e1 = v1 - v0 and e2 = v2 - v0
 * lane-wise (geom_tri's subtractions), then 3 transposes. Lanes past the
 * count are masked off by the caller (group_lanes). */
ACCEL_INLINE void fleaf_group(const struct bvh_fleaf *l, uint32_t g, vf4 f[9])
{
	const uint8_t *ix = bvh_fleaf_idx(l) + 12 * g;
	const float *V = bvh_fleaf_verts(l);
	vf4 p0 = vf4_loadu(V + 3 * ix[0]), p1 = vf4_loadu(V + 3 * ix[1]);
	vf4 p2 = vf4_loadu(V + 3 * ix[2]), p3 = vf4_loadu(V + 3 * ix[3]);
	vf4 a0 = vf4_loadu(V + 3 * ix[4]), a1 = vf4_loadu(V + 3 * ix[5]);
	vf4 a2 = vf4_loadu(V + 3 * ix[6]), a3 = vf4_loadu(V + 3 * ix[7]);
	vf4 b0 = vf4_loadu(V + 3 * ix[8]), b1 = vf4_loadu(V + 3 * ix[9]);
	vf4 b2 = vf4_loadu(V + 3 * ix[10]), b3 = vf4_loadu(V + 3 * ix[11]);
	if (!WATERTIGHT) {   /* Möller-Trumbore takes edges, the watertight test vertices */
		a0 = vf4_sub(a0, p0); a1 = vf4_sub(a1, p1); a2 = vf4_sub(a2, p2); a3 = vf4_sub(a3, p3);
		b0 = vf4_sub(b0, p0); b1 = vf4_sub(b1, p1); b2 = vf4_sub(b2, p2); b3 = vf4_sub(b3, p3);
	}
	vf4_transpose(&p0, &p1, &p2, &p3);
	vf4_transpose(&a0, &a1, &a2, &a3);
	vf4_transpose(&b0, &b1, &b2, &b3);
	f[0] = p0; f[1] = p1; f[2] = p2; f[3] = a0; f[4] = a1; f[5] = a2; f[6] = b0; f[7] = b1; f[8] = b2;
}

/* Lanes of group g that hold a triangle of a leaf of c. */
static inline int group_lanes(uint32_t c, uint32_t g)
{
	uint32_t k = c - 4 * g;
	return k >= 4 ? 15 : (1 << k) - 1;
}

/* Keeps the lanes j of m (results ta, ua, va[j] for triangle prim_index[first
 * + j]) that beat h. */
static inline void take_lanes(const struct accel *acc, uint32_t first, int m, const float *ta, const float *ua,
			      const float *va, struct hit *h)
{
	for (; m; m &= m - 1) {
		int j = lowest_w8(m);
		uint32_t k = acc->prim_index[first + (uint32_t)j];
		if (accel_better(ta[j], k, h)) {
			h->t = ta[j]; h->u = ua[j]; h->v = va[j]; h->prim = k;
		}
	}
}

static inline void take_hits_w4(const struct accel *acc, uint32_t first, int m, vf4 t, vf4 u, vf4 v, struct hit *h)
{
	float ta[4], ua[4], va[4];
	vf4_storeu(ta, t); vf4_storeu(ua, u); vf4_storeu(va, v);
	take_lanes(acc, first, m, ta, ua, va, h);
}

/* With native 8-wide vectors (simd.h) a fast leaf of 5 to 8 triangles is
 * tested in one go: its two groups side by side, lane j = triangle first + j. */
static inline void fleaf_both(const struct bvh_fleaf *l, vf8 f[9])
{
	vf4 a[9], b[9];
	fleaf_group(l, 0, a);
	fleaf_group(l, 1, b);
	for (int k = 0; k < 9; k++)
		f[k] = vf8_from4(a[k], b[k]);
}

static inline void take_hits_w8(const struct accel *acc, uint32_t first, int m, vf8 t, vf8 u, vf8 v, struct hit *h)
{
	float ta[8], ua[8], va[8];
	vf8_storeu(ta, t); vf8_storeu(ua, u); vf8_storeu(va, v);
	take_lanes(acc, first, m, ta, ua, va, h);
}

#endif
