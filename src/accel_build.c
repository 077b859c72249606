/* accel_build.c - building the accelerator: the memory plan, the layouts
 * and their names, the binary tree collapsed and moved into place, the
 * decoded top. It calls no kernel: the decode of the top is accel_node.h's,
 * the one the kernels use. The queries are accel.c's. */
#include "accel_node.h"
#include <string.h>

#define ALIGN 64

#define DECODED_SHARE 4   /* the fast layout decodes one node in DECODED_SHARE (decode_top) */

static size_t up64(size_t n) { return (n + ALIGN - 1) & ~(size_t)(ALIGN - 1); }


/* Most leaf references a build of quality q may make. */
static uint32_t max_refs(uint32_t ntris, enum accel_quality q)
{
	return q == ACCEL_QUALITY_HIGH ? bvh_split_refs(ntris) : ntris;
}

/* The plan's three phases of a build, bottom up from its mark, each the
 * worst case for c's counts (accel_build_layout follows them):
 *   build     bvh_build2's scratch (two copies of the references, the
 *             binning slots, room for 2 R binary nodes);
 *   collapse  prim_index and the binary tree moved down to the mark, the
 *             4-wide nodes and fast leaf records above them, the collapse's
 *             own scratch;
 *   kept      prim_index, the 4-wide nodes and the leaf records (the ref
 *             layout: prim_index and the binary tree); the fast layout's
 *             decoded top lies in this room's slack (decode_top).
 * R is the references' budget (ntris, or bvh_split_refs for high quality).
 * The collapse's worst case is a tree of one-reference leaves (L = R
 * leaves: 2R - 1 binary nodes, (2R - 1)/3 4-wide nodes, 15 words of leaf
 * record each), 171 B per reference against the build's 153: real trees
 * have leaves of 4-6 references and stay far below, so the build phase is
 * what a run's peak is made of, and the plan is at most 171/153 of it over
 * the BVH's part. */
struct accel_need { size_t build, collapse, kept; };

static struct accel_need need_of(const struct scene_counts *c, int layout, enum accel_quality q)
{
	struct accel_need nd = { 0, 0, 0 };
	uint32_t n = c->ntris;
	if (n == 0)
		return nd;
	if (layout == ACCEL_REF)
		q = ACCEL_QUALITY_MEDIUM;   /* the reference tree is never split */
	uint32_t r = max_refs(n, q);
	size_t pi = arena_need((size_t)r * sizeof(uint32_t), ALIGN);
	size_t bin = arena_need((2 * (size_t)r - 1) * sizeof(struct bvh_node2), ALIGN);
	nd.build = bvh_build2_bytes(n, r);
	if (layout == ACCEL_REF) {
		nd.kept = nd.collapse = pi + bin;
		return nd;
	}
	uint32_t nq = bvh_qnodes_max(r);
	size_t qn = arena_need((size_t)nq * sizeof(struct bvh_qnode), ALIGN);
	size_t lf = layout == ACCEL_FAST ? arena_need(bvh_fleaf_words_max(r) * sizeof(uint32_t), ALIGN) : 0;
	nd.collapse = pi + bin + qn + lf + bvh_collapse_scratch_bytes(r, layout == ACCEL_FAST ? c->npos : 0);
	nd.kept = pi + qn + lf;
	return nd;
}

static size_t during(struct accel_need nd) { return nd.build > nd.collapse ? nd.build : nd.collapse; }

size_t accel_layout_bytes(const struct scene_counts *c, int layout, enum accel_quality q)
{
	if (layout != ACCEL_ANY_LAYOUT)
		return need_of(c, layout, q).kept;
	size_t most = 0;
	for (int l = ACCEL_FAST; l <= ACCEL_REF; l++) {
		size_t k = need_of(c, l, q).kept;
		most = k > most ? k : most;
	}
	return most;
}

size_t accel_layout_scratch_bytes(const struct scene_counts *c, int layout, enum accel_quality q)
{
	/* the scratch lies above the kept arrays' room: what the build and
	 * collapse take beyond it */
	size_t most = 0, kept = accel_layout_bytes(c, layout, q);
	for (int l = ACCEL_FAST; l <= ACCEL_REF; l++) {
		if (layout != ACCEL_ANY_LAYOUT && l != layout)
			continue;
		size_t d = during(need_of(c, l, q));
		most = d > most ? d : most;
	}
	return most > kept ? most - kept : 0;
}

size_t accel_layout_build_bytes(const struct scene_counts *c, int layout, enum accel_quality q)
{
	if (layout != ACCEL_ANY_LAYOUT)
		return need_of(c, layout, q).build;
	size_t least = (size_t)-1;
	for (int l = ACCEL_FAST; l <= ACCEL_REF; l++) {
		size_t b = need_of(c, l, q).build;
		least = b < least ? b : least;
	}
	return least;
}

