/* accel_packet.c - closest hit for 8-ray packets over the 4-wide BVH (any
 * hit is accel_anyhit.c's; the packet form they share, accel_packet.h).
 *
 *  - packets: up to 8 rays on the lanes of vf8 (simd.h: one instruction per
 *    8 rays on AVX2, two 4-wide halves elsewhere), each child box tested
 *    against all of them (Wald, Slusallek, Benthin, Wagner 2001,
 *    "Interactive Rendering with Coherent Ray Tracing"). Where vf8 is two
 *    4-wide halves, the subtree is finished by the single-ray kernel
 *    (accel_single.c), lane by lane, when two lanes or fewer are left active
 *    at a node; with native 8-wide vectors a packet goes on to the end
 *    (PACKET_HANDOVER says why). Closest-hit packets whose rays leave one
 *    point in one octant (a pinhole camera's) are tested at inner nodes as
 *    one frustum instead (frustum_make_w8), and up to 8 such packets as one
 *    frustum group (accel_packet_intersect with more than a packet).
 * Streams, which trace coherent groups of a batch as these packets, are in
 * accel_stream.c. Hits are the single-ray kernel's, bit for bit (the same
 * triangle test, lane by lane, and the same tie rule). */
#include "accel_packet.h"

/* Each lane's octant, and whether they share one: closest hit orders a
 * node's children by them (any hit does not need them). */
static inline void octants_w8(struct ray_w8 *x)
{
	int bx = vm8_movemask(x->nx), by = vm8_movemask(x->ny), bz = vm8_movemask(x->nz);
	x->uni = 1;
	for (int i = 0; i < ACCEL_PACKET; i++) {
		x->oct[i] = ((bx >> i) & 1) | ((by >> i) & 1) << 1 | ((bz >> i) & 1) << 2;
		x->uni &= x->oct[i] == x->oct[0];
	}
}

struct entry_w8 { uint32_t ref, cnt; int mask; float t[ACCEL_PACKET]; };

/* Pushes the children of n hit by some lane, in the node's order for the
 * octant so that the next nearest is on top, all but the nearest: that one
 * is returned (*ref, *cnt, *mask) and traversed next without a trip through
 * the stack. */
