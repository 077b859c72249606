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

/* ---- one ray ----------------------------------------------------------- */

struct ray1 {
	vf4 ox, oy, oz;        /* origin, splat */
	vf4 ix, iy, iz;        /* 1/d, splat */
	vf4 dx, dy, dz;        /* d, splat (triangle tests) */
	int nx, ny, nz, oct;   /* sign of 1/d per axis */
};

static inline void ray1_init(struct ray1 *x, const struct ray *r)
{
	struct accel_rayx s;
	accel_rayx_init(&s, r);
	x->ox = vf4_set1(r->o.x); x->oy = vf4_set1(r->o.y); x->oz = vf4_set1(r->o.z);
	x->ix = vf4_set1(s.inv.x); x->iy = vf4_set1(s.inv.y); x->iz = vf4_set1(s.inv.z);
	x->dx = vf4_set1(r->d.x); x->dy = vf4_set1(r->d.y); x->dz = vf4_set1(r->d.z);
	x->nx = s.neg[0]; x->ny = s.neg[1]; x->nz = s.neg[2]; x->oct = s.oct;
}

/* Planes of the 4 children on one axis: origin + q * scale (bvh_qplane). */
static inline vf4 planes(const uint8_t *q, float origin, float scale)
{
	return vf4_madd(vf4_from_vi4(vi4_load_u8(q)), vf4_set1(scale), vf4_set1(origin));
}

/* The slab test of accel_box on the 4 decoded child boxes; NaN (0*inf) in a
 * slab value is the first operand of max/min and so is ignored. */
