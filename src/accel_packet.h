/* accel_packet.h - internal to the packet kernels, accel_packet.c (closest
 * hit: lane by lane, frustum packets and groups) and accel_any.c (any hit):
 * the 8-ray form on the lanes of vf8, its box and leaf tests, and what both
 * loops share (hand-overs to the single-ray kernel, the scene's box, a
 * packet's start). */
#ifndef GLINT_ACCEL_PACKET_H
#define GLINT_ACCEL_PACKET_H

#include "accel_trav.h"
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

/* ---- packets of 8 rays --------------------------------------------------- */

/* 8 rays on the lanes of vf8: one instruction per 8 rays on AVX2, two 4-wide
 * halves elsewhere (which still decode each node's planes once for 8 rays). */
struct ray8 {
	vf8 ox, oy, oz, dx, dy, dz, ix, iy, iz, tmin;
	vf8 qx, qy, qz;        /* o * (1/d): the slab test (accel_trav.h) */
	vm8 nx, ny, nz;        /* lanes whose 1/d is negative on the axis */
	int oct[ACCEL_PACKET]; /* ray8_octants: each lane's octant (closest hit only) */
	int uni;               /* all in one octant (oct[0]): no per-lane plane select */
};

/* struct ray starts o.x o.y o.z tmin d.x d.y d.z tmax (checked below): two
 * 4-wide loads per ray and two transposes per 4 rays give the SoA packet. */
_Static_assert(sizeof(struct hit) == 16 && offsetof(struct hit, prim) == 4 && offsetof(struct hit, u) == 8 &&
	       offsetof(struct hit, v) == 12, "struct hit: t, prim, u, v (best8_store writes 4 records at once)");
_Static_assert(offsetof(struct ray, tmin) == 12 && offsetof(struct ray, d) == 16 &&
	       offsetof(struct ray, tmax) == 28, "struct ray layout");

static inline void ray8_init(struct ray8 *x, vf8 *tmax, const struct ray r[ACCEL_PACKET])
{
	vf4 o[2][4], d[2][4];
	for (int h = 0; h < 2; h++) {
		for (int i = 0; i < 4; i++) {
			const float *b = (const float *)(const void *)&r[4 * h + i];
			o[h][i] = vf4_loadu(b);
			d[h][i] = vf4_loadu(b + 4);
		}
		vf4_transpose(&o[h][0], &o[h][1], &o[h][2], &o[h][3]);
		vf4_transpose(&d[h][0], &d[h][1], &d[h][2], &d[h][3]);
	}
	x->ox = vf8_from4(o[0][0], o[1][0]); x->oy = vf8_from4(o[0][1], o[1][1]);
	x->oz = vf8_from4(o[0][2], o[1][2]); x->tmin = vf8_from4(o[0][3], o[1][3]);
	x->dx = vf8_from4(d[0][0], d[1][0]); x->dy = vf8_from4(d[0][1], d[1][1]);
	x->dz = vf8_from4(d[0][2], d[1][2]); *tmax = vf8_from4(d[0][3], d[1][3]);
	/* 1/d as accel_rayx_init computes it (IEEE division), signs from the sign bit */
	vf8 one = vf8_set1(1.0f);
	x->ix = vf8_div(one, x->dx); x->iy = vf8_div(one, x->dy); x->iz = vf8_div(one, x->dz);
	x->qx = vf8_mul(x->ox, x->ix); x->qy = vf8_mul(x->oy, x->iy); x->qz = vf8_mul(x->oz, x->iz);
	x->nx = vf8_signmask(x->ix); x->ny = vf8_signmask(x->iy); x->nz = vf8_signmask(x->iz);
}

/* One child box (its planes as splats) against the 8 rays: accel_box per
 * lane, near and far planes picked per lane by the sign of 1/d. */
