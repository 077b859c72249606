/* accel_any.c - any hit for 8-ray packets (shadow rays): each child box
 * tested against the packet's lanes (box_hit8), lanes dropped as they find
 * an occluder, a one-triangle shadow cache per thread, and the single-ray
 * kernel for the last lanes where hand-overs pay (accel_packet.h). The
 * answers are the single-ray kernel's (the same triangle test, lane by
 * lane). */
#include "accel_packet.h"

/* Lanes that miss every inverted infinite box (an empty child slot, see
 * planes_all): origin and direction finite, and o * (1/d) finite on some
 * axis k (x - x is 0 only for finite x). On that axis 1/d is finite and not
 * 0, so the near plane is +inf and the far one -inf, and t0 <= t1 fails
 * whatever the other axes give (NaN is passed over, or is tmin or tmax's
 * own, which fails the test too). */
static inline int ray8_tame(const struct ray8 *x)
{
	vf8 z = vf8_set1(0.0f);
#define FINITE8(v) vf8_eq(vf8_sub((v), (v)), z)
	vm8 f = vm8_and(vm8_and(FINITE8(x->ox), vm8_and(FINITE8(x->oy), FINITE8(x->oz))),
			vm8_and(FINITE8(x->dx), vm8_and(FINITE8(x->dy), FINITE8(x->dz))));
	vm8 q = vm8_or(FINITE8(x->qx), vm8_or(FINITE8(x->qy), FINITE8(x->qz)));
#undef FINITE8
	return vm8_movemask(vm8_and(f, q));
}

/* Triangle j of fast leaf l against the 8 rays, straight from the leaf's
 * table: each vertex one 4-wide load (the table's trailing zero covers the
 * last), e1 and e2 subtracted 4-wide (geom_tri's subtractions, lane by
 * lane), then splat. Scalar loads and subtractions, as gcc made of 8-wide
 * splats, took 2% more instructions (callgrind, sponza-interior shadow
 * rays: 425.8 against 412.8 per ray with AVX2's one-permute splat4). For any hit,
 * where a leaf is often left after its first triangles, this beat
 * leaf_soa_fill's transpose of the whole leaf (sponza-interior shadow
 * rays, best of 10 alternating runs: 19.66 against 18.53 Mrays/s). */
static inline int fleaf_tri_vs8(const uint8_t *g, const float *vt, const struct ray8 *x, vf8 tmax)
{
	vf4 a = vf4_loadu(vt + 3 * (size_t)g[0]);
	vf4 e1 = vf4_sub(vf4_loadu(vt + 3 * (size_t)g[4]), a), e2 = vf4_sub(vf4_loadu(vt + 3 * (size_t)g[8]), a);
	vf8 t, u, v;
	return tri8_mt(vf8_splat4(a, 0), vf8_splat4(a, 1), vf8_splat4(a, 2),
		       vf8_splat4(e1, 0), vf8_splat4(e1, 1), vf8_splat4(e1, 2),
		       vf8_splat4(e2, 0), vf8_splat4(e2, 1), vf8_splat4(e2, 2),
		       x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, &t, &u, &v);
}

/* The shadow cache (Haines and Greenberg 1986, "The Light Buffer: A
 * Shadow-Testing Accelerator", IEEE CG&A 6(9)): neighbouring shadow rays
 * are mostly blocked by the same triangle, so each thread keeps the last
 * triangle that occluded a lane of one of its packets, and tests it on a
 * packet's lanes before the traversal starts. Exact: it is a triangle of
 * the scene (any id below ntris is one; the first packet tests triangle 0),
 * tested as the leaves test it, and occlusion is a hit on any triangle. On
 * sponza-interior's bench shadow rays it answers 228729 of the 446796
 * occluded rays and all lanes of 21551 of the 130414 packets; callgrind,
 * the first 131072 of those rays: 381.0 instructions per ray against 395.2;
 * the shadow ray file 1.045x (two builds at once, median of 10 runs).
 * Two triangles (least recently used out) answered 250248 rays for 388.2
 * instructions, with the same time. Lanes handed to the single-ray kernel
 * (PACKET_HANDOVER: SSE, NEON) do not update it. */
static _Thread_local uint32_t last_occluder;

static inline int cached_occluder8(const struct scene *s, const struct ray8 *x, vf8 tmax)
{
	uint32_t id = last_occluder;
	if (id >= s->ntris)
		return 0;
	const uint32_t *ti = s->tri + 3 * (size_t)id;
	v3 p0 = s->pos[ti[0]], e1 = v3_sub(s->pos[ti[1]], p0), e2 = v3_sub(s->pos[ti[2]], p0);
	vf8 t, u, v;
	return tri8_mt(vf8_set1(p0.x), vf8_set1(p0.y), vf8_set1(p0.z), vf8_set1(e1.x), vf8_set1(e1.y),
		       vf8_set1(e1.z), vf8_set1(e2.x), vf8_set1(e2.y), vf8_set1(e2.z),
		       x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, &t, &u, &v);
}

