/* bvh.c - binned SAH build (Wald 2007), collapse to 4-wide, quantization. */
#include "bvh.h"
#include "../simd/simd.h"
#include <string.h>

float bvh_pad(const struct scene *s)
{
	/* 2^-16 of the largest coordinate magnitude: well above the few-ulp
	 * errors of the slab test and of Möller-Trumbore on non-grazing rays,
	 * small enough not to cost culling. */
	float m = 0.0f;
	for (uint32_t i = 0; i < s->npos; i++) {
		v3 p = s->pos[i];
		float ax = fabsf(p.x), ay = fabsf(p.y), az = fabsf(p.z);
		/* fmaxf's rule, NaN ignored, without the libm call */
		m = ax > m ? ax : m;
		m = ay > m ? ay : m;
		m = az > m ? az : m;
	}
	if (!(m > 0.0f))
		m = 1.0f;
	return m * (1.0f / 65536.0f);
}

/* ---- binary build ---------------------------------------------------- */

/* A range of prim_index still to be split, with its box and centroid box
 * (found by the parent's partition pass, so each node costs two passes over
 * its triangles: binning and partition). */
struct range { uint32_t node, begin, end, cap, depth, buf; box3 bb, cb; };
/* [begin, end) holds the range's references; [end, cap) is free, for the
 * references that spatial splits below it add (shared out by the splits).
 * buf: which of the build's two copies of the references holds them. A
 * split reads its range from one copy and writes the sides to the other,
 * at the same places: ranges of one level are disjoint, so the two
 * copies serve every level, and the partition has no loop-carried load. */

/* A triangle box as two rows of 4 floats (lane 3 is 0), so that one vector
 * min and one max grow a bin by it. The build keeps them in prim_index
 * order (partition moves a box with its id), so both passes stream through
 * memory instead of gathering. */
struct tbox { _Alignas(16) float lo[4]; float hi[4]; };   /* 32 B; aligned for the f4 loads */
_Static_assert(sizeof(struct tbox) == 32 && _Alignof(struct tbox) == 16, "tbox: two aligned rows");

size_t bvh_build2_bytes(uint32_t n, uint32_t max_refs)
{
	size_t m = max_refs > n ? max_refs : n;
	return 2 * arena_need(m * sizeof(struct tbox), 16) +   /* reference boxes, two copies */
	       arena_need(m * sizeof(uint32_t), 64) +          /* prim_index */
	       arena_need(m * sizeof(uint32_t), 16) +          /* its second copy */
	       arena_need(4 * m * sizeof(uint32_t), 16) +      /* slots of binning */
	       (max_refs > n ? arena_need(m, 16) : 0) +        /* spatial splits' go */
	       arena_need(2 * m * sizeof(struct bvh_node2), 64) +
	       arena_need((BVH_DEPTH_MAX + 1) * sizeof(struct range), 16);
}

/* min/max without libm's NaN rules (build data has no NaN): inlined. */
static inline float mn(float a, float b) { return a < b ? a : b; }
static inline float mx(float a, float b) { return a > b ? a : b; }
static inline box3 bx_union(box3 a, const box3 *b)
{
	a.lo.x = mn(a.lo.x, b->lo.x); a.lo.y = mn(a.lo.y, b->lo.y); a.lo.z = mn(a.lo.z, b->lo.z);
	a.hi.x = mx(a.hi.x, b->hi.x); a.hi.y = mx(a.hi.y, b->hi.y); a.hi.z = mx(a.hi.z, b->hi.z);
	return a;
}

/* f4: 4 floats for the build's box rows. vf4_min/vf4_max are mn/mx lane by
 * lane (simd.h), and every other op is one IEEE operation per lane, so the
 * vector build computes the scalar expressions bit for bit. Except where
 * the vector unit flushes denormals (GLINT_SIMD_FTZ: armv7 NEON, whose VFP
 * keeps them): plain floats there, so the tree is the same for every scene
 * on every target. */
#if GLINT_SIMD_FTZ
typedef struct { float f[4]; } f4;
static inline f4 f4_ld(const float *p) { f4 r; memcpy(r.f, p, sizeof r.f); return r; }
static inline void f4_st(float *p, f4 a) { memcpy(p, a.f, sizeof a.f); }
static inline f4 f4_set(float x, float y, float z) { f4 r = { { x, y, z, 0.0f } }; return r; }
static inline f4 f4_mn(f4 a, f4 b) { for (int k = 0; k < 4; k++) a.f[k] = mn(a.f[k], b.f[k]); return a; }
static inline f4 f4_mx(f4 a, f4 b) { for (int k = 0; k < 4; k++) a.f[k] = mx(a.f[k], b.f[k]); return a; }
static inline f4 f4_sub(f4 a, f4 b) { for (int k = 0; k < 4; k++) a.f[k] = a.f[k] - b.f[k]; return a; }
static inline f4 f4_add(f4 a, f4 b) { for (int k = 0; k < 4; k++) a.f[k] = a.f[k] + b.f[k]; return a; }
static inline f4 f4_mul(f4 a, f4 b) { for (int k = 0; k < 4; k++) a.f[k] = a.f[k] * b.f[k]; return a; }
/* side ? a : b, side 0 or 1 */
static inline f4 f4_sel(uint32_t side, f4 a, f4 b) { return side ? a : b; }
static inline f4 f4_cen(f4 lo, f4 hi) { for (int k = 0; k < 4; k++) lo.f[k] = (lo.f[k] + hi.f[k]) * 0.5f; return lo; }
/* Bins of centroid c on the three axes, (int)((c - lo) * scale) clamped
 * to [0, BVH_BINS), as slots k * BVH_BINS + bin of the binset (q[3] = 0). */
static inline void f4_slots(f4 c, f4 lo, f4 sc, uint32_t q[4])
{
	for (int k = 0; k < 3; k++) {
		int b = (int)((c.f[k] - lo.f[k]) * sc.f[k]);
		q[k] = (uint32_t)(b < 0 ? 0 : b >= BVH_BINS ? BVH_BINS - 1 : b) + (uint32_t)(k * BVH_BINS);
	}
	q[3] = 0;
}
#else
typedef vf4 f4;
static inline f4 f4_ld(const float *p) { return vf4_load(p); }
static inline void f4_st(float *p, f4 a) { vf4_store(p, a); }
static inline f4 f4_set(float x, float y, float z) { return vf4_setr(x, y, z, 0.0f); }
static inline f4 f4_mn(f4 a, f4 b) { return vf4_min(a, b); }
static inline f4 f4_mx(f4 a, f4 b) { return vf4_max(a, b); }
static inline f4 f4_sub(f4 a, f4 b) { return vf4_sub(a, b); }
static inline f4 f4_add(f4 a, f4 b) { return vf4_add(a, b); }
static inline f4 f4_mul(f4 a, f4 b) { return vf4_mul(a, b); }
static inline f4 f4_sel(uint32_t side, f4 a, f4 b)
{
	return vf4_select(vi4_as_vm4(vi4_set1(-(int32_t)side)), a, b);
}
static inline f4 f4_cen(f4 lo, f4 hi) { return vf4_mul(vf4_add(lo, hi), vf4_set1(0.5f)); }
/* The same in every lane: truncation toward zero is the C cast (simd.h). */
static inline void f4_slots(f4 c, f4 lo, f4 sc, uint32_t q[4])
{
	vi4 b = vi4_from_vf4_trunc(vf4_mul(vf4_sub(c, lo), sc));
	b = vi4_min(vi4_max(b, vi4_zero()), vi4_set1(BVH_BINS - 1));
	vi4_store((int32_t *)(void *)q, vi4_add(b, vi4_setr(0, BVH_BINS, 2 * BVH_BINS, 0)));
}
#endif