static inline int push_w8(const struct bvh_qnode *n, const int *m, const vf8 *tn, int oct, struct entry_w8 *st, int sp,
			 uint32_t *ref, uint32_t *cnt, int *mask)
{
	unsigned ord = node_order(n, oct);
	int pend = -1;
	for (int i = BVH_WIDTH - 1; i >= 0; i--) {
		int c = node_order_slot(ord, i);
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

static inline int children_w8(const struct accel *acc, uint32_t ref, const struct ray_w8 *x, int active, vf8 tmax,
			    int *m, vf8 *tn)
{
	STAT(nodes, 1);
	const struct bvh_qnode *n = &acc->qnodes[ref];
	struct planes6 tmp;
	const struct planes6 *p = node_planes(acc, ref, &tmp);
	int valid = child_mask(n);
	node_hit_w8(p, x->uni ? x->oct[0] : -1, x, tmax, m, tn);
	/* branch-free: a child slot that is empty gets no lane */
	int any = 0;
	for (int c = 0; c < BVH_WIDTH; c++) {
		m[c] &= active & -((valid >> c) & 1);
		any |= m[c];
	}
	return any;
}

/* Inner node *ref for the lanes in *active: the children they hit, the
 * nearest next (*ref, *cnt, *active; no lane left: *active = 0), the others
 * pushed. Returns the new stack depth. */
ACCEL_INLINE int descend_w8(const struct accel *acc, const struct ray_w8 *x, vf8 tmax, struct entry_w8 *st, int sp,
			   uint32_t *ref, uint32_t *cnt, int *active)
{
	const struct bvh_qnode *n = &acc->qnodes[*ref];
	int m[BVH_WIDTH];
	vf8 tn[BVH_WIDTH];
	if (children_w8(acc, *ref, x, *active, tmax, m, tn))
		return push_w8(n, m, tn, x->oct[lowest_w8(*active)], st, sp, ref, cnt, active);
	*active = 0;
	return sp;
}

/* A packet's best hits so far, lane by lane: no hit yet = prim INT32_MAX at
 * t = the ray's tmax. */
struct best_w8 { vf8 t, u, v; vi8 p; };

/* Triangle `prim`'s hits m (t, u, v) taken by the lanes of act where nearer
 * (ties: the lower triangle id, whatever the order the leaves come in). */
static inline void best_take_w8(struct best_w8 *b, int m, vm8 act, uint32_t prim, vf8 t, vf8 u, vf8 v)
{
	vi8 k = vi8_set1((int32_t)prim);
	vm8 better = vm8_or(vf8_lt(t, b->t), vm8_and(vf8_eq(t, b->t), vi8_lt(k, b->p)));
	vm8 take = vm8_and(vm8_and(vm8_from_bits(m), act), better);
	b->t = vf8_select(take, t, b->t);
	b->u = vf8_select(take, u, b->u);
	b->v = vf8_select(take, v, b->v);
	b->p = vi8_select(take, k, b->p);
}

/* Leaf ref's triangles against the lanes in `active`, kept where nearer.
 * Returns whether some lane hit one of them (its best t may then be
 * nearer). */
static inline int leaf_closest_w8(const struct accel *acc, uint32_t ref, uint32_t cnt, const struct ray_w8 *x, int active,
				struct best_w8 *b)
{
	uint32_t first, count;
	leaf_range(acc, ref, cnt, &first, &count);
	STAT(leaves, 1);
	STAT(tris, count);
	vm8 act = vm8_from_bits(active);
	struct leaf_soa L;
	leaf_soa_fill(acc, ref, cnt, &L);
	int took = 0;
	for (uint32_t j = 0; j < count; j++) {
		vf8 t, u, v;
		int m = tri_vs_w8(&L, j, x, b->t, &t, &u, &v);
		if (m & active) {
			best_take_w8(b, m, act, acc->prim_index[first + j], t, u, v);
			took = 1;
		}
	}
	return took;
}

/* The lanes of `lanes` as hits (shapes tested after the triangles). */
static inline void best_store_w8(const struct accel *acc, const struct ray r[ACCEL_PACKET], int lanes,
			       const struct best_w8 *b, struct hit h[ACCEL_PACKET])
{
	float ta[ACCEL_PACKET], ua[ACCEL_PACKET], va[ACCEL_PACKET];
	int32_t pa[ACCEL_PACKET];
	if (lanes == 0xff && !acc->scene->nshapes) {
		/* a full packet without shapes: the four rows transposed into the 8
		 * records (a miss keeps the ray's tmax in b->t) */
		vm8 hit = vi8_lt(b->p, vi8_set1(INT32_MAX));
		vf8 z = vf8_set1(0.0f);
		float pf[ACCEL_PACKET];
		vi8_storeu(pa, vi8_select(hit, b->p, vi8_set1(-1)));   /* PRIM_NONE */
		memcpy(pf, pa, sizeof pf);
		vf8_storeu(ta, b->t); vf8_storeu(ua, vf8_select(hit, b->u, z)); vf8_storeu(va, vf8_select(hit, b->v, z));
		for (int q = 0; q < ACCEL_PACKET; q += 4) {
			vf4 c0 = vf4_loadu(ta + q), c1 = vf4_loadu(pf + q), c2 = vf4_loadu(ua + q), c3 = vf4_loadu(va + q);
			vf4_transpose(&c0, &c1, &c2, &c3);
			float rec[4][4];
			vf4_storeu(rec[0], c0); vf4_storeu(rec[1], c1); vf4_storeu(rec[2], c2); vf4_storeu(rec[3], c3);
			memcpy(&h[q], rec, sizeof rec);
		}
		return;
	}
	vf8_storeu(ta, b->t); vf8_storeu(ua, b->u); vf8_storeu(va, b->v); vi8_storeu(pa, b->p);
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

/* ---- packets from one point: one box test for the packet ----------------
 *
 * Rays that leave one point in one octant (a pinhole camera's 4x2 pixel
 * tiles) are tested at inner nodes as one frustum, not lane by lane
 * (Reshetov, Soupikov, Hurley 2005, "Multi-Level Ray Tracing Algorithm",
 * SIGGRAPH; Boulos et al. 2006, "Geometric and Arithmetic Culling Methods
 * for Entire Ray Packets", Utah tech. report): on each axis the lanes' 1/d
 * lie in [ilo, ihi], all of one sign, so at a plane p every lane's slab
 * distance (p - o) / d lies between (p - o) ilo and (p - o) ihi. At a near
 * plane in front of o the least of the two is p - o times the 1/d of least
 * magnitude (inear), at a far plane the greatest is p - o times the one of
 * greatest magnitude (ifar); a plane behind o gives a distance of the wrong
 * sign either way, which the test's tmin >= 0 (frustum_make_w8 asks it) or
 * its near distance >= 0 makes the same answer. So a child costs one fused
 * p inear - o inear per plane, as the lanes' own test: the four children in
 * one 4-wide test, where the lanes' test takes one 8-wide test per child.
 * (min((p - o) ilo, (p - o) ihi) per plane, as first written, took 5% more
 * time; picking the rows by branches on the octant, 5% more again.) Leaves
 * test every lane of the packet (leaf_pt_closest_w8, tri_mt_w8's arithmetic),
 * so the hits are the lanes' own, bit for bit: a hit found in a leaf a
 * lane's box test would have skipped is still a hit of that ray, and the
 * tie rule does not depend on the order the leaves come in.
 *
 * Conservative: a lane that hits a triangle at t passes every box on the
 * way, which holds the triangle's box grown by bvh_pad (2^-16 of the largest
 * coordinate) on each side, so its slab distances clear t by pad / |d| at
 * least; this test rounds three times (1/d, o (1/d), the fused step), 2^-24
 * of (M + |o|) / |d| each at most, which stays below that while the origin
 * is within 84 times the scene's largest coordinate M (3 * 2^-24 (M + |o|)
 * <= 2^-16 M); without FMA p (1/d) rounds as well and the reach is 63 M.
 * The lanes' own test (fl(p (1/d) - o (1/d))) needs the same reach.
 * Empty child slots decode to inverted infinite boxes (planes_all): their
 * near distance is +inf, their far one -inf, for any finite nonzero 1/d. */
struct frustum_w8 {
	vf4 inear[3], ifar[3];     /* each axis' 1/d of least and of greatest magnitude, splat */
	vf4 onear[3], ofar[3];     /* the common origin times each */
	vf4 org[3];                /* the common origin, splat */
	vf4 tmin;                  /* the least tmin of the lanes */
	uint32_t nearf[3], farf[3]; /* each axis' near and far plane row in planes6 (ray1.nearf) */
	int oct;
};

/* Whether the lanes of `active` (two or more) leave one point, in one
 * octant (from the sign masks: octants_w8' per-lane loop is left to the
 * lane-by-lane traversal), with finite 1/d and tmin >= 0, and within
 * FRUSTUM_CONE of the first one's direction; if so the frustum for them in
 * *f.
 *
 * A wider packet's frustum takes in more of the tree than its rays do:
 * sponza-interior's primary packets (4x2 pixel tiles, 60 degrees high)
 * with every packet so tested took 1549 instructions per ray at 64x64
 * against 1406 lane by lane (callgrind), where a tile spans about 3
 * degrees; 1155 against 1289 at 96x96 (2 degrees), 698 against 1055 at
 * 256x256. */
#define FRUSTUM_CONE 0.99878f   /* cos^2 of 2 degrees */
static inline int frustum_make_w8(const struct ray_w8 *x, int active, struct frustum_w8 *f)
{
	if ((active & (active - 1)) == 0)
		return 0;
	int bx = vm8_movemask(x->nx) & active, by = vm8_movemask(x->ny) & active, bz = vm8_movemask(x->nz) & active;
	if ((bx && bx != active) || (by && by != active) || (bz && bz != active))
		return 0;
	int l = lowest_w8(active);
	float o[3][ACCEL_PACKET];
	vf8_storeu(o[0], x->ox); vf8_storeu(o[1], x->oy); vf8_storeu(o[2], x->oz);
	vf8 z = vf8_set1(0.0f);
#define FINITE8(v) vf8_eq(vf8_sub((v), (v)), z)
#define FINITE8X3(a, b, c) vm8_and(FINITE8(a), vm8_and(FINITE8(b), FINITE8(c)))
	/* one point (NaN fails the compare); o, d and 1/d finite, so 1/d is
	 * neither infinite nor 0, which would make an empty slot's infinite
	 * planes NaN (tmin and tmax need no test: a lane with either NaN
	 * misses the scene's box, root_hit_w8, and is not active) */
	vm8 ok = vm8_and(vm8_and(vf8_eq(x->ox, vf8_set1(o[0][l])), vf8_eq(x->oy, vf8_set1(o[1][l]))),
			 vf8_eq(x->oz, vf8_set1(o[2][l])));
	ok = vm8_and(ok, vm8_and(FINITE8X3(x->ox, x->oy, x->oz),
				 vm8_and(FINITE8X3(x->dx, x->dy, x->dz), FINITE8X3(x->ix, x->iy, x->iz))));
#undef FINITE8X3
#undef FINITE8
	float d[3][ACCEL_PACKET];
	vf8_storeu(d[0], x->dx); vf8_storeu(d[1], x->dy); vf8_storeu(d[2], x->dz);
	vf8 c = vf8_add(vf8_add(vf8_mul(x->dx, vf8_set1(d[0][l])), vf8_mul(x->dy, vf8_set1(d[1][l]))),
			vf8_mul(x->dz, vf8_set1(d[2][l])));
	vf8 len = vf8_add(vf8_add(vf8_mul(x->dx, x->dx), vf8_mul(x->dy, x->dy)), vf8_mul(x->dz, x->dz));
	float l0 = d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l];
	ok = vm8_and(ok, vm8_and(vf8_gt(c, z), vf8_ge(vf8_mul(c, c), vf8_mul(vf8_set1(FRUSTUM_CONE * l0), len))));
	ok = vm8_and(ok, vf8_ge(x->tmin, z));
	if ((vm8_movemask(ok) & active) != active)
		return 0;
	f->oct = (bx != 0) | (by != 0) << 1 | (bz != 0) << 2;
	vm8 act = vm8_from_bits(active);
	const vf8 *inv[3] = { &x->ix, &x->iy, &x->iz };
	vf8 big = vf8_set1(GL_INF), small = vf8_set1(-GL_INF);
	for (int k = 0; k < 3; k++) {
		vf8 lo = vf8_select(act, *inv[k], big), hi = vf8_select(act, *inv[k], small);
		vf4 ilo = vf4_hmin4(vf4_min(vf8_lo(lo), vf8_hi(lo)));
		vf4 ihi = vf4_hmax4(vf4_max(vf8_lo(hi), vf8_hi(hi)));
		int neg = (f->oct >> k) & 1;
		f->nearf[k] = 8u * (uint32_t)k + 4u * (uint32_t)neg;
		f->farf[k] = 8u * (uint32_t)k + 4u * (uint32_t)!neg;
		vf4 ok4 = vf4_set1(o[k][l]);
		f->inear[k] = neg ? ihi : ilo;
		f->ifar[k] = neg ? ilo : ihi;
		f->org[k] = ok4;
		f->onear[k] = vf4_mul(ok4, f->inear[k]);
		f->ofar[k] = vf4_mul(ok4, f->ifar[k]);
	}
	vf8 tm = vf8_select(act, x->tmin, big);
	f->tmin = vf4_hmin4(vf4_min(vf8_lo(tm), vf8_hi(tm)));
	return 1;
}

/* The four children of a node (planes p) against the frustum, up to tmax:
 * the mask of those it may meet, their near distances in *tn. */
static inline int frustum_hit_node(const struct planes6 *p, const struct frustum_w8 *f, vf4 tmax, vf4 *tn)
{
	const float *q = p->lx;
	vf4 t0x = vf4_fmsub_fast(vf4_loadu(q + f->nearf[0]), f->inear[0], f->onear[0]);
	vf4 t0y = vf4_fmsub_fast(vf4_loadu(q + f->nearf[1]), f->inear[1], f->onear[1]);
	vf4 t0z = vf4_fmsub_fast(vf4_loadu(q + f->nearf[2]), f->inear[2], f->onear[2]);
	vf4 t1x = vf4_fmsub_fast(vf4_loadu(q + f->farf[0]), f->ifar[0], f->ofar[0]);
	vf4 t1y = vf4_fmsub_fast(vf4_loadu(q + f->farf[1]), f->ifar[1], f->ofar[1]);
	vf4 t1z = vf4_fmsub_fast(vf4_loadu(q + f->farf[2]), f->ifar[2], f->ofar[2]);
	vf4 t0 = vf4_max(t0x, vf4_max(t0y, vf4_max(t0z, f->tmin)));
	vf4 t1 = vf4_min(t1x, vf4_min(t1y, vf4_min(t1z, tmax)));
	*tn = t0;
	return vm4_movemask(vf4_le(t0, t1));
}

/* ---- one-point leaves ----
 *
 * For rays from one point o, tri_mt_w8's tvec = o - v0, qvec = tvec x e1 and
 * e2 . qvec are the same in every lane, so a frustum packet's leaf makes
 * them once, 4 triangles to a vector, with tri_mt_w8's operations in its order
 * (each lane's own bits): F[k][j] = component k of triangle j, e1 xyz, e2
 * xyz, tvec xyz, qvec xyz, e2 . qvec. A group makes them once for all its
 * packets on the leaf: sponza-interior's 1024x1024 primary groups 1.08-1.12x
 * against once per packet, the bunny's 1.04-1.06x (alternating runs); once
 * per packet had been 3% faster than leaf_closest_w8 (the same speed for one
 * packet alone). */
struct leaf_pt { float F[13][BVH_LEAF_MAX]; };

static inline void leaf_pt_fill(const struct accel *acc, uint32_t ref, uint32_t cnt, const struct frustum_w8 *f,
				uint32_t count, struct leaf_pt *L)
{
	struct leaf_soa S;
	leaf_soa_fill(acc, ref, cnt, &S);
	for (uint32_t g = 0; 4 * g < count; g++) {
		vf4 v0x = vf4_loadu(&S.F[0][4 * g]), v0y = vf4_loadu(&S.F[1][4 * g]), v0z = vf4_loadu(&S.F[2][4 * g]);
		vf4 e1x = vf4_loadu(&S.F[3][4 * g]), e1y = vf4_loadu(&S.F[4][4 * g]), e1z = vf4_loadu(&S.F[5][4 * g]);
		vf4 e2x = vf4_loadu(&S.F[6][4 * g]), e2y = vf4_loadu(&S.F[7][4 * g]), e2z = vf4_loadu(&S.F[8][4 * g]);
		vf4 tv[3], q[3], tq;
		tri_mt_origin_w4(v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, f->org[0], f->org[1], f->org[2], tv, q, &tq);
		vf4 row[13] = { e1x, e1y, e1z, e2x, e2y, e2z, tv[0], tv[1], tv[2], q[0], q[1], q[2], tq };
		for (int k = 0; k < 13; k++)
			vf4_storeu(&L->F[k][4 * g], row[k]);
	}
}

/* Triangle j of L against the 8 rays: the rest of tri_mt_w8, lane by lane. */
static inline int tri_pt_vs_w8(const struct leaf_pt *L, uint32_t j, const struct ray_w8 *x, vf8 tmax,
			     vf8 *t, vf8 *u, vf8 *v)
{
	vf8 tv[3] = { vf8_set1(L->F[6][j]), vf8_set1(L->F[7][j]), vf8_set1(L->F[8][j]) };
	vf8 q[3] = { vf8_set1(L->F[9][j]), vf8_set1(L->F[10][j]), vf8_set1(L->F[11][j]) };
	return tri_mt_dir_w8(vf8_set1(L->F[0][j]), vf8_set1(L->F[1][j]), vf8_set1(L->F[2][j]), vf8_set1(L->F[3][j]),
			   vf8_set1(L->F[4][j]), vf8_set1(L->F[5][j]), tv, q, vf8_set1(L->F[12][j]), x->dx, x->dy, x->dz,
			   x->tmin, tmax, t, u, v);
}

/* ---- frustum traversal: one packet, or a group of them ----
 *
 * A group is up to ACCEL_GROUP / ACCEL_PACKET packets from one point (a
 * tile's 4x2 packets) going down the tree together: inner nodes take one
 * test, of the frustum around all of them (Reshetov et al. 2005's
 * multi-level tracing keeps the large frustum for the upper tree in the same
 * way), and where a hit child is a leaf each packet's own frustum picks
 * which packets test it, so the leaf work stays what each packet would do
 * alone. The node steps, the node's cache line and the child order are paid
 * once for the group. Sponza-interior's 1024x1024 primary rays, alternating
 * runs of one binary (4x2 packets one at a time = 1): tiles of 4x4 1.2x, 8x4
 * 1.3x, 8x8 1.35-1.4x. The packets' leaf pick is what keeps a wide group
 * from testing every leaf with every packet: without it a strip of 64x1
 * (packets of 8x1) took 1.8x longer; 8x8 blocks measured the same either
 * way (35.2-36.7 Mrays/s against 35.5-36.0, once the leaf terms were
 * shared). */
struct fpack {
	struct ray_w8 x;
	struct best_w8 b;
	struct frustum_w8 f;
	vf4 reach;      /* the greatest best t of the active lanes (-inf: none) */
	int active;
};

static inline void fpack_reach(struct fpack *k)
{
	vf8 t = vf8_select(vm8_from_bits(k->active), k->b.t, vf8_set1(-GL_INF));
	k->reach = vf4_hmax4(vf4_max(vf8_lo(t), vf8_hi(t)));
}

static inline vf4 group_reach(const struct fpack *pk, int np)
{
	vf4 r = pk[0].reach;
	for (int k = 1; k < np; k++)
		r = vf4_max(r, pk[k].reach);
	return r;
}

/* Leaf L (triangles first.. of prim_index, count of them) against packet k
 * (frustum_make_w8 took its lanes). */
static inline int leaf_pt_closest_w8(const struct accel *acc, const struct leaf_pt *L, uint32_t first, uint32_t count,
				   struct fpack *k)
{
	STAT(leaves, 1);
	STAT(tris, count);
	vm8 act = vm8_from_bits(k->active);
	int took = 0;
	for (uint32_t j = 0; j < count; j++) {
		vf8 t, u, v;
		int m = tri_pt_vs_w8(L, j, &k->x, k->b.t, &t, &u, &v);
		if (m & k->active) {
			best_take_w8(&k->b, m, act, acc->prim_index[first + j], t, u, v);
			took = 1;
		}
	}
	if (took)
		fpack_reach(k);
	return took;
}

/* ---- AVX-512: two packets' leaf tests in one 16-wide step ----
 *
 * Where vf16 is one register (GLINT_SIMD_NATIVE16), a group's packets are
 * taken two at a time at a leaf both of them meet: each one-point triangle
 * (leaf_pt) is tested against the 16 rays of the pair in one tri_mt_dir_w16
 * (ACCEL_DEFINE_TRI_MT(16, ...)), whose lanes do tri_mt_dir_w8's operations
 * in its order, so each lane's hit is its own, bit for bit, and the hits go
 * to each packet's best as before (best_take_w8). The packets stay 4x2
 * tiles, so the leaf pick (group_leaves) keeps each one's own frustum: the
 * pair is a 16-ray packet where both go, two 8-ray packets where one does.
 * The rays' directions of a pair are made 16 wide once per group. */
#ifndef ACCEL_PAIRS
#define ACCEL_PAIRS GLINT_SIMD_NATIVE16
#endif
#if ACCEL_PAIRS   /* compiled only where it is used (clang warns of unused inlines) */
struct pair_w16 { vf16 dx, dy, dz, tmin; };

static inline void pair_make_w16(const struct fpack *a, struct pair_w16 *d)
{
	d->dx = vf16_from8(a[0].x.dx, a[1].x.dx);
	d->dy = vf16_from8(a[0].x.dy, a[1].x.dy);
	d->dz = vf16_from8(a[0].x.dz, a[1].x.dz);
	d->tmin = vf16_from8(a[0].x.tmin, a[1].x.tmin);
}

/* Leaf L (triangles first.. of prim_index, count of them) against packets
 * a[0] and a[1], both active on it. */
static inline int leaf_pt_closest_pair(const struct accel *acc, const struct leaf_pt *L, uint32_t first, uint32_t count,
				       struct fpack *a, const struct pair_w16 *d)
{
	STAT(leaves, 2);
	STAT(tris, 2 * count);
	vm8 act0 = vm8_from_bits(a[0].active), act1 = vm8_from_bits(a[1].active);
	int active = a[0].active | a[1].active << ACCEL_PACKET, took0 = 0, took1 = 0;
	for (uint32_t j = 0; j < count; j++) {
		vf16 tv[3] = { vf16_set1(L->F[6][j]), vf16_set1(L->F[7][j]), vf16_set1(L->F[8][j]) };
		vf16 q[3] = { vf16_set1(L->F[9][j]), vf16_set1(L->F[10][j]), vf16_set1(L->F[11][j]) };
		vf16 t, u, v;
		int m = tri_mt_dir_w16(vf16_set1(L->F[0][j]), vf16_set1(L->F[1][j]), vf16_set1(L->F[2][j]),
				       vf16_set1(L->F[3][j]), vf16_set1(L->F[4][j]), vf16_set1(L->F[5][j]), tv, q,
				       vf16_set1(L->F[12][j]), d->dx, d->dy, d->dz, d->tmin,
				       vf16_from8(a[0].b.t, a[1].b.t), &t, &u, &v) & active;
		if (!m)
			continue;
		uint32_t prim = acc->prim_index[first + j];
		if (m & 0xff) {
			best_take_w8(&a[0].b, m & 0xff, act0, prim, vf16_lo(t), vf16_lo(u), vf16_lo(v));
			took0 = 1;
		}
		if (m >> ACCEL_PACKET) {
			best_take_w8(&a[1].b, m >> ACCEL_PACKET, act1, prim, vf16_hi(t), vf16_hi(u), vf16_hi(v));
			took1 = 1;
		}
	}
	if (took0)
		fpack_reach(&a[0]);
	if (took1)
		fpack_reach(&a[1]);
	return took0 | took1;
}

/* The np packets of pk (on: those on the leaf) against leaf L: pairs where
 * both are on, one packet at a time otherwise. */
static inline int leaf_pt_closest_group(const struct accel *acc, const struct leaf_pt *L, uint32_t first,
					uint32_t count, struct fpack *pk, int np, int on, const struct pair_w16 *pair)
{
	int took = 0;
	for (int k = 0; k < np; k += 2) {
		int two = (on >> k) & 3;
		if (two == 3 && k + 1 < np) {
			took |= leaf_pt_closest_pair(acc, L, first, count, &pk[k], &pair[k / 2]);
			continue;
		}
		for (int i = k; i < k + 2 && i < np; i++)
			if ((on >> i) & 1)
				took |= leaf_pt_closest_w8(acc, L, first, count, &pk[i]);
	}
	return took;
}
#endif

/* A group's node p, whose hit children m include the leaves in `leaves`:
 * the packets (of `on`) that meet each leaf by their own frustum, in
 * on_child[c]; leaves none of them meets leave m. */
static inline int group_leaves(const struct planes6 *p, const struct fpack *pk, int np, int on, int leaves, int m,
			       int on_child[BVH_WIDTH])
{
	int meet[BVH_WIDTH] = { 0 };
	for (int k = 0; k < np; k++) {
		if (!((on >> k) & 1))
			continue;
		vf4 tk;
		int mk = frustum_hit_node(p, &pk[k].f, pk[k].reach, &tk);
		for (int c = 0; c < BVH_WIDTH; c++)
			meet[c] |= ((mk >> c) & 1) << k;
	}
	for (int c = 0; c < BVH_WIDTH; c++) {
		if (!((leaves >> c) & 1))
			continue;
		on_child[c] = meet[c];
		if (!meet[c])
			m &= ~(1 << c);
	}
	return m;
}

/* Closest hits for the np packets pk (np == 1: one packet), frustum f
 * around them all: nodes in the node's order for the octant, nearest first,
 * an entry skipped once every lane has a hit nearer than its near distance. */
static void frustum_closest(const struct accel *acc, struct fpack *pk, int np, const struct frustum_w8 *f)
{
	vf4 reach = group_reach(pk, np);
	struct { uint32_t ref, cnt; float t; int on; } st[ACCEL_STACK];
	int sp = 0, on = 0;   /* on: the packets on the entry */
	for (int k = 0; k < np; k++)
		on |= (pk[k].active != 0) << k;
	uint32_t ref = 0, cnt = 0;
#if ACCEL_PAIRS
	struct pair_w16 pair[ACCEL_GROUP / ACCEL_PACKET / 2];
	for (int k = 0; k + 1 < np; k += 2)
		pair_make_w16(&pk[k], &pair[k / 2]);
#endif
	for (;;) {
		if (ref & BVH_LEAF) {
			/* made once for the packets on it: the terms hang on the common origin only */
			uint32_t first, count;
			leaf_range(acc, ref, cnt, &first, &count);
			struct leaf_pt L;
			leaf_pt_fill(acc, ref, cnt, f, count, &L);
			int took = 0;
#if ACCEL_PAIRS
			took = leaf_pt_closest_group(acc, &L, first, count, pk, np, on, pair);
#else
			for (int k = 0; k < np; k++)
				if ((on >> k) & 1)
					took |= leaf_pt_closest_w8(acc, &L, first, count, &pk[k]);
#endif
			if (took)
				reach = group_reach(pk, np);
		} else {
			STAT(nodes, 1);
			const struct bvh_qnode *n = &acc->qnodes[ref];
			struct planes6 tmp;
			const struct planes6 *p = node_planes(acc, ref, &tmp);
			vf4 tn;
			int m = frustum_hit_node(p, f, reach, &tn);
			int on_child[BVH_WIDTH];
			for (int c = 0; c < BVH_WIDTH; c++)
				on_child[c] = on;
			if (np > 1 && m) {
				int leaves = child_leaves(n);
				if (m & leaves)
					m = group_leaves(p, pk, np, on, m & leaves, m, on_child);
			}
			if (m) {
				float t[BVH_WIDTH];
				vf4_storeu(t, tn);
				unsigned ord = node_order(n, f->oct);
				int next = -1;
				for (int i = BVH_WIDTH - 1; i >= 0; i--) {
					int c = node_order_slot(ord, i);
					if (!((m >> c) & 1))
						continue;
					if (next >= 0) {
						st[sp].ref = n->child[next];
						st[sp].cnt = bvh_qcount(n, next);
						st[sp].t = t[next];
						st[sp].on = on_child[next];
						sp++;
					}
					next = c;
				}
				ref = n->child[next];
				cnt = bvh_qcount(n, next);
				on = on_child[next];
				continue;
			}
		}
		float r0 = vf4_x(reach);
		while (sp > 0 && st[sp - 1].t > r0)
			sp--;
		if (!sp)
			break;
		sp--;
		ref = st[sp].ref;
		cnt = st[sp].cnt;
		on = st[sp].on;
	}
}

static void intersect_w8(const struct accel *acc, const struct ray r[ACCEL_PACKET], int lanes, struct hit h[ACCEL_PACKET])
{
	STAT(rays, popcount_w8(lanes));
	struct fpack P;
	int active = packet_begin_w8(acc, r, lanes, &P.x, &P.b.t);
	P.b.u = vf8_set1(0.0f); P.b.v = vf8_set1(0.0f); P.b.p = vi8_set1(INT32_MAX);
	if (frustum_make_w8(&P.x, active, &P.f)) {
		P.active = active;
		fpack_reach(&P);
		frustum_closest(acc, &P, 1, &P.f);
		best_store_w8(acc, r, lanes, &P.b, h);
		return;
	}
	octants_w8(&P.x);
	float ta[ACCEL_PACKET], ua[ACCEL_PACKET], va[ACCEL_PACKET];
	int32_t pa[ACCEL_PACKET];
	struct lanes1 L1;
	L1.made = 0;
	struct entry_w8 st[ACCEL_STACK];
	int sp = 0;
	uint32_t ref = 0, cnt = 0;   /* the entry being traversed, for the lanes in active */
	for (;;) {
		if (!active) {
			/* pop: lanes whose best hit is nearer than the entry are done with it */
			while (sp > 0 && !active) {
				const struct entry_w8 *en = &st[--sp];
				active = en->mask & vm8_movemask(vf8_le(vf8_loadu(en->t), P.b.t));
				ref = en->ref;
				cnt = en->cnt;
			}
			if (!active)
				break;
		}
		int lanes_left = popcount_w8(active);
		if (HANDOVER(lanes_left, ref)) {
			/* few lanes left: the single-ray kernel finishes this subtree */
			vf8_storeu(ta, P.b.t); vf8_storeu(ua, P.b.u); vf8_storeu(va, P.b.v); vi8_storeu(pa, P.b.p);
			for (int a = active; a; a &= a - 1) {
				int l = lowest_w8(a);
				struct hit hh = { ta[l], pa[l] == INT32_MAX ? PRIM_NONE : (uint32_t)pa[l], ua[l], va[l] };
				accel_closest1x(acc, &r[l], lane1(&L1, r, l), &hh, ref, cnt);
				if (hh.prim != PRIM_NONE) {
					ta[l] = hh.t; ua[l] = hh.u; va[l] = hh.v; pa[l] = (int32_t)hh.prim;
				}
			}
			P.b.t = vf8_loadu(ta); P.b.u = vf8_loadu(ua); P.b.v = vf8_loadu(va); P.b.p = vi8_loadu(pa);
			active = 0;
			continue;
		}
		if (ref & BVH_LEAF) {
			leaf_closest_w8(acc, ref, cnt, &P.x, active, &P.b);
			active = 0;
			continue;
		}
		sp = descend_w8(acc, &P.x, P.b.t, st, sp, &ref, &cnt, &active);
	}
	best_store_w8(acc, r, lanes, &P.b, h);
}

/* The packets of r[0..n) (runs of ACCEL_PACKET, the last one possibly
 * short, its rays in tail) as a frustum group in pk and *f: every packet with
 * a lane in the scene's box passes frustum_make_w8, from the same point, in the
 * same octant, its first lane within FRUSTUM_CONE of the group's first.
 * Returns the number of packets, 0 when they do not make a group. */
static int group_make(const struct accel *acc, const struct ray *r, int n, const struct ray *tail, struct fpack *pk,
		      struct frustum_w8 *f)
{
	int np = (n + ACCEL_PACKET - 1) / ACCEL_PACKET, lead = -1;
	const struct ray *r0 = NULL;
	for (int k = 0; k < np; k++) {
		int left = n - ACCEL_PACKET * k, lanes = left >= ACCEL_PACKET ? 0xff : (1 << left) - 1;
		const struct ray *q = left >= ACCEL_PACKET ? r + ACCEL_PACKET * k : tail;
		struct fpack *P = &pk[k];
		P->active = packet_begin_w8(acc, q, lanes, &P->x, &P->b.t);
		P->b.u = vf8_set1(0.0f); P->b.v = vf8_set1(0.0f); P->b.p = vi8_set1(INT32_MAX);
		P->reach = vf4_set1(-GL_INF);
		if (!P->active)
			continue;
		if (!frustum_make_w8(&P->x, P->active, &P->f))
			return 0;
		const struct ray *q0 = &q[lowest_w8(P->active)];
		if (lead < 0) {
			lead = k;
			r0 = q0;
		} else {
			float c = v3_dot(r0->d, q0->d);
			if (P->f.oct != pk[lead].f.oct || q0->o.x != r0->o.x || q0->o.y != r0->o.y || q0->o.z != r0->o.z ||
			    !(c > 0.0f) || c * c < FRUSTUM_CONE * v3_dot(r0->d, r0->d) * v3_dot(q0->d, q0->d))
				return 0;
		}
		fpack_reach(P);
	}
	if (lead < 0)
		return 0;
	*f = pk[lead].f;
	for (int k = lead + 1; k < np; k++) {
		if (!pk[k].active)
			continue;
		for (int a = 0; a < 3; a++) {   /* the 1/d of least magnitude and of greatest, of all */
			int neg = (f->oct >> a) & 1;
			vf4 in = pk[k].f.inear[a], fa = pk[k].f.ifar[a];
			f->inear[a] = neg ? vf4_max(f->inear[a], in) : vf4_min(f->inear[a], in);
			f->ifar[a] = neg ? vf4_min(f->ifar[a], fa) : vf4_max(f->ifar[a], fa);
		}
		f->tmin = vf4_min(f->tmin, pk[k].f.tmin);
	}
	for (int a = 0; a < 3; a++) {
		f->onear[a] = vf4_mul(f->org[a], f->inear[a]);
		f->ofar[a] = vf4_mul(f->org[a], f->ifar[a]);
	}
	return np;
}

void accel_packet_intersect(const struct accel *acc, const struct ray *r, int n, struct hit *h)
{
	if (WATERTIGHT || n < 2) {
		for (int i = 0; i < n; i++)
			accel_single_intersect(acc, &r[i], &h[i]);
		return;
	}
	for (; n > ACCEL_GROUP; n -= ACCEL_GROUP, r += ACCEL_GROUP, h += ACCEL_GROUP)
		accel_packet_intersect(acc, r, ACCEL_GROUP, h);
	struct ray p[ACCEL_PACKET];
	struct hit ph[ACCEL_PACKET];
	int full = n / ACCEL_PACKET * ACCEL_PACKET, tail = n - full;
	if (tail)
		packet_fill(r + full, tail, p, ACCEL_PACKET);
	if (n > ACCEL_PACKET) {
		struct fpack pk[ACCEL_GROUP / ACCEL_PACKET];
		struct frustum_w8 f;
		int np = group_make(acc, r, n, p, pk, &f);
		if (np) {
			STAT(rays, n);
			frustum_closest(acc, pk, np, &f);
			for (int k = 0; k < np; k++) {
				int left = n - ACCEL_PACKET * k;
				if (left >= ACCEL_PACKET) {
					best_store_w8(acc, r + ACCEL_PACKET * k, 0xff, &pk[k].b, h + ACCEL_PACKET * k);
				} else {
					best_store_w8(acc, p, (1 << left) - 1, &pk[k].b, ph);
					memcpy(h + full, ph, (size_t)left * sizeof *h);
				}
			}
			return;
		}
	}
	for (int k = 0; k < full; k += ACCEL_PACKET)   /* full packets are traced in place */
		intersect_w8(acc, r + k, 0xff, h + k);
	if (tail) {
		intersect_w8(acc, p, (1 << tail) - 1, ph);
		memcpy(h + full, ph, (size_t)tail * sizeof *h);
	}
}
