/* accel_block.c - large incoherent ray streams through the 4-wide BVH,
 * breadth of rays rather than of boxes: a block of up to STREAM_BLOCK rays
 * goes down the tree together, depth first, each node decoded once for all
 * the rays that reached it and tested against them one by one (one ray
 * against the 4 child boxes on the SIMD lanes; with native 8-wide vectors,
 * 8 rays at a time against each child box), each ray's id appended to the
 * lists of the children it hits. A leaf is loaded and transposed once
 * for its whole list. Lists thinner than STREAM_THIN go on with the
 * single-ray kernel (accel_single.c).
 *
 * The idea is ray stream traversal in the line of Wald, Gribble, Boulos,
 * Kensler 2007 ("SIMD ray stream tracing", SCI tech. report), Tsakok 2009
 * ("Faster incoherent rays: multi-BVH ray stream tracing", HPG) and
 * Barringer, Akenine-Möller 2014 ("Dynamic ray stream traversal", ACM TOG
 * 33(4)): what the single-ray walk pays in dependent loads along the node
 * chain is here paid once per node for many rays, whose tests are
 * independent of each other and so overlap in the pipeline. Children are
 * visited in the node's order for the block's most common octant; a ray of
 * another octant may then meet a far child first, which costs it culling
 * but not correctness (every test uses the ray's current nearest hit).
 *
 * Hits are the single-ray kernel's, bit for bit: the same plane decode, the
 * same slab arithmetic per ray, the same triangle test lane by lane, the
 * same tie rule. */
#include "accel_leaf.h"
#include "accel_kern.h"

#define STREAM_BLOCK ACCEL_STREAM_BLOCK  /* rays traced together (ids are 16-bit) */
#ifndef STREAM_THIN
#define STREAM_THIN 2      /* shorter lists go on singly */
#endif
#ifndef STREAM_GROUP8
#define STREAM_GROUP8 GLINT_SIMD_NATIVE8  /* node test 8 rays at a time (simd.h says when) */
#endif
#ifndef STREAM_IDS
#define STREAM_IDS (16 * STREAM_BLOCK)  /* pending lists; a list that does not fit goes on singly */
#endif
_Static_assert(STREAM_BLOCK <= 65536 && STREAM_IDS >= STREAM_BLOCK && STREAM_THIN >= 1,
	       "16-bit ids; room for the root's list");
/* tests/test_accel_stream.c builds this file with a tiny STREAM_IDS and
 * counts the lists that go on singly for want of room */
#ifdef STREAM_COUNT_SPILLS
static long stream_spills;
#define SPILL() (stream_spills++)
#else
#define SPILL() ((void)0)
#endif

/* A ray of the block, as the tests want it (48 B): the box test's 8 floats
 * first, so that 8 rays are two 4x4 transposes away from SoA form. */
struct sray {
	float ox, oy, oz, tmin;
	float ix, iy, iz;          /* 1/d, as accel_rayx_init */
	float tmax;                /* the culling distance: the nearest hit so far (any hit: -inf once found) */
	float dx, dy, dz;
	uint8_t nx, ny, nz;        /* byte offset of the near row in struct planes6's pair: 0 or PLANES6_ROW */
	uint8_t live;              /* 15 while the ray is traced (any hit: 0 once it is found) */
#if WATERTIGHT
	float wo[3], ws[3];        /* the watertight test's origin[k[i]] and shear (struct wt_ray) */
	int8_t wk[3], pad[5];
#endif
};
_Static_assert(sizeof(struct sray) == (WATERTIGHT ? 80 : 48) && offsetof(struct sray, ix) == 16, "sray layout");

/* struct planes6's row layout, which sray.nx..nz index by bytes, is asserted in accel_node.h. */

struct sentry { uint32_t ref, cnt, off, len; };

/* A block's state: ~88 B per ray, in the calling thread's workspace
 * (struct accel_ws: neither the call nor a thread's stack pays for it). Ray id i
 * of the block is rays[map[i]], its result hits[map[i]] or occ[map[i]]. */
