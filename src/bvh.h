/* bvh.h - building the bounding volume hierarchy over the scene's triangles.
 *
 * Two stages, both arena-only (no malloc):
 *
 *  1. bvh_build2: a binary tree by binned SAH (Wald 2007, "On fast
 *     Construction of SAH-based Bounding Volume Hierarchies", IEEE RT'07):
 *     12 bins over the centroid bounds per axis, split at the cheapest plane,
 *     leaves of at most 8 (fast) or 4 (compact) triangles. Built into
 *     caller scratch. Given a reference budget (max_refs > ntris: accel's
 *     high quality) large nodes also price spatial splits (Stich, Friedrich,
 *     Dietrich 2009), which cut the triangles a plane crosses so that each
 *     side keeps a reference with a clipped box: a triangle may then be in
 *     several leaves, each box covering its part (on sponza 12% more
 *     references, 28% fewer node tests per bounce ray, twice the build time;
 *     on the bunny, whose triangles are all small, 1% and nothing).
 *
 *  2. bvh_collapse: the binary tree folded into 4-wide nodes (each node adopts
 *     the children of its largest inner children until it has 4), whose child
 *     boxes are quantized to 8 bits per plane relative to the node (struct
 *     bvh_qnode, one 64-byte cache line; the idea of quantized wide nodes is
 *     from Ylitie, Karras, Laine 2017, "Efficient Incoherent Ray Traversal on
 *     GPUs Through Compressed Wide BVHs"). Lower planes are rounded down and
 *     upper planes up, and every plane is then checked against bvh_qdecode,
 *     the very arithmetic the traversal uses, so a decoded box always contains
 *     the exact one.
 *
 * Every triangle box is padded by bvh_pad (a few dozen ulps of the scene's
 * largest coordinate) so that rounding in the slab test or in Möller-Trumbore
 * cannot put a reported hit outside the boxes above it, and so that a ray
 * lying exactly in a box face plane (0 * inf in the slab test) is always at
 * least the padding away from the geometry in that box. The guarantee holds
 * for ray origins within about a hundred scene radii: from farther away
 * Möller-Trumbore's own rounding (relative to |o - v0|) outgrows the padding,
 * and brute force and the kernels may then disagree on near-grazing hits
 * (the bunny from 1000 radii: 5 rays in 20000, the binary reference tree
 * with exact boxes alike; scaling the slab exits as Ize 2013 does changed
 * nothing there and cost 4-14% of speed).
 *
 * Leaf references (struct bvh_qnode.child with BVH_LEAF set), by layout:
 *   compact  BVH_COMPACT: the low bits give the first entry of the leaf in
 *            the leaf-ordered triangle list (accel.prim_index), meta the
 *            count (1..4); the triangles are read through prim_index from
 *            the scene's indexed mesh and gathered per visit.
 *   fast     BVH_FAST: the low bits give the word offset of the leaf's
 *            record (struct bvh_fleaf) in the leaf array: up to 8 triangles
 *            (two groups of 4 for the SIMD lanes) over a leaf-local table of
 *            their distinct vertices, stored once each. A leaf of c
 *            triangles takes 12 B per distinct vertex + 12 B per group + 12
 *            B: leaves of ~6 triangles share ~8 vertices, so the fast layout
 *            is ~29 B/triangle with its nodes and ids, where 9 precomputed
 *            floats per triangle (v0, e1, e2) alone would be 36. The
 *            traversal computes e1 = v1 - v0, e2 = v2 - v0 from the table,
 *            geom_tri's own subtractions, so hits stay bit-identical to
 *            brute force; the table keeps a leaf in one or two cache lines,
 *            which the measurements showed matters more than the
 *            subtractions saved. */
#ifndef GLINT_BVH_H
#define GLINT_BVH_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include "vec.h"
#include "err.h"
#include "arena.h"
#include "scene.h"

