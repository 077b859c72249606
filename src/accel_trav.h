/* accel_trav.h - internal to accel_trav.c (single rays), accel_packet.c and
 * accel_any.c (8-ray packets) and accel_batch.c (streams): the ray form, the node
 * decode, the triangle test and the leaf access they share, and the
 * single-ray kernels the packets hand their last lanes to. The packet and
 * stream files are compiled with -O3 (the Makefile says why); the
 * single-ray file measured faster at -O2. */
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

/* For the few kernel steps gcc keeps out of line (big, with several
 * callers), where the call and the reloads of the ray state cost: the
 * packet node step (descend8, packets 1.04-1.19x faster inlined) and a fast
 * leaf group's load (fleaf_group, single rays 1.01-1.17x); glint bench,
 * bunny and sponza-interior, alternating binaries. */
#if defined(__GNUC__)
#define ACCEL_INLINE static inline __attribute__((always_inline))
#else
#define ACCEL_INLINE static inline
#endif

#if GLINT_WATERTIGHT
#define WATERTIGHT 1
#else
#define WATERTIGHT 0
#endif

/* Rays in an any-hit packet (accel_any.c): 16 where vf16 is one register
 * (AVX-512), else ACCEL_PACKET; streams form their shadow packets to it. */
#define ACCEL_ANY_PACKET (GLINT_SIMD_NATIVE16 ? 16 : ACCEL_PACKET)

/* ---- one ray, as the node test wants it ------------------------------------ */

/* The slab test, in every kernel: t = p * (1/d) - o * (1/d) with the product
 * o * (1/d) made once per ray, one fused multiply-subtract per plane where
 * the build has one (simd.h: vf4_fmsub_fast), instead of (p - o) * (1/d).
 * The two differ by a rounding of o * (1/d): a shift along the ray of
 * |o| 2^-24 on the axis, far inside the padding of every box (bvh_pad:
 * 2^-16 of the scene's largest coordinate), so no box that holds a hit is
 * culled and the hits stay those of brute force, bit for bit. Where 1/d is
 * infinite (d = 0 on an axis), inf - inf makes a NaN, which min/max then
 * pass over (simd.h: the NaN goes first): that axis does not cull, which
 * only costs visits. */
/* The watertight test's per-ray set-up (Woop, Benthin, Wald 2013, and
 * accel_tri_watertight's, operation for operation): kz the axis of the
 * largest |d|, kx and ky the next two (swapped when d[kz] < 0, so that the
 * winding is kept), and the shear s = (d[kx] / d[kz], d[ky] / d[kz],
 * 1 / d[kz]) that makes the ray the +z axis. */
struct wt_ray { int k[3]; float s[3]; };

static inline void wt_ray_init(struct wt_ray *w, v3 d)
{
	v3 ad = v3_make(fabsf(d.x), fabsf(d.y), fabsf(d.z));
	int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
	int kx = kz == 2 ? 0 : kz + 1, ky = kx == 2 ? 0 : kx + 1;
	float dz = v3_get(d, kz);
	if (dz < 0.0f) { int tmp = kx; kx = ky; ky = tmp; }
	w->k[0] = kx; w->k[1] = ky; w->k[2] = kz;
	w->s[0] = v3_get(d, kx) / dz; w->s[1] = v3_get(d, ky) / dz; w->s[2] = 1.0f / dz;
}

struct ray1 {
	vf4 ox, oy, oz;        /* origin, splat */
	vf4 ix, iy, iz;        /* 1/d, splat */
	vf4 qx, qy, qz;        /* o * (1/d), splat (the slab test above) */
	vf4 dx, dy, dz;        /* d, splat (triangle tests) */
	int oct;               /* sign of 1/d per axis, bit k for axis k */
	/* byte offsets in struct bvh_qnode of the near and far plane rows per
	 * axis (lo_* / hi_* by the sign of 1/d): chosen once per ray, so the
	 * node test has no per-node select */
	uint32_t near[3], far[3];
	/* the same rows of a node the build keeps decoded (struct planes6 in
	 * acc.qplanes): offsets in floats */
	uint32_t nearf[3], farf[3];
#if WATERTIGHT
	struct wt_ray w;       /* the watertight test's shear (tri4_wt) */
	vf4 wo[3], ws[3];      /* origin[w.k[i]] and w.s[i], splat */
#endif
};

