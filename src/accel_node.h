/* accel_node.h - the BVH node as every kernel sees it, internal to accel*.c:
 * the ray forms of the box test (struct accel_rayx for the scalar reference
 * and the scene's box, struct ray1 for one ray against a node's children on
 * the lanes of a vf4), the node's planes and their decode (struct planes6,
 * the build's decoded top, acc.qplanes), the child slots (empty ones, leaf
 * ones) and the per-octant child order. A change of struct bvh_qnode's
 * layout touches bvh.h, bvh.c and this file; the kernels reach the node
 * only through what is here (and bvh_qcount).
 *
 * Widths, the one template idiom of the kernels: a step written once for
 * several vector widths is a macro ACCEL_DEFINE_<STEP>(W, V, M) (W the
 * lanes, V and M the vector and mask types, simd.h) that defines functions
 * and types named stem_w##W, so that tri_mt_w8 or box_hit_uni_w16 is found
 * by grepping for its stem (tri_mt_w, box_hit_uni_w). A file that picks one
 * width at compile time names it through ACCEL_W(stem, W) (accel_anyhit.c).
 *
 * The slab test is the one of Williams, Barrus, Morley, Shirley 2005 ("An
 * Efficient and Robust Ray-Box Intersection Algorithm", JGT 10(1)): 1/d with
 * +-inf for zero components and the near plane picked by the sign of 1/d.
 * 0 * inf (the origin exactly in a slab plane of a ray parallel to it) gives
 * NaN; the min/max below ignore NaN so that slab constrains nothing. Boxes
 * are padded (bvh_pad), so such a ray is never closer than the padding to the
 * geometry inside and either answer would be exact.
 *
 * In the SIMD kernels the slab distance is t = p * (1/d) - o * (1/d) with
 * the product o * (1/d) made once per ray, one fused multiply-subtract per
 * plane where the build has one (simd.h: vf4_fmsub_fast), instead of
 * (p - o) * (1/d). The two differ by a rounding of o * (1/d): a shift along
 * the ray of |o| 2^-24 on the axis, far inside the padding of every box
 * (bvh_pad: 2^-16 of the scene's largest coordinate), so no box that holds
 * a hit is culled and the hits stay those of brute force, bit for bit.
 * Where 1/d is infinite (d = 0 on an axis), inf - inf makes a NaN, which
 * min/max then pass over (simd.h: the NaN goes first): that axis does not
 * cull, which only costs visits. */
#ifndef GLINT_ACCEL_NODE_H
#define GLINT_ACCEL_NODE_H

#include "accel.h"
#include "bvh.h"
#include "accel_tri.h"
#include "../simd/simd.h"
#include <stddef.h>
#include <string.h>

#define ACCEL_W_(stem, w) stem##_w##w
#define ACCEL_W(stem, w) ACCEL_W_(stem, w)   /* ACCEL_W(box_hit, 16) -> box_hit_w16 */

/* The node tests hold a node's children on the lanes of one vf4, and the
 * child order packs a slot in 2 bits, 4 slots in a byte per octant: a wider
 * node needs those (below) rewritten, not only BVH_WIDTH. */
_Static_assert(BVH_WIDTH == 4, "accel_node.h: a node's children are the 4 lanes of a vf4");

/* Traversal counters (accel.h): compiled in with GLINT_TRAV_STATS=1 only
 * (the counters are the debug build's own thread-local, accel_single.c). */
#if GLINT_TRAV_STATS
extern _Thread_local struct accel_stats accel_tstats;
#define STAT(field, n) (accel_tstats.field += (uint64_t)(n))
#else
#define STAT(field, n) ((void)0)
#endif

/* For the few kernel steps gcc keeps out of line (big, with several
 * callers), where the call and the reloads of the ray state cost: the
 * packet node step (descend_w8, packets 1.04-1.19x faster inlined) and a
 * fast leaf group's load (fleaf_group, single rays 1.01-1.17x); glint bench,
 * bunny and sponza-interior, alternating binaries. */
#if defined(__GNUC__)
#define ACCEL_INLINE static inline __attribute__((always_inline))
#else
#define ACCEL_INLINE static inline
#endif

#define ACCEL_STACK (3 * BVH_DEPTH_MAX + 4)  /* binary: depth + 1; 4-wide: 3 per level + 1 */

/* ---- the scalar ray form: the reference tree and the scene's box ---------- */

/* A ray prepared for box tests. */
struct accel_rayx {
	v3 o, inv;
	int neg[3];            /* 1/d[k] < 0 (sign bit; -0 counts as negative) */
	int oct;               /* neg[0] | neg[1] << 1 | neg[2] << 2 */
};

