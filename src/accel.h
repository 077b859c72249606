/* accel.h - ray queries against the scene: closest hit and any hit.
 *
 *   size_t need = accel_bytes(&counts, q) + accel_scratch_bytes(&counts, q);  // memory plan
 *   accel_build(&acc, &scene, &arena, &err);   // BVH; scratch is released before it returns
 *   if (accel_intersect(&acc, &ray, &hit)) ... // nearest hit with tmin <= t <= tmax
 *   if (accel_occluded(&acc, &ray)) ...        // any hit with tmin <= t <= tmax
 *   struct accel_ws *ws = accel_ws_init(mem);  // per thread: accel_ws_bytes() from the arena
 *   accel_intersect_stream(&acc, ws, rays, hits, n);   // a batch, any order inside
 *
 * The stream entry points take a batch of rays, may trace them in any order
 * (packets for camera rays, the rest together in blocks) and return
 * results in input order. Integrators call these; geom_brute_* is the
 * reference.
 *
 * Structure (bvh.h has the build): a binned-SAH binary tree is built in
 * scratch, collapsed to BVH_WIDTH (4) wide nodes with 8-bit quantized child
 * boxes (64 B). Leaves hold up to BVH_LEAF_MAX (8) triangles in the fast
 * layout and up to BVH_LEAF_MAX4 (4) in the compact one (below). Analytic
 * shapes (scene->shapes, a handful) are not in the tree: every query tests
 * them linearly after the triangles.
 *
 * Layouts (accel_build_layout; the CLI's --bvh fast|compact|ref):
 *   ACCEL_FAST     leaves of up to 8 triangles with a leaf-local table of
 *                  their distinct vertices (struct bvh_fleaf), tested 4 at a
 *                  time (8 with native 8-wide vectors). About 29 B/triangle: ~20 vertex table and lane
 *                  indices + 4 id + ~5 nodes.
 *   ACCEL_COMPACT  leaves are ranges of triangle ids; vertices come from the
 *                  scene's indexed mesh and are gathered into the same SoA
 *                  form per leaf visit. About 12 B/triangle (4 id + ~8 nodes).
 *   ACCEL_REF      the binary tree only (accel_build_ref), 32 B per node.
 * Quality (the CLI's --bvh-quality high|medium, Embree's names for its own
 * two builders of this kind): ACCEL_QUALITY_HIGH (the default) is the binned
 * SAH with spatial splits (bvh.h), ACCEL_QUALITY_MEDIUM the binned SAH
 * alone, about half the build time and up to 25% less memory where splits
 * would add references. ACCEL_REF is always unsplit: the tests' independent
 * reference.
 * accel_build uses ACCEL_FAST, high quality. accel_layout_bytes bounds a layout's BVH, accel_bytes any layout's (upper bounds:
 * the exact figure after the build is acc.bytes); scratch is returned before
 * accel_build* returns, and an arena too small fails with an "out of memory"
 * rt_fail_rt message, leaving the arena as it was.
 *
 * Files: accel.c is this header's face (every query; which kernel serves
 * it), accel_build.c the build and memory plan, accel_single.c,
 * accel_packet.c, accel_anyhit.c, accel_stream.c and accel_block.c the
 * kernels by ray form, accel_ref.c the reference; accel_node.h, accel_tri.h,
 * accel_leaf.h, accel_packet.h and accel_kern.h are their internal headers.
 *
 * Kernels (what `glint bench` compares; all give the same hits):
 *   accel_intersect / accel_occluded         one ray, 4 child boxes at once
 *   accel_intersect_packet / occluded_       up to 8 rays on the SIMD lanes (best
 *                                            for coherent rays: primary, shadow
 *                                            rays to one point; more rays go as
 *                                            runs of 8, and camera packets from
 *                                            one point as frustum groups of up
 *                                            to ACCEL_GROUP rays); drops to
 *                                            single-ray traversal when two or
 *                                            fewer lanes are left; any hit first
 *                                            tests the triangle that last
 *                                            occluded one of the workspace's packets
 *                                            (a shadow cache: 4 B of struct accel_ws)
 *   accel_*_stream                           ACCEL_MODE_AUTO: reorders a batch by
 *                                            direction octant and traces groups of
 *                                            3 to 8 coherent rays (camera rays from
 *                                            one point; rays from nearby points
 *                                            within ~4 degrees, such as shadow rays
 *                                            to one light) as packets, the rest by
 *                                            block traversal; accel_*_stream_mode
 *                                            forces ACCEL_MODE_SINGLE, ACCEL_MODE_PACKET
 *                                            (groups that are not coherent go singly)
 *                                            or ACCEL_MODE_BLOCK
 *   ACCEL_MODE_BLOCK                         block traversal (accel_block.c): up to
 *                                            ACCEL_STREAM_BLOCK (4096) rays of one
 *                                            octant go down the tree together, each
 *                                            node and leaf loaded and decoded once for
 *                                            all rays that reach it, which are then
 *                                            tested one by one (best for incoherent
 *                                            rays: diffuse bounces, scattered shadow
 *                                            rays); ~88 B per ray of the workspace;
 *                                            the rays of a stream go to it sorted by
 *                                            octant, ACCEL_STREAM_SORT (16384) at a
 *                                            time, so that a block's rays want the
 *                                            same child order (7 B per ray, also
 *                                            in the workspace)
 *   accel_ref_*                              the binary tree, scalar, pbrt style:
 *                                            the simple reference for tests (needs
 *                                            accel_build_ref, which keeps the tree)
 * Closest hit agrees with geom_brute_intersect: among equal t the lowest
 * triangle id wins, and a triangle wins over a shape at equal t. The kernels
 * repeat geom_tri's arithmetic, so hits are bit-identical to brute force
 * (armv7 NEON, which flushes denormals, to 1e-6), except for Möller-Trumbore
 * "ghost" hits of rays lying in a triangle's plane, whose t is noise.
 *
 * The fast layout also keeps the top quarter of its nodes (the first in
 * breadth-first order: the levels nearly every ray passes) decoded, as the
 * 6 x 4 float planes the 8-bit ones stand for, bit for bit: a packet's visit
 * to such a node starts with its box tests instead of waiting on the decode
 * (acc.qplanes, 24 B per node of the tree, inside the plan of accel_bytes).
 *
 * Numbers for reports: acc.nqnodes (4-wide nodes), acc.bytes (nodes + leaf
 * data + prim_index + decoded planes, the BVH's own memory, excluding the
 * scene's mesh), acc.nleaves, acc.depth.
 *
 * Build option: -DGLINT_WATERTIGHT=1 switches the triangle test of the 4-wide
 * traversal (not of the reference or brute force) to the watertight test of
 * Woop, Benthin, Wald 2013 (accel_tri_watertight, always compiled): single
 * rays and the block traversal test 4 or 8 triangles at once with its SIMD
 * form (accel_tri.h's tri_wt_w4 / tri_wt_w8, the scalar test's bits; the fast
 * layout's leaves hand it their vertices instead of edges), packets run as
 * single rays. It is not the default: it costs more than the 3 % the project
 * allowed for that. Instructions per ray against Möller-Trumbore (callgrind,
 * SIMD=avx2, glint bench, 1 thread), primary/bounce/shadow: teapot 64x64
 * packet 1.38/0.88/0.99, stream 1.28/1.08/1.06; bunny 128x128 packet
 * 0.91/0.69/0.84, stream 1.09/1.08/0.94 (packets run as single rays, which
 * costs the coherent primary rays; the incoherent ones are cheaper as single
 * rays than as Möller-Trumbore packets). In time (bunny 128x128, one core,
 * best of 3) it is 0.77-0.92x as fast in every test: its three divisions
 * per lane (t, u, v) against one cost more than they count. */