static inline f4 f4_inf(void) { return f4_set(GL_INF, GL_INF, GL_INF); }
static inline f4 f4_ninf(void) { return f4_set(-GL_INF, -GL_INF, -GL_INF); }
static inline f4 f4_v3(v3 a) { return f4_set(a.x, a.y, a.z); }
static inline v3 v3_f4(f4 a)
{
	float t[4];
	f4_st(t, a);
	return v3_make(t[0], t[1], t[2]);
}
static inline box3 box3_f4(f4 lo, f4 hi)
{
	box3 b;
	b.lo = v3_f4(lo);
	b.hi = v3_f4(hi);
	return b;
}
/* box3_area of (lo, hi), the same expression */
static inline float area_f4(f4 lo, f4 hi)
{
	float d[4];
	f4_st(d, f4_sub(hi, lo));
	if (d[0] < 0.0f) return 0.0f;
	return 2.0f * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
}

/* Bounds of boxes tb[from..to) and of their centroids, folded in index
 * order, which is the order the partition below meets them: that keeps
 * even -0 and NaN (which make mn/mx depend on order) as they were. */
struct bounds { f4 bl, bh, cl, ch; };
static inline void bounds_fold(struct bounds *r, const struct tbox *t)
{
	f4 l = f4_ld(t->lo), h = f4_ld(t->hi), c = f4_cen(l, h);
	r->bl = f4_mn(r->bl, l); r->bh = f4_mx(r->bh, h);
	r->cl = f4_mn(r->cl, c); r->ch = f4_mx(r->ch, c);
}
static struct bounds bounds_of(const struct tbox *tb, uint32_t from, uint32_t to)
{
	struct bounds r = { f4_inf(), f4_ninf(), f4_inf(), f4_ninf() };
	for (uint32_t i = from; i < to; i++)
		bounds_fold(&r, &tb[i]);
	return r;
}

/* The bins of one pass. Each triangle grows one bin per axis; a second set
 * takes every other triangle of a long range, so that consecutive
 * triangles (often in the same bin) do not wait on each other's stores.
 * Merging the sets reorders mn/mx, exact unless a coordinate is -0 or NaN,
 * which the caller rules out first. */
#define BVH_SLOTS (3 * BVH_BINS)   /* slot k * BVH_BINS + j: bin j on axis k */
struct binset { struct { f4 lo, hi; } b[BVH_SLOTS]; uint32_t n[BVH_SLOTS]; };
static inline void binset_empty(struct binset *s, uint32_t q)
{
	s->b[q].lo = f4_inf();
	s->b[q].hi = f4_ninf();
	s->n[q] = 0;
}
static inline void binset_clear(struct binset *s)
{
	for (uint32_t q = 0; q < BVH_SLOTS; q++)
		binset_empty(s, q);
}
/* The bin is mn's and mx's second operand, which minps and maxps may read
 * from memory (a < b ? a : b is not symmetric, so the compiler may not swap
 * them): a load fewer per update. */
static inline void binset_grow(struct binset *s, uint32_t q, f4 l, f4 h)
{
	s->n[q]++;
	s->b[q].lo = f4_mn(l, s->b[q].lo);
	s->b[q].hi = f4_mx(h, s->b[q].hi);
}
/* Bins triangle t, and keeps its slots in q (16-byte aligned). */
static inline void binset_add(struct binset *s, const struct tbox *t, f4 vlo, f4 vsc, uint32_t q[4])
{
	f4 l = f4_ld(t->lo), h = f4_ld(t->hi);
	f4_slots(f4_cen(l, h), vlo, vsc, q);
	binset_grow(s, q[0], l, h);
	binset_grow(s, q[1], l, h);
	binset_grow(s, q[2], l, h);
}

/* The SIMD triangle tests of a leaf of n: the kernels test 4 triangles
 * at once, so the SAH prices a leaf of 1..4 alike (Wald, Benthin, Boulos
 * 2008, "Getting Rid of Packets", price their 4-wide leaves the same way):
 * leaves fill their lanes, and there are fewer of them and of nodes. */
static inline uint32_t simd_tests(uint32_t n) { return (n + 3) / 4; }

/* A range of 5 to 8 triangles (a fast leaf of two SIMD tests) is split where
 * its best split's children cost less than BVH_LEAF_SPLIT SIMD tests for a
 * ray that enters it (their areas times their tests, over its own area):
 * the single-ray kernel pays about that for one more node, and an 8-ray
 * packet, which tests a leaf's triangles one by one, saves more. Sponza-
 * interior, 512x512 (glint bench --modes packet, GLINT_TRAV_STATS): primary
 * packets' triangles per ray 2.61 -> 1.61 and their node tests 2.05 ->
 * 2.21, shadow packets 1.82 -> 1.66 and 1.26 -> 1.29, bounce packets 11.92
 * -> 10.58 and 6.29 -> 6.53; the fast layout 36.4 -> 37.7 B per triangle
 * (sponza), 31.1 -> 31.6 (the bunny). 1.0 split more (sponza 39.5 B per
 * triangle, the bunny 34.2: over half of Embree's 79.1 and 66.9), 0.6
 * almost nothing. */
#define BVH_LEAF_SPLIT 0.9f

/* ---- spatial splits ---------------------------------------------------- */

/* Stich, Friedrich, Dietrich 2009, "Spatial Splits in Bounding Volume
 * Hierarchies" (HPG'09): where the two sides of a node's best object split
 * overlap, a plane may also cut the triangles it crosses, each side keeping
 * a reference to the triangle whose box is clipped to that side. Long thin
 * triangles (a floor, a wall) then no longer stretch boxes that rays cross
 * for nothing. A node tries when its object split's sides overlap by more
 * than BVH_SPLIT_ALPHA of the root's area (the paper's criterion), it has
 * at least BVH_SPLIT_MIN references and its range has free slots (the
 * reference budget, shared out to the sides as they split). All of it is
 * scalar IEEE arithmetic in a fixed order, so the tree is the same on every
 * target.
 *
 * BVH_SPLIT_MIN: on sponza-interior (traversal counters, 512^2 rays, single
 * rays) trying at every node of 5 or more cut bounce node tests from 18.2
 * to 13.1 per ray and shadow from 12.9 to 8.8, with 17% more references and
 * 12x the build time; from 1024 up the same 13.0 and 8.6, 2x the build time,
 * and fewer triangle tests (17.4 against 18.7 per bounce ray): the budget
 * goes where the big triangles are. */