static inline int node_hit1(const struct bvh_qnode *n, const struct ray1 *x, vf4 tmin, vf4 tmax, vf4 *tnear)
{
	float sx = bvh_qscale(n->exp[0]), sy = bvh_qscale(n->exp[1]), sz = bvh_qscale(n->exp[2]);
	vf4 x0 = vf4_mul(vf4_sub(planes(x->nx ? n->hi_x : n->lo_x, n->origin[0], sx), x->ox), x->ix);
	vf4 x1 = vf4_mul(vf4_sub(planes(x->nx ? n->lo_x : n->hi_x, n->origin[0], sx), x->ox), x->ix);
	vf4 y0 = vf4_mul(vf4_sub(planes(x->ny ? n->hi_y : n->lo_y, n->origin[1], sy), x->oy), x->iy);
	vf4 y1 = vf4_mul(vf4_sub(planes(x->ny ? n->lo_y : n->hi_y, n->origin[1], sy), x->oy), x->iy);
	vf4 z0 = vf4_mul(vf4_sub(planes(x->nz ? n->hi_z : n->lo_z, n->origin[2], sz), x->oz), x->iz);
	vf4 z1 = vf4_mul(vf4_sub(planes(x->nz ? n->lo_z : n->hi_z, n->origin[2], sz), x->oz), x->iz);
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

/* Fast leaf: 9 runs of c floats at base. */
static inline int leaf_fast1(const float *base, uint32_t c, const struct ray1 *x, vf4 tmin, vf4 tmax,
			     vf4 *t, vf4 *u, vf4 *v)
{
	int m = tri4_mt(vf4_loadu(base), vf4_loadu(base + c), vf4_loadu(base + 2 * c),
			vf4_loadu(base + 3 * c), vf4_loadu(base + 4 * c), vf4_loadu(base + 5 * c),
			vf4_loadu(base + 6 * c), vf4_loadu(base + 7 * c), vf4_loadu(base + 8 * c),
			x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, tmin, tmax, t, u, v);
	return m & ((1 << c) - 1);
}

#if GLINT_WATERTIGHT
#define WATERTIGHT 1
#else
#define WATERTIGHT 0
#endif

/* Leaf `ref` (count c) against ray r for the closest hit; updates h. */
static inline void leaf_closest1(const struct accel *acc, uint32_t first, uint32_t c, const struct ray1 *x,
				 const struct ray *r, struct hit *h)
{
	if (acc->tris && !WATERTIGHT) {
		vf4 t, u, v;
		float tb = h->prim == PRIM_NONE ? r->tmax : h->t;
		int m = leaf_fast1(acc->tris + 9 * (size_t)first, c, x, vf4_set1(r->tmin), vf4_set1(tb), &t, &u, &v);
		if (!m)
			return;
		float ta[4], ua[4], va[4];
		vf4_storeu(ta, t); vf4_storeu(ua, u); vf4_storeu(va, v);
		for (uint32_t j = 0; j < c; j++) {
			uint32_t k = acc->prim_index[first + j];
			if ((m >> j) & 1 && accel_better(ta[j], k, h)) {
				h->t = ta[j]; h->u = ua[j]; h->v = va[j]; h->prim = k;
			}
		}
		return;
	}
	struct ray rr = *r;
	if (h->prim != PRIM_NONE)
		rr.tmax = h->t;
	const struct scene *s = acc->scene;
	for (uint32_t j = 0; j < c; j++) {
		uint32_t k = acc->prim_index[first + j];
		const uint32_t *ti = s->tri + 3 * k;
		float t, u, v;
		int hit = WATERTIGHT ? accel_tri_watertight(&rr, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t, &u, &v)
				     : geom_tri(&rr, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t, &u, &v);
		if (hit && accel_better(t, k, h)) {
			h->t = t; h->u = u; h->v = v; h->prim = k;
			rr.tmax = t;
		}
	}
}

static inline int leaf_any1(const struct accel *acc, uint32_t first, uint32_t c, const struct ray1 *x,
			    const struct ray *r)
{
	if (acc->tris && !WATERTIGHT) {
		vf4 t, u, v;
		return leaf_fast1(acc->tris + 9 * (size_t)first, c, x, vf4_set1(r->tmin), vf4_set1(r->tmax), &t, &u, &v) != 0;
	}
	const struct scene *s = acc->scene;
	for (uint32_t j = 0; j < c; j++) {
		const uint32_t *ti = s->tri + 3 * acc->prim_index[first + j];
		float t, u, v;
		if (WATERTIGHT ? accel_tri_watertight(r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t, &u, &v)
			       : geom_tri(r, s->pos[ti[0]], s->pos[ti[1]], s->pos[ti[2]], &t, &u, &v))
			return 1;
	}
	return 0;
}

struct entry { uint32_t ref, cnt; float t; };

/* Pushes the hit children of n (mask m, entry distances tn) so that the
 * nearest is popped first. */
static inline int push_children(const struct bvh_qnode *n, int m, vf4 tn, int oct, struct entry *st, int sp)
{
	float ta[4];
	vf4_storeu(ta, tn);
	unsigned ord = n->order[oct];
	for (int i = 3; i >= 0; i--) {
		unsigned c = (ord >> (2 * i)) & 3u;
		if (!((m >> c) & 1) || n->child[c] == BVH_EMPTY)
			continue;
		st[sp].ref = n->child[c];
		st[sp].cnt = bvh_qcount(n, (int)c);
		st[sp].t = ta[c];
		sp++;
	}
	return sp;
}

/* Closest hit of r in the subtree at node `start`, improving h (which may
 * already hold a hit from elsewhere: packets hand their lanes over here). */
static void closest1(const struct accel *acc, const struct ray *r, struct hit *h, uint32_t start)
{
	struct ray1 x;
	ray1_init(&x, r);
	struct entry st[ACCEL_STACK];
	int sp = 0;
	st[sp].ref = start; st[sp].cnt = 0; st[sp].t = -GL_INF; sp++;
	vf4 tmin = vf4_set1(r->tmin);
	while (sp > 0) {
		struct entry en = st[--sp];
		if (h->prim != PRIM_NONE && en.t > h->t)
			continue;
		if (en.ref & BVH_LEAF) {
			leaf_closest1(acc, en.ref & ~BVH_LEAF, en.cnt, &x, r, h);
			continue;
		}
		const struct bvh_qnode *n = &acc->qnodes[en.ref];
		vf4 tn;
		int m = node_hit1(n, &x, tmin, vf4_set1(h->prim == PRIM_NONE ? r->tmax : h->t), &tn);
		if (m)
			sp = push_children(n, m, tn, x.oct, st, sp);
	}
}

static int any1(const struct accel *acc, const struct ray *r, uint32_t start)
{
	struct ray1 x;
	ray1_init(&x, r);
	struct entry st[ACCEL_STACK];
	int sp = 0;
	st[sp].ref = start; st[sp].cnt = 0; st[sp].t = 0; sp++;
	vf4 tmin = vf4_set1(r->tmin), tmax = vf4_set1(r->tmax);
	while (sp > 0) {
		struct entry en = st[--sp];
		if (en.ref & BVH_LEAF) {
			if (leaf_any1(acc, en.ref & ~BVH_LEAF, en.cnt, &x, r))
				return 1;
			continue;
		}
		const struct bvh_qnode *n = &acc->qnodes[en.ref];
		vf4 tn;
		int m = node_hit1(n, &x, tmin, tmax, &tn);
		if (m)
			sp = push_children(n, m, tn, x.oct, st, sp);
	}
	return 0;
}

int accel_intersect(const struct accel *acc, const struct ray *r, struct hit *h)
{
	if (!acc->qnodes)
		return accel_ref_intersect(acc, r, h);
	h->prim = PRIM_NONE;
	h->t = r->tmax;
	h->u = h->v = 0.0f;
	if (acc->nqnodes)
		closest1(acc, r, h, 0);
	accel_shapes_intersect(acc->scene, r, h);
	return h->prim != PRIM_NONE;
}

int accel_occluded(const struct accel *acc, const struct ray *r)
{
	if (!acc->qnodes)
		return accel_ref_occluded(acc, r);
	if (acc->nqnodes && any1(acc, r, 0))
		return 1;
	return accel_shapes_occluded(acc->scene, r);
}
