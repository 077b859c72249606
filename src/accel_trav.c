/* accel_trav.c - traversal of the 4-wide quantized BVH with the SIMD layer.
 *
 *  - single rays: one ray against the 4 child boxes of a node at once,
 *    children visited nearest first in the node's order for the ray octant;
 *    a stack of (child, entry t) so that a nearer hit found later culls
 *    entries already pushed.
 *  - packets: 4 rays on the 4 lanes, each child box tested against all 4
 *    (Wald, Slusallek, Benthin, Wagner 2001, "Interactive Rendering with
 *    Coherent Ray Tracing"). When one lane is left active at a node the
 *    subtree is finished by the single-ray kernel for that lane.
 *  - streams: a batch is cut into chunks, bucketed by direction octant and
 *    traced as packets of 4 coherent rays, or singly (accel.h).
 *
 * Triangle tests repeat geom_tri's arithmetic operation by operation (the
 * fast layout stores the very e1, e2 it computes), so hits are the brute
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

/* Möller-Trumbore on up to 4 triangles (SoA, c per run) against one ray,
 * geom_tri's operations in geom_tri's order. Returns the lane mask. */
static inline int tri4_mt(vf4 v0x, vf4 v0y, vf4 v0z, vf4 e1x, vf4 e1y, vf4 e1z, vf4 e2x, vf4 e2y, vf4 e2z,
			  vf4 ox, vf4 oy, vf4 oz, vf4 dx, vf4 dy, vf4 dz, vf4 tmin, vf4 tmax,
			  vf4 *t, vf4 *u, vf4 *v)
{
	vf4 pvx = vf4_sub(vf4_mul(dy, e2z), vf4_mul(dz, e2y));
	vf4 pvy = vf4_sub(vf4_mul(dz, e2x), vf4_mul(dx, e2z));
	vf4 pvz = vf4_sub(vf4_mul(dx, e2y), vf4_mul(dy, e2x));
	vf4 det = vf4_add(vf4_add(vf4_mul(e1x, pvx), vf4_mul(e1y, pvy)), vf4_mul(e1z, pvz));
	vf4 inv = vf4_div(vf4_set1(1.0f), det);
	vf4 tvx = vf4_sub(ox, v0x), tvy = vf4_sub(oy, v0y), tvz = vf4_sub(oz, v0z);
	vf4 uu = vf4_mul(vf4_add(vf4_add(vf4_mul(tvx, pvx), vf4_mul(tvy, pvy)), vf4_mul(tvz, pvz)), inv);
	vf4 qx = vf4_sub(vf4_mul(tvy, e1z), vf4_mul(tvz, e1y));
	vf4 qy = vf4_sub(vf4_mul(tvz, e1x), vf4_mul(tvx, e1z));
	vf4 qz = vf4_sub(vf4_mul(tvx, e1y), vf4_mul(tvy, e1x));
	vf4 vv = vf4_mul(vf4_add(vf4_add(vf4_mul(dx, qx), vf4_mul(dy, qy)), vf4_mul(dz, qz)), inv);
	vf4 tt = vf4_mul(vf4_add(vf4_add(vf4_mul(e2x, qx), vf4_mul(e2y, qy)), vf4_mul(e2z, qz)), inv);
	vf4 zero = vf4_zero(), one = vf4_set1(1.0f);
	/* rejections written as geom_tri's (NaN passes them, as there) */
	vm4 rej = vm4_or(vm4_or(vf4_lt(uu, zero), vf4_gt(uu, one)),
			 vm4_or(vf4_lt(vv, zero), vf4_gt(vf4_add(uu, vv), one)));
	vm4 ok = vm4_and(vm4_and(vf4_ne(det, zero), vf4_ge(tt, tmin)), vf4_le(tt, tmax));
	*t = tt; *u = uu; *v = vv;
	return vm4_movemask(vm4_andnot(ok, rej));
}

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
struct lanes1 { struct ray1 x[4]; int made; };

static inline const struct ray1 *lane1(struct lanes1 *L, const struct ray r[4], int l)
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

