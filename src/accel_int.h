/* accel_int.h - internal to accel*.c: what the traversals share.
 *
 * The slab test is the one of Williams, Barrus, Morley, Shirley 2005 ("An
 * Efficient and Robust Ray-Box Intersection Algorithm", JGT 10(1)): 1/d with
 * +-inf for zero components and the near plane picked by the sign of 1/d.
 * 0 * inf (the origin exactly in a slab plane of a ray parallel to it) gives
 * NaN; the min/max below ignore NaN so that slab constrains nothing. Boxes
 * are padded (bvh_pad), so such a ray is never closer than the padding to the
 * geometry inside and either answer would be exact. */
#ifndef GLINT_ACCEL_INT_H
#define GLINT_ACCEL_INT_H

#include "accel.h"
#include "bvh.h"

/* Writes the decoded planes of nodes [0, n) of acc (accel_trav.c: the
 * traversal's own decode, 24 floats per node) to out. */
void accel_planes_decode(const struct accel *acc, float *out, uint32_t n);

/* A ray prepared for box tests. */
struct accel_rayx {
	v3 o, inv;
	int neg[3];            /* 1/d[k] < 0 (sign bit; -0 counts as negative) */
	int oct;               /* neg[0] | neg[1] << 1 | neg[2] << 2 */
};

static inline void accel_rayx_init(struct accel_rayx *x, const struct ray *r)
{
	x->o = r->o;
	x->inv = v3_make(1.0f / r->d.x, 1.0f / r->d.y, 1.0f / r->d.z);
	x->neg[0] = signbit(x->inv.x) != 0;
	x->neg[1] = signbit(x->inv.y) != 0;
	x->neg[2] = signbit(x->inv.z) != 0;
	x->oct = x->neg[0] | x->neg[1] << 1 | x->neg[2] << 2;
}

/* a > b ? a : b, and b when a is NaN (the slab value goes first). */
static inline float accel_max(float a, float b) { return a > b ? a : b; }
static inline float accel_min(float a, float b) { return a < b ? a : b; }

/* Slab test against box b over [tmin, tmax]; *tn = entry distance. */
static inline int accel_box(const box3 *b, const struct accel_rayx *x, float tmin, float tmax, float *tn)
{
	float x0 = ((x->neg[0] ? b->hi.x : b->lo.x) - x->o.x) * x->inv.x;
	float x1 = ((x->neg[0] ? b->lo.x : b->hi.x) - x->o.x) * x->inv.x;
	float y0 = ((x->neg[1] ? b->hi.y : b->lo.y) - x->o.y) * x->inv.y;
	float y1 = ((x->neg[1] ? b->lo.y : b->hi.y) - x->o.y) * x->inv.y;
	float z0 = ((x->neg[2] ? b->hi.z : b->lo.z) - x->o.z) * x->inv.z;
	float z1 = ((x->neg[2] ? b->lo.z : b->hi.z) - x->o.z) * x->inv.z;
	float t0 = accel_max(x0, accel_max(y0, accel_max(z0, tmin)));
	float t1 = accel_min(x1, accel_min(y1, accel_min(z1, tmax)));
	*tn = t0;
	return t0 <= t1;
}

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

/* Triangle k of the scene with the reference test (bit-identical to brute force). */
static inline int accel_tri_ref(const struct scene *s, const struct ray *r, uint32_t k,
				float *t, float *u, float *v)
{
	const uint32_t *i = s->tri + 3 * k;
	return geom_tri(r, s->pos[i[0]], s->pos[i[1]], s->pos[i[2]], t, u, v);
}

#define ACCEL_STACK (3 * BVH_DEPTH_MAX + 4)  /* binary: depth + 1; 4-wide: 3 per level + 1 */

#endif
