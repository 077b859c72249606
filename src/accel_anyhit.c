/* accel_anyhit.c - any hit for packets of 8 rays, or 16 where vf16 is one
 * register (shadow rays): each child box
 * tested against the packet's lanes (box_hit_w8), lanes dropped as they find
 * an occluder, a one-triangle shadow cache per workspace (struct accel_ws:
 * one per thread), and the single-ray
 * kernel for the last lanes where hand-overs pay (accel_packet.h). The
 * answers are the single-ray kernel's (the same triangle test, lane by
 * lane). */
#include "accel_packet.h"

/* The packet width: 16 rays where vf16 is one register (AVX-512), where the
 * node and triangle tests cost one instruction per 16 rays; 8 elsewhere. The
 * shadow rays of 16 neighbouring pixels, which all end at the light, mostly
 * visit the same nodes: 16-ray packets measured 1.15-1.21x against 8-ray
 * ones on sponza-interior's bench shadow rays and 1.06-1.16x on the bunny's
 * (SIMD=avx512 both, alternating runs on one core).
 * ANY_W(stem) names the width's form (accel_node.h's idiom): ANY_W(box_hit)
 * is box_hit_w16 there, box_hit_w8 elsewhere; VA and MA name the simd.h
 * operations of the width's vector and mask. */
#if GLINT_SIMD_NATIVE16
#define ANY_LANES 16
#define VA(op) vf16_##op
#define MA(op) vm16_##op
typedef vf16 vfa;
typedef vm16 vma;
#else
#define ANY_LANES 8
#define VA(op) vf8_##op
#define MA(op) vm8_##op
typedef vf8 vfa;
typedef vm8 vma;
#endif
#define ANY_W(stem) ACCEL_W(stem, ANY_LANES)
#define ANY_ALL ((1 << ANY_LANES) - 1)
_Static_assert(ANY_LANES == ACCEL_ANY_PACKET, "accel_anyhit.c: the width streams form their packets to");
/* hand-overs index lanes1 (ACCEL_PACKET lanes): off wherever packets are wider */
_Static_assert(ANY_LANES == ACCEL_PACKET || !PACKET_HANDOVER, "accel_anyhit.c: hand-overs need ANY_LANES == ACCEL_PACKET");

/* Lanes that miss every inverted infinite box (an empty child slot, see
 * planes_all): origin and direction finite, and o * (1/d) finite on some
 * axis k (x - x is 0 only for finite x). On that axis 1/d is finite and not
 * 0, so the near plane is +inf and the far one -inf, and t0 <= t1 fails
 * whatever the other axes give (NaN is passed over, or is tmin or tmax's
 * own, which fails the test too). */
static inline int rays_tame(const struct ANY_W(ray) *x)
{
	vfa z = VA(set1)(0.0f);
#define FINITE(v) VA(eq)(VA(sub)((v), (v)), z)
#define AND(a, b) MA(and)(a, b)
	vma f = AND(AND(FINITE(x->ox), AND(FINITE(x->oy), FINITE(x->oz))),
		    AND(FINITE(x->dx), AND(FINITE(x->dy), FINITE(x->dz))));
	vma q = MA(or)(FINITE(x->qx), MA(or)(FINITE(x->qy), FINITE(x->qz)));
#undef AND
#undef FINITE
	return MA(movemask)(MA(and)(f, q));
}

/* Triangle j of fast leaf l against the packet's rays, straight from the leaf's
 * table: each vertex one 4-wide load (the table's trailing zero covers the
 * last), e1 and e2 subtracted 4-wide (geom_tri's subtractions, lane by
 * lane), then splat. Scalar loads and subtractions, as gcc made of 8-wide
 * splats, took 2% more instructions (callgrind, sponza-interior shadow
 * rays: 425.8 against 412.8 per ray with AVX2's one-permute splat4). For any hit,
 * where a leaf is often left after its first triangles, this beat
 * leaf_soa_fill's transpose of the whole leaf (sponza-interior shadow
 * rays, best of 10 alternating runs: 19.66 against 18.53 Mrays/s). */
static inline int fleaf_tri_vs(const uint8_t *g, const float *vt, const struct ANY_W(ray) *x, vfa tmax)
{
	vf4 a = vf4_loadu(vt + 3 * (size_t)g[0]);
	vf4 e1 = vf4_sub(vf4_loadu(vt + 3 * (size_t)g[4]), a), e2 = vf4_sub(vf4_loadu(vt + 3 * (size_t)g[8]), a);
	vfa t, u, v;
	return ANY_W(tri_mt)(VA(splat4)(a, 0), VA(splat4)(a, 1), VA(splat4)(a, 2),
			      VA(splat4)(e1, 0), VA(splat4)(e1, 1), VA(splat4)(e1, 2),
			      VA(splat4)(e2, 0), VA(splat4)(e2, 1), VA(splat4)(e2, 2),
			      x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, &t, &u, &v);
}