/* ---- packets of 4 rays --------------------------------------------------- */

struct ray4 {
	vf4 ox, oy, oz, dx, dy, dz, ix, iy, iz, tmin;
	vm4 nx, ny, nz;        /* lanes whose 1/d is negative on the axis */
	int oct[4];
	int uni;               /* all four in one octant (oct[0]): no per-lane plane select */
};

/* struct ray starts o.x o.y o.z tmin d.x d.y d.z tmax (checked below): two
 * 4-wide loads per ray and two transposes give the SoA packet. */
_Static_assert(offsetof(struct ray, tmin) == 12 && offsetof(struct ray, d) == 16 &&
	       offsetof(struct ray, tmax) == 28, "struct ray layout");

static inline void ray4_init(struct ray4 *x, const struct ray r[4])
{
	float b[4][8];
	for (int i = 0; i < 4; i++)
		memcpy(b[i], &r[i], sizeof b[i]);
	vf4 o0 = vf4_loadu(b[0]), o1 = vf4_loadu(b[1]), o2 = vf4_loadu(b[2]), o3 = vf4_loadu(b[3]);
	vf4 d0 = vf4_loadu(b[0] + 4), d1 = vf4_loadu(b[1] + 4), d2 = vf4_loadu(b[2] + 4), d3 = vf4_loadu(b[3] + 4);
	vf4_transpose(&o0, &o1, &o2, &o3);
	vf4_transpose(&d0, &d1, &d2, &d3);
	x->ox = o0; x->oy = o1; x->oz = o2; x->tmin = o3;
	x->dx = d0; x->dy = d1; x->dz = d2;
	/* 1/d as accel_rayx_init computes it (IEEE division), signs from the sign bit */
	x->ix = vf4_rcp(d0); x->iy = vf4_rcp(d1); x->iz = vf4_rcp(d2);
	x->nx = vi4_as_vm4(vi4_sra(vf4_as_vi4(x->ix), 31));
	x->ny = vi4_as_vm4(vi4_sra(vf4_as_vi4(x->iy), 31));
	x->nz = vi4_as_vm4(vi4_sra(vf4_as_vi4(x->iz), 31));
	int bx = vm4_movemask(x->nx), by = vm4_movemask(x->ny), bz = vm4_movemask(x->nz);
	for (int i = 0; i < 4; i++)
		x->oct[i] = ((bx >> i) & 1) | ((by >> i) & 1) << 1 | ((bz >> i) & 1) << 2;
	x->uni = x->oct[0] == x->oct[1] && x->oct[0] == x->oct[2] && x->oct[0] == x->oct[3];
}

/* The 6 plane vectors of n (4 children each), decoded once per node. */
struct planes6 { vf4 lx, hx, ly, hy, lz, hz; };

static inline void planes_all(const struct bvh_qnode *n, struct planes6 *p)
{
	struct frame f;
	node_frame(n, &f);
	p->lx = planes(n->lo_x, f.ox, f.sx); p->hx = planes(n->hi_x, f.ox, f.sx);
	p->ly = planes(n->lo_y, f.oy, f.sy); p->hy = planes(n->hi_y, f.oy, f.sy);
	p->lz = planes(n->lo_z, f.oz, f.sz); p->hz = planes(n->hi_z, f.oz, f.sz);
}

/* Child box (lanes of the planes) against the 4 rays: accel_box per lane. */
static inline int box_hit4(vf4 lx, vf4 hx, vf4 ly, vf4 hy, vf4 lz, vf4 hz, const struct ray4 *x, vf4 tmax, vf4 *tnear)
{
	vf4 x0 = vf4_mul(vf4_sub(vf4_select(x->nx, hx, lx), x->ox), x->ix);
	vf4 x1 = vf4_mul(vf4_sub(vf4_select(x->nx, lx, hx), x->ox), x->ix);
	vf4 y0 = vf4_mul(vf4_sub(vf4_select(x->ny, hy, ly), x->oy), x->iy);
	vf4 y1 = vf4_mul(vf4_sub(vf4_select(x->ny, ly, hy), x->oy), x->iy);
	vf4 z0 = vf4_mul(vf4_sub(vf4_select(x->nz, hz, lz), x->oz), x->iz);
	vf4 z1 = vf4_mul(vf4_sub(vf4_select(x->nz, lz, hz), x->oz), x->iz);
	vf4 t0 = vf4_max(x0, vf4_max(y0, vf4_max(z0, x->tmin)));
	vf4 t1 = vf4_min(x1, vf4_min(y1, vf4_min(z1, tmax)));
	*tnear = t0;
	return vm4_movemask(vf4_le(t0, t1));
}