size_t accel_bytes(const struct scene_counts *c, enum accel_quality q)
{
	return accel_layout_bytes(c, ACCEL_ANY_LAYOUT, q);
}

size_t accel_scratch_bytes(const struct scene_counts *c, enum accel_quality q)
{
	return accel_layout_scratch_bytes(c, ACCEL_ANY_LAYOUT, q);
}

int accel_layout_parse(const char *name)
{
	if (!strcmp(name, "fast")) return ACCEL_FAST;
	if (!strcmp(name, "compact")) return ACCEL_COMPACT;
	if (!strcmp(name, "ref")) return ACCEL_REF;
	return -1;
}

const char *accel_layout_name(int layout)
{
	return layout == ACCEL_FAST ? "fast" : layout == ACCEL_COMPACT ? "compact" : "ref";
}

int accel_quality_parse(const char *name)
{
	if (!strcmp(name, "high")) return ACCEL_QUALITY_HIGH;
	if (!strcmp(name, "medium")) return ACCEL_QUALITY_MEDIUM;
	return -1;
}

const char *accel_quality_name(int quality) { return quality == ACCEL_QUALITY_HIGH ? "high" : "medium"; }

static int too_small(struct rt_err *e, const struct arena *a, const struct scene *s, int layout,
		     enum accel_quality q, size_t mark)
{
	struct scene_counts c;
	memset(&c, 0, sizeof c);
	c.ntris = s->ntris;
	c.npos = s->npos;
	size_t kept = accel_layout_bytes(&c, layout, q), scratch = accel_layout_scratch_bytes(&c, layout, q);
	return rt_fail_rt(e, "BVH build: out of memory: %u triangles need up to %zu bytes "
			  "(%zu kept, %zu scratch) but the arena has %zu of %zu bytes free",
			  s->ntris, kept + scratch, kept, scratch, a->size - mark, a->size);
}

/* The final arrays are built as the last scratch blocks, then moved down to
 * the mark in the same order: each destination lies at or below its source
 * and below the next source, so memmove in ascending order is safe. */
struct moved { void **p; size_t size; };

static int move_down(struct arena *a, size_t mark, struct moved *m, int n)
{
	arena_reset(a, mark);
	for (int i = 0; i < n; i++) {
		if (!*m[i].p)
			continue;
		/* it fitted higher up, so this cannot fail in a plain arena; a test
		 * build that injects allocation faults (tests/test_fault.c) fails it */
		void *d = arena_alloc(a, up64(m[i].size), ALIGN);
		if (!d)
			return -1;
		memmove(d, *m[i].p, m[i].size);
		*m[i].p = d;
	}
	return 0;
}

/* After bvh_build2 only its prim_index and the binary nodes it made are
 * alive: both go down to the mark (prim_index lies above the two box copies,
 * the nodes above everything), so that the collapse and its output take the
 * room of the build's dead scratch instead of growing above it. */
static int tree_down(struct bvh2 *b, struct arena *a, size_t mark)
{
	struct moved m[2] = { { (void **)&b->prim_index, b->nrefs * sizeof *b->prim_index },
			      { (void **)&b->nodes, b->nnodes * sizeof *b->nodes } };
	return move_down(a, mark, m, 2);
}

/* Words the fast leaf records of b take at most (each leaf's vertices all
 * distinct), with the 3 words of slack after the last record. */
static size_t fleaf_words_bound(const struct bvh2 *b)
{
	size_t w = 3;
	for (uint32_t i = 0; i < b->nnodes; i++)
		if (b->nodes[i].count)
			w += bvh_fleaf_words(b->nodes[i].count, 3u * b->nodes[i].count);
	return w;
}

/* The fast layout's decoded top (accel.h): a quarter of the nodes, 96 B
 * each, so 24 B per node of the tree (about 2 B per triangle), laid in the
 * room the plan keeps for the BVH (need_of), whose worst tree of one-triangle
 * leaves (107 B per reference) is far above what builds make (sponza: 36 B),
 * so the plan does not grow; where that room is short (only a tree near the
 * worst) fewer nodes are kept decoded, which changes no hit. Measured with the any-hit
 * packets' loop (accel_anyhit.c), before its hand-overs were put back, on
 * sponza-interior shadow rays, one thread, old and new build at once on the
 * two cores, medians of 6 runs: without a decoded top 0.92x of the loop
 * before it, with the top 1440-1536 of its 5760 nodes 1.15-1.25x, with all
 * of them 1.04x more than with a quarter. The decode lies on the chain from
 * one node to the next, which the top levels share with every ray. */