#define BVH_SPATIAL_BINS 16
#ifndef BVH_SPLIT_ALPHA
#define BVH_SPLIT_ALPHA 1e-5f
#endif
#ifndef BVH_SPLIT_MIN
#define BVH_SPLIT_MIN 1024
#endif

static inline void tbox_empty(struct tbox *b)
{
	for (int k = 0; k < 3; k++)
		b->lo[k] = GL_INF, b->hi[k] = -GL_INF;
	b->lo[3] = b->hi[3] = 0.0f;
}
static inline int tbox_is_empty(const struct tbox *b)
{
	return !(b->lo[0] <= b->hi[0] && b->lo[1] <= b->hi[1] && b->lo[2] <= b->hi[2]);
}
static inline void tbox_grow(struct tbox *b, const float p[3])
{
	for (int k = 0; k < 3; k++)
		b->lo[k] = mn(b->lo[k], p[k]), b->hi[k] = mx(b->hi[k], p[k]);
}
/* the bins' growth (binset_grow): one min and one max of the rows */
static inline void tbox_union(struct tbox *a, const struct tbox *b)
{
	f4_st(a->lo, f4_mn(f4_ld(a->lo), f4_ld(b->lo)));
	f4_st(a->hi, f4_mx(f4_ld(a->hi), f4_ld(b->hi)));
}
static inline float tbox_area(const struct tbox *b)
{
	if (tbox_is_empty(b))
		return 0.0f;
	float dx = b->hi[0] - b->lo[0], dy = b->hi[1] - b->lo[1], dz = b->hi[2] - b->lo[2];
	return 2.0f * (dx * dy + dy * dz + dz * dx);
}

/* The parts of reference (tri, b) on either side of the plane x_k = p: the
 * box of the triangle's points on that side, padded like every triangle
 * box, then clipped to b. A part comes out empty when nothing of the
 * triangle inside b lies on its side. */
static void split_ref(const struct scene *s, uint32_t tri, const struct tbox *b, int k, float p, float pad,
		      struct tbox *l, struct tbox *r)
{
	const uint32_t *t = s->tri + 3 * (size_t)tri;
	float v[3][3];
	for (int i = 0; i < 3; i++) {
		v3 q = s->pos[t[i]];
		v[i][0] = q.x, v[i][1] = q.y, v[i][2] = q.z;
	}
	struct tbox L, R;
	tbox_empty(&L);
	tbox_empty(&R);
	for (int i = 0; i < 3; i++) {
		const float *a = v[i], *c = v[i == 2 ? 0 : i + 1];
		if (a[k] <= p)
			tbox_grow(&L, a);
		if (a[k] >= p)
			tbox_grow(&R, a);
		if ((a[k] < p && c[k] > p) || (a[k] > p && c[k] < p)) {   /* the edge crosses */
			float u = (p - a[k]) / (c[k] - a[k]), q[3];
			for (int j = 0; j < 3; j++)
				q[j] = a[j] + (c[j] - a[j]) * u;
			q[k] = p;
			tbox_grow(&L, q);
			tbox_grow(&R, q);
		}
	}
	for (int j = 0; j < 3; j++) {
		l->lo[j] = mx(L.lo[j] - pad, b->lo[j]), l->hi[j] = mn(L.hi[j] + pad, b->hi[j]);
		r->lo[j] = mx(R.lo[j] - pad, b->lo[j]), r->hi[j] = mn(R.hi[j] + pad, b->hi[j]);
	}
	l->lo[3] = l->hi[3] = r->lo[3] = r->hi[3] = 0.0f;
}

/* Area of the overlap of the two sides of an object split. */
static float overlap_area(const struct bounds *sb)
{
	struct tbox o;
	f4_st(o.lo, f4_mx(sb->bl, sb->cl));
	f4_st(o.hi, f4_mn(sb->bh, sb->ch));
	return tbox_area(&o);
}

struct spatial { int axis; float plane, cost; };

/* Bin of a scaled coordinate f, clamped to [0, BVH_SPATIAL_BINS). */
static inline int spatial_bin(float f)
{
	return f < 0.0f ? 0 : f >= (float)BVH_SPATIAL_BINS ? BVH_SPATIAL_BINS - 1 : (int)f;
}

/* The cheapest spatial split of refs [begin, end) in box bb, by the SAH of
 * BVH_SPATIAL_BINS bins per axis over bb: each reference's box is cut at
 * the planes it spans, its pieces grow the bins they fall in, and it
 * enters the count of its first bin and leaves at its last (the paper's
 * chopped-reference binning). */
static struct spatial spatial_find(const struct tbox *tb, uint32_t begin, uint32_t end, box3 bb, float pad)
{
	struct spatial best = { -1, 0.0f, GL_INF };
	for (int k = 0; k < 3; k++) {
		float lo = v3_get(bb.lo, k), ext = v3_get(bb.hi, k) - lo;
		if (!(ext > 0.0f))
			continue;
		float w = ext / (float)BVH_SPATIAL_BINS, inv = (float)BVH_SPATIAL_BINS * (1.0f - 1e-6f) / ext;
		struct tbox bin[BVH_SPATIAL_BINS], acc, right[BVH_SPATIAL_BINS];
		uint32_t enter[BVH_SPATIAL_BINS] = { 0 }, leave[BVH_SPATIAL_BINS] = { 0 }, nright[BVH_SPATIAL_BINS];
		for (int j = 0; j < BVH_SPATIAL_BINS; j++)
			tbox_empty(&bin[j]);
		for (uint32_t i = begin; i < end; i++) {
			int j0 = spatial_bin((tb[i].lo[k] - lo) * inv), j1 = spatial_bin((tb[i].hi[k] - lo) * inv);
			/* a reference across planes: its box cut at them (the
			 * triangle is clipped exactly only at the plane chosen,
			 * spatial_partition; clipping it here too found the same
			 * trees on sponza at 3-5x the build time) */
			for (int j = j0; j <= j1; j++) {
				struct tbox c = tb[i];
				if (j > j0)
					c.lo[k] = mx(c.lo[k], lo + (float)j * w - pad);
				if (j < j1)
					c.hi[k] = mn(c.hi[k], lo + (float)(j + 1) * w + pad);
				tbox_union(&bin[j], &c);
			}
			enter[j0]++;
			leave[j1]++;
		}
		uint32_t c = 0;
		tbox_empty(&acc);
		for (int j = BVH_SPATIAL_BINS - 1; j > 0; j--) {
			tbox_union(&acc, &bin[j]);
			c += leave[j];
			right[j] = acc;
			nright[j] = c;
		}
		c = 0;
		tbox_empty(&acc);
		for (int j = 0; j < BVH_SPATIAL_BINS - 1; j++) {
			tbox_union(&acc, &bin[j]);
			c += enter[j];
			if (c == 0 || nright[j + 1] == 0)
				continue;
			float cost = tbox_area(&acc) * (float)simd_tests(c) +
				     tbox_area(&right[j + 1]) * (float)simd_tests(nright[j + 1]);
			if (cost < best.cost)
				best = (struct spatial){ k, lo + (float)(j + 1) * w, cost };
		}
	}
	return best;
}

