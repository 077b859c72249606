/* accel_packet.h - the packet form, internal to the packet kernels
 * (accel_packet.c: closest hit, lane by lane, frustum packets and groups;
 * accel_anyhit.c: any hit) and the stream's grouping (accel_stream.c): W
 * rays on the lanes of one W-wide vector, their box and leaf tests, written
 * once as ACCEL_DEFINE_PACKET(W, V, M) for W = 8 (vf8: closest and any hit)
 * and 16 (vf16: AVX-512's any hit), and what both loops share (hand-overs
 * to the single-ray kernel, a packet's start). The width idiom is
 * accel_node.h's. */
#ifndef GLINT_ACCEL_PACKET_H
#define GLINT_ACCEL_PACKET_H

#include "accel_leaf.h"
#include "accel_kern.h"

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

/* ---- packets of 8 rays (and of 16 for AVX-512's any hit) ------------------ */

/* struct ray starts o.x o.y o.z tmin d.x d.y d.z tmax: ray_init_w8 / _w16
 * load it as two 4-wide halves. */
_Static_assert(sizeof(struct hit) == 16 && offsetof(struct hit, prim) == 4 && offsetof(struct hit, u) == 8 &&
	       offsetof(struct hit, v) == 12, "struct hit: t, prim, u, v (best_store_w8 writes 4 records at once)");
_Static_assert(offsetof(struct ray, tmin) == 12 && offsetof(struct ray, d) == 16 &&
	       offsetof(struct ray, tmax) == 28, "struct ray layout");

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

/* A vf8 / vf16 from consecutive vf4s (lane 0 of q[0] first). */
static inline vf8 vf8_from4s(const vf4 q[2]) { return vf8_from4(q[0], q[1]); }
static inline vf16 vf16_from4s(const vf4 q[4]) { return vf16_from8(vf8_from4(q[0], q[1]), vf8_from4(q[2], q[3])); }

/* ---- the width template ----------------------------------------------------- */

#define ACCEL_DEFINE_PACKET(W, V, M)                                                                            \
/* W rays on the lanes of V: one instruction per W rays where V is one                                          \
 * register (vf8 on AVX2, vf16 on AVX-512), halves elsewhere (which still                                       \
 * decode each node's planes once for W rays). */                                                               \
struct ray_w##W {                                                                                               \
	V ox, oy, oz, dx, dy, dz, ix, iy, iz, tmin;                                                             \
	V qx, qy, qz;  /* o * (1/d): the slab test (accel_node.h) */                                            \
	M nx, ny, nz;  /* lanes whose 1/d is negative on the axis */                                            \
	int oct[W];    /* octants_w8: each lane's octant (closest hit only) */                                \
	int uni;        /* all in one octant (oct[0]): no per-lane plane select */                              \
};                                                                                                              \
                                                                                                                \
/* struct ray starts o.x o.y o.z tmin d.x d.y d.z tmax (checked above                                           \
 * accel_packet.h): two 4-wide loads per ray and two transposes per 4 rays                                      \
 * give the SoA packet, c[k][g] = field k of rays 4g to 4g + 3. */                                              \
static inline void ray_init_w##W(struct ray_w##W *x, V *tmax, const struct ray *r)                              \
{                                                                                                               \
	vf4 c[8][W / 4];                                                                                        \
	for (int g = 0; g < W / 4; g++) {                                                                       \
		vf4 o[4], d[4];                                                                                 \
		for (int i = 0; i < 4; i++) {                                                                   \
			const float *b = (const float *)(const void *)&r[4 * g + i];                            \
			o[i] = vf4_loadu(b);                                                                    \
			d[i] = vf4_loadu(b + 4);                                                                \
		}                                                                                               \
		vf4_transpose(&o[0], &o[1], &o[2], &o[3]);                                                      \
		vf4_transpose(&d[0], &d[1], &d[2], &d[3]);                                                      \
		for (int k = 0; k < 4; k++) {                                                                   \
			c[k][g] = o[k];                                                                         \
			c[4 + k][g] = d[k];                                                                     \
		}                                                                                               \
	}                                                                                                       \
	x->ox = V##_from4s(c[0]); x->oy = V##_from4s(c[1]); x->oz = V##_from4s(c[2]); x->tmin = V##_from4s(c[3]); \
	x->dx = V##_from4s(c[4]); x->dy = V##_from4s(c[5]); x->dz = V##_from4s(c[6]); *tmax = V##_from4s(c[7]); \
	/* 1/d as accel_rayx_init computes it (IEEE division), signs from the sign bit */                       \
	V one = V##_set1(1.0f);                                                                                 \
	x->ix = V##_div(one, x->dx); x->iy = V##_div(one, x->dy); x->iz = V##_div(one, x->dz);                  \
	x->qx = V##_mul(x->ox, x->ix); x->qy = V##_mul(x->oy, x->iy); x->qz = V##_mul(x->oz, x->iz);            \
	x->nx = V##_signmask(x->ix); x->ny = V##_signmask(x->iy); x->nz = V##_signmask(x->iz);                  \
}                                                                                                               \
                                                                                                                \
/* One child box against the W rays when all lanes share the octant: each                                       \
 * axis' near and far planes (n*, f*, as splats) are picked once per node. */                                   \
