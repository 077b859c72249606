/* bvh.c - binned SAH build (Wald 2007), collapse to 4-wide, quantization. */
#include "bvh.h"
#include <string.h>

float bvh_pad(const struct scene *s)
{
	/* 2^-16 of the largest coordinate magnitude: well above the few-ulp
	 * errors of the slab test and of Möller-Trumbore on non-grazing rays,
	 * small enough not to cost culling. */
	float m = 0.0f;
	for (uint32_t i = 0; i < s->npos; i++) {
		v3 p = s->pos[i];
		m = fmaxf(m, fmaxf(fabsf(p.x), fmaxf(fabsf(p.y), fabsf(p.z))));
	}
	if (!(m > 0.0f))
		m = 1.0f;
	return m * (1.0f / 65536.0f);
}

/* ---- binary build ---------------------------------------------------- */

struct range { uint32_t node, begin, end, depth; };

size_t bvh_build2_bytes(uint32_t n)
{
	size_t m = n ? n : 1;
	return arena_need(m * sizeof(box3), 16) +          /* triangle boxes */
	       arena_need(m * sizeof(v3), 16) +            /* centroids */
	       arena_need(m * sizeof(uint32_t), 64) +      /* prim_index */
	       arena_need(2 * m * sizeof(struct bvh_node2), 64) +
	       arena_need((m + 1) * sizeof(struct range), 16);
}

static inline float axis_of(v3 p, int k) { return k == 0 ? p.x : k == 1 ? p.y : p.z; }

/* Bin of centroid coordinate c: the same expression in the sweep and in the
 * partition, so both sides agree on every triangle. */
static inline int bin_of(float c, float lo, float scale)
{
	int b = (int)((c - lo) * scale);
	return b < 0 ? 0 : b >= BVH_BINS ? BVH_BINS - 1 : b;
}

