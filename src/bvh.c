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

/* A range of prim_index still to be split, with its box and centroid box
 * (found by the parent's partition pass, so each node costs two passes over
 * its triangles: binning and partition). */
struct range { uint32_t node, begin, end, depth; box3 bb, cb; };

size_t bvh_build2_bytes(uint32_t n)
{
	size_t m = n ? n : 1;
	return arena_need(m * sizeof(box3), 16) +          /* triangle boxes */
	       arena_need(m * sizeof(v3), 16) +            /* centroids */
	       arena_need(m * sizeof(uint32_t), 64) +      /* prim_index */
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
static inline box3 bx_grow(box3 a, v3 p)
{
	a.lo.x = mn(a.lo.x, p.x); a.lo.y = mn(a.lo.y, p.y); a.lo.z = mn(a.lo.z, p.z);
	a.hi.x = mx(a.hi.x, p.x); a.hi.y = mx(a.hi.y, p.y); a.hi.z = mx(a.hi.z, p.z);
	return a;
}

static inline float axis_of(v3 p, int k) { return k == 0 ? p.x : k == 1 ? p.y : p.z; }

/* Bin of centroid coordinate c: the same expression in the binning and in
 * the partition, so both agree on every triangle. */
static inline int bin_of(float c, float lo, float scale)
{
	int b = (int)((c - lo) * scale);
	return b < 0 ? 0 : b >= BVH_BINS ? BVH_BINS - 1 : b;
}

int bvh_build2(struct bvh2 *b, const struct scene *s, uint32_t leaf_max, struct arena *a, struct rt_err *e)
{
	uint32_t n = s->ntris;
	memset(b, 0, sizeof *b);
	if (n == 0)
		return 0;
	box3 *tb = arena_alloc(a, n * sizeof *tb, 16);
	v3 *cen = arena_alloc(a, n * sizeof *cen, 16);
	uint32_t *idx = arena_alloc(a, n * sizeof *idx, 64);
	struct bvh_node2 *nodes = arena_alloc(a, 2 * (size_t)n * sizeof *nodes, 64);
	/* one entry per level: each split pushes one side and goes on with the other */
	struct range *stack = arena_alloc(a, (BVH_DEPTH_MAX + 1) * sizeof *stack, 16);
	if (!tb || !cen || !idx || !nodes || !stack)
		return rt_fail_rt(e, "BVH build: arena of %zu bytes is too small for %u triangles "
				  "(the build needs up to %zu bytes of scratch)",
				  a->size, n, bvh_build2_bytes(n));
	float pad = bvh_pad(s);
	v3 pv = v3_splat(pad);
	box3 all = box3_empty(), call = box3_empty();
	for (uint32_t k = 0; k < n; k++) {
		const uint32_t *t = s->tri + 3 * k;
		box3 bb = box3_empty();
		bb = bx_grow(bb, s->pos[t[0]]);
		bb = bx_grow(bb, s->pos[t[1]]);
		bb = bx_grow(bb, s->pos[t[2]]);
		bb.lo = v3_sub(bb.lo, pv);
		bb.hi = v3_add(bb.hi, pv);
		tb[k] = bb;
		cen[k] = box3_centre(bb);
		idx[k] = k;
		all = bx_union(all, &bb);
		call = bx_grow(call, cen[k]);
	}

	uint32_t nnodes = 1, nleaves = 0, depth = 0;
	int sp = 0;
	stack[sp++] = (struct range){ 0, 0, n, 1, all, call };
	while (sp > 0) {
		struct range r = stack[--sp];
		for (;;) {
			struct bvh_node2 *nd = &nodes[r.node];
			uint32_t cnt = r.end - r.begin;
			box3 bb = r.bb, cb = r.cb;
			nd->box = bb;
			if (r.depth > depth)
				depth = r.depth;

			/* SAH over BVH_BINS bins per axis, all three axes binned in
			 * one pass; costs in units of one triangle test. */
			float best = GL_INF;
			int best_axis = -1, best_split = 0;
			float lo3[3], sc3[3];
			for (int k = 0; k < 3; k++) {
				float ext = axis_of(cb.hi, k) - axis_of(cb.lo, k);
				lo3[k] = axis_of(cb.lo, k);
				sc3[k] = ext > 0.0f ? (float)BVH_BINS * (1.0f - 1e-6f) / ext : 0.0f;
			}
			if (cnt > 1 && (sc3[0] > 0.0f || sc3[1] > 0.0f || sc3[2] > 0.0f)) {
				uint32_t bc[3][BVH_BINS];
				box3 bbx[3][BVH_BINS];
				for (int k = 0; k < 3; k++)
					for (int j = 0; j < BVH_BINS; j++) {
						bc[k][j] = 0;
						bbx[k][j] = box3_empty();
					}
				for (uint32_t i = r.begin; i < r.end; i++) {
					uint32_t p = idx[i];
					v3 c = cen[p];
					int jx = bin_of(c.x, lo3[0], sc3[0]);
					int jy = bin_of(c.y, lo3[1], sc3[1]);
					int jz = bin_of(c.z, lo3[2], sc3[2]);
					bc[0][jx]++; bbx[0][jx] = bx_union(bbx[0][jx], &tb[p]);
					bc[1][jy]++; bbx[1][jy] = bx_union(bbx[1][jy], &tb[p]);
					bc[2][jz]++; bbx[2][jz] = bx_union(bbx[2][jz], &tb[p]);
				}
				for (int k = 0; k < 3; k++) {
					if (!(sc3[k] > 0.0f))
						continue;
					/* sweep from the right, then from the left */
					float ra[BVH_BINS];
					uint32_t rc[BVH_BINS];
					box3 acc = box3_empty();
					uint32_t c = 0;
					for (int j = BVH_BINS - 1; j > 0; j--) {
						acc = bx_union(acc, &bbx[k][j]);
						c += bc[k][j];
						ra[j] = box3_area(acc);
						rc[j] = c;
					}
					acc = box3_empty();
					c = 0;
					for (int j = 0; j < BVH_BINS - 1; j++) {
						acc = bx_union(acc, &bbx[k][j]);
						c += bc[k][j];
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
			/* Leaves are tested 4 triangles at a time: a leaf is taken
			 * unless splitting is estimated to pay twice over. */
			float area = box3_area(bb);
			float split_cost = area > 0.0f ? 1.0f + best / area : (float)cnt;
			if (cnt <= leaf_max && (best_axis < 0 || (float)cnt <= 2.0f * split_cost)) {
				nd->first = r.begin;
				nd->count = (uint16_t)cnt;
				nd->axis = 0;
				nleaves++;
				break;
			}
			uint32_t mid = r.begin + cnt / 2;
			box3 lb = box3_empty(), lc = box3_empty(), rb = box3_empty(), rcb = box3_empty();
			if (best_axis >= 0 && r.depth < BVH_SAH_DEPTH) {
				float lo = lo3[best_axis], scale = sc3[best_axis];
				uint32_t i = r.begin, j = r.end;
				while (i < j) {
					uint32_t p = idx[i];
					if (bin_of(axis_of(cen[p], best_axis), lo, scale) <= best_split) {
						lb = bx_union(lb, &tb[p]);
						lc = bx_grow(lc, cen[p]);
						i++;
					} else {
						rb = bx_union(rb, &tb[p]);
						rcb = bx_grow(rcb, cen[p]);
						idx[i] = idx[j - 1];
						idx[j - 1] = p;
						j--;
					}
				}
				mid = i;
			}
			if (!(best_axis >= 0 && r.depth < BVH_SAH_DEPTH) || mid == r.begin || mid == r.end) {
				/* all centroids coincide, or the tree is already deep
				 * (a pathological scene): halve by index order, which
				 * bounds the depth at BVH_SAH_DEPTH + 32 */
				mid = r.begin + cnt / 2;
				lb = lc = rb = rcb = box3_empty();
				for (uint32_t i = r.begin; i < r.end; i++) {
					uint32_t p = idx[i];
					if (i < mid) { lb = bx_union(lb, &tb[p]); lc = bx_grow(lc, cen[p]); }
					else { rb = bx_union(rb, &tb[p]); rcb = bx_grow(rcb, cen[p]); }
				}
			}
			nd->first = nnodes;
			nd->count = 0;
			nd->axis = (uint16_t)(best_axis < 0 ? 0 : best_axis);
			uint32_t left = nnodes;
			nnodes += 2;
			if (sp > BVH_DEPTH_MAX)   /* cannot happen: depth is capped above */
				return rt_fail_rt(e, "BVH build: tree deeper than %d levels", BVH_DEPTH_MAX) - 1;
			stack[sp++] = (struct range){ left + 1, mid, r.end, r.depth + 1, rb, rcb };
			r = (struct range){ left, r.begin, mid, r.depth + 1, lb, lc };
		}
	}
	b->nodes = nodes;
	b->nnodes = nnodes;
	b->prim_index = idx;
	b->nleaves = nleaves;
	b->depth = depth;
	return 0;
}

/* ---- collapse to 4-wide ---------------------------------------------- */

/* The children a 4-wide node adopts for binary inner node b: start with b's
 * two children and keep opening the inner child of largest surface area
 * (its children tend to be the ones a ray would visit next) until there are
 * four or only leaves remain. Returns the count. */
static int gather(const struct bvh2 *b, uint32_t node, uint32_t out[4])
{
	const struct bvh_node2 *nd = &b->nodes[node];
	if (nd->count) {            /* a leaf root */
		out[0] = node;
		return 1;
	}
	int n = 2;
	out[0] = nd->first;
	out[1] = nd->first + 1;
	while (n < 4) {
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
		uint32_t node = stack[--sp], ch[4];
		nq++;
		int n = gather(b, node, ch);
		for (int i = 0; i < n; i++)
			if (!b->nodes[ch[i]].count)
				stack[sp++] = ch[i];
	}
	return nq;
}

size_t bvh_collapse_scratch_bytes(uint32_t ntris)
{
	return arena_need(bvh_qnodes_max(ntris) * sizeof(uint32_t), 16);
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
	for (int i = 0; i < 4; i++) {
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
	for (int o = 0; o < 8; o++) {
		float key[4];
		int ord[4] = { 0, 1, 2, 3 };
		v3 dir = v3_make(o & 1 ? -1.0f : 1.0f, o & 2 ? -1.0f : 1.0f, o & 4 ? -1.0f : 1.0f);
		for (int i = 0; i < 4; i++)
			key[i] = i < n ? v3_dot(box3_centre(cb[i]), dir) : GL_INF;
		for (int i = 1; i < 4; i++)   /* insertion sort; stable */
			for (int j = i; j > 0 && key[ord[j]] < key[ord[j - 1]]; j--) {
				int t = ord[j]; ord[j] = ord[j - 1]; ord[j - 1] = t;
			}
		q->order[o] = (uint8_t)(ord[0] | ord[1] << 2 | ord[2] << 4 | ord[3] << 6);
	}
}

/* Writes the fast record of binary leaf bn at leaf (struct bvh_fleaf);
 * returns its words. */
static uint32_t fleaf_write(const struct bvh2 *b, const struct bvh_node2 *bn, const struct scene *s, uint32_t *leaf)
{
	struct bvh_fleaf *h = (struct bvh_fleaf *)(void *)leaf;
	uint32_t c = bn->count, g = bvh_fleaf_groups(c), vid[3 * BVH_LEAF_MAX], nv = 0;
	uint8_t *idx = (uint8_t *)(h + 1);
	for (uint32_t j = 0; j < 4 * g; j++) {
		uint32_t jj = j < c ? j : j & ~3u;   /* unused lanes repeat the group's lane 0 */
		const uint32_t *t = s->tri + 3 * b->prim_index[bn->first + jj];
		for (int k = 0; k < 3; k++) {
			uint32_t v = 0;
			while (v < nv && vid[v] != t[k])
				v++;
			if (v == nv)
				vid[nv++] = t[k];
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
	if (!src)
		return rt_fail_rt(e, "BVH collapse: out of memory");
	/* breadth first: siblings' nodes are adjacent, and so are the leaf
	 * records of a node's leaf children */
	uint32_t next = 1;
	size_t words = 0;
	src[0] = 0;
	for (uint32_t i = 0; i < nq; i++) {
		uint32_t ch[4];
		int n = gather(b, src[i], ch);
		box3 cb[4];
		struct bvh_qnode *qn = &q[i];
		memset(qn, 0, sizeof *qn);
		qn->meta = 0;
		for (int c = 0; c < 4; c++) {
			if (c >= n) {
				qn->child[c] = BVH_EMPTY;
				continue;
			}
			const struct bvh_node2 *bn = &b->nodes[ch[c]];
			cb[c] = bn->box;
			if (bn->count && leaf) {
				qn->child[c] = BVH_LEAF | (uint32_t)words;
				words += fleaf_write(b, bn, s, leaf + words);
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