#ifndef GLINT_ACCEL_H
#define GLINT_ACCEL_H

#include "scene.h"
#include "geom.h"

struct bvh_node2;
struct bvh_qnode;

enum accel_layout { ACCEL_FAST, ACCEL_COMPACT, ACCEL_REF };
/* Build quality, after Embree's: high adds spatial splits to the binned SAH
 * (bvh.h), medium is the binned SAH alone (about half the build time). */
enum accel_quality { ACCEL_QUALITY_HIGH, ACCEL_QUALITY_MEDIUM };
enum accel_mode { ACCEL_MODE_AUTO, ACCEL_MODE_SINGLE, ACCEL_MODE_PACKET, ACCEL_MODE_BLOCK };

struct accel {
	const struct scene *scene;
	struct bvh_node2 *nodes;   /* binary BVH: kept only by accel_build_ref (else NULL) */
	uint32_t nnodes;
	uint32_t *prim_index;      /* leaf order -> triangle id */
	struct bvh_qnode *qnodes;  /* 4-wide quantized nodes, [0] = root (NULL for ACCEL_REF) */
	uint32_t nqnodes;
	uint32_t *leaf;            /* ACCEL_FAST leaf records (struct bvh_fleaf, bvh.h), else NULL */
	float *qplanes;            /* ACCEL_FAST: nodes [0, nqplanes) decoded, 24 floats each (below) */
	uint32_t nqplanes;
	int layout;                /* enum accel_layout */
	int quality;               /* enum accel_quality (ACCEL_REF: always medium) */
	uint32_t nleaves, depth;   /* leaves and depth of the binary tree */
	uint32_t nrefs;            /* leaf references: ntris plus the spatial splits' extra */
	size_t bytes;              /* BVH memory: nodes + leaf data + prim_index + qplanes */
	box3 bounds;               /* padded box of all triangles: rays missing it skip the tree */
};

/* The memory plan of a build of quality q (enum accel_quality) and layout
 * (enum accel_layout, or ACCEL_ANY_LAYOUT: the most of the three): the bytes
 * the BVH keeps, and the scratch the build takes above them (released
 * before it returns). accel_bytes and accel_scratch_bytes: any layout. */