/* The shadow cache (Haines and Greenberg 1986, "The Light Buffer: A
 * Shadow-Testing Accelerator", IEEE CG&A 6(9)): neighbouring shadow rays
 * are mostly blocked by the same triangle, so each workspace keeps the last
 * triangle that occluded a lane of one of its packets, and tests it on a
 * packet's lanes before the traversal starts. Exact: it is a triangle of
 * the scene (any id below ntris is one; a new workspace's first packet tests triangle 0),
 * tested as the leaves test it, and occlusion is a hit on any triangle. On
 * sponza-interior's bench shadow rays it answers 228729 of the 446796
 * occluded rays and all lanes of 21551 of the 130414 packets; callgrind,
 * the first 131072 of those rays: 381.0 instructions per ray against 395.2;
 * the shadow ray file 1.045x (two builds at once, median of 10 runs).
 * Two triangles (least recently used out) answered 250248 rays for 388.2
 * instructions, with the same time. Lanes handed to the single-ray kernel
 * (PACKET_HANDOVER: SSE, NEON) do not update it. */
static inline int cached_occluder(const struct scene *s, uint32_t id, const struct ANY_W(ray) *x, vfa tmax)
{
	if (id >= s->ntris)
		return 0;
	const uint32_t *ti = s->tri + 3 * (size_t)id;
	v3 p0 = s->pos[ti[0]], e1 = v3_sub(s->pos[ti[1]], p0), e2 = v3_sub(s->pos[ti[2]], p0);
	vfa t, u, v;
	return ANY_W(tri_mt)(VA(set1)(p0.x), VA(set1)(p0.y), VA(set1)(p0.z), VA(set1)(e1.x), VA(set1)(e1.y),
			      VA(set1)(e1.z), VA(set1)(e2.x), VA(set1)(e2.y), VA(set1)(e2.z),
			      x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, &t, &u, &v);
}

/* Any hit for a packet. Leaner than intersect_w8: a stack entry is a child
 * and its lanes, without entry distances (nothing culls by them), children
 * go in slot order, and each node's planes are read where the build keeps
 * them decoded (node_planes). Callgrind, the first 131072 sponza-interior
 * shadow rays: 3931 instructions per packet against 4805 with intersect_w8's
 * scheme (entry distances, octant order, planes decoded at every visit).
 *
 * Its last lanes go to the single-ray kernel as intersect_w8's do, where
 * hand-overs pay (PACKET_HANDOVER).
 *
 * The node test is box_hit_w8 (box_hit_w16) for every packet, not children_w8
 * with its entry distances, and the push is not push_w8: both measured
 * slower in this loop (children_w8: 0.86x, the two builds at once on the two
 * cores, median of 6 runs; push_w8's octant order: 0.94x, best of 10
 * alternating runs). A packet in one octant (most shadow packets: their
 * rays end at one point) picks each axis' near and far planes once per node
 * and skips box_hit_w8's six selects per child (box_hit_uni_w8), in the same loop:
 * 1.03-1.06x on sponza-interior's shadow rays (AVX2, alternating runs on
 * one core); a whole copy of the loop for such packets had taken 7% more
 * instructions as gcc compiled it. */
