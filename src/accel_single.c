/* accel_single.c - single rays through the 4-wide quantized BVH with the
 * SIMD layer: one ray against the 4 child boxes of a node at once, children
 * visited nearest first in the node's order for the ray octant, a stack of
 * (child, entry t) so that a nearer hit found later culls entries already
 * pushed. The other kernels hand rays over to it (accel_closest1x,
 * accel_any1x: packets' last lanes, blocks' thin lists); it calls nothing
 * above it.
 *
 * Triangle tests repeat geom_tri's arithmetic operation by operation (e1,
 * e2 are geom_tri's very subtractions), so hits are the brute
 * force's bit for bit wherever the SIMD layer is IEEE (all but armv7 NEON's
 * denormal flushing). Closest-hit ties keep the lowest triangle id. */
#include "accel_leaf.h"
#include "accel_kern.h"

/* ---- counters (GLINT_TRAV_STATS) ------------------------------------------ */

/* The debug build's counters stay thread-local (they are not in the
 * workspace: no shipped build has them); accel.c's accel_stats_take reads
 * the calling thread's. */
#if GLINT_TRAV_STATS
_Thread_local struct accel_stats accel_tstats;
#endif

/* ---- one ray ----------------------------------------------------------- */

/* The slab test of accel_box on the 4 decoded child boxes; NaN (0*inf) in a
 * slab value is the first operand of max/min and so is ignored. */
static inline int node_hit1(const struct bvh_qnode *n, const struct ray1 *x, vf4 tmin, vf4 tmax, vf4 *tnear)
{
	float sx = bvh_qscale(n->exp[0]), sy = bvh_qscale(n->exp[1]), sz = bvh_qscale(n->exp[2]);
	vf4 ox = vf4_set1(n->origin[0]), oy = vf4_set1(n->origin[1]), oz = vf4_set1(n->origin[2]);
	vf4 vsx = vf4_set1(sx), vsy = vf4_set1(sy), vsz = vf4_set1(sz);
	const uint8_t *b = (const uint8_t *)(const void *)n;
	vf4 x0 = vf4_fmsub_fast(planes(b + x->near[0], ox, vsx), x->ix, x->qx);
	vf4 x1 = vf4_fmsub_fast(planes(b + x->far[0], ox, vsx), x->ix, x->qx);
	vf4 y0 = vf4_fmsub_fast(planes(b + x->near[1], oy, vsy), x->iy, x->qy);
	vf4 y1 = vf4_fmsub_fast(planes(b + x->far[1], oy, vsy), x->iy, x->qy);
	vf4 z0 = vf4_fmsub_fast(planes(b + x->near[2], oz, vsz), x->iz, x->qz);
	vf4 z1 = vf4_fmsub_fast(planes(b + x->far[2], oz, vsz), x->iz, x->qz);
	vf4 t0 = vf4_max(x0, vf4_max(y0, vf4_max(z0, tmin)));
	vf4 t1 = vf4_min(x1, vf4_min(y1, vf4_min(z1, tmax)));
	*tnear = t0;
	return vm4_movemask(vf4_le(t0, t1));
}

/* The same test on a node whose planes the build keeps decoded (p: its 24
 * floats in acc.qplanes), rows picked by the ray's octant as above: no
 * decode on the way from a node to the next. Callgrind, glint bench at
 * 512x512 on sponza-interior: single shadow rays 1408 instructions per ray
 * against 1592 decoding every node, single bounce rays 2383 against 2648;
 * the sponza-interior shadow ray file in single mode 1.18x (the two builds at
 * once on the two cores, median of 6 runs). */
static inline int node_hit1f(const float *p, const struct ray1 *x, vf4 tmin, vf4 tmax, vf4 *tnear)
{
	vf4 x0 = vf4_fmsub_fast(vf4_loadu(p + x->nearf[0]), x->ix, x->qx);
	vf4 x1 = vf4_fmsub_fast(vf4_loadu(p + x->farf[0]), x->ix, x->qx);
	vf4 y0 = vf4_fmsub_fast(vf4_loadu(p + x->nearf[1]), x->iy, x->qy);
	vf4 y1 = vf4_fmsub_fast(vf4_loadu(p + x->farf[1]), x->iy, x->qy);
	vf4 z0 = vf4_fmsub_fast(vf4_loadu(p + x->nearf[2]), x->iz, x->qz);
	vf4 z1 = vf4_fmsub_fast(vf4_loadu(p + x->farf[2]), x->iz, x->qz);
	vf4 t0 = vf4_max(x0, vf4_max(y0, vf4_max(z0, tmin)));
	vf4 t1 = vf4_min(x1, vf4_min(y1, vf4_min(z1, tmax)));
	*tnear = t0;
	return vm4_movemask(vf4_le(t0, t1));
}