struct accel_block {
	const struct accel *acc;
	const struct ray *rays;
	const uint32_t *map;
	struct hit *hits;
	uint8_t *occ;
	struct sentry st[ACCEL_STACK];
	int oct;                       /* the block's most common octant */
	int uni;                       /* every ray of the block is of octant oct */
	struct sray R[STREAM_BLOCK];
	uint16_t ids[STREAM_IDS];
	uint16_t tmp[BVH_WIDTH][STREAM_BLOCK + 8];   /* + 8: u16x8_compact writes 8 slots */
};
size_t accel_block_bytes(void) { return sizeof(struct accel_block); }

/* The block's rays; the ids of those that meet the scene's bounds start the
 * root's list. Returns that list's length. */
static uint32_t stream_init(struct accel_block *s, const struct accel *acc, const struct ray *rays,
			    const uint32_t *map, int n)
{
	int hist[8] = { 0 };
	uint32_t len = 0;
	s->acc = acc;
	s->rays = rays;
	s->map = map;
	/* The ray's 16-byte halves straight into the block's copy, 1/d from
	 * one 4-wide division (accel_rayx_init's, lane by lane); the root
	 * test is accel_box's */
	vm4 lane3 = vm4_from_bits(8);
	for (int i = 0; i < n; i++) {
		/* struct ray: o.x o.y o.z tmin d.x d.y d.z tmax (asserted in accel_packet.h) */
		const struct ray *r = &rays[map[i]];
		const float *f = (const float *)(const void *)r;
		vf4 d = vf4_loadu(f + 4), inv = vf4_rcp(d);
		int oct = vm4_movemask(vi4_as_vm4(vi4_sra(vf4_as_vi4(inv), 31))) & 7;
		struct sray *R = &s->R[i];
		vf4_storeu(&R->ox, vf4_loadu(f));
		vf4_storeu(&R->ix, vf4_select(lane3, d, inv));   /* 1/d and tmax */
		R->dx = r->d.x; R->dy = r->d.y; R->dz = r->d.z;
		/* the octant's bit k times PLANES6_ROW, kept in place (one and, one
		 * shift: a shift down first cost 2 instructions per ray more) */
		R->nx = (uint8_t)((oct & 1) * PLANES6_ROW);
		R->ny = (uint8_t)((oct & 2) * (PLANES6_ROW / 2));
		R->nz = (uint8_t)((oct & 4) * (PLANES6_ROW / 4));
		R->live = 15;
#if WATERTIGHT
		struct wt_ray w;
		wt_ray_init(&w, r->d);
		for (int k = 0; k < 3; k++) {
			R->wo[k] = v3_get(r->o, w.k[k]);
			R->ws[k] = w.s[k];
			R->wk[k] = (int8_t)w.k[k];
		}
#endif
		hist[oct]++;
		struct accel_rayx x = { r->o, v3_make(R->ix, R->iy, R->iz), { oct & 1, (oct >> 1) & 1, oct >> 2 }, oct };
		float tn;
		if (acc->nqnodes && accel_box(&acc->bounds, &x, r->tmin, r->tmax, &tn))
			s->ids[len++] = (uint16_t)i;
	}
	s->oct = 0;
	for (int o = 1; o < 8; o++)
		if (hist[o] > hist[s->oct])
			s->oct = o;
	s->uni = hist[s->oct] == n;
	return len;
}

/* Ray id as the single-ray kernel wants it, from the block's copy (no
 * division again). */
static inline void stream_ray1(const struct accel_block *s, int id, struct ray1 *x)
{
	const struct sray *R = &s->R[id];
	int neg[3] = { R->nx != 0, R->ny != 0, R->nz != 0 };
	ray1_set(x, v3_make(R->ox, R->oy, R->oz), v3_make(R->ix, R->iy, R->iz), v3_make(R->dx, R->dy, R->dz), neg);
}

/* accel_box on the decoded child boxes of p for ray R (node_hit1's
 * arithmetic, with the rows picked by R's octant). */
