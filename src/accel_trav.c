/* accel_trav.c - traversal of the 4-wide quantized BVH with the SIMD layer.
 *
 *  - single rays: one ray against the 4 child boxes of a node at once,
 *    children visited nearest first in the node's order for the ray octant;
 *    a stack of (child, entry t) so that a nearer hit found later culls
 *    entries already pushed.
 *  - packets: up to 8 rays on the lanes of vf8, each child box tested
 *    against all of them (Wald, Slusallek, Benthin, Wagner 2001,
 *    "Interactive Rendering with Coherent Ray Tracing"). When two lanes or
 *    fewer are left active at a node the subtree is finished by the
 *    single-ray kernel, lane by lane.
 *  - streams: a batch is cut into chunks, bucketed by direction octant and
 *    traced as packets of 3 to 8 coherent rays, or singly (accel.h).
 *
 * Triangle tests repeat geom_tri's arithmetic operation by operation (e1,
 * e2 are geom_tri's very subtractions), so hits are the brute
 * force's bit for bit wherever the SIMD layer is IEEE (all but armv7 NEON's
 * denormal flushing). Closest-hit ties keep the lowest triangle id. */
#include "accel_int.h"
#include "../simd/simd.h"
#include <stddef.h>
#include <string.h>

/* ---- counters (GLINT_TRAV_STATS) ------------------------------------------ */

#if GLINT_TRAV_STATS
static _Thread_local struct accel_stats stats;
#define STAT(field, n) (stats.field += (uint64_t)(n))
int accel_stats_take(struct accel_stats *out)
{
	*out = stats;
	memset(&stats, 0, sizeof stats);
	return 1;
}
#else
#define STAT(field, n) ((void)0)
int accel_stats_take(struct accel_stats *out)
{
	memset(out, 0, sizeof *out);
	return 0;
}
#endif

/* ---- one ray ----------------------------------------------------------- */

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

/* The slab test of accel_box on the 4 decoded child boxes; NaN (0*inf) in a
 * slab value is the first operand of max/min and so is ignored. */