/* Inner node ref against one ray: from its decoded planes where the build
 * keeps them, else from its 8-bit planes (the same floats, bit for bit). */
static inline int node_test1(const struct accel *acc, uint32_t ref, const struct ray1 *x, vf4 tmin, vf4 tmax,
			     vf4 *tnear)
{
	if (ref < acc->nqplanes)
		return node_hit1f(acc->qplanes + PLANES6_FLOATS * (size_t)ref, x, tmin, tmax, tnear);
	return node_hit1(&acc->qnodes[ref], x, tmin, tmax, tnear);
}

/* A compact leaf gathered as 9 runs of 4 floats at base (leaf_gather);
 * lanes past c are masked off. */
/* Up to 4 (8) triangles f (SoA, leaf_gather's / fleaf_group's form) against
 * one ray with the build's triangle test. */
static inline int tri_1_w4(const vf4 f[9], const struct ray1 *x, vf4 tmin, vf4 tmax, vf4 *t, vf4 *u, vf4 *v)
{
#if WATERTIGHT
	return tri_wt_w4(f, x->wo, x->ws, x->w.k, tmin, tmax, t, u, v);
#else
	return tri_mt_w4(f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], x->ox, x->oy, x->oz, x->dx, x->dy, x->dz,
		       tmin, tmax, t, u, v);
#endif
}

static inline int tri_1_w8(const vf8 f[9], const struct ray1 *x, vf8 tmin, vf8 tmax, vf8 *t, vf8 *u, vf8 *v)
{
#if WATERTIGHT
	vf8 o[3], sh[3];
	for (int k = 0; k < 3; k++) {
		o[k] = vf8_from4(x->wo[k], x->wo[k]);
		sh[k] = vf8_from4(x->ws[k], x->ws[k]);
	}
	return tri_wt_w8(f, o, sh, x->w.k, tmin, tmax, t, u, v);
#else
	return tri_mt_w8(f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], vf8_from4(x->ox, x->ox),
		       vf8_from4(x->oy, x->oy), vf8_from4(x->oz, x->oz), vf8_from4(x->dx, x->dx), vf8_from4(x->dy, x->dy),
		       vf8_from4(x->dz, x->dz), tmin, tmax, t, u, v);
#endif
}

static inline int leaf_soa1(const float *base, uint32_t c, const struct ray1 *x, vf4 tmin, vf4 tmax,
			    vf4 *t, vf4 *u, vf4 *v)
{
	vf4 f[9];
	for (int i = 0; i < 9; i++)
		f[i] = vf4_loadu(base + 4 * i);
	return tri_1_w4(f, x, tmin, tmax, t, u, v) & ((1 << c) - 1);
}

/* Group g of a fast leaf against one ray. */
static inline int fleaf_group1(const struct bvh_fleaf *l, uint32_t g, const struct ray1 *x, vf4 tmin, vf4 tmax,
			       vf4 *t, vf4 *u, vf4 *v)
{
	vf4 f[9];
	fleaf_group(l, g, f);
	return tri_1_w4(f, x, tmin, tmax, t, u, v);
}