#define BVH_LEAF_MAX 8      /* fast leaves; compact and ref leaves stop at BVH_LEAF_MAX4 */
#define BVH_LEAF_MAX4 4     /* meta's 2 bits per child */
#define BVH_BINS 12
#define BVH_SAH_DEPTH 64   /* below this depth splits halve the range: depth <= 96 */
#define BVH_DEPTH_MAX 97

/* Binary node, the build layout and the reference traversal's. */
struct bvh_node2 {
	box3 box;              /* 24 B: padded bounds */
	uint32_t first;        /*  4 B: leaf: first prim_index entry; inner: left child (right = first+1) */
	uint16_t count;        /*  2 B: triangles in a leaf, 0 for an inner node */
	uint16_t axis;         /*  2 B: split axis (near child first by the ray's sign on it) */
};
_Static_assert(sizeof(struct bvh_node2) == 32, "bvh_node2 is 32 bytes");

#define BVH_LEAF  0x80000000u  /* child ref: a leaf; low bits by layout (above) */
#define BVH_EMPTY 0xFFFFFFFFu  /* child ref: no child */

/* Children per node of the collapsed tree: the kernels' loops over a node's
 * children run to it (accel_node.h says what else a wider node needs). */
#define BVH_WIDTH 4

/* BVH_WIDTH-wide quantized node: one cache line. Child c's box on axis k decodes as
 * origin[k] + q * 2^exp[k] for q = lo/hi planes (bvh_qdecode). */
struct bvh_qnode {
	float origin[3];       /* 12 B: lower corner of the node box */
	int8_t exp[3];         /*  3 B: per-axis power-of-two plane scale */
	uint8_t meta;          /*  1 B: 2 bits per child: leaf triangle count - 1 */
	uint8_t lo_x[BVH_WIDTH], hi_x[BVH_WIDTH], lo_y[BVH_WIDTH], hi_y[BVH_WIDTH], lo_z[BVH_WIDTH],
		hi_z[BVH_WIDTH]; /* 24 B: planes */
	uint32_t child[BVH_WIDTH]; /* 16 B: node index, BVH_LEAF|first, or BVH_EMPTY */
	uint8_t order[8];      /*  8 B: per ray octant (bit k = d[k] < 0), 4 child slots
	                        *       2 bits each, nearest first; empty children last */
};
_Static_assert(sizeof(struct bvh_qnode) == 64, "bvh_qnode is one 64-byte cache line");

/* Fast leaf record, 4-byte aligned, at a word offset of the leaf array:
 *   struct bvh_fleaf   8 B
 *   uint8_t idx[g][3][4]   12 B per group g of 4 triangles: table index of
 *                          v0, v1, v2 of the group's 4 lanes (lanes past
 *                          count repeat lane 0 and are masked off)
 *   float v[nverts][3]     12 B per distinct vertex
 *   float zero             4 B: a 16-byte load of the last vertex reads a
 *                          0 (never a denormal from the next header) */
struct bvh_fleaf {
	uint32_t first;        /* 4 B: first prim_index entry (triangle ids) */
	uint8_t count;         /* 1 B: triangles, 1..BVH_LEAF_MAX */
	uint8_t nverts;        /* 1 B: distinct vertices, 3..3*count */
	uint8_t pad[2];        /* 2 B */
};
_Static_assert(sizeof(struct bvh_fleaf) == 8, "bvh_fleaf is 8 bytes");

static inline uint32_t bvh_fleaf_groups(uint32_t count) { return (count + 3) / 4; }
static inline uint32_t bvh_fleaf_words(uint32_t count, uint32_t nverts)
{
	return 2 + 3 * bvh_fleaf_groups(count) + 3 * nverts + 1;
}
/* Upper bound of the leaf array for n triangles (3 vertices each, one leaf
 * each at worst) */
static inline size_t bvh_fleaf_words_max(uint32_t n) { return (size_t)n * (2 + 3 + 9 + 1) + 4; }
static inline const uint8_t *bvh_fleaf_idx(const struct bvh_fleaf *l) { return (const uint8_t *)(l + 1); }
static inline const float *bvh_fleaf_verts(const struct bvh_fleaf *l)
{
	return (const float *)(const void *)((const uint8_t *)(l + 1) + 12 * bvh_fleaf_groups(l->count));
}