/* Plane rows of struct bvh_qnode: lo_k then hi_k, 4 bytes each, per axis. */
#define QROW_LO(k) ((uint32_t)offsetof(struct bvh_qnode, lo_x) + 8u * (uint32_t)(k))
_Static_assert(offsetof(struct bvh_qnode, hi_x) == offsetof(struct bvh_qnode, lo_x) + 4 &&
	       offsetof(struct bvh_qnode, lo_y) == offsetof(struct bvh_qnode, lo_x) + 8 &&
	       offsetof(struct bvh_qnode, hi_y) == offsetof(struct bvh_qnode, lo_x) + 12 &&
	       offsetof(struct bvh_qnode, lo_z) == offsetof(struct bvh_qnode, lo_x) + 16 &&
	       offsetof(struct bvh_qnode, hi_z) == offsetof(struct bvh_qnode, lo_x) + 20, "bvh_qnode plane rows");

/* The ray with origin o, 1/d inv, direction d, neg[k] = 1/d[k] < 0. */
static inline void ray1_set(struct ray1 *x, v3 o, v3 inv, v3 d, const int neg[3])
{
	x->ox = vf4_set1(o.x); x->oy = vf4_set1(o.y); x->oz = vf4_set1(o.z);
	x->ix = vf4_set1(inv.x); x->iy = vf4_set1(inv.y); x->iz = vf4_set1(inv.z);
	x->qx = vf4_set1(o.x * inv.x); x->qy = vf4_set1(o.y * inv.y); x->qz = vf4_set1(o.z * inv.z);
	x->dx = vf4_set1(d.x); x->dy = vf4_set1(d.y); x->dz = vf4_set1(d.z);
	x->oct = neg[0] | neg[1] << 1 | neg[2] << 2;
	for (int k = 0; k < 3; k++) {
		x->near[k] = QROW_LO(k) + 4u * (uint32_t)neg[k];
		x->far[k] = QROW_LO(k) + 4u - 4u * (uint32_t)neg[k];
		x->nearf[k] = 8u * (uint32_t)k + 4u * (uint32_t)neg[k];
		x->farf[k] = 8u * (uint32_t)k + 4u - 4u * (uint32_t)neg[k];
	}
#if WATERTIGHT
	wt_ray_init(&x->w, d);
	for (int k = 0; k < 3; k++) {
		x->wo[k] = vf4_set1(v3_get(o, x->w.k[k]));
		x->ws[k] = vf4_set1(x->w.s[k]);
	}
#endif
}

static inline void ray1_init(struct ray1 *x, const struct ray *r)
{
	struct accel_rayx s;
	accel_rayx_init(&s, r);
	ray1_set(x, r->o, s.inv, r->d, s.neg);
}

/* Planes of the 4 children on one axis: origin + q * scale (bvh_qplane),
 * origin and scale as splats. q * 2^e is exact, so the fused form rounds
 * where bvh_qplane does and gives its bits. */