/* The same when all lanes share the octant: near / far planes are chosen
 * once per node (n*, f*), so the arithmetic per lane is unchanged. */
static inline int box_hit4u(vf4 nx, vf4 fx, vf4 ny, vf4 fy, vf4 nz, vf4 fz, const struct ray4 *x, vf4 tmax, vf4 *tnear)
{
	vf4 x0 = vf4_mul(vf4_sub(nx, x->ox), x->ix), x1 = vf4_mul(vf4_sub(fx, x->ox), x->ix);
	vf4 y0 = vf4_mul(vf4_sub(ny, x->oy), x->iy), y1 = vf4_mul(vf4_sub(fy, x->oy), x->iy);
	vf4 z0 = vf4_mul(vf4_sub(nz, x->oz), x->iz), z1 = vf4_mul(vf4_sub(fz, x->oz), x->iz);
	vf4 t0 = vf4_max(x0, vf4_max(y0, vf4_max(z0, x->tmin)));
	vf4 t1 = vf4_min(x1, vf4_min(y1, vf4_min(z1, tmax)));
	*tnear = t0;
	return vm4_movemask(vf4_le(t0, t1));
}

#define BOX_HIT4U(nx, fx, ny, fy, nz, fz, C, x, tmax, tn) \
	box_hit4u(vf4_bcast(nx, C), vf4_bcast(fx, C), vf4_bcast(ny, C), vf4_bcast(fy, C), \
		  vf4_bcast(nz, C), vf4_bcast(fz, C), x, tmax, tn)

#define BOX_HIT4(p, C, x, tmax, tn) \
	box_hit4(vf4_bcast((p).lx, C), vf4_bcast((p).hx, C), vf4_bcast((p).ly, C), vf4_bcast((p).hy, C), \
		 vf4_bcast((p).lz, C), vf4_bcast((p).hz, C), x, tmax, tn)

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

static inline int tri_vs4(const float f[9], const struct ray4 *x, vf4 tmax, vf4 *t, vf4 *u, vf4 *v)
{
	return tri4_mt(vf4_set1(f[0]), vf4_set1(f[1]), vf4_set1(f[2]), vf4_set1(f[3]), vf4_set1(f[4]),
		       vf4_set1(f[5]), vf4_set1(f[6]), vf4_set1(f[7]), vf4_set1(f[8]),
		       x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, t, u, v);
}

/* Packets hand a subtree to the single-ray kernel, lane by lane, when one
 * lane is left, or at an inner node when at most HANDOVER_LANES are: two
 * lanes use half the packet's box tests, and the single-ray node test with
 * its nearest-first order does better on them. Measured (callgrind,
 * instructions/ray, bunny and sponza-interior): 2 beats 1 and 3 overall
 * (the compact layout's coherent primary rays lose ~3% on sponza-interior,
 * its leaves being gathered per lane; restricting it to the fast layout
 * measured worse for both). */
#ifndef HANDOVER_LANES
#define HANDOVER_LANES 2
#endif

struct entry4 { uint32_t ref, cnt; int mask; float t[4]; };

/* Lanes whose ray meets the scene's (exact, padded) triangle bounds. */
static inline int root_hit4(const struct accel *acc, const struct ray4 *x, vf4 tmax, vf4 *tn)
{
	box3 b = acc->bounds;
	return box_hit4(vf4_set1(b.lo.x), vf4_set1(b.hi.x), vf4_set1(b.lo.y), vf4_set1(b.hi.y),
			vf4_set1(b.lo.z), vf4_set1(b.hi.z), x, tmax, tn);
}