int bvh_build2(struct bvh2 *b, const struct scene *s, struct arena *a, struct rt_err *e)
{
	uint32_t n = s->ntris;
	memset(b, 0, sizeof *b);
	if (n == 0)
		return 0;
	box3 *tb = arena_alloc(a, n * sizeof *tb, 16);
	v3 *cen = arena_alloc(a, n * sizeof *cen, 16);
	uint32_t *idx = arena_alloc(a, n * sizeof *idx, 64);
	struct bvh_node2 *nodes = arena_alloc(a, 2 * (size_t)n * sizeof *nodes, 64);
	struct range *stack = arena_alloc(a, ((size_t)n + 1) * sizeof *stack, 16);
	if (!tb || !cen || !idx || !nodes || !stack)
		return rt_fail_rt(e, "BVH build: arena of %zu bytes is too small for %u triangles "
				  "(the build needs up to %zu bytes of scratch)",
				  a->size, n, bvh_build2_bytes(n));
	float pad = bvh_pad(s);
	v3 pv = v3_splat(pad);
	for (uint32_t k = 0; k < n; k++) {
		const uint32_t *t = s->tri + 3 * k;
		box3 bb = box3_empty();
		bb = box3_grow(bb, s->pos[t[0]]);
		bb = box3_grow(bb, s->pos[t[1]]);
		bb = box3_grow(bb, s->pos[t[2]]);
		bb.lo = v3_sub(bb.lo, pv);
		bb.hi = v3_add(bb.hi, pv);
		tb[k] = bb;
		cen[k] = box3_centre(bb);
		idx[k] = k;
	}

	uint32_t nnodes = 1, nleaves = 0, depth = 0;
	int sp = 0;
	stack[sp++] = (struct range){ 0, 0, n, 1 };
	while (sp > 0) {
		struct range r = stack[--sp];
		for (;;) {
			struct bvh_node2 *nd = &nodes[r.node];
			uint32_t cnt = r.end - r.begin;
			box3 bb = box3_empty(), cb = box3_empty();
			for (uint32_t i = r.begin; i < r.end; i++) {
				bb = box3_union(bb, tb[idx[i]]);
				cb = box3_grow(cb, cen[idx[i]]);
			}
			nd->box = bb;
			if (r.depth > depth)
				depth = r.depth;

			/* SAH over BVH_BINS bins per axis; costs in units of one
			 * triangle test, a box test counted as one. */
			float best = GL_INF;
			int best_axis = -1, best_split = 0;
			if (cnt > 1) {
				for (int k = 0; k < 3; k++) {
					float lo = axis_of(cb.lo, k), ext = axis_of(cb.hi, k) - lo;
					if (!(ext > 0.0f))
						continue;
					float scale = (float)BVH_BINS * (1.0f - 1e-6f) / ext;
					uint32_t bc[BVH_BINS] = { 0 };
					box3 bbx[BVH_BINS];
					for (int j = 0; j < BVH_BINS; j++)
						bbx[j] = box3_empty();
					for (uint32_t i = r.begin; i < r.end; i++) {
						int j = bin_of(axis_of(cen[idx[i]], k), lo, scale);
						bc[j]++;
						bbx[j] = box3_union(bbx[j], tb[idx[i]]);
					}
					/* sweep from the right, then from the left */
					float ra[BVH_BINS];
					uint32_t rc[BVH_BINS];
					box3 acc = box3_empty();
					uint32_t c = 0;
					for (int j = BVH_BINS - 1; j > 0; j--) {
						acc = box3_union(acc, bbx[j]);
						c += bc[j];
						ra[j] = box3_area(acc);
						rc[j] = c;
					}
					acc = box3_empty();
					c = 0;
					for (int j = 0; j < BVH_BINS - 1; j++) {
						acc = box3_union(acc, bbx[j]);
						c += bc[j];
						if (c == 0 || rc[j + 1] == 0)
							continue;
						float cost = box3_area(acc) * (float)c + ra[j + 1] * (float)rc[j + 1];
						if (cost < best) {
							best = cost;
							best_axis = k;
							best_split = j;
						}
					}
				}
			}
			float area = box3_area(bb);
			float split_cost = area > 0.0f ? 1.0f + best / area : (float)cnt;
			if (cnt <= BVH_LEAF_MAX && (best_axis < 0 || (float)cnt <= split_cost)) {
				nd->first = r.begin;
				nd->count = (uint16_t)cnt;
				nd->axis = 0;
				nleaves++;
				break;
			}
			uint32_t mid;
			if (best_axis >= 0 && r.depth < BVH_SAH_DEPTH) {
				float lo = axis_of(cb.lo, best_axis);
				float scale = (float)BVH_BINS * (1.0f - 1e-6f) / (axis_of(cb.hi, best_axis) - lo);
				uint32_t i = r.begin, j = r.end;
				while (i < j) {
					if (bin_of(axis_of(cen[idx[i]], best_axis), lo, scale) <= best_split) {
						i++;
					} else {
						uint32_t tmp = idx[i]; idx[i] = idx[j - 1]; idx[j - 1] = tmp;
						j--;
					}
				}
				mid = i;
			} else {
				/* all centroids coincide, or the tree is already deep
				 * (a pathological scene): halve by index order, which
				 * bounds the depth at BVH_SAH_DEPTH + 32 */
				mid = r.begin + cnt / 2;
			}
			if (mid == r.begin || mid == r.end)
				mid = r.begin + cnt / 2;
			nd->first = nnodes;
			nd->count = 0;
			nd->axis = (uint16_t)(best_axis < 0 ? 0 : best_axis);
			uint32_t left = nnodes;
			nnodes += 2;
			stack[sp++] = (struct range){ left + 1, mid, r.end, r.depth + 1 };
			r = (struct range){ left, r.begin, mid, r.depth + 1 };
		}
	}
	b->nodes = nodes;
	b->nnodes = nnodes;
	b->prim_index = idx;
	b->nleaves = nleaves;
	b->depth = depth;
	return 0;
}

/* ---- collapse (phase B) ------------------------------------------------ */

uint32_t bvh_collapse_count(const struct bvh2 *b) { (void)b; return 0; }
size_t bvh_collapse_scratch_bytes(uint32_t ntris) { (void)ntris; return 0; }
int bvh_collapse(const struct bvh2 *b, const struct scene *s, struct bvh_qnode *q,
		 float *tris, struct arena *scratch, struct rt_err *e)
{
	(void)b; (void)s; (void)q; (void)tris; (void)scratch;
	return rt_fail_rt(e, "bvh_collapse: not yet");
}
box3 bvh_qdecode(const struct bvh_qnode *n, int c) { (void)n; (void)c; return box3_empty(); }