/* Where each reference of a spatial split goes (its own scratch: a split
 * that does not fit falls back to the object split, which still needs the
 * bins of binning) */
enum { GO_LEFT, GO_RIGHT, GO_BOTH, GO_LEFT_PART, GO_RIGHT_PART };

/* Splits refs [begin, end) of tb, idx at x_k = p into [begin, *lend) and
 * [*rbegin, *rend) of the other copy dtb, didx, the free slots of [end,
 * cap) shared out in proportion to the sides' sizes. A reference the plane
 * crosses is split in two unless moving it whole to one side is estimated
 * cheaper (the paper's reference unsplitting, costs per reference).
 * Returns -1 (nothing written) when the split would leave a side empty or
 * does not fit. */
static int spatial_partition(const struct scene *s, const struct tbox *tb, const uint32_t *idx, uint8_t *go,
			     struct tbox *dtb, uint32_t *didx, uint32_t begin, uint32_t end, uint32_t cap,
			     int k, float p, float pad, uint32_t *lend, uint32_t *rbegin, uint32_t *rend)
{
	struct tbox bl, br, l, r;
	tbox_empty(&bl);
	tbox_empty(&br);
	uint32_t nl = 0, nr = 0;
	for (uint32_t i = begin; i < end; i++) {
		if (tb[i].hi[k] <= p) {
			go[i] = GO_LEFT, tbox_union(&bl, &tb[i]), nl++;
		} else if (tb[i].lo[k] >= p) {
			go[i] = GO_RIGHT, tbox_union(&br, &tb[i]), nr++;
		} else {
			split_ref(s, idx[i], &tb[i], k, p, pad, &l, &r);
			int le = tbox_is_empty(&l), re = tbox_is_empty(&r);
			go[i] = le ? GO_RIGHT_PART : re ? GO_LEFT_PART : GO_BOTH;
			if (!le)
				tbox_union(&bl, &l), nl++;
			if (!re)
				tbox_union(&br, &r), nr++;
		}
	}
	float al = tbox_area(&bl), ar = tbox_area(&br), both = al * (float)nl + ar * (float)nr;
	uint32_t ml = 0, mr = 0;
	for (uint32_t i = begin; i < end; i++) {
		if (go[i] == GO_BOTH) {
			struct tbox ul = bl, ur = br;
			tbox_union(&ul, &tb[i]);
			tbox_union(&ur, &tb[i]);
			float to_left = tbox_area(&ul) * (float)nl + ar * (float)(nr - 1);
			float to_right = al * (float)(nl - 1) + tbox_area(&ur) * (float)nr;
			if (to_left < both && to_left <= to_right)
				go[i] = GO_LEFT;
			else if (to_right < both)
				go[i] = GO_RIGHT;
		}
		ml += go[i] != GO_RIGHT && go[i] != GO_RIGHT_PART;
		mr += go[i] != GO_LEFT && go[i] != GO_LEFT_PART;
	}
	if (ml == 0 || mr == 0 || ml + mr > cap - begin)
		return -1;
	uint32_t slack = cap - begin - ml - mr;
	uint32_t sl = (uint32_t)((uint64_t)slack * ml / (ml + mr));
	uint32_t li = begin, ri = begin + ml + sl;
	*lend = li + ml;
	*rbegin = ri;
	*rend = ri + mr;
	for (uint32_t i = begin; i < end; i++) {
		const struct tbox *b = &tb[i];
		uint32_t id = idx[i], g = go[i];
		if (g >= GO_BOTH)
			split_ref(s, id, b, k, p, pad, &l, &r);
		if (g == GO_LEFT || g == GO_BOTH || g == GO_LEFT_PART)
			dtb[li] = g == GO_LEFT ? *b : l, didx[li++] = id;
		if (g == GO_RIGHT || g == GO_BOTH || g == GO_RIGHT_PART)
			dtb[ri] = g == GO_RIGHT ? *b : r, didx[ri++] = id;
	}
	return 0;
}

/* The object split of refs [begin, end) of tb, idx: those whose slot (of
 * binning, at slots[4 * i]) is at most split to [begin, ...) of the other
 * copy dtb, didx, the others to [rbegin, ...), each side in the order met
 * (the bins counted the sides). Nothing read depends on what the loop
 * wrote, so there is no branch but the loop's and no chain of loads from
 * one reference to the next. Also the sides' centroid bounds (cl, ch of
 * l and r). */
static void part_object(const struct tbox *tb, const uint32_t *idx, const uint32_t *slots, struct tbox *dtb,
			uint32_t *didx, uint32_t begin, uint32_t end, uint32_t rbegin, uint32_t split,
			struct bounds *l, struct bounds *r)
{
	f4 inf = f4_inf(), ninf = f4_ninf();
	f4 lcl = inf, lch = ninf, rcl = inf, rch = ninf;
	uint32_t i = begin, j = rbegin;
	for (uint32_t t = begin; t < end; t++) {
		f4 lo = f4_ld(tb[t].lo), hi = f4_ld(tb[t].hi);
		uint32_t right = slots[4 * t] > split;
		uint32_t dst = right ? j : i;
		f4_st(dtb[dst].lo, lo);
		f4_st(dtb[dst].hi, hi);
		didx[dst] = idx[t];
		f4 c = f4_cen(lo, hi);
		lcl = f4_mn(lcl, f4_sel(right, inf, c));
		lch = f4_mx(lch, f4_sel(right, ninf, c));
		rcl = f4_mn(rcl, f4_sel(right, c, inf));
		rch = f4_mx(rch, f4_sel(right, c, ninf));
		i += 1u - right;
		j += right;
	}
	l->cl = lcl; l->ch = lch;
	r->cl = rcl; r->ch = rch;
}

/* After an object split of [begin, end) at mid: the left side's share of
 * the free slots [end, cap), in proportion to its size. The right side is
 * written that many slots past mid. */
static uint32_t slack_left(uint32_t begin, uint32_t mid, uint32_t end, uint32_t cap)
{
	return (uint32_t)((uint64_t)(cap - end) * (mid - begin) / (end - begin));
}

/* n references (boxes and ids) from place from of one copy to place to of
 * the other. */