static inline vf4 planes(const uint8_t *q, vf4 origin, vf4 scale)
{
	return vf4_fmadd_fast(vf4_from_vi4(vi4_load_u8(q)), scale, origin);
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

/* The 6 plane rows of n (4 children each), decoded once per node and kept
 * as floats: each child's plane is then one broadcast load per packet, or
 * a row one load per ray of a stream. */
struct planes6 { float lx[4], hx[4], ly[4], hy[4], lz[4], hz[4]; };
_Static_assert(offsetof(struct planes6, hx) == 4 * sizeof(float) && offsetof(struct planes6, ly) == 8 * sizeof(float) &&
	       offsetof(struct planes6, lz) == 16 * sizeof(float), "planes6 rows: lo_k at 8k floats, hi_k 4 after (ray1.nearf; accel_stream.c's sray.nx in bytes)");

/* The child slots of n that are empty (BVH_EMPTY), as a lane mask. */
static inline vm4 child_empty(const struct bvh_qnode *n)
{
	return vi4_eq(vi4_loadu((const int32_t *)(const void *)n->child), vi4_set1(-1));   /* BVH_EMPTY as int32 */
}

/* An empty child slot gets the inverted infinite box (lo +inf, hi -inf),
 * which the any-hit packets rely on instead of a slot mask (occluded8). */
static inline void planes_all(const struct bvh_qnode *n, struct planes6 *p)
{
	struct frame f;
	node_frame(n, &f);
	vm4 e = child_empty(n);
	vf4 lo = vf4_set1(GL_INF), hi = vf4_set1(-GL_INF);
	vf4_storeu(p->lx, vf4_select(e, lo, planes(n->lo_x, f.ox, f.sx)));
	vf4_storeu(p->hx, vf4_select(e, hi, planes(n->hi_x, f.ox, f.sx)));
	vf4_storeu(p->ly, vf4_select(e, lo, planes(n->lo_y, f.oy, f.sy)));
	vf4_storeu(p->hy, vf4_select(e, hi, planes(n->hi_y, f.oy, f.sy)));
	vf4_storeu(p->lz, vf4_select(e, lo, planes(n->lo_z, f.oz, f.sz)));
	vf4_storeu(p->hz, vf4_select(e, hi, planes(n->hi_z, f.oz, f.sz)));
}

/* The planes of inner node ref: the build's decoded copy for the top of the
 * tree (acc.qplanes, filled by planes_all), else decoded into *tmp. */
_Static_assert(sizeof(struct planes6) == 24 * sizeof(float), "planes6: 24 floats, acc.qplanes' record");
static inline const struct planes6 *node_planes(const struct accel *acc, uint32_t ref, struct planes6 *tmp)
{
	if (ref < acc->nqplanes)
		return (const struct planes6 *)(const void *)(acc->qplanes + 24 * (size_t)ref);
	planes_all(&acc->qnodes[ref], tmp);
	return tmp;
}

/* Möller-Trumbore on 4 (vf4) or 8 (vf8) lanes: up to 4 triangles against
 * one ray, or one triangle against a packet. geom_tri's operations in
 * geom_tri's order, so each lane gives its bits; the rejections are written
 * as geom_tri's (NaN passes them, as there). Returns the lane mask.
 * NAME_origin makes the terms that hang on the origin and the triangle
 * only (tvec = o - v0, qvec = tvec x e1, e2 . qvec), NAME_dir the rest, so
 * that rays from one point can make the first once per triangle
 * (accel_packet.c's one-point leaves). */
#define DEFINE_TRI_MT(NAME, V, M)                                                                   \
static inline void NAME##_origin(V v0x, V v0y, V v0z, V e1x, V e1y, V e1z, V e2x, V e2y, V e2z,     \
				 V ox, V oy, V oz, V tv[3], V q[3], V *tq)                          \
{                                                                                                   \
	tv[0] = V##_sub(ox, v0x); tv[1] = V##_sub(oy, v0y); tv[2] = V##_sub(oz, v0z);               \
	q[0] = V##_sub(V##_mul(tv[1], e1z), V##_mul(tv[2], e1y));                                   \
	q[1] = V##_sub(V##_mul(tv[2], e1x), V##_mul(tv[0], e1z));                                   \
	q[2] = V##_sub(V##_mul(tv[0], e1y), V##_mul(tv[1], e1x));                                   \
	*tq = V##_add(V##_add(V##_mul(e2x, q[0]), V##_mul(e2y, q[1])), V##_mul(e2z, q[2]));         \
}                                                                                                   \
static inline int NAME##_dir(V e1x, V e1y, V e1z, V e2x, V e2y, V e2z, const V tv[3], const V q[3], \
			     V tq, V dx, V dy, V dz, V tmin, V tmax, V *t, V *u, V *v)              \
{                                                                                                   \
	V pvx = V##_sub(V##_mul(dy, e2z), V##_mul(dz, e2y));                                        \
	V pvy = V##_sub(V##_mul(dz, e2x), V##_mul(dx, e2z));                                        \
	V pvz = V##_sub(V##_mul(dx, e2y), V##_mul(dy, e2x));                                        \
	V det = V##_add(V##_add(V##_mul(e1x, pvx), V##_mul(e1y, pvy)), V##_mul(e1z, pvz));          \
	V inv = V##_div(V##_set1(1.0f), det);                                                       \
	V uu = V##_mul(V##_add(V##_add(V##_mul(tv[0], pvx), V##_mul(tv[1], pvy)), V##_mul(tv[2], pvz)), inv); \
	V vv = V##_mul(V##_add(V##_add(V##_mul(dx, q[0]), V##_mul(dy, q[1])), V##_mul(dz, q[2])), inv); \
	V tt = V##_mul(tq, inv);                                                                    \
	V zero = V##_set1(0.0f), one = V##_set1(1.0f);                                              \
	M rej = M##_or(M##_or(V##_lt(uu, zero), V##_gt(uu, one)),                                   \
		       M##_or(V##_lt(vv, zero), V##_gt(V##_add(uu, vv), one)));                     \
	M ok = M##_and(M##_and(V##_ne(det, zero), V##_ge(tt, tmin)), V##_le(tt, tmax));             \
	*t = tt; *u = uu; *v = vv;                                                                  \
	return M##_movemask(M##_andnot(ok, rej));                                                   \
}                                                                                                   \
static inline int NAME(V v0x, V v0y, V v0z, V e1x, V e1y, V e1z, V e2x, V e2y, V e2z,                \
		       V ox, V oy, V oz, V dx, V dy, V dz, V tmin, V tmax, V *t, V *u, V *v)        \
{                                                                                                   \
	V tv[3], q[3], tq;                                                                          \
	NAME##_origin(v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, ox, oy, oz, tv, q, &tq);          \
	return NAME##_dir(e1x, e1y, e1z, e2x, e2y, e2z, tv, q, tq, dx, dy, dz, tmin, tmax, t, u, v); \
}
DEFINE_TRI_MT(tri4_mt, vf4, vm4)
DEFINE_TRI_MT(tri8_mt, vf8, vm8)
DEFINE_TRI_MT(tri16_mt, vf16, vm16)

