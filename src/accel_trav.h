/* accel_trav.h - internal to accel_trav.c (single rays) and accel_packet.c
 * (8-ray packets, streams): the ray form, the node decode, the triangle
 * test and the leaf access the two share, and the single-ray kernels the
 * packets hand their last lanes to. accel_packet.c is compiled with -O3
 * (the Makefile says why); the single-ray file measured faster at -O2. */
#ifndef GLINT_ACCEL_TRAV_H
#define GLINT_ACCEL_TRAV_H

#include "accel_int.h"
#include "../simd/simd.h"
#include <stddef.h>
#include <string.h>

/* Traversal counters (accel.h): compiled in with GLINT_TRAV_STATS=1 only. */
#if GLINT_TRAV_STATS
extern _Thread_local struct accel_stats accel_tstats;
#define STAT(field, n) (accel_tstats.field += (uint64_t)(n))
#else
#define STAT(field, n) ((void)0)
#endif

#if GLINT_WATERTIGHT
#define WATERTIGHT 1
#else
#define WATERTIGHT 0
#endif

/* ---- one ray, as the node test wants it ------------------------------------ */

struct ray1 {
	vf4 ox, oy, oz;        /* origin, splat */
	vf4 ix, iy, iz;        /* 1/d, splat */
	vf4 dx, dy, dz;        /* d, splat (triangle tests) */
	int oct;               /* sign of 1/d per axis, bit k for axis k */
	/* byte offsets in struct bvh_qnode of the near and far plane rows per
	 * axis (lo_* / hi_* by the sign of 1/d): chosen once per ray, so the
	 * node test has no per-node select */
	uint32_t near[3], far[3];
};

/* Plane rows of struct bvh_qnode: lo_k then hi_k, 4 bytes each, per axis. */
#define QROW_LO(k) ((uint32_t)offsetof(struct bvh_qnode, lo_x) + 8u * (uint32_t)(k))
_Static_assert(offsetof(struct bvh_qnode, hi_x) == offsetof(struct bvh_qnode, lo_x) + 4 &&
	       offsetof(struct bvh_qnode, lo_y) == offsetof(struct bvh_qnode, lo_x) + 8 &&
	       offsetof(struct bvh_qnode, hi_y) == offsetof(struct bvh_qnode, lo_x) + 12 &&
	       offsetof(struct bvh_qnode, lo_z) == offsetof(struct bvh_qnode, lo_x) + 16 &&
	       offsetof(struct bvh_qnode, hi_z) == offsetof(struct bvh_qnode, lo_x) + 20, "bvh_qnode plane rows");

static inline void ray1_init(struct ray1 *x, const struct ray *r)
{
	struct accel_rayx s;
	accel_rayx_init(&s, r);
	x->ox = vf4_set1(r->o.x); x->oy = vf4_set1(r->o.y); x->oz = vf4_set1(r->o.z);
	x->ix = vf4_set1(s.inv.x); x->iy = vf4_set1(s.inv.y); x->iz = vf4_set1(s.inv.z);
	x->dx = vf4_set1(r->d.x); x->dy = vf4_set1(r->d.y); x->dz = vf4_set1(r->d.z);
	x->oct = s.oct;
	for (int k = 0; k < 3; k++) {
		x->near[k] = QROW_LO(k) + 4u * (uint32_t)s.neg[k];
		x->far[k] = QROW_LO(k) + 4u - 4u * (uint32_t)s.neg[k];
	}
}

/* Planes of the 4 children on one axis: origin + q * scale (bvh_qplane),
 * origin and scale as splats. */
static inline vf4 planes(const uint8_t *q, vf4 origin, vf4 scale)
{
	return vf4_madd(vf4_from_vi4(vi4_load_u8(q)), scale, origin);
}

/* A node's frame as splats: origin[k] and 2^exp[k] (bvh_qscale's bits: the
 * byte of exp + 127 is (u8(exp) + 127) mod 256 for exp in [-100, 127]), from
 * one 16-byte header load and one 4-byte load instead of per-axis scalars.
 * Used by the packet kernels; the single-ray test keeps scalar splats, which
 * measured fewer instructions there (fewer live vector registers). */
_Static_assert(offsetof(struct bvh_qnode, exp) == 12 && offsetof(struct bvh_qnode, origin) == 0,
	       "bvh_qnode header: origin then exp");
struct frame { vf4 ox, oy, oz, sx, sy, sz; };

static inline void node_frame(const struct bvh_qnode *n, struct frame *f)
{
	vf4 o = vf4_loadu(n->origin);   /* lane 3 holds exp/meta bits, unused */
	vi4 e = vi4_and(vi4_add(vi4_load_u8((const uint8_t *)(const void *)n->exp), vi4_set1(127)), vi4_set1(255));
	vf4 sc = vi4_as_vf4(vi4_sll(e, 23));
	f->ox = vf4_bcast(o, 0); f->oy = vf4_bcast(o, 1); f->oz = vf4_bcast(o, 2);
	f->sx = vf4_bcast(sc, 0); f->sy = vf4_bcast(sc, 1); f->sz = vf4_bcast(sc, 2);
}