/* Lane-mask helpers by table (called once per packet stack pop). */
static const int8_t popcount_tab[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };
static const int8_t lowest_tab[16] = { 3, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0 };
static inline int popcount4(int m) { return popcount_tab[m & 15]; }
static inline int lowest(int m) { return lowest_tab[m & 15]; }

/* Pushes the children of n hit by some lane, in the node's order for the
 * octant so that the next nearest is on top, all but the nearest: that one
 * is returned (*ref, *cnt, *mask) and traversed next without a trip through
 * the stack. */
static inline int push4n(const struct bvh_qnode *n, const int *m, const vf4 *tn, int oct, struct entry4 *st, int sp,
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
			vf4_storeu(st[sp].t, tn[pend]);
			sp++;
		}
		pend = c;
	}
	*ref = n->child[pend];
	*cnt = bvh_qcount(n, pend);
	*mask = m[pend];
	return sp;
}

static inline int children4(const struct bvh_qnode *n, const struct ray4 *x, int active, vf4 tmax, int *m, vf4 *tn)
{
	STAT(nodes, 1);
	struct planes6 p;
	planes_all(n, &p);
	int valid = child_mask(n);
	if (x->uni) {
		int o = x->oct[0];
		vf4 nx = o & 1 ? p.hx : p.lx, fx = o & 1 ? p.lx : p.hx;
		vf4 ny = o & 2 ? p.hy : p.ly, fy = o & 2 ? p.ly : p.hy;
		vf4 nz = o & 4 ? p.hz : p.lz, fz = o & 4 ? p.lz : p.hz;
		m[0] = BOX_HIT4U(nx, fx, ny, fy, nz, fz, 0, x, tmax, &tn[0]);
		m[1] = BOX_HIT4U(nx, fx, ny, fy, nz, fz, 1, x, tmax, &tn[1]);
		m[2] = BOX_HIT4U(nx, fx, ny, fy, nz, fz, 2, x, tmax, &tn[2]);
		m[3] = BOX_HIT4U(nx, fx, ny, fy, nz, fz, 3, x, tmax, &tn[3]);
	} else {
		m[0] = BOX_HIT4(p, 0, x, tmax, &tn[0]);
		m[1] = BOX_HIT4(p, 1, x, tmax, &tn[1]);
		m[2] = BOX_HIT4(p, 2, x, tmax, &tn[2]);
		m[3] = BOX_HIT4(p, 3, x, tmax, &tn[3]);
	}
	/* branch-free: a child slot that is empty gets no lane */
	m[0] &= active & -(valid & 1);
	m[1] &= active & -((valid >> 1) & 1);
	m[2] &= active & -((valid >> 2) & 1);
	m[3] &= active & -((valid >> 3) & 1);
	return m[0] | m[1] | m[2] | m[3];
}