static inline int sray_hit(const struct planes6 *p, const struct sray *R)
{
	const uint8_t *b = (const uint8_t *)(const void *)p;
	vf4 ox = vf4_set1(R->ox), oy = vf4_set1(R->oy), oz = vf4_set1(R->oz);
	vf4 ix = vf4_set1(R->ix), iy = vf4_set1(R->iy), iz = vf4_set1(R->iz);
	vf4 qx = vf4_mul(ox, ix), qy = vf4_mul(oy, iy), qz = vf4_mul(oz, iz);
	vf4 x0 = vf4_fmsub_fast(vf4_loadu((const float *)(const void *)(b + R->nx)), ix, qx);
	vf4 x1 = vf4_fmsub_fast(vf4_loadu((const float *)(const void *)(b + PLANES6_ROW - R->nx)), ix, qx);
	vf4 y0 = vf4_fmsub_fast(vf4_loadu((const float *)(const void *)(b + 2 * PLANES6_ROW + R->ny)), iy, qy);
	vf4 y1 = vf4_fmsub_fast(vf4_loadu((const float *)(const void *)(b + 3 * PLANES6_ROW - R->ny)), iy, qy);
	vf4 z0 = vf4_fmsub_fast(vf4_loadu((const float *)(const void *)(b + 4 * PLANES6_ROW + R->nz)), iz, qz);
	vf4 z1 = vf4_fmsub_fast(vf4_loadu((const float *)(const void *)(b + 5 * PLANES6_ROW - R->nz)), iz, qz);
	vf4 t0 = vf4_max(x0, vf4_max(y0, vf4_max(z0, vf4_set1(R->tmin))));
	vf4 t1 = vf4_min(x1, vf4_min(y1, vf4_min(z1, vf4_set1(R->tmax))));
	return vm4_movemask(vf4_le(t0, t1));
}

static void ray_single(struct accel_block *s, int id, uint32_t ref, uint32_t cnt, int any);

#if STREAM_GROUP8
/* The node test 8 rays at a time, for the ids [0, k) of the list, k the
 * largest multiple of 8 in len: each ray's id appended to the lists
 * (s->tmp, counts cn[0..3]) of the children it hits. Returns k. In a block
 * of one octant (uni, a constant here: two copies of the loop), each
 * child's near and far planes are picked once per node; otherwise per lane
 * by the sign of 1/d, which costs 24 selects per 8 rays. */