/* Any hit for a packet. Leaner than intersect8: a stack entry is a child
 * and its lanes, without entry distances (nothing culls by them), children
 * go in slot order, and each node's planes are read where the build keeps
 * them decoded (node_planes). Callgrind, the first 131072 sponza-interior
 * shadow rays: 3931 instructions per packet against 4805 with intersect8's
 * scheme (entry distances, octant order, planes decoded at every visit).
 *
 * Its last lanes go to the single-ray kernel as intersect8's do, where
 * hand-overs pay (PACKET_HANDOVER).
 *
 * The node test is box_hit8 for every packet, not children8 with its
 * one-octant branch, and the push is not push8n: both measured slower in
 * this loop (children8: 0.86x, the two builds at once on the two cores,
 * median of 6 runs; push8n's octant order: 0.94x, best of 10 alternating
 * runs). A packet in one octant (most shadow packets: their rays end at
 * one point) reads each axis' near and far planes by row offset and skips
 * box_hit8's six selects per child (box_near8), in the same loop: 1.03-1.06x
 * on sponza-interior's shadow rays (AVX2, alternating runs on one core);
 * a whole copy of the loop for such packets had taken 7% more instructions
 * as gcc compiled it. */
static void occluded8(const struct accel *acc, const struct ray r[ACCEL_PACKET], int lanes, uint8_t occ[ACCEL_PACKET])
{
	STAT(rays, popcount8(lanes));
	struct ray8 x;
	vf8 tmax;
	int active = packet_begin(acc, r, lanes, &x, &tmax);
	int done = ~lanes & 255;   /* lanes past the packet's count count as done */
	struct lanes1 L1;
	L1.made = 0;
	/* The node test below does not mask empty child slots (3% of the
	 * instructions on sponza-interior's shadow rays): their boxes are
	 * inverted and infinite, which every lane of ray8_tame misses. Another
	 * lane (a non-finite ray, or a direction so short that o * (1/d)
	 * overflows on every axis; none in rendering) is answered by
	 * accel_occluded, shapes included. */
	int odd = lanes & ~ray8_tame(&x);
	for (int a = odd; a; a &= a - 1) {
		int l = lowest(a);
		if (accel_occluded(acc, &r[l]))
			done |= 1 << l;
		active &= ~(1 << l);
	}
	if (active)
		done |= cached_occluder8(acc->scene, &x, tmax) & active;
	/* one octant: near and far planes by row offset in struct planes6 */
	int nm[3] = { vm8_movemask(x.nx), vm8_movemask(x.ny), vm8_movemask(x.nz) }, nearo[3], faro[3];
	const int *near = nearo, *far = faro;
	for (int k = 0; k < 3; k++) {
		if (nm[k] != 0 && nm[k] != 255)
			near = 0;
		nearo[k] = 8 * k + (nm[k] ? 4 : 0);
		faro[k] = 8 * k + (nm[k] ? 0 : 4);
	}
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
		int lanes_left = popcount8(active);
		if (HANDOVER(lanes_left, ref)) {
			for (int a = active; a; a &= a - 1) {
				int l = lowest(a);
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
					int hit = fleaf_tri_vs8(g, vt, &x, tmax) & active;
					if (hit) {
						done |= hit;
						last_occluder = acc->prim_index[first + j];
					}
				}
			} else {
				struct leaf_soa L;
				leaf_soa_fill(acc, ref, cnt, &L);
				for (uint32_t j = 0; j < count && (active & ~done); j++) {
					vf8 t, u, v;
					int hit = tri_vs8(&L, j, &x, tmax, &t, &u, &v) & active;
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
		int m[4], any = 0;
		STAT(nodes, 1);
		if (near) {
			const float *f = (const float *)(const void *)p;   /* rows by offset: planes6 is 24 floats */
			for (int c = 0; c < 4; c++) {
				m[c] = box_near8(vf8_set1(f[near[0] + c]), vf8_set1(f[far[0] + c]), vf8_set1(f[near[1] + c]),
						 vf8_set1(f[far[1] + c]), vf8_set1(f[near[2] + c]), vf8_set1(f[far[2] + c]),
						 &x, tmax) & active;
				any |= m[c];
			}
		} else {
			for (int c = 0; c < 4; c++) {
				vf8 tn;
				m[c] = box_hit8(vf8_set1(p->lx[c]), vf8_set1(p->hx[c]), vf8_set1(p->ly[c]), vf8_set1(p->hy[c]),
						vf8_set1(p->lz[c]), vf8_set1(p->hz[c]), &x, tmax, &tn) & active;
				any |= m[c];
			}
		}
		if (!any) {
			active = 0;
			continue;
		}
		int next = -1;   /* the lowest slot hit goes next, the others are pushed */
		for (int c = 3; c >= 0; c--) {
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
	if (!acc->scene->nshapes) {
		for (int i = 0; i < ACCEL_PACKET; i++)
			if ((lanes >> i) & 1)
				occ[i] = (uint8_t)((done >> i) & 1);
		return;
	}
	for (int i = 0; i < ACCEL_PACKET; i++)
		if ((lanes >> i) & 1)
			occ[i] = (uint8_t)(((done >> i) & 1) ||
					   (!((odd >> i) & 1) && accel_shapes_occluded(acc->scene, &r[i])));
}

void accel_occluded_packet(const struct accel *acc, const struct ray *r, int n, uint8_t *occ)
{
	if (!acc->qnodes || WATERTIGHT || n < 2) {
		for (int i = 0; i < n; i++)
			occ[i] = (uint8_t)accel_occluded(acc, &r[i]);
		return;
	}
	for (; n > ACCEL_PACKET; n -= ACCEL_PACKET, r += ACCEL_PACKET, occ += ACCEL_PACKET)
		occluded8(acc, r, 0xff, occ);
	if (n == ACCEL_PACKET) {   /* a full packet is traced in place */
		occluded8(acc, r, (1 << n) - 1, occ);
		return;
	}
	struct ray p[ACCEL_PACKET];
	uint8_t po[ACCEL_PACKET];
	packet_fill(r, n, p);
	occluded8(acc, p, (1 << n) - 1, po);
	memcpy(occ, po, (size_t)n);
}