/* The watertight test (accel_tri_watertight's operations in its order, so
 * each lane gives its bits) on N = 4 or 8 lanes: up to N triangles, f[0..9)
 * = v0, v1, v2 (x, y, z each: the mesh's own vertices, not edges, so that a
 * vertex shared by two triangles gives both the same sheared point), against
 * one ray of shear w (origin o[i] = origin[w->k[i]], s[i] = w->s[i], splats).
 * Lanes with an edge function exactly 0 recompute the three in double, as
 * the paper (and accel_tri_watertight) does. */
#define DEFINE_TRI_WT(NAME, V, M, N)                                                                \
static inline int NAME(const V f[9], const V o[3], const V sh[3], const int k[3], V tmin, V tmax,   \
		       V *t, V *u, V *v)                                                            \
{                                                                                                   \
	int kx = k[0], ky = k[1], kz = k[2];                                                        \
	V az = V##_sub(f[kz], o[2]), bz = V##_sub(f[3 + kz], o[2]), cz = V##_sub(f[6 + kz], o[2]);  \
	V ax = V##_sub(V##_sub(f[kx], o[0]), V##_mul(sh[0], az));                                   \
	V ay = V##_sub(V##_sub(f[ky], o[1]), V##_mul(sh[1], az));                                   \
	V bx = V##_sub(V##_sub(f[3 + kx], o[0]), V##_mul(sh[0], bz));                               \
	V by = V##_sub(V##_sub(f[3 + ky], o[1]), V##_mul(sh[1], bz));                               \
	V cx = V##_sub(V##_sub(f[6 + kx], o[0]), V##_mul(sh[0], cz));                               \
	V cy = V##_sub(V##_sub(f[6 + ky], o[1]), V##_mul(sh[1], cz));                               \
	V U = V##_sub(V##_mul(cx, by), V##_mul(cy, bx));                                            \
	V W0 = V##_sub(V##_mul(ax, cy), V##_mul(ay, cx));                                           \
	V W1 = V##_sub(V##_mul(bx, ay), V##_mul(by, ax));                                           \
	V zero = V##_set1(0.0f);                                                                    \
	int zm = M##_movemask(M##_or(M##_or(V##_eq(U, zero), V##_eq(W0, zero)), V##_eq(W1, zero))); \
	if (zm) {                                                                                   \
		float e[6][N], r[3][N];                                                             \
		V##_storeu(e[0], ax); V##_storeu(e[1], ay); V##_storeu(e[2], bx);                   \
		V##_storeu(e[3], by); V##_storeu(e[4], cx); V##_storeu(e[5], cy);                   \
		V##_storeu(r[0], U); V##_storeu(r[1], W0); V##_storeu(r[2], W1);                    \
		for (int j = 0; j < N; j++) {                                                       \
			if (!(zm >> j & 1))                                                         \
				continue;                                                           \
			double dax = e[0][j], day = e[1][j], dbx = e[2][j], dby = e[3][j];          \
			double dcx = e[4][j], dcy = e[5][j];                                        \
			r[0][j] = (float)(dcx * dby - dcy * dbx);                                   \
			r[1][j] = (float)(dax * dcy - day * dcx);                                   \
			r[2][j] = (float)(dbx * day - dby * dax);                                   \
		}                                                                                   \
		U = V##_loadu(r[0]); W0 = V##_loadu(r[1]); W1 = V##_loadu(r[2]);                   \
	}                                                                                           \
	M rej = M##_and(M##_or(M##_or(V##_lt(U, zero), V##_lt(W0, zero)), V##_lt(W1, zero)),        \
			M##_or(M##_or(V##_gt(U, zero), V##_gt(W0, zero)), V##_gt(W1, zero)));       \
	V det = V##_add(V##_add(U, W0), W1);                                                        \
	V T = V##_add(V##_add(V##_mul(U, V##_mul(sh[2], az)), V##_mul(W0, V##_mul(sh[2], bz))),     \
		      V##_mul(W1, V##_mul(sh[2], cz)));                                             \
	V tt = V##_div(T, det);                                                                     \
	M ok = M##_and(M##_and(V##_ne(det, zero), V##_ge(tt, tmin)), V##_le(tt, tmax));             \
	*t = tt; *u = V##_div(W0, det); *v = V##_div(W1, det);                                      \
	return M##_movemask(M##_andnot(ok, rej));                                                   \
}
DEFINE_TRI_WT(tri4_wt, vf4, vm4, 4)
DEFINE_TRI_WT(tri8_wt, vf8, vm8, 8)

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