static inline int node_hit1(const struct bvh_qnode *n, const struct ray1 *x, vf4 tmin, vf4 tmax, vf4 *tnear)
{
	float sx = bvh_qscale(n->exp[0]), sy = bvh_qscale(n->exp[1]), sz = bvh_qscale(n->exp[2]);
	vf4 ox = vf4_set1(n->origin[0]), oy = vf4_set1(n->origin[1]), oz = vf4_set1(n->origin[2]);
	vf4 vsx = vf4_set1(sx), vsy = vf4_set1(sy), vsz = vf4_set1(sz);
	const uint8_t *b = (const uint8_t *)(const void *)n;
	vf4 x0 = vf4_mul(vf4_sub(planes(b + x->near[0], ox, vsx), x->ox), x->ix);
	vf4 x1 = vf4_mul(vf4_sub(planes(b + x->far[0], ox, vsx), x->ox), x->ix);
	vf4 y0 = vf4_mul(vf4_sub(planes(b + x->near[1], oy, vsy), x->oy), x->iy);
	vf4 y1 = vf4_mul(vf4_sub(planes(b + x->far[1], oy, vsy), x->oy), x->iy);
	vf4 z0 = vf4_mul(vf4_sub(planes(b + x->near[2], oz, vsz), x->oz), x->iz);
	vf4 z1 = vf4_mul(vf4_sub(planes(b + x->far[2], oz, vsz), x->oz), x->iz);
	vf4 t0 = vf4_max(x0, vf4_max(y0, vf4_max(z0, tmin)));
	vf4 t1 = vf4_min(x1, vf4_min(y1, vf4_min(z1, tmax)));
	*tnear = t0;
	return vm4_movemask(vf4_le(t0, t1));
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

/* A compact leaf gathered as 9 runs of 4 floats at base (leaf_gather);
 * lanes past c are masked off. */
static inline int leaf_soa1(const float *base, uint32_t c, const struct ray1 *x, vf4 tmin, vf4 tmax,
			    vf4 *t, vf4 *u, vf4 *v)
{
	int m = tri4_mt(vf4_loadu(base), vf4_loadu(base + 4), vf4_loadu(base + 8),
			vf4_loadu(base + 12), vf4_loadu(base + 16), vf4_loadu(base + 20),
			vf4_loadu(base + 24), vf4_loadu(base + 28), vf4_loadu(base + 32),
			x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, tmin, tmax, t, u, v);
	return m & ((1 << c) - 1);
}

/* Compact leaf: v0, e1, e2 from the indexed mesh (geom_tri's subtractions)
 * into buf as 9 runs of 4; unused lanes repeat triangle 0. */
static inline const float *leaf_gather(const struct accel *acc, uint32_t first, uint32_t c, float buf[36])
{
	const struct scene *s = acc->scene;
	for (uint32_t j = 0; j < 4; j++) {
		const uint32_t *ti = s->tri + 3 * acc->prim_index[first + (j < c ? j : 0)];
		v3 p0 = s->pos[ti[0]], e1 = v3_sub(s->pos[ti[1]], p0), e2 = v3_sub(s->pos[ti[2]], p0);
		buf[j] = p0.x; buf[4 + j] = p0.y; buf[8 + j] = p0.z;
		buf[12 + j] = e1.x; buf[16 + j] = e1.y; buf[20 + j] = e1.z;
		buf[24 + j] = e2.x; buf[28 + j] = e2.y; buf[32 + j] = e2.z;
	}
	return buf;
}

/* Group g (4 triangles) of a fast leaf against one ray: each lane's v0, v1,
 * v2 as one 16-byte load from the vertex table (the 4th float is the next
 * vertex's x or the record's zero word, and is dropped by the transposes),
 * e1 = v1 - v0 and e2 = v2 - v0 lane-wise (geom_tri's subtractions), then 3
 * transposes to SoA. Lanes past the count are masked off by the caller. */
static inline int fleaf_group1(const struct bvh_fleaf *l, uint32_t g, const struct ray1 *x, vf4 tmin, vf4 tmax,
			       vf4 *t, vf4 *u, vf4 *v)
{
	const uint8_t *ix = bvh_fleaf_idx(l) + 12 * g;
	const float *V = bvh_fleaf_verts(l);
	vf4 p0 = vf4_loadu(V + 3 * ix[0]), p1 = vf4_loadu(V + 3 * ix[1]);
	vf4 p2 = vf4_loadu(V + 3 * ix[2]), p3 = vf4_loadu(V + 3 * ix[3]);
	vf4 a0 = vf4_sub(vf4_loadu(V + 3 * ix[4]), p0), a1 = vf4_sub(vf4_loadu(V + 3 * ix[5]), p1);
	vf4 a2 = vf4_sub(vf4_loadu(V + 3 * ix[6]), p2), a3 = vf4_sub(vf4_loadu(V + 3 * ix[7]), p3);
	vf4 b0 = vf4_sub(vf4_loadu(V + 3 * ix[8]), p0), b1 = vf4_sub(vf4_loadu(V + 3 * ix[9]), p1);
	vf4 b2 = vf4_sub(vf4_loadu(V + 3 * ix[10]), p2), b3 = vf4_sub(vf4_loadu(V + 3 * ix[11]), p3);
	vf4_transpose(&p0, &p1, &p2, &p3);
	vf4_transpose(&a0, &a1, &a2, &a3);
	vf4_transpose(&b0, &b1, &b2, &b3);
	return tri4_mt(p0, p1, p2, a0, a1, a2, b0, b1, b2, x->ox, x->oy, x->oz, x->dx, x->dy, x->dz,
		       tmin, tmax, t, u, v);
}

/* Lanes of group g that hold a triangle of a leaf of c. */
static inline int group_lanes(uint32_t c, uint32_t g)
{
	uint32_t k = c - 4 * g;
	return k >= 4 ? 15 : (1 << k) - 1;
}

static inline const struct bvh_fleaf *fleaf(const struct accel *acc, uint32_t ref)
{
	return (const struct bvh_fleaf *)(const void *)(acc->leaf + (ref & ~BVH_LEAF));
}

#if GLINT_WATERTIGHT
#define WATERTIGHT 1
#else
#define WATERTIGHT 0
#endif

/* Keeps the lanes of m (results t, u, v for triangles first + j) that beat h. */
static inline void take_hits(const struct accel *acc, uint32_t first, int m, vf4 t, vf4 u, vf4 v, struct hit *h)
{
	float ta[4], ua[4], va[4];
	vf4_storeu(ta, t); vf4_storeu(ua, u); vf4_storeu(va, v);
	for (; m; m &= m - 1) {
		int j = m & 1 ? 0 : m & 2 ? 1 : m & 4 ? 2 : 3;
		uint32_t k = acc->prim_index[first + (uint32_t)j];
		if (accel_better(ta[j], k, h)) {
			h->t = ta[j]; h->u = ua[j]; h->v = va[j]; h->prim = k;
		}
	}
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

/* Leaf `ref` (count c when compact) against ray r for the closest hit; updates h. */
static inline void leaf_closest1(const struct accel *acc, uint32_t ref, uint32_t c, const struct ray1 *x,
				 const struct ray *r, struct hit *h)
{
	STAT(leaves, 1);
	STAT(tris, acc->leaf ? fleaf(acc, ref)->count : c);
	if (!WATERTIGHT) {
		vf4 t, u, v, tmin = vf4_set1(r->tmin);
		if (acc->leaf) {
			const struct bvh_fleaf *l = fleaf(acc, ref);
			for (uint32_t g = 0; 4 * g < l->count; g++) {
				vf4 tb = vf4_set1(h->prim == PRIM_NONE ? r->tmax : h->t);
				int m = fleaf_group1(l, g, x, tmin, tb, &t, &u, &v) & group_lanes(l->count, g);
				if (m)
					take_hits(acc, l->first + 4 * g, m, t, u, v, h);
			}
			return;
		}
		float buf[36];
		uint32_t first = ref & ~BVH_LEAF;
		vf4 tb = vf4_set1(h->prim == PRIM_NONE ? r->tmax : h->t);
		int m = leaf_soa1(leaf_gather(acc, first, c, buf), c, x, tmin, tb, &t, &u, &v);
		if (m)
			take_hits(acc, first, m, t, u, v, h);
		return;
	}
	struct ray rr = *r;
	if (h->prim != PRIM_NONE)
		rr.tmax = h->t;
	const struct scene *s = acc->scene;
	uint32_t first, count;
	leaf_range(acc, ref, c, &first, &count);
	for (uint32_t j = 0; j < count; j++) {
		uint32_t k = acc->prim_index[first + j];
		const uint32_t *ti = s->tri + 3 * k;
		float t, u, v;
		if (accel_tri_watertight(&rr, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t, &u, &v) &&
		    accel_better(t, k, h)) {
			h->t = t; h->u = u; h->v = v; h->prim = k;
			rr.tmax = t;
		}
	}
}

static inline int leaf_any1(const struct accel *acc, uint32_t ref, uint32_t c, const struct ray1 *x,
			    const struct ray *r)
{
	STAT(leaves, 1);
	STAT(tris, acc->leaf ? fleaf(acc, ref)->count : c);
	if (!WATERTIGHT) {
		vf4 t, u, v, tmin = vf4_set1(r->tmin), tmax = vf4_set1(r->tmax);
		if (acc->leaf) {
			const struct bvh_fleaf *l = fleaf(acc, ref);
			for (uint32_t g = 0; 4 * g < l->count; g++)
				if (fleaf_group1(l, g, x, tmin, tmax, &t, &u, &v) & group_lanes(l->count, g))
					return 1;
			return 0;
		}
		float buf[36];
		return leaf_soa1(leaf_gather(acc, ref & ~BVH_LEAF, c, buf), c, x, tmin, tmax, &t, &u, &v) != 0;
	}
	const struct scene *s = acc->scene;
	uint32_t first, count;
	leaf_range(acc, ref, c, &first, &count);
	for (uint32_t j = 0; j < count; j++) {
		const uint32_t *ti = s->tri + 3 * acc->prim_index[first + j];
		float t, u, v;
		if (accel_tri_watertight(r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t, &u, &v))
			return 1;
	}
	return 0;
}

struct entry { uint32_t ref, cnt; float t; };

/* Lanes of n that hold a child. */
static inline int child_mask(const struct bvh_qnode *n)
{
	return vm4_movemask(vm4_not(vi4_eq(vi4_loadu((const int32_t *)(const void *)n->child), vi4_set1(-1))));
}

/* Hit children of n (mask m) in the node's order for the ray octant: the
 * nearest becomes *ref / *cnt, the others are pushed so that the next
 * nearest is on top. */
static inline int descend(const struct bvh_qnode *n, int m, vf4 tn, int oct, uint32_t *ref, uint32_t *cnt,
			  struct entry *st, int sp)
{
	/* most nodes have one child hit: no ordering, no push */
	static const int8_t low[16] = { 0, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0 };
	if (!(m & (m - 1))) {
		int c = low[m];
		*ref = n->child[c];
		*cnt = bvh_qcount(n, c);
		return sp;
	}
	float ta[4];
	vf4_storeu(ta, tn);
	unsigned ord = n->order[oct];
	int list[4], k = 0;
	for (int i = 0; i < 4; i++) {
		int c = (int)((ord >> (2 * i)) & 3u);
		if ((m >> c) & 1)
			list[k++] = c;
	}
	for (int i = k - 1; i > 0; i--) {
		int c = list[i];
		st[sp].ref = n->child[c];
		st[sp].cnt = bvh_qcount(n, c);
		st[sp].t = ta[c];
		sp++;
	}
	*ref = n->child[list[0]];
	*cnt = bvh_qcount(n, list[0]);
	return sp;
}

/* Closest hit of r in the subtree at `start` (count cnt when a leaf),
 * improving h (which may already hold a hit: packets hand lanes over). */
static void closest1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, struct hit *h,
		      uint32_t start, uint32_t cnt)
{
	struct entry st[ACCEL_STACK];
	int sp = 0;
	uint32_t ref = start, rc = cnt;
	vf4 tmin = vf4_set1(r->tmin);
	/* the culling distance, a splat kept in step with h (leaves change it) */
	vf4 tmax = vf4_set1(h->prim == PRIM_NONE ? r->tmax : h->t);
	for (;;) {
		if (ref & BVH_LEAF) {
			leaf_closest1(acc, ref, rc, x, r, h);
			tmax = vf4_set1(h->prim == PRIM_NONE ? r->tmax : h->t);
		} else {
			const struct bvh_qnode *n = &acc->qnodes[ref];
			vf4 tn;
			STAT(nodes, 1);
			int m = node_hit1(n, x, tmin, tmax, &tn) & child_mask(n);
			if (m) {
				sp = descend(n, m, tn, x->oct, &ref, &rc, st, sp);
				continue;
			}
		}
		/* equal entry t may still hold a lower-id tie: cull strictly */
		do {
			if (!sp)
				return;
			--sp;
		} while (h->prim != PRIM_NONE && st[sp].t > h->t);
		ref = st[sp].ref;
		rc = st[sp].cnt;
	}
}

static int any1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, uint32_t start, uint32_t cnt)
{
	struct entry st[ACCEL_STACK];
	int sp = 0;
	uint32_t ref = start, rc = cnt;
	vf4 tmin = vf4_set1(r->tmin), tmax = vf4_set1(r->tmax);
	for (;;) {
		if (ref & BVH_LEAF) {
			if (leaf_any1(acc, ref, rc, x, r))
				return 1;
		} else {
			const struct bvh_qnode *n = &acc->qnodes[ref];
			vf4 tn;
			STAT(nodes, 1);
			int m = node_hit1(n, x, tmin, tmax, &tn) & child_mask(n);
			if (m) {
				sp = descend(n, m, tn, x->oct, &ref, &rc, st, sp);
				continue;
			}
		}
		if (!sp)
			return 0;
		--sp;
		ref = st[sp].ref;
		rc = st[sp].cnt;
	}
}