static void refs_copy(struct tbox *dtb, uint32_t *didx, uint32_t to, const struct tbox *tb, const uint32_t *idx,
		      uint32_t from, uint32_t n)
{
	memcpy(dtb + to, tb + from, n * sizeof *tb);
	memcpy(didx + to, idx + from, n * sizeof *idx);
}

/* A leaf of range r. Its references go to copy 0, where the tree's
 * prim_index is gathered from: the same places there are free (r's
 * subtree owns [begin, cap) in both copies). */
static void leaf_of(struct bvh_node2 *nd, const struct range *r, uint32_t *const idx[2])
{
	nd->first = r->begin;
	nd->count = (uint16_t)(r->end - r->begin);
	nd->axis = 0;
	if (r->buf)
		memcpy(idx[0] + r->begin, idx[1] + r->begin, (r->end - r->begin) * sizeof *idx[0]);
}

int bvh_build2(struct bvh2 *b, const struct scene *s, uint32_t leaf_max, uint32_t max_refs, struct arena *a,
	       struct rt_err *e)
{
	uint32_t n = s->ntris;
	memset(b, 0, sizeof *b);
	if (n == 0)
		return 0;
	/* two copies of the references (struct range's buf); pk: the slots of
	 * each reference from binning, 4 words (the fourth 0) */
	uint32_t cap = max_refs > n ? max_refs : n;
	struct tbox *tbs[2];
	uint32_t *idxs[2];
	tbs[0] = arena_alloc(a, (size_t)cap * sizeof *tbs[0], 16);
	tbs[1] = arena_alloc(a, (size_t)cap * sizeof *tbs[1], 16);
	idxs[0] = arena_alloc(a, (size_t)cap * sizeof *idxs[0], 64);
	idxs[1] = arena_alloc(a, (size_t)cap * sizeof *idxs[1], 16);
	uint32_t *pk = arena_alloc(a, 4 * (size_t)cap * sizeof *pk, 16);
	uint8_t *go = cap > n ? arena_alloc(a, cap, 16) : NULL;
	struct bvh_node2 *nodes = arena_alloc(a, 2 * (size_t)cap * sizeof *nodes, 64);
	/* one entry per level: each split pushes one side and goes on with the other */
	struct range *stack = arena_alloc(a, (BVH_DEPTH_MAX + 1) * sizeof *stack, 16);
	if (!tbs[0] || !tbs[1] || !idxs[0] || !idxs[1] || !pk || (cap > n && !go) || !nodes || !stack)
		return rt_fail_rt(e, "BVH build: arena of %zu bytes is too small for %u triangles "
				  "(the build needs up to %zu bytes of scratch)",
				  a->size, n, bvh_build2_bytes(n, max_refs));
	struct tbox *tb = tbs[0];   /* the references' first places */
	uint32_t *idx = idxs[0];
	float pad = bvh_pad(s);
	f4 pv = f4_set(pad, pad, pad);
	struct bounds all = { f4_inf(), f4_ninf(), f4_inf(), f4_ninf() };
	f4 zero = f4_set(0.0f, 0.0f, 0.0f), fin = zero;   /* stays 0 while every box is finite */
	for (uint32_t k = 0; k < n; k++) {
		const uint32_t *t = s->tri + 3 * k;
		f4 p0 = f4_v3(s->pos[t[0]]), p1 = f4_v3(s->pos[t[1]]), p2 = f4_v3(s->pos[t[2]]);
		f4 lo = f4_mn(f4_mn(f4_mn(f4_inf(), p0), p1), p2);
		f4 hi = f4_mx(f4_mx(f4_mx(f4_ninf(), p0), p1), p2);
		lo = f4_sub(lo, pv);
		hi = f4_add(hi, pv);
		f4_st(tb[k].lo, lo);
		f4_st(tb[k].hi, hi);
		fin = f4_add(fin, f4_add(f4_mul(lo, zero), f4_mul(hi, zero)));
		idx[k] = k;
		bounds_fold(&all, &tb[k]);
	}
	/* v - pad and v + pad are never -0 when pad > 0, and never NaN when
	 * finite (x * 0 is 0 then, NaN for an infinity or NaN): then mn and
	 * mx may fold the bins' boxes in any order. */
	v3 fz = v3_f4(fin);
	int any_order = pad > 0.0f && fz.x == 0.0f && fz.y == 0.0f && fz.z == 0.0f;
	box3 ab = box3_f4(all.bl, all.bh);
	/* spatial splits keep the bins' any-order folding exact (their boxes
	 * are padded too) */
	int splits = cap > n && any_order;
	float split_area = BVH_SPLIT_ALPHA * box3_area(ab);