static void decode_top(struct accel *acc, struct arena *a, size_t mark, enum accel_quality q)
{
	struct scene_counts c;
	memset(&c, 0, sizeof c);
	c.ntris = acc->scene->ntris;
	size_t used = arena_mark(a) - mark, plan = accel_layout_bytes(&c, ACCEL_FAST, q);
	size_t room = plan > used + ALIGN ? plan - used - ALIGN : 0;
	uint32_t n = acc->nqnodes / DECODED_SHARE;
	if ((size_t)n * PLANES6_FLOATS * sizeof(float) > room)
		n = (uint32_t)(room / (PLANES6_FLOATS * sizeof(float)));
	float *pl = n ? arena_alloc(a, up64((size_t)n * PLANES6_FLOATS * sizeof(float)), ALIGN) : NULL;
	if (!pl)
		return;
	accel_planes_decode(acc, pl, n);
	acc->qplanes = pl;
	acc->nqplanes = n;
	acc->bytes += (size_t)n * PLANES6_FLOATS * sizeof(float);
}

int accel_build_layout(struct accel *acc, const struct scene *s, enum accel_layout layout,
		       enum accel_quality quality, struct arena *a, struct rt_err *e)
{
	memset(acc, 0, sizeof *acc);
	acc->scene = s;
	acc->layout = layout;
	acc->quality = layout == ACCEL_REF ? ACCEL_QUALITY_MEDIUM : quality;
	size_t mark = arena_mark(a);
	struct bvh2 b;
	/* the reference tree keeps each triangle in one leaf: an independent check */
	enum accel_quality qual = (enum accel_quality)acc->quality;
	int rc = bvh_build2(&b, s, layout == ACCEL_FAST ? BVH_LEAF_MAX : BVH_LEAF_MAX4, max_refs(s->ntris, qual), a, e);
	if (rc) {
		arena_reset(a, mark);
		return rc == -1 ? too_small(e, a, s, layout, qual, mark) : -1;
	}
	acc->nleaves = b.nleaves;
	acc->nrefs = b.nrefs;
	acc->depth = b.depth;
	acc->bounds = b.nnodes ? b.nodes[0].box : box3_empty();
	if (s->ntris == 0) {
		arena_reset(a, mark);
		return 0;
	}
	if (tree_down(&b, a, mark)) {
		arena_reset(a, mark);
		return too_small(e, a, s, layout, qual, mark);
	}
	if (layout == ACCEL_REF) {   /* the tree as it lies now: prim_index, then the nodes */
		acc->nodes = b.nodes;
		acc->nnodes = b.nnodes;
		acc->prim_index = b.prim_index;
		acc->bytes = b.nnodes * sizeof *b.nodes + b.nrefs * sizeof *b.prim_index;
		return 0;
	}
	uint32_t nq = bvh_collapse_count(&b);
	size_t qbytes = nq * sizeof(struct bvh_qnode);
	size_t lmax = layout == ACCEL_FAST ? fleaf_words_bound(&b) * sizeof(uint32_t) : 0;
	size_t pbytes = b.nrefs * sizeof(uint32_t);
	struct bvh_qnode *q = arena_alloc(a, up64(qbytes), ALIGN);
	uint32_t *leaf = lmax ? arena_alloc(a, up64(lmax), ALIGN) : NULL;
	if (!q || (lmax && !leaf)) {
		arena_reset(a, mark);
		return too_small(e, a, s, layout, qual, mark);
	}
	size_t words;
	if (bvh_collapse(&b, s, q, leaf, &words, a, e)) {
		arena_reset(a, mark);
		return too_small(e, a, s, layout, qual, mark);
	}
	/* 3 words of slack: a 16-byte load at the last record's zero word
	 * stays inside the array */
	size_t tbytes = leaf ? (words + 3) * sizeof(uint32_t) : 0;
	if (leaf)
		memset(leaf + words, 0, 3 * sizeof(uint32_t));
	acc->qnodes = q;
	acc->nqnodes = nq;
	acc->leaf = leaf;
	acc->prim_index = b.prim_index;
	/* prim_index stays where it is; the nodes and records go down over the
	 * binary tree */
	struct moved m[3] = { { (void **)&acc->prim_index, pbytes },
			      { (void **)&acc->qnodes, qbytes },
			      { (void **)&acc->leaf, tbytes } };
	if (move_down(a, mark, m, 3)) {
		arena_reset(a, mark);
		return too_small(e, a, s, layout, qual, mark);
	}
	acc->bytes = qbytes + tbytes + pbytes;
	if (layout == ACCEL_FAST)
		decode_top(acc, a, mark, qual);
	return 0;
}

int accel_build(struct accel *acc, const struct scene *s, struct arena *a, struct rt_err *e)
{
	return accel_build_layout(acc, s, ACCEL_FAST, ACCEL_QUALITY_HIGH, a, e);
}

int accel_build_ref(struct accel *acc, const struct scene *s, struct arena *a, struct rt_err *e)
{
	return accel_build_layout(acc, s, ACCEL_REF, ACCEL_QUALITY_MEDIUM, a, e);
}