static void closest1(const struct accel *acc, const struct ray *r, struct hit *h, uint32_t start, uint32_t cnt)
{
	struct ray1 x;
	ray1_init(&x, r);
	closest1x(acc, r, &x, h, start, cnt);
}

static int any1(const struct accel *acc, const struct ray *r, uint32_t start, uint32_t cnt)
{
	struct ray1 x;
	ray1_init(&x, r);
	return any1x(acc, r, &x, start, cnt);
}

/* Packet lanes handed to the single-ray kernels: each lane's struct ray1 is
 * made the first time it is needed and kept for the packet's later hand-overs. */
struct lanes1 { struct ray1 x[ACCEL_PACKET]; int made; };

static inline const struct ray1 *lane1(struct lanes1 *L, const struct ray r[ACCEL_PACKET], int l)
{
	if (!((L->made >> l) & 1)) {
		ray1_init(&L->x[l], &r[l]);
		L->made |= 1 << l;
	}
	return &L->x[l];
}

int accel_intersect(const struct accel *acc, const struct ray *r, struct hit *h)
{
	STAT(rays, 1);
	if (!acc->qnodes)
		return accel_ref_intersect(acc, r, h);
	h->prim = PRIM_NONE;
	h->t = r->tmax;
	h->u = h->v = 0.0f;
	struct accel_rayx x;
	float tn;
	accel_rayx_init(&x, r);
	if (acc->nqnodes && accel_box(&acc->bounds, &x, r->tmin, r->tmax, &tn))
		closest1(acc, r, h, 0, 0);
	accel_shapes_intersect(acc->scene, r, h);
	return h->prim != PRIM_NONE;
}