#define ACCEL_ANY_LAYOUT (-1)
size_t accel_layout_bytes(const struct scene_counts *c, int layout, enum accel_quality q);
size_t accel_layout_scratch_bytes(const struct scene_counts *c, int layout, enum accel_quality q);
/* The build's own scratch alone (bvh_build2's, taken whole by every build
 * of that layout and quality; ACCEL_ANY_LAYOUT: the least of the three):
 * a floor of what a build takes, not a bound. */
size_t accel_layout_build_bytes(const struct scene_counts *c, int layout, enum accel_quality q);
size_t accel_bytes(const struct scene_counts *c, enum accel_quality q);
size_t accel_scratch_bytes(const struct scene_counts *c, enum accel_quality q);
int accel_build(struct accel *acc, const struct scene *s, struct arena *a, struct rt_err *e);
int accel_build_layout(struct accel *acc, const struct scene *s, enum accel_layout layout,
		       enum accel_quality quality, struct arena *a, struct rt_err *e);
/* Keeps the binary tree only (layout ACCEL_REF); every query then runs the
 * reference traversal. */
int accel_build_ref(struct accel *acc, const struct scene *s, struct arena *a, struct rt_err *e);
/* "fast", "compact", "ref" -> layout; -1 when unknown. */
int accel_layout_parse(const char *name);
const char *accel_layout_name(int layout);
/* "high", "medium" -> quality; -1 when unknown. */
int accel_quality_parse(const char *name);
const char *accel_quality_name(int quality);

int accel_intersect(const struct accel *acc, const struct ray *r, struct hit *h);
int accel_occluded(const struct accel *acc, const struct ray *r);

/* A packet of n <= ACCEL_PACKET rays on the SIMD lanes (vf8: AVX2, or two
 * 4-wide halves); any rays are correct, coherent ones are fast. Both take
 * any n >= 0: each run of ACCEL_PACKET rays is a packet (the last may be
 * short), and accel_intersect_packet sends up to ACCEL_GROUP rays from one
 * point in a narrow cone (a tile of camera rays, 4x2 pixels to a packet)
 * down the tree as one group. accel_occluded_packet's packets are 16 rays
 * where the build has 16-wide vectors (SIMD=avx512), so hand it 16 or more
 * coherent rays at a time (shadow rays of neighbouring pixels). */
#define ACCEL_PACKET 8
#define ACCEL_GROUP 64
/* The batch queries (packets and streams) keep state between calls and
 * within one: the shadow cache, the octant sort and the block traversal's
 * rays and lists (~0.5 MiB in all). It lives in a workspace the caller
 * gives, one per thread (never shared by two threads at once), in the
 * memory plan: accel_ws_bytes() bytes, 64-byte aligned, made ready once by
 * accel_ws_init, for any accel. The single-ray queries need none. */
struct accel_ws;                          /* one thread's scratch for the batch queries */
size_t accel_ws_bytes(void);
struct accel_ws *accel_ws_init(void *mem);/* mem: accel_ws_bytes() bytes, 64-byte aligned (from the arena) */

void accel_intersect_packet(const struct accel *acc, struct accel_ws *ws, const struct ray *r, int n, struct hit *h);
void accel_occluded_packet(const struct accel *acc, struct accel_ws *ws, const struct ray *r, int n, uint8_t *occ);

void accel_intersect_stream(const struct accel *acc, struct accel_ws *ws, const struct ray *rays, struct hit *hits,
			    int n);
void accel_occluded_stream(const struct accel *acc, struct accel_ws *ws, const struct ray *rays, uint8_t *occluded,
			   int n);
void accel_intersect_stream_mode(const struct accel *acc, struct accel_ws *ws, const struct ray *rays,
				 struct hit *hits, int n, enum accel_mode mode);
void accel_occluded_stream_mode(const struct accel *acc, struct accel_ws *ws, const struct ray *rays,
				uint8_t *occluded, int n, enum accel_mode mode);

/* Traversal counters of the calling thread, compiled in only with
 * -DGLINT_TRAV_STATS=1 (`glint bench` then prints STATS lines: what bounds
 * a kernel, as node and triangle tests per ray). accel_stats_take returns
 * them and starts again from zero; it returns 0 (and zeros) when they are
 * not compiled in. A packet's node test counts once for its (up to 8) rays. */
struct accel_stats {
	uint64_t rays;         /* rays given to the entry points */
	uint64_t nodes;        /* 4-wide node tests (one ray or one packet against 4 boxes) */
	uint64_t leaves;       /* leaf visits */
	uint64_t tris;         /* triangles in the leaves visited */
};
int accel_stats_take(struct accel_stats *out);

/* Reference: the binary tree, one ray, scalar (needs acc.nodes). */
int accel_ref_intersect(const struct accel *acc, const struct ray *r, struct hit *h);
int accel_ref_occluded(const struct accel *acc, const struct ray *r);

/* Woop, Benthin, Wald 2013, "Watertight Ray/Triangle Intersection" (JCGT
 * 2(1)): shared edges are never missed. Returns 1 and t, u, v (barycentrics
 * of p1, p2 as in geom_tri) when tmin <= t <= tmax. */
int accel_tri_watertight(const struct ray *r, v3 p0, v3 p1, v3 p2, float *t, float *u, float *v);

#endif