static void occluded_lanes(const struct accel *acc, struct accel_ws *ws, const struct ray r[ANY_LANES], int lanes,
			   uint8_t occ[ANY_LANES])
{
	uint32_t last_occluder = ws->last_occluder;   /* the shadow cache, back to ws at the end */
	STAT(rays, ANY_W(popcount)(lanes));
	struct ANY_W(ray) x;
	vfa tmax;
	int active = ANY_W(packet_begin)(acc, r, lanes, &x, &tmax);
	int done = ~lanes & ANY_ALL;   /* lanes past the packet's count count as done */
	struct lanes1 L1;
	L1.made = 0;
	/* The node test below does not mask empty child slots (3% of the
	 * instructions on sponza-interior's shadow rays): their boxes are
	 * inverted and infinite, which every lane of rays_tame misses. Another
	 * lane (a non-finite ray, or a direction so short that o * (1/d)
	 * overflows on every axis; none in rendering) is answered by
	 * accel_single_occluded, shapes included. */
	int odd = lanes & ~rays_tame(&x);
	for (int a = odd; a; a &= a - 1) {
		int l = lowest_w16(a);
		if (accel_single_occluded(acc, &r[l]))
			done |= 1 << l;
		active &= ~(1 << l);
	}
	if (active)
		done |= cached_occluder(acc->scene, last_occluder, &x, tmax) & active;
	/* the octant when every lane is in one (bit k: 1/d negative on axis k), else -1 */
	int nx = MA(movemask)(x.nx), ny = MA(movemask)(x.ny), nz = MA(movemask)(x.nz);
	int oct = (nx == 0 || nx == ANY_ALL) && (ny == 0 || ny == ANY_ALL) && (nz == 0 || nz == ANY_ALL)
			  ? (nx & 1) | (ny & 1) << 1 | (nz & 1) << 2 : -1;
	struct { uint32_t ref, cnt; int mask; } st[ACCEL_STACK];
	int sp = 0;
	uint32_t ref = 0, cnt = 0;
	for (;;) {
		active &= ~done;
		while (!active && sp > 0) {
			sp--;
			active = st[sp].mask & ~done;
			ref = st[sp].ref;
			cnt = st[sp].cnt;
		}
		if (!active)
			break;
		int lanes_left = ANY_W(popcount)(active);
		if (HANDOVER(lanes_left, ref)) {
			for (int a = active; a; a &= a - 1) {
				int l = lowest_w16(a);
				if (accel_any1x(acc, &r[l], lane1(&L1, r, l), ref, cnt))
					done |= 1 << l;
			}
			active = 0;
			continue;
		}
		if (ref & BVH_LEAF) {
			uint32_t first, count;
			leaf_range(acc, ref, cnt, &first, &count);
			STAT(leaves, 1);
			STAT(tris, count);
			if (acc->leaf) {
				const struct bvh_fleaf *l = fleaf(acc, ref);
				const uint8_t *g = bvh_fleaf_idx(l);   /* triangle j's v0 index: lane j & 3 of group j >> 2 */
				const float *vt = bvh_fleaf_verts(l);
				for (uint32_t j = 0; j < count && (active & ~done); j++, g += (j & 3) ? 1 : 9) {
					int hit = fleaf_tri_vs(g, vt, &x, tmax) & active;
					if (hit) {
						done |= hit;
						last_occluder = acc->prim_index[first + j];
					}
				}
			} else {
				struct leaf_soa L;
				leaf_soa_fill(acc, ref, cnt, &L);
				for (uint32_t j = 0; j < count && (active & ~done); j++) {
					vfa t, u, v;
					int hit = ANY_W(tri_vs)(&L, j, &x, tmax, &t, &u, &v) & active;
					if (hit) {
						done |= hit;
						last_occluder = acc->prim_index[first + j];
					}
				}
			}
			active = 0;
			continue;
		}
		const struct bvh_qnode *n = &acc->qnodes[ref];
		struct planes6 tmp;
		const struct planes6 *p = node_planes(acc, ref, &tmp);
		int m[BVH_WIDTH], any = 0;
		STAT(nodes, 1);
		vfa tn[BVH_WIDTH];
		ANY_W(node_hit)(p, oct, &x, tmax, m, tn);
		for (int c = 0; c < BVH_WIDTH; c++) {
			m[c] &= active;
			any |= m[c];
		}
		if (!any) {
			active = 0;
			continue;
		}
		int next = -1;   /* the lowest slot hit goes next, the others are pushed */
		for (int c = BVH_WIDTH - 1; c >= 0; c--) {
			if (!m[c])
				continue;
			if (next >= 0) {
				st[sp].ref = n->child[next];
				st[sp].cnt = bvh_qcount(n, next);
				st[sp].mask = m[next];
				sp++;
			}
			next = c;
		}
		ref = n->child[next];
		cnt = bvh_qcount(n, next);
		active = m[next];
	}
	ws->last_occluder = last_occluder;
	if (!acc->scene->nshapes) {
		for (int i = 0; i < ANY_LANES; i++)
			if ((lanes >> i) & 1)
				occ[i] = (uint8_t)((done >> i) & 1);
		return;
	}
	for (int i = 0; i < ANY_LANES; i++)
		if ((lanes >> i) & 1)
			occ[i] = (uint8_t)(((done >> i) & 1) ||
					   (!((odd >> i) & 1) && accel_shapes_occluded(acc->scene, &r[i])));
}

void accel_anyhit_occluded(const struct accel *acc, struct accel_ws *ws, const struct ray *r, int n, uint8_t *occ)
{
	if (WATERTIGHT || n < 2) {
		for (int i = 0; i < n; i++)
			occ[i] = (uint8_t)accel_single_occluded(acc, &r[i]);
		return;
	}
	for (; n > ANY_LANES; n -= ANY_LANES, r += ANY_LANES, occ += ANY_LANES)
		occluded_lanes(acc, ws, r, ANY_ALL, occ);
	if (n == ANY_LANES) {   /* a full packet is traced in place */
		occluded_lanes(acc, ws, r, ANY_ALL, occ);
		return;
	}
	struct ray p[ANY_LANES];
	uint8_t po[ANY_LANES];
	packet_fill(r, n, p, ANY_LANES);
	occluded_lanes(acc, ws, p, (1 << n) - 1, po);
	memcpy(occ, po, (size_t)n);
}