int accel_occluded(const struct accel *acc, const struct ray *r)
{
	STAT(rays, 1);
	if (!acc->qnodes)
		return accel_ref_occluded(acc, r);
	struct accel_rayx x;
	float tn;
	accel_rayx_init(&x, r);
	if (acc->nqnodes && accel_box(&acc->bounds, &x, r->tmin, r->tmax, &tn) && any1(acc, r, 0, 0))
		return 1;
	return accel_shapes_occluded(acc->scene, r);
}

/* ---- packets of 8 rays --------------------------------------------------- */

/* 8 rays on the lanes of vf8: one instruction per 8 rays on AVX2, two 4-wide
 * halves elsewhere (which still decode each node's planes once for 8 rays). */
struct ray8 {
	vf8 ox, oy, oz, dx, dy, dz, ix, iy, iz, tmin;
	vm8 nx, ny, nz;        /* lanes whose 1/d is negative on the axis */
	int oct[ACCEL_PACKET];
	int uni;               /* all in one octant (oct[0]): no per-lane plane select */
};

/* struct ray starts o.x o.y o.z tmin d.x d.y d.z tmax (checked below): two
 * 4-wide loads per ray and two transposes per 4 rays give the SoA packet. */
_Static_assert(offsetof(struct ray, tmin) == 12 && offsetof(struct ray, d) == 16 &&
	       offsetof(struct ray, tmax) == 28, "struct ray layout");

static inline void ray8_init(struct ray8 *x, const struct ray r[ACCEL_PACKET])
{
	vf4 o[2][4], d[2][4];
	for (int h = 0; h < 2; h++) {
		for (int i = 0; i < 4; i++) {
			float b[8];
			memcpy(b, &r[4 * h + i], sizeof b);
			o[h][i] = vf4_loadu(b);
			d[h][i] = vf4_loadu(b + 4);
		}
		vf4_transpose(&o[h][0], &o[h][1], &o[h][2], &o[h][3]);
		vf4_transpose(&d[h][0], &d[h][1], &d[h][2], &d[h][3]);
	}
	x->ox = vf8_from4(o[0][0], o[1][0]); x->oy = vf8_from4(o[0][1], o[1][1]);
	x->oz = vf8_from4(o[0][2], o[1][2]); x->tmin = vf8_from4(o[0][3], o[1][3]);
	x->dx = vf8_from4(d[0][0], d[1][0]); x->dy = vf8_from4(d[0][1], d[1][1]);
	x->dz = vf8_from4(d[0][2], d[1][2]);
	/* 1/d as accel_rayx_init computes it (IEEE division), signs from the sign bit */
	vf8 one = vf8_set1(1.0f);
	x->ix = vf8_div(one, x->dx); x->iy = vf8_div(one, x->dy); x->iz = vf8_div(one, x->dz);
	x->nx = vf8_signmask(x->ix); x->ny = vf8_signmask(x->iy); x->nz = vf8_signmask(x->iz);
	int bx = vm8_movemask(x->nx), by = vm8_movemask(x->ny), bz = vm8_movemask(x->nz);
	x->uni = 1;
	for (int i = 0; i < ACCEL_PACKET; i++) {
		x->oct[i] = ((bx >> i) & 1) | ((by >> i) & 1) << 1 | ((bz >> i) & 1) << 2;
		x->uni &= x->oct[i] == x->oct[0];
	}
}

/* The 6 plane rows of n (4 children each), decoded once per node and kept
 * as floats: each child's plane is then one broadcast load per packet. */