void accel_intersect_packet4(const struct accel *acc, const struct ray r[4], struct hit h[4])
{
	if (!acc->qnodes || WATERTIGHT) {
		for (int i = 0; i < 4; i++)
			accel_intersect(acc, &r[i], &h[i]);
		return;
	}
	STAT(rays, 4);
	struct ray4 x;
	ray4_init(&x, r);
	struct lanes1 L1;
	L1.made = 0;
	/* lane state; no hit yet = prim INT32_MAX at t = tmax */
	vf4 bt = vf4_setr(r[0].tmax, r[1].tmax, r[2].tmax, r[3].tmax), bu = vf4_zero(), bv = vf4_zero();
	vi4 bp = vi4_set1(INT32_MAX);
	struct entry4 st[ACCEL_STACK];
	int sp = 0;
	/* the entry being traversed: (ref, cnt) with its active lanes */
	uint32_t ref = 0, cnt = 0;
	int active = 0;
	if (acc->nqnodes) {
		vf4 tn;
		active = root_hit4(acc, &x, bt, &tn);
	}
	for (;;) {
		if (!active) {
			/* pop: lanes whose best hit is nearer than the entry are done with it */
			while (sp > 0 && !active) {
				const struct entry4 *en = &st[--sp];
				active = en->mask & vm4_movemask(vf4_le(vf4_loadu(en->t), bt));
				ref = en->ref;
				cnt = en->cnt;
			}
			if (!active)
				break;
		}
		if (popcount4(active) == 1 || (popcount4(active) <= HANDOVER_LANES && !(ref & BVH_LEAF))) {
			/* few lanes left: the single-ray kernel finishes this subtree */
			float ta[4], ua[4], va[4];
			int32_t pa[4];
			vf4_storeu(ta, bt); vf4_storeu(ua, bu); vf4_storeu(va, bv); vi4_storeu(pa, bp);
			for (int a = active; a; a &= a - 1) {
				int l = lowest(a);
				struct hit hh = { ta[l], pa[l] == INT32_MAX ? PRIM_NONE : (uint32_t)pa[l], ua[l], va[l] };
				closest1x(acc, &r[l], lane1(&L1, r, l), &hh, ref, cnt);
				if (hh.prim != PRIM_NONE) {
					ta[l] = hh.t; ua[l] = hh.u; va[l] = hh.v; pa[l] = (int32_t)hh.prim;
				}
			}
			bt = vf4_loadu(ta); bu = vf4_loadu(ua); bv = vf4_loadu(va); bp = vi4_loadu(pa);
			active = 0;
			continue;
		}
		if (ref & BVH_LEAF) {
			uint32_t first, count;
			leaf_range(acc, ref, cnt, &first, &count);
			STAT(leaves, 1);
			STAT(tris, count);
			vm4 act = vm4_from_bits(active);
			for (uint32_t j = 0; j < count; j++) {
				float f[9];
				leaf_tri(acc, ref, first, j, f);
				vf4 t, u, v;
				int m = tri_vs4(f, &x, bt, &t, &u, &v);
				if (!(m & active))
					continue;
				vi4 k = vi4_set1((int32_t)acc->prim_index[first + j]);
				vm4 better = vm4_or(vf4_lt(t, bt), vm4_and(vf4_eq(t, bt), vi4_lt(k, bp)));
				vm4 take = vm4_and(vm4_and(vm4_from_bits(m), act), better);
				bt = vf4_select(take, t, bt);
				bu = vf4_select(take, u, bu);
				bv = vf4_select(take, v, bv);
				bp = vi4_select(take, k, bp);
			}
			active = 0;
			continue;
		}
		const struct bvh_qnode *n = &acc->qnodes[ref];
		int m[4];
		vf4 tn[4];
		if (children4(n, &x, active, bt, m, tn))
			sp = push4n(n, m, tn, x.oct[lowest(active)], st, sp, &ref, &cnt, &active);
		else
			active = 0;
	}
	float ta[4], ua[4], va[4];
	int32_t pa[4];
	vf4_storeu(ta, bt); vf4_storeu(ua, bu); vf4_storeu(va, bv); vi4_storeu(pa, bp);
	for (int i = 0; i < 4; i++) {
		h[i].t = ta[i];
		h[i].prim = pa[i] == INT32_MAX ? PRIM_NONE : (uint32_t)pa[i];
		h[i].u = pa[i] == INT32_MAX ? 0.0f : ua[i];
		h[i].v = pa[i] == INT32_MAX ? 0.0f : va[i];
		accel_shapes_intersect(acc->scene, &r[i], &h[i]);
		if (h[i].prim == PRIM_NONE)
			h[i].t = r[i].tmax;
	}
}