ACCEL_INLINE uint32_t stream_group_w8(struct accel_block *s, const struct planes6 *p, const uint16_t *ids, uint32_t len,
				    int valid, const int uni, uint32_t cn[BVH_WIDTH])
{
	uint32_t k = 0;
	/* each child's near and far planes for octant o (uni: the block's;
	 * otherwise octant 0, swapped below per lane whose 1/d is negative) */
	struct { vf8 nx, fx, ny, fy, nz, fz; } cb[BVH_WIDTH];
	int o = uni ? s->oct : 0;
	const float *nx = o & 1 ? p->hx : p->lx, *fx = o & 1 ? p->lx : p->hx;
	const float *ny = o & 2 ? p->hy : p->ly, *fy = o & 2 ? p->ly : p->hy;
	const float *nz = o & 4 ? p->hz : p->lz, *fz = o & 4 ? p->lz : p->hz;
	for (int c = 0; c < BVH_WIDTH; c++) {
		cb[c].nx = vf8_set1(nx[c]); cb[c].fx = vf8_set1(fx[c]);
		cb[c].ny = vf8_set1(ny[c]); cb[c].fy = vf8_set1(fy[c]);
		cb[c].nz = vf8_set1(nz[c]); cb[c].fz = vf8_set1(fz[c]);
	}
	const struct sray *R = s->R;
	for (; k + 8 <= len; k += 8) {
		vf4 a[8], b[8];
		const uint16_t *g = ids + k;   /* (not ids[k + i]: gcc then redoes the 32-bit index per ray) */
		for (int i = 0; i < 8; i++) {
			const float *f = &R[g[i]].ox;
			a[i] = vf4_loadu(f);
			b[i] = vf4_loadu(f + 4);
		}
		vf4_transpose(&a[0], &a[1], &a[2], &a[3]); vf4_transpose(&a[4], &a[5], &a[6], &a[7]);
		vf4_transpose(&b[0], &b[1], &b[2], &b[3]); vf4_transpose(&b[4], &b[5], &b[6], &b[7]);
		vf8 ox = vf8_from4(a[0], a[4]), oy = vf8_from4(a[1], a[5]), oz = vf8_from4(a[2], a[6]);
		vf8 tmin = vf8_from4(a[3], a[7]);
		vf8 ix = vf8_from4(b[0], b[4]), iy = vf8_from4(b[1], b[5]), iz = vf8_from4(b[2], b[6]);
		vf8 tmax = vf8_from4(b[3], b[7]);
		vf8 qx = vf8_mul(ox, ix), qy = vf8_mul(oy, iy), qz = vf8_mul(oz, iz);
		vm8 sx = vf8_signmask(ix), sy = vf8_signmask(iy), sz = vf8_signmask(iz);   /* mixed blocks only */
		for (int c = 0; c < BVH_WIDTH; c++) {
			vf8 x0, x1, y0, y1, z0, z1;
			if (uni) {
				x0 = vf8_fmsub_fast(cb[c].nx, ix, qx); x1 = vf8_fmsub_fast(cb[c].fx, ix, qx);
				y0 = vf8_fmsub_fast(cb[c].ny, iy, qy); y1 = vf8_fmsub_fast(cb[c].fy, iy, qy);
				z0 = vf8_fmsub_fast(cb[c].nz, iz, qz); z1 = vf8_fmsub_fast(cb[c].fz, iz, qz);
			} else {
				x0 = vf8_fmsub_fast(vf8_select(sx, cb[c].fx, cb[c].nx), ix, qx);
				x1 = vf8_fmsub_fast(vf8_select(sx, cb[c].nx, cb[c].fx), ix, qx);
				y0 = vf8_fmsub_fast(vf8_select(sy, cb[c].fy, cb[c].ny), iy, qy);
				y1 = vf8_fmsub_fast(vf8_select(sy, cb[c].ny, cb[c].fy), iy, qy);
				z0 = vf8_fmsub_fast(vf8_select(sz, cb[c].fz, cb[c].nz), iz, qz);
				z1 = vf8_fmsub_fast(vf8_select(sz, cb[c].nz, cb[c].fz), iz, qz);
			}
			vf8 t0 = vf8_max(x0, vf8_max(y0, vf8_max(z0, tmin)));
			vf8 t1 = vf8_min(x1, vf8_min(y1, vf8_min(z1, tmax)));
			int m = vm8_movemask(vf8_le(t0, t1)) & -((valid >> c) & 1);
			cn[c] += (uint32_t)u16x8_compact(ids + k, m, s->tmp[c] + cn[c]);
		}
	}
	return k;
}
#endif

/* Inner node e->ref for the rays of its list: their ids go to the lists of
 * the children they hit, which are pushed (far first, so the nearest for the
 * block's octant is on top) in place of the node's own list. A child list
 * with no room left is traced singly (ray_single). */
static inline int stream_node(struct accel_block *s, const struct sentry *e, int sp, int any)
{
	const struct bvh_qnode *n = &s->acc->qnodes[e->ref];
	struct planes6 tmp;
	const struct planes6 *p = node_planes(s->acc, e->ref, &tmp);
	int valid = child_mask(n);
	uint32_t cn[BVH_WIDTH] = { 0 };   /* each child's list length */
	const uint16_t *ids = s->ids + e->off;
	STAT(nodes, e->len);
	uint32_t k = 0;
#if STREAM_GROUP8
	k = s->uni ? stream_group_w8(s, p, ids, e->len, valid, 1, cn) : stream_group_w8(s, p, ids, e->len, valid, 0, cn);
#endif
	for (; k < e->len; k++) {
		uint16_t id = ids[k];
		const struct sray *R = &s->R[id];
		int m = sray_hit(p, R) & valid & R->live;
		for (int c = 0; c < BVH_WIDTH; c++) {   /* branch-free: the id is written, kept where hit */
			s->tmp[c][cn[c]] = id;
			cn[c] += ((uint32_t)m >> c) & 1u;
		}
	}
	unsigned ord = node_order(n, s->oct);
	uint32_t pos = e->off;
	for (int i = BVH_WIDTH - 1; i >= 0; i--) {
		int c = node_order_slot(ord, i);
		if (!cn[c])
			continue;
		if (pos + cn[c] > STREAM_IDS) {
			SPILL();
			for (uint32_t k = 0; k < cn[c]; k++)
				ray_single(s, s->tmp[c][k], n->child[c], bvh_qcount(n, c), any);
			continue;
		}
		memcpy(s->ids + pos, s->tmp[c], cn[c] * sizeof *s->ids);
		s->st[sp].ref = n->child[c];
		s->st[sp].cnt = bvh_qcount(n, c);
		s->st[sp].off = pos;
		s->st[sp].len = cn[c];
		sp++;
		pos += cn[c];
	}
	return sp;
}