struct planes6 { float lx[4], hx[4], ly[4], hy[4], lz[4], hz[4]; };

static inline void planes_all(const struct bvh_qnode *n, struct planes6 *p)
{
	struct frame f;
	node_frame(n, &f);
	vf4_storeu(p->lx, planes(n->lo_x, f.ox, f.sx)); vf4_storeu(p->hx, planes(n->hi_x, f.ox, f.sx));
	vf4_storeu(p->ly, planes(n->lo_y, f.oy, f.sy)); vf4_storeu(p->hy, planes(n->hi_y, f.oy, f.sy));
	vf4_storeu(p->lz, planes(n->lo_z, f.oz, f.sz)); vf4_storeu(p->hz, planes(n->hi_z, f.oz, f.sz));
}

/* One child box (its planes as splats) against the 8 rays: accel_box per
 * lane, near and far planes picked per lane by the sign of 1/d. */
static inline int box_hit8(vf8 lx, vf8 hx, vf8 ly, vf8 hy, vf8 lz, vf8 hz, const struct ray8 *x, vf8 tmax, vf8 *tnear)
{
	vf8 x0 = vf8_mul(vf8_sub(vf8_select(x->nx, hx, lx), x->ox), x->ix);
	vf8 x1 = vf8_mul(vf8_sub(vf8_select(x->nx, lx, hx), x->ox), x->ix);
	vf8 y0 = vf8_mul(vf8_sub(vf8_select(x->ny, hy, ly), x->oy), x->iy);
	vf8 y1 = vf8_mul(vf8_sub(vf8_select(x->ny, ly, hy), x->oy), x->iy);
	vf8 z0 = vf8_mul(vf8_sub(vf8_select(x->nz, hz, lz), x->oz), x->iz);
	vf8 z1 = vf8_mul(vf8_sub(vf8_select(x->nz, lz, hz), x->oz), x->iz);
	vf8 t0 = vf8_max(x0, vf8_max(y0, vf8_max(z0, x->tmin)));
	vf8 t1 = vf8_min(x1, vf8_min(y1, vf8_min(z1, tmax)));
	*tnear = t0;
	return vm8_movemask(vf8_le(t0, t1));
}

/* The same when all lanes share the octant: near / far planes (n*, f*) are
 * chosen once per node, the arithmetic per lane is unchanged. */