/* Möller-Trumbore on 4 (vf4) or 8 (vf8) lanes: up to 4 triangles against
 * one ray, or one triangle against a packet. geom_tri's operations in
 * geom_tri's order, so each lane gives its bits; the rejections are written
 * as geom_tri's (NaN passes them, as there). Returns the lane mask. */
#define DEFINE_TRI_MT(NAME, V, M)                                                                   \
static inline int NAME(V v0x, V v0y, V v0z, V e1x, V e1y, V e1z, V e2x, V e2y, V e2z,                \
		       V ox, V oy, V oz, V dx, V dy, V dz, V tmin, V tmax, V *t, V *u, V *v)        \
{                                                                                                   \
	V pvx = V##_sub(V##_mul(dy, e2z), V##_mul(dz, e2y));                                        \
	V pvy = V##_sub(V##_mul(dz, e2x), V##_mul(dx, e2z));                                        \
	V pvz = V##_sub(V##_mul(dx, e2y), V##_mul(dy, e2x));                                        \
	V det = V##_add(V##_add(V##_mul(e1x, pvx), V##_mul(e1y, pvy)), V##_mul(e1z, pvz));          \
	V inv = V##_div(V##_set1(1.0f), det);                                                       \
	V tvx = V##_sub(ox, v0x), tvy = V##_sub(oy, v0y), tvz = V##_sub(oz, v0z);                   \
	V uu = V##_mul(V##_add(V##_add(V##_mul(tvx, pvx), V##_mul(tvy, pvy)), V##_mul(tvz, pvz)), inv); \
	V qx = V##_sub(V##_mul(tvy, e1z), V##_mul(tvz, e1y));                                       \
	V qy = V##_sub(V##_mul(tvz, e1x), V##_mul(tvx, e1z));                                       \
	V qz = V##_sub(V##_mul(tvx, e1y), V##_mul(tvy, e1x));                                       \
	V vv = V##_mul(V##_add(V##_add(V##_mul(dx, qx), V##_mul(dy, qy)), V##_mul(dz, qz)), inv);   \
	V tt = V##_mul(V##_add(V##_add(V##_mul(e2x, qx), V##_mul(e2y, qy)), V##_mul(e2z, qz)), inv); \
	V zero = V##_set1(0.0f), one = V##_set1(1.0f);                                              \
	M rej = M##_or(M##_or(V##_lt(uu, zero), V##_gt(uu, one)),                                   \
		       M##_or(V##_lt(vv, zero), V##_gt(V##_add(uu, vv), one)));                     \
	M ok = M##_and(M##_and(V##_ne(det, zero), V##_ge(tt, tmin)), V##_le(tt, tmax));             \
	*t = tt; *u = uu; *v = vv;                                                                  \
	return M##_movemask(M##_andnot(ok, rej));                                                   \
}
DEFINE_TRI_MT(tri4_mt, vf4, vm4)
DEFINE_TRI_MT(tri8_mt, vf8, vm8)

static inline const struct bvh_fleaf *fleaf(const struct accel *acc, uint32_t ref)
{
	return (const struct bvh_fleaf *)(const void *)(acc->leaf + (ref & ~BVH_LEAF));
}

#if GLINT_WATERTIGHT
#define WATERTIGHT 1
#else
#define WATERTIGHT 0
#endif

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

/* Lanes of n that hold a child. */
static inline int child_mask(const struct bvh_qnode *n)
{
	return vm4_movemask(vm4_not(vi4_eq(vi4_loadu((const int32_t *)(const void *)n->child), vi4_set1(-1))));
}

/* Triangle j of a leaf (range first.., count c) as 9 scalars: v0, e1, e2
 * (geom_tri's subtractions). */
static inline void leaf_tri(const struct accel *acc, uint32_t ref, uint32_t first, uint32_t j, float f[9])
{
	v3 p0, p1, p2;
	if (acc->leaf) {
		const struct bvh_fleaf *l = fleaf(acc, ref);
		const uint8_t *ix = bvh_fleaf_idx(l) + 12 * (j / 4) + j % 4;
		const float *V = bvh_fleaf_verts(l);
		p0 = v3_make(V[3 * ix[0]], V[3 * ix[0] + 1], V[3 * ix[0] + 2]);
		p1 = v3_make(V[3 * ix[4]], V[3 * ix[4] + 1], V[3 * ix[4] + 2]);
		p2 = v3_make(V[3 * ix[8]], V[3 * ix[8] + 1], V[3 * ix[8] + 2]);
	} else {
		const struct scene *s = acc->scene;
		const uint32_t *ti = s->tri + 3 * acc->prim_index[first + j];
		p0 = s->pos[ti[0]]; p1 = s->pos[ti[1]]; p2 = s->pos[ti[2]];
	}
	v3 e1 = v3_sub(p1, p0), e2 = v3_sub(p2, p0);
	f[0] = p0.x; f[1] = p0.y; f[2] = p0.z; f[3] = e1.x; f[4] = e1.y; f[5] = e1.z;
	f[6] = e2.x; f[7] = e2.y; f[8] = e2.z;
}

/* The single-ray kernels (accel_trav.c) from subtree `start` (count cnt
 * when a compact leaf): the closest hit improving h, which may already hold
 * one, and any hit. */
void accel_closest1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, struct hit *h,
		     uint32_t start, uint32_t cnt);
int accel_any1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, uint32_t start, uint32_t cnt);

#endif
