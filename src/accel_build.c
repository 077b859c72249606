/* accel_build.c - building the accelerator: the memory plan, the layouts
 * and their names, the binary tree collapsed and moved into place, the
 * decoded top. It calls no kernel: the decode of the top is accel_node.h's,
 * the one the kernels use. The queries are accel.c's. */
#include "accel_node.h"
#include <string.h>

#define ALIGN 64

static size_t up64(size_t n) { return (n + ALIGN - 1) & ~(size_t)(ALIGN - 1); }


/* Most leaf references a build of quality q may make. */
static uint32_t max_refs(uint32_t ntris, enum accel_quality q)
{
	return q == ACCEL_QUALITY_HIGH ? bvh_split_refs(ntris) : ntris;
}

size_t accel_bytes(const struct scene_counts *c, enum accel_quality q)
{
	uint32_t n = c->ntris, refs = max_refs(n, q);
	size_t m = n ? n : 1;
	size_t wide = up64(bvh_qnodes_max(refs) * sizeof(struct bvh_qnode)) +
		      up64(bvh_fleaf_words_max(refs) * sizeof(uint32_t)) + up64((refs ? refs : 1) * sizeof(uint32_t));
	size_t ref = up64(2 * m * sizeof(struct bvh_node2)) + up64(m * sizeof(uint32_t));
	return (wide > ref ? wide : ref) + 4 * ALIGN;
}

size_t accel_scratch_bytes(const struct scene_counts *c, enum accel_quality q)
{
	uint32_t n = c->ntris;
	/* the build's own scratch, then the collapse's, then a copy of the
	 * final arrays (they are moved down over the scratch at the end) */
	return bvh_build2_bytes(n, max_refs(n, q)) + bvh_collapse_scratch_bytes(max_refs(n, q), c->npos) +
	       accel_bytes(c, q) + ALIGN;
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

static int too_small(struct rt_err *e, const struct arena *a, const struct scene *s, enum accel_quality q,
		     size_t mark)
{
	struct scene_counts c;
	memset(&c, 0, sizeof c);
	c.ntris = s->ntris;
	return rt_fail_rt(e, "BVH build: out of memory: %u triangles need up to %zu bytes "
			  "(%zu kept, %zu scratch) but the arena has %zu of %zu bytes free",
			  s->ntris, accel_bytes(&c, q) + accel_scratch_bytes(&c, q), accel_bytes(&c, q),
			  accel_scratch_bytes(&c, q), a->size - mark, a->size);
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

/* The fast layout's decoded top (accel.h): a quarter of the nodes, 96 B
 * each, so 24 B per node of the tree (about 2 B per triangle). It is laid
 * in the room accel_bytes plans for the BVH, whose node bound (2n/3 nodes
 * for n references) is far above what builds make (about n/13), so the plan
 * does not grow; where that room is short (never seen) fewer nodes are kept
 * decoded. Measured with the any-hit packets' loop (accel_anyhit.c), before its
 * hand-overs were put back, on sponza-interior shadow rays, one thread, old
 * and new build at once on the two cores, medians of 6 runs: without a
 * decoded top 0.92x of the loop before it, with the top 1440-1536 of its
 * 5760 nodes 1.15-1.25x, with all of them 1.04x more than with a quarter.
 * The decode lies on the chain from one node to the next, which the top
 * levels share with every ray. */
#define DECODED_SHARE 4   /* one node in DECODED_SHARE */
static void decode_top(struct accel *acc, struct arena *a, size_t mark, enum accel_quality q)
{
	struct scene_counts c;
	memset(&c, 0, sizeof c);
	c.ntris = acc->scene->ntris;
	size_t used = arena_mark(a) - mark, plan = accel_bytes(&c, q);
	size_t room = plan > used + 2 * ALIGN ? plan - used - 2 * ALIGN : 0;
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
		return rc == -1 ? too_small(e, a, s, qual, mark) : -1;
	}
	acc->nleaves = b.nleaves;
	acc->nrefs = b.nrefs;
	acc->depth = b.depth;
	acc->bounds = b.nnodes ? b.nodes[0].box : box3_empty();
	uint32_t n = s->ntris;
	if (n == 0) {
		arena_reset(a, mark);
		return 0;
	}
	if (layout == ACCEL_REF) {
		struct bvh_node2 *nodes = arena_alloc(a, up64(b.nnodes * sizeof *nodes), ALIGN);
		uint32_t *pi = arena_alloc(a, up64(n * sizeof *pi), ALIGN);
		if (!nodes || !pi) {
			arena_reset(a, mark);
			return too_small(e, a, s, qual, mark);
		}
		memcpy(nodes, b.nodes, b.nnodes * sizeof *nodes);
		memcpy(pi, b.prim_index, n * sizeof *pi);
		acc->nodes = nodes;
		acc->nnodes = b.nnodes;
		acc->prim_index = pi;
		struct moved m[2] = { { (void **)&acc->nodes, b.nnodes * sizeof *nodes },
				      { (void **)&acc->prim_index, n * sizeof *pi } };
		if (move_down(a, mark, m, 2)) {
			arena_reset(a, mark);
			return too_small(e, a, s, qual, mark);
		}
		acc->bytes = m[0].size + m[1].size;
		return 0;
	}
	uint32_t nq = bvh_collapse_count(&b);
	size_t qbytes = nq * sizeof(struct bvh_qnode);
	size_t lmax = layout == ACCEL_FAST ? bvh_fleaf_words_max(b.nrefs) * sizeof(uint32_t) : 0;
	size_t pbytes = b.nrefs * sizeof(uint32_t);
	struct bvh_qnode *q = arena_alloc(a, up64(qbytes), ALIGN);
	uint32_t *leaf = lmax ? arena_alloc(a, up64(lmax), ALIGN) : NULL;
	uint32_t *pi = arena_alloc(a, up64(pbytes), ALIGN);
	if (!q || !pi || (lmax && !leaf)) {
		arena_reset(a, mark);
		return too_small(e, a, s, qual, mark);
	}
	memcpy(pi, b.prim_index, pbytes);
	size_t words;
	if (bvh_collapse(&b, s, q, leaf, &words, a, e)) {
		arena_reset(a, mark);
		return too_small(e, a, s, qual, mark);
	}
	/* 3 words of slack: a 16-byte load at the last record's zero word
	 * stays inside the array */
	size_t tbytes = leaf ? (words + 3) * sizeof(uint32_t) : 0;
	if (leaf)
		memset(leaf + words, 0, 3 * sizeof(uint32_t));
	acc->qnodes = q;
	acc->nqnodes = nq;
	acc->leaf = leaf;
	acc->prim_index = pi;
	struct moved m[3] = { { (void **)&acc->qnodes, qbytes },
			      { (void **)&acc->leaf, tbytes },
			      { (void **)&acc->prim_index, pbytes } };
	if (move_down(a, mark, m, 3)) {
		arena_reset(a, mark);
		return too_small(e, a, s, qual, mark);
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