static inline int box_hit8(vf8 lx, vf8 hx, vf8 ly, vf8 hy, vf8 lz, vf8 hz, const struct ray8 *x, vf8 tmax, vf8 *tnear)
{
	vf8 x0 = vf8_fmsub_fast(vf8_select(x->nx, hx, lx), x->ix, x->qx);
	vf8 x1 = vf8_fmsub_fast(vf8_select(x->nx, lx, hx), x->ix, x->qx);
	vf8 y0 = vf8_fmsub_fast(vf8_select(x->ny, hy, ly), x->iy, x->qy);
	vf8 y1 = vf8_fmsub_fast(vf8_select(x->ny, ly, hy), x->iy, x->qy);
	vf8 z0 = vf8_fmsub_fast(vf8_select(x->nz, hz, lz), x->iz, x->qz);
	vf8 z1 = vf8_fmsub_fast(vf8_select(x->nz, lz, hz), x->iz, x->qz);
	vf8 t0 = vf8_max(x0, vf8_max(y0, vf8_max(z0, x->tmin)));
	vf8 t1 = vf8_min(x1, vf8_min(y1, vf8_min(z1, tmax)));
	*tnear = t0;
	return vm8_movemask(vf8_le(t0, t1));
}

/* box_hit8 for a packet in one octant: each axis' near and far plane
 * already picked (the same planes box_hit8's selects give every lane). */
static inline int box_near8(vf8 nx, vf8 fx, vf8 ny, vf8 fy, vf8 nz, vf8 fz, const struct ray8 *x, vf8 tmax)
{
	vf8 x0 = vf8_fmsub_fast(nx, x->ix, x->qx), x1 = vf8_fmsub_fast(fx, x->ix, x->qx);
	vf8 y0 = vf8_fmsub_fast(ny, x->iy, x->qy), y1 = vf8_fmsub_fast(fy, x->iy, x->qy);
	vf8 z0 = vf8_fmsub_fast(nz, x->iz, x->qz), z1 = vf8_fmsub_fast(fz, x->iz, x->qz);
	vf8 t0 = vf8_max(x0, vf8_max(y0, vf8_max(z0, x->tmin)));
	vf8 t1 = vf8_min(x1, vf8_min(y1, vf8_min(z1, tmax)));
	return vm8_movemask(vf8_le(t0, t1));
}

/* A leaf's triangles in SoA form, F[k][j] = component k (v0 xyz, e1 xyz, e2
 * xyz) of triangle j: fleaf_group per group of a fast leaf, leaf_gather
 * for a compact one; made once per leaf visit so that each triangle is
 * then 9 broadcast loads per packet. */
struct leaf_soa { float F[9][BVH_LEAF_MAX]; };

static inline void leaf_soa_fill(const struct accel *acc, uint32_t ref, uint32_t cnt, struct leaf_soa *L)
{
	if (acc->leaf) {
		const struct bvh_fleaf *l = fleaf(acc, ref);
		for (uint32_t g = 0; 4 * g < l->count; g++) {
			vf4 f[9];
			fleaf_group(l, g, f);
			for (int k = 0; k < 9; k++)
				vf4_storeu(&L->F[k][4 * g], f[k]);
		}
		return;
	}
	float buf[36];
	leaf_gather(acc, ref & ~BVH_LEAF, cnt, buf);
	for (int k = 0; k < 9; k++)
		memcpy(L->F[k], buf + 4 * k, 4 * sizeof(float));
}

/* Triangle j of L against the 8 rays. */
static inline int tri_vs8(const struct leaf_soa *L, uint32_t j, const struct ray8 *x, vf8 tmax,
			  vf8 *t, vf8 *u, vf8 *v)
{
	return tri8_mt(vf8_set1(L->F[0][j]), vf8_set1(L->F[1][j]), vf8_set1(L->F[2][j]), vf8_set1(L->F[3][j]),
		       vf8_set1(L->F[4][j]), vf8_set1(L->F[5][j]), vf8_set1(L->F[6][j]), vf8_set1(L->F[7][j]),
		       vf8_set1(L->F[8][j]), x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, t, u, v);
}