void accel_occluded_packet4(const struct accel *acc, const struct ray r[4], uint8_t occ[4])
{
	if (!acc->qnodes || WATERTIGHT) {
		for (int i = 0; i < 4; i++)
			occ[i] = (uint8_t)accel_occluded(acc, &r[i]);
		return;
	}
	STAT(rays, 4);
	struct ray4 x;
	ray4_init(&x, r);
	struct lanes1 L1;
	L1.made = 0;
	vf4 tmax = vf4_setr(r[0].tmax, r[1].tmax, r[2].tmax, r[3].tmax);
	int done = 0;
	struct entry4 st[ACCEL_STACK];
	int sp = 0;
	uint32_t ref = 0, cnt = 0;
	int active = 0;
	if (acc->nqnodes) {
		vf4 tn;
		active = root_hit4(acc, &x, tmax, &tn);
	}
	while (done != 15) {
		active &= ~done;
		if (!active) {
			while (sp > 0 && !active) {
				const struct entry4 *en = &st[--sp];
				active = en->mask & ~done;
				ref = en->ref;
				cnt = en->cnt;
			}
			if (!active)
				break;
		}
		if (popcount4(active) == 1 || (popcount4(active) <= HANDOVER_LANES && !(ref & BVH_LEAF))) {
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
				vf4 t, u, v;
				done |= tri_vs4(f, &x, tmax, &t, &u, &v) & active;
			}
			active = 0;
			continue;
		}
		const struct bvh_qnode *n = &acc->qnodes[ref];
		int m[4];
		vf4 tn[4];
		if (children4(n, &x, active, tmax, m, tn))
			sp = push4n(n, m, tn, x.oct[lowest(active)], st, sp, &ref, &cnt, &active);
		else
			active = 0;
	}
	for (int i = 0; i < 4; i++)
		occ[i] = (uint8_t)(((done >> i) & 1) || accel_shapes_occluded(acc->scene, &r[i]));
}

/* ---- streams --------------------------------------------------------------- */

#define CHUNK 64

/* Four rays are worth a packet when their directions lie within ~25 degrees
 * of the first one's (they then mostly visit the same nodes). */
static int coherent4(const struct ray *r[4])
{
	v3 d0 = r[0]->d;
	float l0 = v3_dot(d0, d0);
	for (int i = 1; i < 4; i++) {
		v3 d = r[i]->d;
		float c = v3_dot(d0, d);
		if (!(c > 0.0f) || c * c < 0.81f * l0 * v3_dot(d, d))
			return 0;
	}
	return 1;
}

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
		int i = 0;
		for (int o = 0; o < 8; o++) {
			for (; i + 4 <= end[o]; i += 4) {
				const struct ray *p[4] = { &cr[idx[i]], &cr[idx[i + 1]], &cr[idx[i + 2]], &cr[idx[i + 3]] };
				if (mode == ACCEL_MODE_PACKET || coherent4(p)) {
					struct ray pr[4] = { *p[0], *p[1], *p[2], *p[3] };
					struct hit ph[4];
					accel_intersect_packet4(acc, pr, ph);
					for (int k = 0; k < 4; k++)
						ch[idx[i + k]] = ph[k];
				} else {
					for (int k = 0; k < 4; k++)
						accel_intersect(acc, p[k], &ch[idx[i + k]]);
				}
			}
			for (; i < end[o]; i++)
				accel_intersect(acc, &cr[idx[i]], &ch[idx[i]]);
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
		int i = 0;
		for (int o = 0; o < 8; o++) {
			for (; i + 4 <= end[o]; i += 4) {
				const struct ray *p[4] = { &cr[idx[i]], &cr[idx[i + 1]], &cr[idx[i + 2]], &cr[idx[i + 3]] };
				if (mode == ACCEL_MODE_PACKET || coherent4(p)) {
					struct ray pr[4] = { *p[0], *p[1], *p[2], *p[3] };
					uint8_t po[4];
					accel_occluded_packet4(acc, pr, po);
					for (int k = 0; k < 4; k++)
						co[idx[i + k]] = po[k];
				} else {
					for (int k = 0; k < 4; k++)
						co[idx[i + k]] = (uint8_t)accel_occluded(acc, p[k]);
				}
			}
			for (; i < end[o]; i++)
				co[idx[i]] = (uint8_t)accel_occluded(acc, &cr[idx[i]]);
		}
	}
}