/* Lanes of n that hold a child. */
static inline int child_mask(const struct bvh_qnode *n) { return vm4_movemask(vm4_not(child_empty(n))); }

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

/* Lowest set bit of an 8-bit lane mask m != 0 (lowest16: of a 16-bit one). */
static const int8_t lowest_tab[16] = { 3, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0 };
static inline int lowest(int m) { return m & 15 ? lowest_tab[m & 15] : 4 + lowest_tab[(m >> 4) & 15]; }
static inline int lowest16(int m) { return m & 255 ? lowest(m) : 8 + lowest(m >> 8); }

/* Keeps the lanes j of m (results ta, ua, va[j] for triangle prim_index[first
 * + j]) that beat h. */
static inline void take_lanes(const struct accel *acc, uint32_t first, int m, const float *ta, const float *ua,
			      const float *va, struct hit *h)
{
	for (; m; m &= m - 1) {
		int j = lowest(m);
		uint32_t k = acc->prim_index[first + (uint32_t)j];
		if (accel_better(ta[j], k, h)) {
			h->t = ta[j]; h->u = ua[j]; h->v = va[j]; h->prim = k;
		}
	}
}

static inline void take_hits(const struct accel *acc, uint32_t first, int m, vf4 t, vf4 u, vf4 v, struct hit *h)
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

static inline void take_hits8(const struct accel *acc, uint32_t first, int m, vf8 t, vf8 u, vf8 v, struct hit *h)
{
	float ta[8], ua[8], va[8];
	vf8_storeu(ta, t); vf8_storeu(ua, u); vf8_storeu(va, v);
	take_lanes(acc, first, m, ta, ua, va, h);
}

/* The single-ray kernels (accel_trav.c) from subtree `start` (count cnt
 * when a compact leaf): the closest hit improving h, which may already hold
 * one, and any hit. */
void accel_closest1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, struct hit *h,
		     uint32_t start, uint32_t cnt);
int accel_any1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, uint32_t start, uint32_t cnt);

/* Ray streams (accel_stream.c): rays[map[0..n)] in blocks of up to
 * ACCEL_STREAM_BLOCK down the tree together; results to hits[map[i]] or
 * occ[map[i]]. */
/* The octant sort's per-thread state before the block traversal (accel_batch.c). */
size_t accel_sort_bytes(void);
/* The stream's octant sort takes ACCEL_STREAM_SORT rays at a time
 * (accel_batch.c), and hands the block traversal blocks of up to
 * ACCEL_STREAM_BLOCK rays of one octant: by default a quarter of the sort,
 * as one octant's share of diffuse bounces is about an eighth (larger
 * blocks were cut there: 8192 took the instructions of 4096). A node's
 * decode and the pushes of its children are paid once per block, so
 * larger blocks pay them for more rays: sponza-interior's bounces in block
 * mode, callgrind at 512x512, 1413.3 instructions per ray with 1024,
 * 1301.4 with 2048 and 1225.0 with 4096 (measured with a 4-wide root test
 * in stream_init, since taken back: 1246.0 with 4096 now); in time, one build at a time on
 * one core, alternating, 1024x1024, 4096 against 1024: bounce block 1.22x,
 * bounce stream 1.21x, the bunny's bounce block 1.12x, shadow block 1.04x
 * (best of 4-6 runs each). It costs 0.29 MiB more per thread. The
 * integrators' streams are ITG_BATCH (1024) rays; a batch of 4096, which
 * would fill the blocks, rendered sponza-interior no faster (path, one
 * thread, 320x200 at 8 spp, best of 3: 1.64 s against 1.67) for 1.1 MiB more per
 * thread, and is not taken. */
#ifndef ACCEL_STREAM_SORT
#define ACCEL_STREAM_SORT 16384
#endif
#ifndef ACCEL_STREAM_BLOCK
#define ACCEL_STREAM_BLOCK (ACCEL_STREAM_SORT / 4)
#endif
void accel_stream_closest(const struct accel *acc, const struct ray *rays, const uint32_t *map,
			  struct hit *hits, int n);
void accel_stream_any(const struct accel *acc, const struct ray *rays, const uint32_t *map, uint8_t *occ, int n);

#endif