	/* kept empty between nodes (each node empties what it used) */
	struct binset bs[2];
	binset_clear(&bs[0]);
	binset_clear(&bs[1]);
	uint32_t nnodes = 1, nleaves = 0, depth = 0;
	int sp = 0;
	stack[sp++] = (struct range){ 0, 0, n, splits ? cap : n, 1, 0, ab, box3_f4(all.cl, all.ch) };
	while (sp > 0) {
		struct range r = stack[--sp];
		for (;;) {
			struct bvh_node2 *nd = &nodes[r.node];
			uint32_t cnt = r.end - r.begin;
			/* the range's copy, and the other one, which its sides go to */
			const struct tbox *rtb = tbs[r.buf];
			const uint32_t *ridx = idxs[r.buf];
			struct tbox *dtb = tbs[r.buf ^ 1];
			uint32_t *didx = idxs[r.buf ^ 1];
			box3 bb = r.bb, cb = r.cb;
			nd->box = bb;
			if (r.depth > depth)
				depth = r.depth;
			if (simd_tests(cnt) <= 1 && cnt <= leaf_max) {
				/* one SIMD test: the test below always takes these,
				 * unbinned (a split costs a node test more) */
				leaf_of(nd, &r, idxs);
				nleaves++;
				break;
			}

			/* SAH over BVH_BINS bins per axis, all three axes binned in
			 * one pass; costs in SIMD triangle tests (simd_tests). */
			float best = GL_INF;
			int best_axis = -1, best_split = 0;
			uint32_t best_left = 0;   /* triangles on its left */
			/* boxes of the best split's sides from the bins: left in bl,
			 * bh, right in cl, ch */
			struct bounds split_b = { f4_inf(), f4_ninf(), f4_inf(), f4_ninf() };
			float lo3[3], sc3[3];
			for (int k = 0; k < 3; k++) {
				float ext = v3_get(cb.hi, k) - v3_get(cb.lo, k);
				lo3[k] = v3_get(cb.lo, k);
				sc3[k] = ext > 0.0f ? (float)BVH_BINS * (1.0f - 1e-6f) / ext : 0.0f;
			}
			if (cnt > 1 && (sc3[0] > 0.0f || sc3[1] > 0.0f || sc3[2] > 0.0f)) {
				f4 vlo = f4_set(lo3[0], lo3[1], lo3[2]), vsc = f4_set(sc3[0], sc3[1], sc3[2]);
				int two = any_order && cnt >= 32;
				uint32_t i = r.begin;
				if (two) {
					for (; i + 1 < r.end; i += 2) {
						binset_add(&bs[0], &rtb[i], vlo, vsc, &pk[4 * i]);
						binset_add(&bs[1], &rtb[i + 1], vlo, vsc, &pk[4 * i + 4]);
					}
				}
				for (; i < r.end; i++)
					binset_add(&bs[0], &rtb[i], vlo, vsc, &pk[4 * i]);
				if (two) {
					for (uint32_t q = 0; q < BVH_SLOTS; q++) {
						bs[0].b[q].lo = f4_mn(bs[0].b[q].lo, bs[1].b[q].lo);
						bs[0].b[q].hi = f4_mx(bs[0].b[q].hi, bs[1].b[q].hi);
						bs[0].n[q] += bs[1].n[q];
					}
					binset_clear(&bs[1]);
				}
				for (int k = 0; k < 3; k++) {
					if (!(sc3[k] > 0.0f))
						continue;
					/* The bins to sweep: with any_order only the
					 * occupied ones. A plane between two occupied bins
					 * costs the same wherever it lies between them (an
					 * empty bin leaves the sums as they were), and the
					 * first of equal costs wins, so this finds the
					 * plane the sweep over all bins finds. */
					int occ[BVH_BINS], m = 0;
					for (int j = 0; j < BVH_BINS; j++) {
						occ[m] = j;
						m += !any_order || bs[0].n[k * BVH_BINS + j] != 0;
					}
					/* sweep from the right, then from the left */
					float ra[BVH_BINS];
					uint32_t rc[BVH_BINS];
					f4 rlo[BVH_BINS], rhi[BVH_BINS];
					f4 qlo = f4_inf(), qhi = f4_ninf();
					uint32_t c = 0;
					for (int t = m - 1; t > 0; t--) {
						int j = occ[t];
						qlo = f4_mn(qlo, bs[0].b[k * BVH_BINS + j].lo);
						qhi = f4_mx(qhi, bs[0].b[k * BVH_BINS + j].hi);
						c += bs[0].n[k * BVH_BINS + j];
						ra[t] = area_f4(qlo, qhi);
						rc[t] = c;
						rlo[t] = qlo;
						rhi[t] = qhi;
					}
					qlo = f4_inf();
					qhi = f4_ninf();
					c = 0;
					for (int t = 0; t < m - 1; t++) {
						int j = occ[t];
						qlo = f4_mn(qlo, bs[0].b[k * BVH_BINS + j].lo);
						qhi = f4_mx(qhi, bs[0].b[k * BVH_BINS + j].hi);
						c += bs[0].n[k * BVH_BINS + j];
						if (c == 0 || rc[t + 1] == 0)
							continue;
						float cost = area_f4(qlo, qhi) * (float)simd_tests(c) + ra[t + 1] * (float)simd_tests(rc[t + 1]);
						if (cost < best) {
							best = cost;
							best_axis = k;
							best_split = j;
							best_left = c;
							split_b.bl = qlo; split_b.bh = qhi;
							split_b.cl = rlo[t + 1]; split_b.ch = rhi[t + 1];
						}
					}
				}
				/* empty again for the next node: a short range empties
				 * the bins its triangles went to */
				if (cnt < BVH_BINS)
					for (i = r.begin; i < r.end; i++)
						for (int k = 0; k < 3; k++)
							binset_empty(&bs[0], pk[4 * i + (uint32_t)k]);
				else
					binset_clear(&bs[0]);
			}
			/* Leaves are tested 4 triangles at a time: costs count SIMD
			 * triangle tests (simd_tests), one node test costs one, and a
			 * range that fits a leaf is one unless its split's children
			 * cost under BVH_LEAF_SPLIT of a test. */
			struct spatial spl = { -1, 0.0f, GL_INF };
			if (r.cap > r.end && cnt >= BVH_SPLIT_MIN && r.depth < BVH_SAH_DEPTH &&
			    (best_axis < 0 || overlap_area(&split_b) > split_area)) {
				spl = spatial_find(rtb, r.begin, r.end, bb, pad);
				if (spl.cost < best)
					best = spl.cost;
				else
					spl.axis = -1;
			}
			float area = box3_area(bb);
			if (cnt <= leaf_max && ((best_axis < 0 && spl.axis < 0) || !(best < BVH_LEAF_SPLIT * area))) {
				leaf_of(nd, &r, idxs);
				nleaves++;
				break;
			}
			uint32_t lend, rbegin, rend;
			if (spl.axis >= 0 && !spatial_partition(s, rtb, ridx, go, dtb, didx, r.begin, r.end, r.cap, spl.axis,
							      spl.plane, pad, &lend, &rbegin, &rend)) {
				struct bounds lb = bounds_of(dtb, r.begin, lend), rb = bounds_of(dtb, rbegin, rend);
				nd->first = nnodes;
				nd->count = 0;
				nd->axis = (uint16_t)spl.axis;
				uint32_t left = nnodes;
				nnodes += 2;
				stack[sp++] = (struct range){ left + 1, rbegin, rend, r.cap, r.depth + 1, r.buf ^ 1,
							      box3_f4(rb.bl, rb.bh), box3_f4(rb.cl, rb.ch) };
				r = (struct range){ left, r.begin, lend, rbegin, r.depth + 1, r.buf ^ 1,
						    box3_f4(lb.bl, lb.bh), box3_f4(lb.cl, lb.ch) };
				continue;
			}
			int sah = best_axis >= 0 && r.depth < BVH_SAH_DEPTH;
			uint32_t mid = r.begin + (sah ? best_left : cnt / 2);
			uint32_t rb_begin = mid + (r.cap > r.end ? slack_left(r.begin, mid, r.end, r.cap) : 0);
			uint32_t rb_end = rb_begin + (r.end - mid);
			struct bounds lb, rb;
			if (sah) {
				part_object(rtb, ridx, pk + (uint32_t)best_axis, dtb, didx, r.begin, r.end, rb_begin,
					    (uint32_t)(best_axis * BVH_BINS + best_split), &lb, &rb);
				/* their boxes from the bins (exact by any_order) */
				lb.bl = split_b.bl; lb.bh = split_b.bh;
				rb.bl = split_b.cl; rb.bh = split_b.ch;
			} else {
				/* all centroids coincide, or the tree is already deep
				 * (a pathological scene): halve by index order, which
				 * bounds the depth at BVH_SAH_DEPTH + 32 */
				refs_copy(dtb, didx, r.begin, rtb, ridx, r.begin, mid - r.begin);
				refs_copy(dtb, didx, rb_begin, rtb, ridx, mid, r.end - mid);
			}
			if (!sah || !any_order) {
				/* halved, or -0 or NaN about: every box folded in order */
				lb = bounds_of(dtb, r.begin, mid);
				rb = bounds_of(dtb, rb_begin, rb_end);
			}
			nd->first = nnodes;
			nd->count = 0;
			nd->axis = (uint16_t)(best_axis < 0 ? 0 : best_axis);
			uint32_t left = nnodes;
			nnodes += 2;
			if (sp > BVH_DEPTH_MAX)   /* cannot happen: depth is capped above */
				return rt_fail_rt(e, "BVH build: tree deeper than %d levels", BVH_DEPTH_MAX) - 1;
			stack[sp++] = (struct range){ left + 1, rb_begin, rb_end, r.cap, r.depth + 1, r.buf ^ 1,
						      box3_f4(rb.bl, rb.bh), box3_f4(rb.cl, rb.ch) };
			r = (struct range){ left, r.begin, mid, rb_begin, r.depth + 1, r.buf ^ 1, box3_f4(lb.bl, lb.bh),
					    box3_f4(lb.cl, lb.ch) };
		}
	}
	/* the leaves' references, gaps of unused slots closed */
	uint32_t nrefs = 0;
	for (uint32_t i = 0; i < nnodes; i++) {
		struct bvh_node2 *nd = &nodes[i];
		if (!nd->count)
			continue;
		memcpy(pk + nrefs, idx + nd->first, nd->count * sizeof *idx);
		nd->first = nrefs;
		nrefs += nd->count;
	}
	memcpy(idx, pk, nrefs * sizeof *idx);
	b->nodes = nodes;
	b->nnodes = nnodes;
	b->nrefs = nrefs;
	b->prim_index = idx;
	b->nleaves = nleaves;
	b->depth = depth;
	return 0;
}