static inline void accel_rayx_init(struct accel_rayx *x, const struct ray *r)
{
	x->o = r->o;
	x->inv = v3_make(1.0f / r->d.x, 1.0f / r->d.y, 1.0f / r->d.z);
	x->neg[0] = signbit(x->inv.x) != 0;
	x->neg[1] = signbit(x->inv.y) != 0;
	x->neg[2] = signbit(x->inv.z) != 0;
	x->oct = x->neg[0] | x->neg[1] << 1 | x->neg[2] << 2;
}

/* a > b ? a : b, and b when a is NaN (the slab value goes first). */
static inline float accel_max(float a, float b) { return a > b ? a : b; }
static inline float accel_min(float a, float b) { return a < b ? a : b; }

/* Slab test against box b over [tmin, tmax]; *tn = entry distance. */
static inline int accel_box(const box3 *b, const struct accel_rayx *x, float tmin, float tmax, float *tn)
{
	float x0 = ((x->neg[0] ? b->hi.x : b->lo.x) - x->o.x) * x->inv.x;
	float x1 = ((x->neg[0] ? b->lo.x : b->hi.x) - x->o.x) * x->inv.x;
	float y0 = ((x->neg[1] ? b->hi.y : b->lo.y) - x->o.y) * x->inv.y;
	float y1 = ((x->neg[1] ? b->lo.y : b->hi.y) - x->o.y) * x->inv.y;
	float z0 = ((x->neg[2] ? b->hi.z : b->lo.z) - x->o.z) * x->inv.z;
	float z1 = ((x->neg[2] ? b->lo.z : b->hi.z) - x->o.z) * x->inv.z;
	float t0 = accel_max(x0, accel_max(y0, accel_max(z0, tmin)));
	float t1 = accel_min(x1, accel_min(y1, accel_min(z1, tmax)));
	*tn = t0;
	return t0 <= t1;
}

/* ---- the node's planes ------------------------------------------------------ */

/* Plane rows of struct bvh_qnode: lo_k then hi_k, BVH_WIDTH bytes each, per axis. */
#define QROW_LO(k) ((uint32_t)offsetof(struct bvh_qnode, lo_x) + 2u * BVH_WIDTH * (uint32_t)(k))
_Static_assert(offsetof(struct bvh_qnode, hi_x) == offsetof(struct bvh_qnode, lo_x) + BVH_WIDTH &&
	       offsetof(struct bvh_qnode, lo_y) == offsetof(struct bvh_qnode, lo_x) + 2 * BVH_WIDTH &&
	       offsetof(struct bvh_qnode, hi_y) == offsetof(struct bvh_qnode, lo_x) + 3 * BVH_WIDTH &&
	       offsetof(struct bvh_qnode, lo_z) == offsetof(struct bvh_qnode, lo_x) + 4 * BVH_WIDTH &&
	       offsetof(struct bvh_qnode, hi_z) == offsetof(struct bvh_qnode, lo_x) + 5 * BVH_WIDTH,
	       "bvh_qnode plane rows");

/* The 6 plane rows of a node (BVH_WIDTH children each), decoded once per
 * node and kept as floats: each child's plane is then one broadcast load per
 * packet, or a row one load per ray of a stream. Row offsets, for kernels
 * that pick rows by a ray's octant: lo_k at 2k rows, hi_k one row after. */
struct planes6 { float lx[BVH_WIDTH], hx[BVH_WIDTH], ly[BVH_WIDTH], hy[BVH_WIDTH], lz[BVH_WIDTH], hz[BVH_WIDTH]; };
#define PLANES6_ROW (BVH_WIDTH * sizeof(float))   /* bytes per row */
_Static_assert(offsetof(struct planes6, hx) == PLANES6_ROW && offsetof(struct planes6, ly) == 2 * PLANES6_ROW &&
	       offsetof(struct planes6, lz) == 4 * PLANES6_ROW, "planes6 rows: lo_k at 2k rows, hi_k one after");
#define PLANES6_FLOATS (6 * BVH_WIDTH)
_Static_assert(sizeof(struct planes6) == PLANES6_FLOATS * sizeof(float), "planes6: acc.qplanes' record");

/* ---- one ray against a node's children (vf4 lanes) -------------------------- */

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
	struct wt_ray w;       /* the watertight test's shear (tri_wt_w4) */
	vf4 wo[3], ws[3];      /* origin[w.k[i]] and w.s[i], splat */
#endif
};