/* ---- leaves and hand-overs, closest or any hit ---------------------------- */

/* Any hit: ray id is occluded; it leaves every later test (live 0, and
 * tmax -inf for the 8-ray box test, which does not read live). */
static inline void sray_occluded(struct accel_block *s, int id)
{
	s->occ[s->map[id]] = 1;
	s->R[id].live = 0;
	s->R[id].tmax = -GL_INF;
}

/* Ray id from subtree ref (count cnt when a compact leaf) on with the
 * single-ray kernel. */
static void ray_single(struct accel_block *s, int id, uint32_t ref, uint32_t cnt, int any)
{
	struct ray1 x;
	const struct ray *r = &s->rays[s->map[id]];
	if (any) {
		if (!s->R[id].live)
			return;
		stream_ray1(s, id, &x);
		if (accel_any1x(s->acc, r, &x, ref, cnt))
			sray_occluded(s, id);
		return;
	}
	struct hit *h = &s->hits[s->map[id]];
	stream_ray1(s, id, &x);
	accel_closest1x(s->acc, r, &x, h, ref, cnt);
	s->R[id].tmax = h->t;   /* still the ray's tmax when nothing was hit */
}

/* Ray R of a list against W triangles f (SoA, lanes gl): the hit mask, with
 * t, u, v, by the build's triangle test; R's splats made W wide. */