/* ---- collapse to 4-wide ---------------------------------------------- */

/* The children a BVH_WIDTH-wide node adopts for binary inner node b: start with b's
 * two children and keep opening the inner child of largest surface area
 * (its children tend to be the ones a ray would visit next) until there are
 * BVH_WIDTH or only leaves remain. Returns the count. */
static int gather(const struct bvh2 *b, uint32_t node, uint32_t out[BVH_WIDTH])
{
	const struct bvh_node2 *nd = &b->nodes[node];
	if (nd->count) {            /* a leaf root */
		out[0] = node;
		return 1;
	}
	int n = 2;
	out[0] = nd->first;
	out[1] = nd->first + 1;
	while (n < BVH_WIDTH) {
		int best = -1;
		float ba = -1.0f;
		for (int i = 0; i < n; i++) {
			const struct bvh_node2 *c = &b->nodes[out[i]];
			float a = box3_area(c->box);
			if (!c->count && a > ba) {
				ba = a;
				best = i;
			}
		}
		if (best < 0)
			break;
		uint32_t f = b->nodes[out[best]].first;
		out[best] = f;
		out[n++] = f + 1;
	}
	return n;
}

uint32_t bvh_collapse_count(const struct bvh2 *b)
{
	if (!b->nnodes)
		return 0;
	uint32_t stack[3 * BVH_DEPTH_MAX + 4], nq = 0;
	int sp = 0;
	stack[sp++] = 0;
	while (sp > 0) {
		uint32_t node = stack[--sp], ch[BVH_WIDTH];
		nq++;
		int n = gather(b, node, ch);
		for (int i = 0; i < n; i++)
			if (!b->nodes[ch[i]].count)
				stack[sp++] = ch[i];
	}
	return nq;
}

size_t bvh_collapse_scratch_bytes(uint32_t ntris, uint32_t npos)
{
	return arena_need(bvh_qnodes_max(ntris) * sizeof(uint32_t), 16) +
	       arena_need(npos * sizeof(uint32_t), 16) + arena_need(npos, 16);   /* struct vtable */
}

box3 bvh_qdecode(const struct bvh_qnode *n, int c)
{
	float sx = bvh_qscale(n->exp[0]), sy = bvh_qscale(n->exp[1]), sz = bvh_qscale(n->exp[2]);
	box3 b;
	b.lo = v3_make(bvh_qplane(n->origin[0], sx, n->lo_x[c]), bvh_qplane(n->origin[1], sy, n->lo_y[c]),
		       bvh_qplane(n->origin[2], sz, n->lo_z[c]));
	b.hi = v3_make(bvh_qplane(n->origin[0], sx, n->hi_x[c]), bvh_qplane(n->origin[1], sy, n->hi_y[c]),
		       bvh_qplane(n->origin[2], sz, n->hi_z[c]));
	return b;
}

/* Smallest exponent (kept in the normal range, so that armv7 NEON, which
 * flushes denormals, decodes the same) whose 255 steps from lo reach hi. */
static int8_t qexp(float lo, float hi)
{
	float ext = hi - lo;
	int e = -100;
	if (ext > 0.0f && ext < GL_INF) {
		e = ilogbf(ext) - 8;
		if (e < -100)
			e = -100;
	} else if (!(ext <= 0.0f)) {
		e = 127;               /* infinite or NaN extent: nothing finer helps */
	}
	while (e < 127 && bvh_qplane(lo, bvh_qscale((int8_t)e), 255) < hi)
		e++;
	return (int8_t)e;
}

/* Lower plane: the largest q whose decoded plane is <= v (rounded down). */
static uint8_t qlo(float origin, float scale, float v)
{
	float f = floorf((v - origin) / scale);
	int q = !(f >= 0.0f) ? 0 : f > 255.0f ? 255 : (int)f;   /* NaN -> 0 */
	while (q > 0 && bvh_qplane(origin, scale, (uint8_t)q) > v)
		q--;
	return (uint8_t)q;
}

/* Upper plane: the smallest q whose decoded plane is >= v (rounded up). */
static uint8_t qhi(float origin, float scale, float v)
{
	float f = ceilf((v - origin) / scale);
	int q = f < 0.0f ? 0 : !(f <= 255.0f) ? 255 : (int)f;   /* NaN -> 255 */
	while (q < 255 && bvh_qplane(origin, scale, (uint8_t)q) < v)
		q++;
	return (uint8_t)q;
}