/* Triangles per compact leaf child c of a node. */
static inline uint32_t bvh_qcount(const struct bvh_qnode *n, int c) { return ((n->meta >> (2 * c)) & 3u) + 1u; }

/* The decode the traversal uses: one exact product, one rounding add. */
static inline float bvh_qplane(float origin, float scale, uint8_t q) { return origin + (float)q * scale; }
/* 2^e built from its bits (e is kept in [-100, 127], the normal range). */
static inline float bvh_qscale(int8_t e)
{
	uint32_t b = (uint32_t)(e + 127) << 23;
	float f;
	memcpy(&f, &b, sizeof f);
	return f;
}
/* Decoded (conservative) box of child c. */
box3 bvh_qdecode(const struct bvh_qnode *n, int c);

/* Padding added to every triangle box. */
float bvh_pad(const struct scene *s);

/* The binary tree. nodes[0] is the root (absent when ntris == 0). */
struct bvh2 {
	struct bvh_node2 *nodes;
	uint32_t nnodes;
	uint32_t *prim_index;  /* leaf order -> triangle id, nrefs entries */
	uint32_t nrefs;        /* leaf references: ntris, more where spatial splits cut triangles */
	uint32_t nleaves;
	uint32_t depth;        /* longest root-to-leaf path, in nodes */
};

/* Spatial splits' reference budget: BVH_SPLIT_SHARE more references per 100
 * triangles at most (0: none, the plain binned SAH tree). */
#ifndef BVH_SPLIT_SHARE
#define BVH_SPLIT_SHARE 25
#endif
static inline uint32_t bvh_split_refs(uint32_t ntris)
{
	return ntris + (uint32_t)((uint64_t)ntris * BVH_SPLIT_SHARE / 100);
}

/* Upper bound of the scratch bvh_build2 takes (all of it from a). */
size_t bvh_build2_bytes(uint32_t ntris, uint32_t max_refs);
/* Builds into a, leaves of at most leaf_max (<= BVH_LEAF_MAX) triangles and
 * at most max_refs leaf references in all (spatial splits while references
 * are left; max_refs <= ntris: none, each triangle in one leaf); all of it is
 * the caller's to release (arena_reset). Returns 0, -1 when a is too small,
 * -2 on any other failure (in e). */
int bvh_build2(struct bvh2 *b, const struct scene *s, uint32_t leaf_max, uint32_t max_refs, struct arena *a,
	       struct rt_err *e);

/* Number of 4-wide nodes bvh_collapse makes from b (1 when b has only a leaf root). */
uint32_t bvh_collapse_count(const struct bvh2 *b);
/* Upper bound of qnodes for n triangles. A node with fewer than 4 children
 * has only leaves below it (gather stops early only then), so with U nodes
 * of 4 children, at least one inner, and B all-leaf nodes of >= 2 children
 * over L <= n leaves: 4U + 2B <= U + B - 1 + L and B <= L/2, hence
 * U + B <= (2L - 1)/3. */
static inline uint32_t bvh_qnodes_max(uint32_t ntris) { return ntris > 1 ? (2 * ntris) / 3 + 1 : 1; }
/* Upper bound of the scratch bvh_collapse takes beside its output, for
 * ntris references over npos vertices. */
size_t bvh_collapse_scratch_bytes(uint32_t ntris, uint32_t npos);
/* Fills q[0..bvh_collapse_count(b)) (q[0] is the root). leaf (or NULL for the
 * compact layout) receives the fast leaf records, at most
 * bvh_fleaf_words_max(ntris) words; *leaf_words is set to the words used. */
int bvh_collapse(const struct bvh2 *b, const struct scene *s, struct bvh_qnode *q,
		 uint32_t *leaf, size_t *leaf_words, struct arena *scratch, struct rt_err *e);

#endif