static inline int box_hit_uni_w##W(V nx, V fx, V ny, V fy, V nz, V fz, const struct ray_w##W *x, V tmax,        \
				  V *tnear)                                                                     \
{                                                                                                               \
	V x0 = V##_fmsub_fast(nx, x->ix, x->qx), x1 = V##_fmsub_fast(fx, x->ix, x->qx);                         \
	V y0 = V##_fmsub_fast(ny, x->iy, x->qy), y1 = V##_fmsub_fast(fy, x->iy, x->qy);                         \
	V z0 = V##_fmsub_fast(nz, x->iz, x->qz), z1 = V##_fmsub_fast(fz, x->iz, x->qz);                         \
	V t0 = V##_max(x0, V##_max(y0, V##_max(z0, x->tmin)));                                                  \
	V t1 = V##_min(x1, V##_min(y1, V##_min(z1, tmax)));                                                     \
	*tnear = t0;                                                                                            \
	return M##_movemask(V##_le(t0, t1));                                                                    \
}                                                                                                               \
                                                                                                                \
/* The same box for any lanes (accel_box per lane): near and far planes                                         \
 * picked per lane by the sign of 1/d. */                                                                       \
static inline int box_hit_w##W(V lx, V hx, V ly, V hy, V lz, V hz, const struct ray_w##W *x, V tmax,            \
				 V *tnear)                                                                      \
{                                                                                                               \
	return box_hit_uni_w##W(V##_select(x->nx, hx, lx), V##_select(x->nx, lx, hx), V##_select(x->ny, hy, ly), \
			       V##_select(x->ny, ly, hy), V##_select(x->nz, hz, lz), V##_select(x->nz, lz, hz), x, \
			       tmax, tnear);                                                                    \
}                                                                                                               \
                                                                                                                \
/* A node's four children (planes p) against the W rays: m[c] the lanes                                         \
 * that hit child c, tn[c] their entry distances. oct >= 0: every lane is in                                    \
 * octant oct (bit k: 1/d negative on axis k), whose planes are picked by                                       \
 * row once for the node; -1: picked lane by lane. Empty slots are inverted                                     \
 * infinite boxes (planes_all), left to the caller. */                                                          \
static inline void node_hit_w##W(const struct planes6 *p, int oct, const struct ray_w##W *x, V tmax, int m[BVH_WIDTH], \
				   V tn[BVH_WIDTH])                                                                     \
{                                                                                                               \
	if (oct >= 0) {                                                                                         \
		const float *nx = oct & 1 ? p->hx : p->lx, *fx = oct & 1 ? p->lx : p->hx;                       \
		const float *ny = oct & 2 ? p->hy : p->ly, *fy = oct & 2 ? p->ly : p->hy;                       \
		const float *nz = oct & 4 ? p->hz : p->lz, *fz = oct & 4 ? p->lz : p->hz;                       \
		for (int c = 0; c < BVH_WIDTH; c++)                                                             \
			m[c] = box_hit_uni_w##W(V##_set1(nx[c]), V##_set1(fx[c]), V##_set1(ny[c]), V##_set1(fy[c]), \
					       V##_set1(nz[c]), V##_set1(fz[c]), x, tmax, &tn[c]);              \
	} else {                                                                                                \
		for (int c = 0; c < BVH_WIDTH; c++)                                                             \
			m[c] = box_hit_w##W(V##_set1(p->lx[c]), V##_set1(p->hx[c]), V##_set1(p->ly[c]),         \
					      V##_set1(p->hy[c]), V##_set1(p->lz[c]), V##_set1(p->hz[c]), x, tmax, &tn[c]); \
	}                                                                                                       \
}                                                                                                               \
                                                                                                                \
/* Triangle j of L against the W rays. */                                                                       \
static inline int tri_vs_w##W(const struct leaf_soa *L, uint32_t j, const struct ray_w##W *x, V tmax, V *t,     \
				V *u, V *v)                                                                     \
{                                                                                                               \
	return tri_mt_w##W(V##_set1(L->F[0][j]), V##_set1(L->F[1][j]), V##_set1(L->F[2][j]), V##_set1(L->F[3][j]), \
			     V##_set1(L->F[4][j]), V##_set1(L->F[5][j]), V##_set1(L->F[6][j]), V##_set1(L->F[7][j]), \
			     V##_set1(L->F[8][j]), x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, t, u, v); \
}                                                                                                               \
                                                                                                                \
/* Lanes whose ray meets the scene's (exact, padded) triangle bounds. */                                        \
static inline int root_hit_w##W(const struct accel *acc, const struct ray_w##W *x, V tmax, V *tn)               \
{                                                                                                               \
	box3 b = acc->bounds;                                                                                   \
	return box_hit_w##W(V##_set1(b.lo.x), V##_set1(b.hi.x), V##_set1(b.lo.y), V##_set1(b.hi.y),             \
			      V##_set1(b.lo.z), V##_set1(b.hi.z), x, tmax, tn);                                 \
}                                                                                                               \
                                                                                                                \
/* The packet in SIMD form, its rays' tmax, and the lanes of `lanes` whose                                      \
 * ray meets the scene's bounds (the first active set). */                                                      \
static inline int packet_begin_w##W(const struct accel *acc, const struct ray *r, int lanes,                    \
				      struct ray_w##W *x, V *tmax)                                              \
{                                                                                                               \
	ray_init_w##W(x, tmax, r);                                                                              \
	V tn;                                                                                                   \
	return acc->nqnodes ? root_hit_w##W(acc, x, *tmax, &tn) & lanes : 0;                                    \
}

ACCEL_DEFINE_PACKET(8, vf8, vm8)
ACCEL_DEFINE_PACKET(16, vf16, vm16)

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
 * inline function it cost intersect_w8 2% more instructions on aarch64 (gcc 12). */
#define HANDOVER(left, ref) (PACKET_HANDOVER && ((left) == 1 || ((left) <= HANDOVER_LANES && !((ref) & BVH_LEAF))))

/* A packet of w rays: r's n, lanes past n repeating r[0] (and never active). */
static inline void packet_fill(const struct ray *r, int n, struct ray *p, int w)
{
	for (int i = 0; i < w; i++)
		p[i] = r[i < n ? i : 0];
}

#endif