static void quantize(struct bvh_qnode *q, const box3 *cb, int n)
{
	box3 nb = box3_empty();
	for (int i = 0; i < n; i++)
		nb = bx_union(nb, &cb[i]);
	q->origin[0] = nb.lo.x; q->origin[1] = nb.lo.y; q->origin[2] = nb.lo.z;
	q->exp[0] = qexp(nb.lo.x, nb.hi.x);
	q->exp[1] = qexp(nb.lo.y, nb.hi.y);
	q->exp[2] = qexp(nb.lo.z, nb.hi.z);
	float sx = bvh_qscale(q->exp[0]), sy = bvh_qscale(q->exp[1]), sz = bvh_qscale(q->exp[2]);
	for (int i = 0; i < BVH_WIDTH; i++) {
		if (i >= n) {   /* empty: an inverted box, and never looked at (child ref) */
			q->lo_x[i] = q->lo_y[i] = q->lo_z[i] = 255;
			q->hi_x[i] = q->hi_y[i] = q->hi_z[i] = 0;
			continue;
		}
		q->lo_x[i] = qlo(nb.lo.x, sx, cb[i].lo.x); q->hi_x[i] = qhi(nb.lo.x, sx, cb[i].hi.x);
		q->lo_y[i] = qlo(nb.lo.y, sy, cb[i].lo.y); q->hi_y[i] = qhi(nb.lo.y, sy, cb[i].hi.y);
		q->lo_z[i] = qlo(nb.lo.z, sz, cb[i].lo.z); q->hi_z[i] = qhi(nb.lo.z, sz, cb[i].hi.z);
	}
	/* per octant, children by their centre along the octant's diagonal */
	v3 centre[BVH_WIDTH];
	for (int i = 0; i < BVH_WIDTH; i++)
		centre[i] = i < n ? box3_centre(cb[i]) : v3_make(0.0f, 0.0f, 0.0f);
	static const float sign[2] = { 1.0f, -1.0f };
	for (int o = 0; o < 8; o++) {
		float key[BVH_WIDTH];
		v3 dir = v3_make(sign[o & 1], sign[o >> 1 & 1], sign[o >> 2 & 1]);
		for (int i = 0; i < BVH_WIDTH; i++) {
			float k = v3_dot(centre[i], dir);
			key[i] = i < n && k == k ? k : GL_INF;   /* empty or a NaN centre (infinite box) last */
		}
		/* each child's place: the children before it, ties by index (a
		 * stable sort, without the branches a sort takes on the keys,
		 * which mispredicted for a twelfth of sponza's build time) */
		uint32_t place[BVH_WIDTH] = { 0 };
		for (int i = 0; i < BVH_WIDTH; i++)
			for (int j = i + 1; j < BVH_WIDTH; j++) {
				uint32_t j_first = key[j] < key[i];
				place[i] += j_first;
				place[j] += 1u - j_first;
			}
		uint32_t ord = 0;
		for (uint32_t i = 0; i < BVH_WIDTH; i++)
			ord |= i << (2 * place[i]);
		q->order[o] = (uint8_t)ord;
	}
}

/* Where each scene vertex is in the leaf record being written: its table
 * index at[v], valid while leaf[v] is that record's number. A vertex is
 * then found in its leaf's table without a search, whose stop at the
 * vertex mispredicted about once per vertex (on sponza 200 thousand
 * times, 6% of the build's time). */
struct vtable { uint32_t *leaf; uint8_t *at; };

/* Writes the fast record of binary leaf bn at leaf (struct bvh_fleaf), the
 * serial-th record (serial > 0); returns its words. */
static uint32_t fleaf_write(const struct bvh2 *b, const struct bvh_node2 *bn, const struct scene *s, uint32_t *leaf,
			    uint32_t serial, struct vtable *vt)
{
	struct bvh_fleaf *h = (struct bvh_fleaf *)(void *)leaf;
	uint32_t c = bn->count, g = bvh_fleaf_groups(c), vid[3 * BVH_LEAF_MAX], nv = 0;
	uint8_t *idx = (uint8_t *)(h + 1);
	for (uint32_t j = 0; j < 4 * g; j++) {
		uint32_t jj = j < c ? j : j & ~3u;   /* unused lanes repeat the group's lane 0 */
		const uint32_t *t = s->tri + 3 * b->prim_index[bn->first + jj];
		for (int k = 0; k < 3; k++) {
			uint32_t x = t[k], seen = vt->leaf[x] == serial, at = vt->at[x];
			uint32_t v = seen ? at : nv;   /* new: the next index */
			vt->leaf[x] = serial;
			vt->at[x] = (uint8_t)v;
			vid[v] = x;
			nv += 1u - seen;
			idx[12 * (j / 4) + 4 * (uint32_t)k + j % 4] = (uint8_t)v;
		}
	}
	h->first = bn->first;
	h->count = (uint8_t)c;
	h->nverts = (uint8_t)nv;
	h->pad[0] = h->pad[1] = 0;
	float *v = (float *)(void *)(idx + 12 * g);
	for (uint32_t i = 0; i < nv; i++) {
		v3 p = s->pos[vid[i]];
		v[3 * i] = p.x; v[3 * i + 1] = p.y; v[3 * i + 2] = p.z;
	}
	v[3 * nv] = 0.0f;
	return bvh_fleaf_words(c, nv);
}

int bvh_collapse(const struct bvh2 *b, const struct scene *s, struct bvh_qnode *q,
		 uint32_t *leaf, size_t *leaf_words, struct arena *scratch, struct rt_err *e)
{
	*leaf_words = 0;
	uint32_t nq = bvh_collapse_count(b);
	if (!nq)
		return 0;
	uint32_t *src = arena_alloc(scratch, nq * sizeof *src, 16);
	struct vtable vt = { NULL, NULL };
	if (leaf) {
		vt.leaf = arena_alloc(scratch, s->npos * sizeof *vt.leaf, 16);
		vt.at = arena_alloc(scratch, s->npos, 16);
	}
	if (!src || (leaf && (!vt.leaf || !vt.at)))
		return rt_fail_rt(e, "BVH collapse: out of memory");
	if (leaf)
		memset(vt.leaf, 0, s->npos * sizeof *vt.leaf);   /* no record is number 0 */
	uint32_t serial = 0;
	/* breadth first: siblings' nodes are adjacent, and so are the leaf
	 * records of a node's leaf children */
	uint32_t next = 1;
	size_t words = 0;
	src[0] = 0;
	for (uint32_t i = 0; i < nq; i++) {
		uint32_t ch[BVH_WIDTH];
		int n = gather(b, src[i], ch);
		box3 cb[BVH_WIDTH];
		struct bvh_qnode *qn = &q[i];
		memset(qn, 0, sizeof *qn);
		qn->meta = 0;
		for (int c = 0; c < BVH_WIDTH; c++) {
			if (c >= n) {
				qn->child[c] = BVH_EMPTY;
				continue;
			}
			const struct bvh_node2 *bn = &b->nodes[ch[c]];
			cb[c] = bn->box;
			if (bn->count && leaf) {
				qn->child[c] = BVH_LEAF | (uint32_t)words;
				words += fleaf_write(b, bn, s, leaf + words, ++serial, &vt);
			} else if (bn->count) {
				qn->child[c] = BVH_LEAF | bn->first;
				qn->meta |= (uint8_t)((bn->count - 1u) << (2 * c));
			} else {
				qn->child[c] = next;
				src[next++] = ch[c];
			}
		}
		quantize(qn, cb, n);
	}
	*leaf_words = words;
	return 0;
}