static inline int box_hit8u(vf8 nx, vf8 fx, vf8 ny, vf8 fy, vf8 nz, vf8 fz, const struct ray8 *x, vf8 tmax, vf8 *tnear)
{
	vf8 x0 = vf8_mul(vf8_sub(nx, x->ox), x->ix), x1 = vf8_mul(vf8_sub(fx, x->ox), x->ix);
	vf8 y0 = vf8_mul(vf8_sub(ny, x->oy), x->iy), y1 = vf8_mul(vf8_sub(fy, x->oy), x->iy);
	vf8 z0 = vf8_mul(vf8_sub(nz, x->oz), x->iz), z1 = vf8_mul(vf8_sub(fz, x->oz), x->iz);
	vf8 t0 = vf8_max(x0, vf8_max(y0, vf8_max(z0, x->tmin)));
	vf8 t1 = vf8_min(x1, vf8_min(y1, vf8_min(z1, tmax)));
	*tnear = t0;
	return vm8_movemask(vf8_le(t0, t1));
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

static inline int tri_vs8(const float f[9], const struct ray8 *x, vf8 tmax, vf8 *t, vf8 *u, vf8 *v)
{
	return tri8_mt(vf8_set1(f[0]), vf8_set1(f[1]), vf8_set1(f[2]), vf8_set1(f[3]), vf8_set1(f[4]),
		       vf8_set1(f[5]), vf8_set1(f[6]), vf8_set1(f[7]), vf8_set1(f[8]),
		       x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, t, u, v);
}

/* Packets hand a subtree to the single-ray kernel, lane by lane, when one
 * lane is left, or at an inner node when at most HANDOVER_LANES are: the
 * single-ray node test with its nearest-first order does better on them
 * than a packet test that works for all 8 lanes. */
#ifndef HANDOVER_LANES
#define HANDOVER_LANES 2
#endif

struct entry8 { uint32_t ref, cnt; int mask; float t[ACCEL_PACKET]; };

/* Lanes whose ray meets the scene's (exact, padded) triangle bounds. */
static inline int root_hit8(const struct accel *acc, const struct ray8 *x, vf8 tmax, vf8 *tn)
{
	box3 b = acc->bounds;
	return box_hit8(vf8_set1(b.lo.x), vf8_set1(b.hi.x), vf8_set1(b.lo.y), vf8_set1(b.hi.y),
			vf8_set1(b.lo.z), vf8_set1(b.hi.z), x, tmax, tn);
}

/* Lane-mask helpers by table (called once per packet stack pop). */
static const int8_t popcount_tab[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };
static const int8_t lowest_tab[16] = { 3, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0 };
static inline int popcount8(int m) { return popcount_tab[m & 15] + popcount_tab[(m >> 4) & 15]; }
static inline int lowest(int m) { return m & 15 ? lowest_tab[m & 15] : 4 + lowest_tab[(m >> 4) & 15]; }

/* Pushes the children of n hit by some lane, in the node's order for the
 * octant so that the next nearest is on top, all but the nearest: that one
 * is returned (*ref, *cnt, *mask) and traversed next without a trip through
 * the stack. */
static inline int push8n(const struct bvh_qnode *n, const int *m, const vf8 *tn, int oct, struct entry8 *st, int sp,
			 uint32_t *ref, uint32_t *cnt, int *mask)
{
	unsigned ord = n->order[oct];
	int pend = -1;
	for (int i = 3; i >= 0; i--) {
		int c = (int)((ord >> (2 * i)) & 3u);
		if (!m[c])
			continue;
		if (pend >= 0) {
			st[sp].ref = n->child[pend];
			st[sp].cnt = bvh_qcount(n, pend);
			st[sp].mask = m[pend];
			vf8_storeu(st[sp].t, tn[pend]);
			sp++;
		}
		pend = c;
	}
	*ref = n->child[pend];
	*cnt = bvh_qcount(n, pend);
	*mask = m[pend];
	return sp;
}

static inline int children8(const struct bvh_qnode *n, const struct ray8 *x, int active, vf8 tmax, int *m, vf8 *tn)
{
	STAT(nodes, 1);
	struct planes6 p;
	planes_all(n, &p);
	int valid = child_mask(n);
	if (x->uni) {
		int o = x->oct[0];
		const float *nx = o & 1 ? p.hx : p.lx, *fx = o & 1 ? p.lx : p.hx;
		const float *ny = o & 2 ? p.hy : p.ly, *fy = o & 2 ? p.ly : p.hy;
		const float *nz = o & 4 ? p.hz : p.lz, *fz = o & 4 ? p.lz : p.hz;
		for (int c = 0; c < 4; c++)
			m[c] = box_hit8u(vf8_set1(nx[c]), vf8_set1(fx[c]), vf8_set1(ny[c]), vf8_set1(fy[c]),
					 vf8_set1(nz[c]), vf8_set1(fz[c]), x, tmax, &tn[c]);
	} else {
		for (int c = 0; c < 4; c++)
			m[c] = box_hit8(vf8_set1(p.lx[c]), vf8_set1(p.hx[c]), vf8_set1(p.ly[c]), vf8_set1(p.hy[c]),
					vf8_set1(p.lz[c]), vf8_set1(p.hz[c]), x, tmax, &tn[c]);
	}
	/* branch-free: a child slot that is empty gets no lane */
	m[0] &= active & -(valid & 1);
	m[1] &= active & -((valid >> 1) & 1);
	m[2] &= active & -((valid >> 2) & 1);
	m[3] &= active & -((valid >> 3) & 1);
	return m[0] | m[1] | m[2] | m[3];
}

/* The packet's rays, lanes past n repeating r[0] (and never active). */
static inline void packet_fill(const struct ray *r, int n, struct ray p[ACCEL_PACKET])
{
	for (int i = 0; i < ACCEL_PACKET; i++)
		p[i] = r[i < n ? i : 0];
}

static void intersect8(const struct accel *acc, const struct ray r[ACCEL_PACKET], int lanes, struct hit h[ACCEL_PACKET])
{
	STAT(rays, popcount8(lanes));
	struct ray8 x;
	ray8_init(&x, r);
	struct lanes1 L1;
	L1.made = 0;
	/* lane state; no hit yet = prim INT32_MAX at t = tmax */
	float ta[ACCEL_PACKET], ua[ACCEL_PACKET], va[ACCEL_PACKET];
	int32_t pa[ACCEL_PACKET];
	for (int i = 0; i < ACCEL_PACKET; i++)
		ta[i] = r[i].tmax;
	vf8 bt = vf8_loadu(ta), bu = vf8_set1(0.0f), bv = vf8_set1(0.0f);
	vi8 bp = vi8_set1(INT32_MAX);
	struct entry8 st[ACCEL_STACK];
	int sp = 0;
	/* the entry being traversed: (ref, cnt) with its active lanes */
	uint32_t ref = 0, cnt = 0;
	int active = 0;
	if (acc->nqnodes) {
		vf8 tn;
		active = root_hit8(acc, &x, bt, &tn) & lanes;
	}
	for (;;) {
		if (!active) {
			/* pop: lanes whose best hit is nearer than the entry are done with it */
			while (sp > 0 && !active) {
				const struct entry8 *en = &st[--sp];
				active = en->mask & vm8_movemask(vf8_le(vf8_loadu(en->t), bt));
				ref = en->ref;
				cnt = en->cnt;
			}
			if (!active)
				break;
		}
		int lanes_left = popcount8(active);
		if (lanes_left == 1 || (lanes_left <= HANDOVER_LANES && !(ref & BVH_LEAF))) {
			/* few lanes left: the single-ray kernel finishes this subtree */
			vf8_storeu(ta, bt); vf8_storeu(ua, bu); vf8_storeu(va, bv); vi8_storeu(pa, bp);
			for (int a = active; a; a &= a - 1) {
				int l = lowest(a);
				struct hit hh = { ta[l], pa[l] == INT32_MAX ? PRIM_NONE : (uint32_t)pa[l], ua[l], va[l] };
				closest1x(acc, &r[l], lane1(&L1, r, l), &hh, ref, cnt);
				if (hh.prim != PRIM_NONE) {
					ta[l] = hh.t; ua[l] = hh.u; va[l] = hh.v; pa[l] = (int32_t)hh.prim;
				}
			}
			bt = vf8_loadu(ta); bu = vf8_loadu(ua); bv = vf8_loadu(va); bp = vi8_loadu(pa);
			active = 0;
			continue;
		}
		if (ref & BVH_LEAF) {
			uint32_t first, count;
			leaf_range(acc, ref, cnt, &first, &count);
			STAT(leaves, 1);
			STAT(tris, count);
			vm8 act = vm8_from_bits(active);
			for (uint32_t j = 0; j < count; j++) {
				float f[9];
				leaf_tri(acc, ref, first, j, f);
				vf8 t, u, v;
				int m = tri_vs8(f, &x, bt, &t, &u, &v);
				if (!(m & active))
					continue;
				vi8 k = vi8_set1((int32_t)acc->prim_index[first + j]);
				vm8 better = vm8_or(vf8_lt(t, bt), vm8_and(vf8_eq(t, bt), vi8_lt(k, bp)));
				vm8 take = vm8_and(vm8_and(vm8_from_bits(m), act), better);
				bt = vf8_select(take, t, bt);
				bu = vf8_select(take, u, bu);
				bv = vf8_select(take, v, bv);
				bp = vi8_select(take, k, bp);
			}
			active = 0;
			continue;
		}
		const struct bvh_qnode *n = &acc->qnodes[ref];
		int m[4];
		vf8 tn[4];
		if (children8(n, &x, active, bt, m, tn))
			sp = push8n(n, m, tn, x.oct[lowest(active)], st, sp, &ref, &cnt, &active);
		else
			active = 0;
	}
	vf8_storeu(ta, bt); vf8_storeu(ua, bu); vf8_storeu(va, bv); vi8_storeu(pa, bp);
	for (int i = 0; i < ACCEL_PACKET; i++) {
		if (!((lanes >> i) & 1))
			continue;
		h[i].t = ta[i];
		h[i].prim = pa[i] == INT32_MAX ? PRIM_NONE : (uint32_t)pa[i];
		h[i].u = pa[i] == INT32_MAX ? 0.0f : ua[i];
		h[i].v = pa[i] == INT32_MAX ? 0.0f : va[i];
		accel_shapes_intersect(acc->scene, &r[i], &h[i]);
		if (h[i].prim == PRIM_NONE)
			h[i].t = r[i].tmax;
	}
}

static void occluded8(const struct accel *acc, const struct ray r[ACCEL_PACKET], int lanes, uint8_t occ[ACCEL_PACKET])
{
	STAT(rays, popcount8(lanes));
	struct ray8 x;
	ray8_init(&x, r);
	struct lanes1 L1;
	L1.made = 0;
	float tb[ACCEL_PACKET];
	for (int i = 0; i < ACCEL_PACKET; i++)
		tb[i] = r[i].tmax;
	vf8 tmax = vf8_loadu(tb);
	int done = ~lanes & 255;   /* lanes past the packet's count count as done */
	struct entry8 st[ACCEL_STACK];
	int sp = 0;
	uint32_t ref = 0, cnt = 0;
	int active = 0;
	if (acc->nqnodes) {
		vf8 tn;
		active = root_hit8(acc, &x, tmax, &tn) & lanes;
	}
	while (done != 255) {
		active &= ~done;
		if (!active) {
			while (sp > 0 && !active) {
				const struct entry8 *en = &st[--sp];
				active = en->mask & ~done;
				ref = en->ref;
				cnt = en->cnt;
			}
			if (!active)
				break;
		}
		int lanes_left = popcount8(active);
		if (lanes_left == 1 || (lanes_left <= HANDOVER_LANES && !(ref & BVH_LEAF))) {
			for (int a = active; a; a &= a - 1) {
				int l = lowest(a);
				if (any1x(acc, &r[l], lane1(&L1, r, l), ref, cnt))
					done |= 1 << l;
			}
			active = 0;
			continue;
		}
		if (ref & BVH_LEAF) {
			uint32_t first, count;
			leaf_range(acc, ref, cnt, &first, &count);
			STAT(leaves, 1);
			STAT(tris, count);
			for (uint32_t j = 0; j < count && (active & ~done); j++) {
				float f[9];
				leaf_tri(acc, ref, first, j, f);
				vf8 t, u, v;
				done |= tri_vs8(f, &x, tmax, &t, &u, &v) & active;
			}
			active = 0;
			continue;
		}
		const struct bvh_qnode *n = &acc->qnodes[ref];
		int m[4];
		vf8 tn[4];
		if (children8(n, &x, active, tmax, m, tn))
			sp = push8n(n, m, tn, x.oct[lowest(active)], st, sp, &ref, &cnt, &active);
		else
			active = 0;
	}
	for (int i = 0; i < ACCEL_PACKET; i++)
		if ((lanes >> i) & 1)
			occ[i] = (uint8_t)(((done >> i) & 1) || accel_shapes_occluded(acc->scene, &r[i]));
}

void accel_intersect_packet(const struct accel *acc, const struct ray *r, int n, struct hit *h)
{
	if (!acc->qnodes || WATERTIGHT || n < 2) {
		for (int i = 0; i < n; i++)
			accel_intersect(acc, &r[i], &h[i]);
		return;
	}
	struct ray p[ACCEL_PACKET];
	struct hit ph[ACCEL_PACKET];
	packet_fill(r, n, p);
	intersect8(acc, p, (1 << n) - 1, ph);
	memcpy(h, ph, (size_t)n * sizeof *h);
}

void accel_occluded_packet(const struct accel *acc, const struct ray *r, int n, uint8_t *occ)
{
	if (!acc->qnodes || WATERTIGHT || n < 2) {
		for (int i = 0; i < n; i++)
			occ[i] = (uint8_t)accel_occluded(acc, &r[i]);
		return;
	}
	struct ray p[ACCEL_PACKET];
	uint8_t po[ACCEL_PACKET];
	packet_fill(r, n, p);
	occluded8(acc, p, (1 << n) - 1, po);
	memcpy(occ, po, (size_t)n);
}

/* ---- streams --------------------------------------------------------------- */

#define CHUNK 64

/* Rays are worth a packet when their directions lie within ~25 degrees of
 * the first one's (they then mostly visit the same nodes). */
static int coherent(const struct ray *r, int n)
{
	v3 d0 = r[0].d;
	float l0 = v3_dot(d0, d0);
	for (int i = 1; i < n; i++) {
		v3 d = r[i].d;
		float c = v3_dot(d0, d);
		if (!(c > 0.0f) || c * c < 0.81f * l0 * v3_dot(d, d))
			return 0;
	}
	return 1;
}

/* The smallest group traced as a packet; fewer rays go singly. */
#define PACKET_MIN 3

static inline int octant(const struct ray *r)
{
	return (signbit(r->d.x) != 0) | (signbit(r->d.y) != 0) << 1 | (signbit(r->d.z) != 0) << 2;
}

/* Sorts a chunk's indices by octant (counting sort: stable, so the input's
 * own coherence, e.g. pixel order, is kept inside each octant). */
static void chunk_sort(const struct ray *rays, int n, uint8_t *idx, int *bucket_end)
{
	int cnt[8] = { 0 }, pos[8];
	uint8_t oc[CHUNK];
	for (int i = 0; i < n; i++)
		cnt[oc[i] = (uint8_t)octant(&rays[i])]++;
	for (int o = 0, acc = 0; o < 8; o++) {
		pos[o] = acc;
		acc += cnt[o];
		bucket_end[o] = acc;
	}
	for (int i = 0; i < n; i++)
		idx[pos[oc[i]]++] = (uint8_t)i;
}

/* The next group of a chunk sorted by octant: up to ACCEL_PACKET rays of
 * one octant from position i, gathered into p. Returns how many to trace
 * as a packet (0: trace rays[idx[i]] singly). */
static int stream_group(const struct ray *cr, const uint8_t *idx, int i, int end, enum accel_mode mode,
			struct ray p[ACCEL_PACKET])
{
	int k = end - i < ACCEL_PACKET ? end - i : ACCEL_PACKET;
	if (k < PACKET_MIN)
		return 0;
	for (int j = 0; j < k; j++)
		p[j] = cr[idx[i + j]];
	return mode == ACCEL_MODE_PACKET || coherent(p, k) ? k : 0;
}

void accel_intersect_stream_mode(const struct accel *acc, const struct ray *rays, struct hit *hits,
				 int n, enum accel_mode mode)
{
	if (mode == ACCEL_MODE_SINGLE || !acc->qnodes) {
		for (int i = 0; i < n; i++)
			accel_intersect(acc, &rays[i], &hits[i]);
		return;
	}
	for (int base = 0; base < n; base += CHUNK) {
		int m = n - base < CHUNK ? n - base : CHUNK;
		const struct ray *cr = rays + base;
		struct hit *ch = hits + base;
		uint8_t idx[CHUNK];
		int end[8];
		chunk_sort(cr, m, idx, end);
		for (int o = 0, i = 0; o < 8; o++)
			while (i < end[o]) {
				struct ray p[ACCEL_PACKET];
				struct hit ph[ACCEL_PACKET];
				int k = stream_group(cr, idx, i, end[o], mode, p);
				if (!k) {
					accel_intersect(acc, &cr[idx[i]], &ch[idx[i]]);
					i++;
					continue;
				}
				accel_intersect_packet(acc, p, k, ph);
				for (int j = 0; j < k; j++)
					ch[idx[i + j]] = ph[j];
				i += k;
			}
	}
}

void accel_occluded_stream_mode(const struct accel *acc, const struct ray *rays, uint8_t *occ,
				int n, enum accel_mode mode)
{
	if (mode == ACCEL_MODE_SINGLE || !acc->qnodes) {
		for (int i = 0; i < n; i++)
			occ[i] = (uint8_t)accel_occluded(acc, &rays[i]);
		return;
	}
	for (int base = 0; base < n; base += CHUNK) {
		int m = n - base < CHUNK ? n - base : CHUNK;
		const struct ray *cr = rays + base;
		uint8_t *co = occ + base;
		uint8_t idx[CHUNK];
		int end[8];
		chunk_sort(cr, m, idx, end);
		for (int o = 0, i = 0; o < 8; o++)
			while (i < end[o]) {
				struct ray p[ACCEL_PACKET];
				uint8_t po[ACCEL_PACKET];
				int k = stream_group(cr, idx, i, end[o], mode, p);
				if (!k) {
					co[idx[i]] = (uint8_t)accel_occluded(acc, &cr[idx[i]]);
					i++;
					continue;
				}
				accel_occluded_packet(acc, p, k, po);
				for (int j = 0; j < k; j++)
					co[idx[i + j]] = po[j];
				i += k;
			}
	}
}