/* Where vf8 is two 4-wide halves (SSE, NEON: simd.h), packets hand a
 * subtree to the single-ray kernel, lane by lane, when one lane is left, or
 * at an inner node when at most HANDOVER_LANES are: a packet step then
 * costs two vector operations per plane and child for the lanes left, the
 * single-ray step one for all 4 children. aarch64 NEON, qemu instruction
 * counts at 64x64 (glint bench --modes packet): shadow packets without the
 * hand-overs took 1.46x the instructions on the teapot (2798 per ray against
 * 1911) and 1.49x on sponza-interior (2253 against 1510).
 *
 * With native 8-wide vectors (AVX2) a packet goes on to the end, however
 * few lanes are left. That takes more instructions where packets part at
 * once (the bunny's shadow packets, 256x256: 24.9M against 21.9M; its
 * primary packets 2.6% more; sponza-interior's first 131072 shadow rays
 * 2.5% and its primary ray file 3.5% fewer), but less time on both meshes:
 * the two builds at once on the two cores, each run then swapped,
 * sponza-interior shadow ray file 1.08x (median of 10 runs, 0.96 to 1.12),
 * the bunny's bench shadow packets 1.02x at 512x512 and 1.13x at 1024x1024
 * (medians of 6 and 4), primary packets 1.05x on both (sponza-interior's
 * ray file and the bunny's bench, medians of 6). The packet loop's branches
 * follow the packet, where a hand-over starts a second traversal whose
 * branches the predictor has not seen for this subtree. (The SSE build's
 * shadow packets measured 1.04x without hand-overs on the same machine, with
 * as many instructions; it keeps them with NEON, whose in-order cores pay
 * for instructions.) */
#ifndef HANDOVER_LANES
#define HANDOVER_LANES 2
#endif
#ifndef PACKET_HANDOVER
#define PACKET_HANDOVER (!GLINT_SIMD_NATIVE8)
#endif
/* Whether `left` lanes at ref go to the single-ray kernel. A macro: as an
 * inline function it cost intersect8 2% more instructions on aarch64 (gcc 12). */
#define HANDOVER(left, ref) (PACKET_HANDOVER && ((left) == 1 || ((left) <= HANDOVER_LANES && !((ref) & BVH_LEAF))))

/* Lanes whose ray meets the scene's (exact, padded) triangle bounds. */
static inline int root_hit8(const struct accel *acc, const struct ray8 *x, vf8 tmax, vf8 *tn)
{
	box3 b = acc->bounds;
	return box_hit8(vf8_set1(b.lo.x), vf8_set1(b.hi.x), vf8_set1(b.lo.y), vf8_set1(b.hi.y),
			vf8_set1(b.lo.z), vf8_set1(b.hi.z), x, tmax, tn);
}

/* Lane-mask helpers by table (called once per packet stack pop). */
static const int8_t popcount_tab[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };
static inline int popcount8(int m) { return popcount_tab[m & 15] + popcount_tab[(m >> 4) & 15]; }

/* The packet in SIMD form, its rays' tmax, and the lanes of `lanes` whose
 * ray meets the scene's bounds (the first active set). */
static inline int packet_begin(const struct accel *acc, const struct ray r[ACCEL_PACKET], int lanes,
			       struct ray8 *x, vf8 *tmax)
{
	ray8_init(x, tmax, r);
	vf8 tn;
	return acc->nqnodes ? root_hit8(acc, x, *tmax, &tn) & lanes : 0;
}

/* The packet's rays, lanes past n repeating r[0] (and never active). */
static inline void packet_fill(const struct ray *r, int n, struct ray p[ACCEL_PACKET])
{
	for (int i = 0; i < ACCEL_PACKET; i++)
		p[i] = r[i < n ? i : 0];
}

#endif