/* Leaf `ref` (count c when compact) against ray r for the closest hit; updates h. */
static inline void leaf_closest1(const struct accel *acc, uint32_t ref, uint32_t c, const struct ray1 *x,
				 const struct ray *r, struct hit *h)
{
	STAT(leaves, 1);
	STAT(tris, acc->leaf ? fleaf(acc, ref)->count : c);
	{
		vf4 t, u, v, tmin = vf4_set1(r->tmin);
		if (acc->leaf) {
			const struct bvh_fleaf *l = fleaf(acc, ref);
			if (GLINT_SIMD_NATIVE8 && l->count > 4) {
				vf8 f[9], t8, u8, v8;
				fleaf_both(l, f);
				int m = tri_1_w8(f, x, vf8_set1(r->tmin), vf8_set1(h->prim == PRIM_NONE ? r->tmax : h->t),
					       &t8, &u8, &v8) & ((1 << l->count) - 1);
				if (m)
					take_hits_w8(acc, l->first, m, t8, u8, v8, h);
				return;
			}
			for (uint32_t g = 0; 4 * g < l->count; g++) {
				vf4 tb = vf4_set1(h->prim == PRIM_NONE ? r->tmax : h->t);
				int m = fleaf_group1(l, g, x, tmin, tb, &t, &u, &v) & group_lanes(l->count, g);
				if (m)
					take_hits_w4(acc, l->first + 4 * g, m, t, u, v, h);
			}
			return;
		}
		float buf[36];
		uint32_t first = ref & ~BVH_LEAF;
		vf4 tb = vf4_set1(h->prim == PRIM_NONE ? r->tmax : h->t);
		int m = leaf_soa1(leaf_gather(acc, first, c, buf), c, x, tmin, tb, &t, &u, &v);
		if (m)
			take_hits_w4(acc, first, m, t, u, v, h);
		return;
	}
}

static inline int leaf_any1(const struct accel *acc, uint32_t ref, uint32_t c, const struct ray1 *x,
			    const struct ray *r)
{
	STAT(leaves, 1);
	STAT(tris, acc->leaf ? fleaf(acc, ref)->count : c);
	{
		vf4 t, u, v, tmin = vf4_set1(r->tmin), tmax = vf4_set1(r->tmax);
		if (acc->leaf) {
			const struct bvh_fleaf *l = fleaf(acc, ref);
			if (GLINT_SIMD_NATIVE8 && l->count > 4) {
				vf8 f[9], t8, u8, v8;
				fleaf_both(l, f);
				return (tri_1_w8(f, x, vf8_set1(r->tmin), vf8_set1(r->tmax), &t8, &u8, &v8) &
					((1 << l->count) - 1)) != 0;
			}
			for (uint32_t g = 0; 4 * g < l->count; g++)
				if (fleaf_group1(l, g, x, tmin, tmax, &t, &u, &v) & group_lanes(l->count, g))
					return 1;
			return 0;
		}
		float buf[36];
		return leaf_soa1(leaf_gather(acc, ref & ~BVH_LEAF, c, buf), c, x, tmin, tmax, &t, &u, &v) != 0;
	}
}

struct entry { uint32_t ref, cnt; float t; };

/* Hit children of n (mask m) in the node's order for the ray octant: the
 * nearest becomes *ref / *cnt, the others are pushed so that the next
 * nearest is on top. */
static inline int descend(const struct bvh_qnode *n, int m, vf4 tn, int oct, uint32_t *ref, uint32_t *cnt,
			  struct entry *st, int sp)
{
	/* most nodes have one child hit: no ordering, no push */
	static const int8_t low[1 << BVH_WIDTH] = { 0, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0 };
	if (!(m & (m - 1))) {
		int c = low[m];
		*ref = n->child[c];
		*cnt = bvh_qcount(n, c);
		return sp;
	}
	float ta[BVH_WIDTH];
	vf4_storeu(ta, tn);
	unsigned ord = node_order(n, oct);
	int list[BVH_WIDTH], k = 0;
	for (int i = 0; i < BVH_WIDTH; i++) {
		int c = node_order_slot(ord, i);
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
void accel_closest1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, struct hit *h,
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
			int m = node_test1(acc, ref, x, tmin, tmax, &tn) & child_mask(n);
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

int accel_any1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, uint32_t start, uint32_t cnt)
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
			int m = node_test1(acc, ref, x, tmin, tmax, &tn) & child_mask(n);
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
	accel_closest1x(acc, r, &x, h, start, cnt);
}

static int any1(const struct accel *acc, const struct ray *r, uint32_t start, uint32_t cnt)
{
	struct ray1 x;
	ray1_init(&x, r);
	return accel_any1x(acc, r, &x, start, cnt);
}

int accel_single_intersect(const struct accel *acc, const struct ray *r, struct hit *h)
{
	STAT(rays, 1);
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

int accel_single_occluded(const struct accel *acc, const struct ray *r)
{
	STAT(rays, 1);
	struct accel_rayx x;
	float tn;
	accel_rayx_init(&x, r);
	if (acc->nqnodes && accel_box(&acc->bounds, &x, r->tmin, r->tmax, &tn) && any1(acc, r, 0, 0))
		return 1;
	return accel_shapes_occluded(acc->scene, r);
}