#if WATERTIGHT
#define BLOCK_TRI_TEST(W, V, f, R, gl, t, u, v)                                                    \
	(tri_wt_w##W(f, (const V[3]){ V##_set1((R)->wo[0]), V##_set1((R)->wo[1]), V##_set1((R)->wo[2]) }, \
		     (const V[3]){ V##_set1((R)->ws[0]), V##_set1((R)->ws[1]), V##_set1((R)->ws[2]) },  \
		     (const int[3]){ (R)->wk[0], (R)->wk[1], (R)->wk[2] }, V##_set1((R)->tmin),         \
		     V##_set1((R)->tmax), &t, &u, &v) & (gl))
#else
#define BLOCK_TRI_TEST(W, V, f, R, gl, t, u, v)                                                    \
	(tri_mt_w##W(f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], V##_set1((R)->ox),              \
		     V##_set1((R)->oy), V##_set1((R)->oz), V##_set1((R)->dx), V##_set1((R)->dy),            \
		     V##_set1((R)->dz), V##_set1((R)->tmin), V##_set1((R)->tmax), &t, &u, &v) & (gl))
#endif

/* leaf_rays_w4 / leaf_rays_w8 (the width idiom of accel_node.h): W
 * triangles f (SoA, lanes gl, ids from prim_index[first..]) against the
 * rays of a list; 8 for a fast leaf of 5 to 8 triangles in one go
 * (fleaf_both: native 8-wide). */
#define ACCEL_DEFINE_LEAF_RAYS(W, V)                                                                  \
	static inline void leaf_rays_w##W(struct accel_block *s, const V f[9], int gl, uint32_t first,   \
					  const uint16_t *ids, uint32_t len, int any)                    \
	{                                                                                               \
		for (uint32_t k = 0; k < len; k++) {                                                    \
			struct sray *R = &s->R[ids[k]];                                                 \
			if (any && !R->live)                                                            \
				continue;                                                               \
			V t, u, v;                                                                      \
			int m = BLOCK_TRI_TEST(W, V, f, R, gl, t, u, v);                                \
			if (!m)                                                                         \
				continue;                                                               \
			if (any) {                                                                      \
				sray_occluded(s, ids[k]);                                               \
			} else {                                                                        \
				struct hit *h = &s->hits[s->map[ids[k]]];                               \
				take_hits_w##W(s->acc, first, m, t, u, v, h);                           \
				R->tmax = h->t;                                                         \
			}                                                                               \
		}                                                                                       \
	}
ACCEL_DEFINE_LEAF_RAYS(4, vf4)
ACCEL_DEFINE_LEAF_RAYS(8, vf8)

/* Leaf e->ref against the rays of its list, group by group: each group
 * loaded and transposed once (fast) or gathered once (compact). */
static inline void stream_leaf(struct accel_block *s, const struct sentry *e, int any)
{
	const struct accel *acc = s->acc;
	const uint16_t *ids = s->ids + e->off;
	STAT(leaves, e->len);
	vf4 f[9];
	if (acc->leaf) {
		const struct bvh_fleaf *l = fleaf(acc, e->ref);
		STAT(tris, (uint64_t)l->count * e->len);
		if (GLINT_SIMD_NATIVE8 && l->count > 4) {
			vf8 f8[9];
			fleaf_both(l, f8);
			leaf_rays_w8(s, f8, (1 << l->count) - 1, l->first, ids, e->len, any);
			return;
		}
		for (uint32_t g = 0; 4 * g < l->count; g++) {
			fleaf_group(l, g, f);
			leaf_rays_w4(s, f, group_lanes(l->count, g), l->first + 4 * g, ids, e->len, any);
		}
		return;
	}
	float buf[36];
	uint32_t first = e->ref & ~BVH_LEAF;
	STAT(tris, (uint64_t)e->cnt * e->len);
	leaf_gather(acc, first, e->cnt, buf);
	for (int i = 0; i < 9; i++)
		f[i] = vf4_loadu(buf + 4 * i);
	leaf_rays_w4(s, f, (1 << e->cnt) - 1, first, ids, e->len, any);
}

/* The block's walk: lists thinner than STREAM_THIN go on singly, leaves
 * test their list, inner nodes split theirs among their children. */
static inline void stream_walk(struct accel_block *s, uint32_t len, int any)
{
	int sp = 0;
	if (len) {
		s->st[0].ref = 0; s->st[0].cnt = 0; s->st[0].off = 0; s->st[0].len = len;
		sp = 1;
	}
	while (sp) {
		struct sentry e = s->st[--sp];
		if (e.len < STREAM_THIN) {
			for (uint32_t k = 0; k < e.len; k++)
				ray_single(s, s->ids[e.off + k], e.ref, e.cnt, any);
		} else if (e.ref & BVH_LEAF) {
			stream_leaf(s, &e, any);
		} else {
			sp = stream_node(s, &e, sp, any);
		}
	}
}

void accel_block_closest(const struct accel *acc, struct accel_block *s, const struct ray *rays, const uint32_t *map,
			 struct hit *hits, int n)
{
	STAT(rays, n);
	s->hits = hits;
	for (int base = 0; base < n; base += STREAM_BLOCK) {
		int m = n - base < STREAM_BLOCK ? n - base : STREAM_BLOCK;
		for (int i = 0; i < m; i++) {
			struct hit *h = &hits[map[base + i]];
			h->prim = PRIM_NONE;
			h->t = rays[map[base + i]].tmax;
			h->u = h->v = 0.0f;
		}
		stream_walk(s, stream_init(s, acc, rays, map + base, m), 0);
		for (int i = 0; i < m; i++)
			accel_shapes_intersect(acc->scene, &rays[map[base + i]], &hits[map[base + i]]);
	}
}

void accel_block_any(const struct accel *acc, struct accel_block *s, const struct ray *rays, const uint32_t *map,
		     uint8_t *occ, int n)
{
	STAT(rays, n);
	s->occ = occ;
	for (int base = 0; base < n; base += STREAM_BLOCK) {
		int m = n - base < STREAM_BLOCK ? n - base : STREAM_BLOCK;
		for (int i = 0; i < m; i++)
			occ[map[base + i]] = 0;
		stream_walk(s, stream_init(s, acc, rays, map + base, m), 1);
		for (int i = 0; i < m; i++)
			if (!occ[map[base + i]])
				occ[map[base + i]] = (uint8_t)accel_shapes_occluded(acc->scene, &rays[map[base + i]]);
	}
}
