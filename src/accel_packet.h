/* accel_packet.h - internal to the packet kernels, accel_packet.c (closest
 * hit: lane by lane, frustum packets and groups) and accel_any.c (any hit):
 * the 8-ray form on the lanes of vf8 and the 16-ray form on vf16 (one text
 * for both, accel_packet_w.h), their box and leaf tests, and what both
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

/* ---- packets of 8 rays (and of 16 for AVX-512's any hit) ------------------ */

/* struct ray starts o.x o.y o.z tmin d.x d.y d.z tmax: ray8_init / ray16_init
 * load it as two 4-wide halves. */
_Static_assert(sizeof(struct hit) == 16 && offsetof(struct hit, prim) == 4 && offsetof(struct hit, u) == 8 &&
	       offsetof(struct hit, v) == 12, "struct hit: t, prim, u, v (best8_store writes 4 records at once)");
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

#define PW 8
#include "accel_packet_w.h"
#undef PW
#define PW 16
#include "accel_packet_w.h"
#undef PW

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

/* Lane-mask helpers by table (called once per packet stack pop). */
static const int8_t popcount_tab[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };
static inline int popcount8(int m) { return popcount_tab[m & 15] + popcount_tab[(m >> 4) & 15]; }
static inline int popcount16(int m) { return popcount8(m) + popcount8(m >> 8); }

/* A packet of w rays: r's n, lanes past n repeating r[0] (and never active). */
static inline void packet_fill(const struct ray *r, int n, struct ray *p, int w)
{
	for (int i = 0; i < w; i++)
		p[i] = r[i < n ? i : 0];
}

#endif