/* The ray with origin o, 1/d inv, direction d, neg[k] = 1/d[k] < 0. */
static inline void ray1_set(struct ray1 *x, v3 o, v3 inv, v3 d, const int neg[3])
{
	x->ox = vf4_set1(o.x); x->oy = vf4_set1(o.y); x->oz = vf4_set1(o.z);
	x->ix = vf4_set1(inv.x); x->iy = vf4_set1(inv.y); x->iz = vf4_set1(inv.z);
	x->qx = vf4_set1(o.x * inv.x); x->qy = vf4_set1(o.y * inv.y); x->qz = vf4_set1(o.z * inv.z);
	x->dx = vf4_set1(d.x); x->dy = vf4_set1(d.y); x->dz = vf4_set1(d.z);
	x->oct = neg[0] | neg[1] << 1 | neg[2] << 2;
	for (int k = 0; k < 3; k++) {
		x->near[k] = QROW_LO(k) + BVH_WIDTH * (uint32_t)neg[k];
		x->far[k] = QROW_LO(k) + BVH_WIDTH - BVH_WIDTH * (uint32_t)neg[k];
		x->nearf[k] = 2u * BVH_WIDTH * (uint32_t)k + BVH_WIDTH * (uint32_t)neg[k];
		x->farf[k] = 2u * BVH_WIDTH * (uint32_t)k + BVH_WIDTH - BVH_WIDTH * (uint32_t)neg[k];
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

/* ---- decode --------------------------------------------------------------- */

/* Planes of the children on one axis: origin + q * scale (bvh_qplane),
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

/* The child slots of n that are empty (BVH_EMPTY), as a lane mask. */
static inline vm4 child_empty(const struct bvh_qnode *n)
{
	return vi4_eq(vi4_loadu((const int32_t *)(const void *)n->child), vi4_set1(-1));   /* BVH_EMPTY as int32 */
}

/* Lanes of n that hold a child. */
static inline int child_mask(const struct bvh_qnode *n) { return vm4_movemask(vm4_not(child_empty(n))); }

/* Slots of n whose child is a leaf (BVH_LEAF is the top bit; BVH_EMPTY has
 * it too, and a caller masks it off with the boxes hit). */
static inline int child_leaves(const struct bvh_qnode *n)
{
	int m = 0;
	for (int c = 0; c < BVH_WIDTH; c++)
		m |= (int)(n->child[c] >> 31) << c;
	return m;
}

/* An empty child slot gets the inverted infinite box (lo +inf, hi -inf),
 * which the any-hit packets rely on instead of a slot mask (accel_anyhit.c). */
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

/* Nodes [0, n) of acc decoded (planes_all) into out, PLANES6_FLOATS each:
 * the build's decoded top (acc.qplanes). */
static inline void accel_planes_decode(const struct accel *acc, float *out, uint32_t n)
{
	for (uint32_t i = 0; i < n; i++)
		planes_all(&acc->qnodes[i], (struct planes6 *)(void *)(out + PLANES6_FLOATS * (size_t)i));
}

/* The planes of inner node ref: the build's decoded copy for the top of the
 * tree (acc.qplanes, filled by planes_all), else decoded into *tmp. */
static inline const struct planes6 *node_planes(const struct accel *acc, uint32_t ref, struct planes6 *tmp)
{
	if (ref < acc->nqplanes)
		return (const struct planes6 *)(const void *)(acc->qplanes + PLANES6_FLOATS * (size_t)ref);
	planes_all(&acc->qnodes[ref], tmp);
	return tmp;
}

/* ---- child order ------------------------------------------------------------ */

/* n->order[oct], for a ray octant oct (bit k: 1/d negative on axis k), lists
 * the slots nearest first, 2 bits each: node_order_slot(ord, i) is the i-th
 * (i < BVH_WIDTH). Empty slots come last. */
static inline unsigned node_order(const struct bvh_qnode *n, int oct) { return n->order[oct]; }
static inline int node_order_slot(unsigned ord, int i) { return (int)((ord >> (2 * i)) & 3u); }

/* ---- lane masks ------------------------------------------------------------- */

/* Lowest set bit of an 8-bit lane mask m != 0 (lowest_w16: of a 16-bit one);
 * by table, as popcount_w8 / _w16 below (called once per packet stack pop). */
static const int8_t lowest_tab[16] = { 3, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0 };
static inline int lowest_w8(int m) { return m & 15 ? lowest_tab[m & 15] : 4 + lowest_tab[(m >> 4) & 15]; }
static inline int lowest_w16(int m) { return m & 255 ? lowest_w8(m) : 8 + lowest_w8(m >> 8); }
static const int8_t popcount_tab[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };
static inline int popcount_w8(int m) { return popcount_tab[m & 15] + popcount_tab[(m >> 4) & 15]; }
static inline int popcount_w16(int m) { return popcount_w8(m) + popcount_w8(m >> 8); }

#endif
