/* accel_ref.c - the reference traversal: the binary tree, one ray, scalar,
 * near child first (as in pbrt's BVHAccel), kept simple on purpose. The
 * 4-wide kernels (accel_single.c, accel_packet.c, accel_anyhit.c,
 * accel_block.c, reached through accel.c) are tested against it and
 * against brute force. */
#include "accel_leaf.h"

int accel_ref_intersect(const struct accel *acc, const struct ray *r, struct hit *h)
{
	const struct scene *s = acc->scene;
	h->prim = PRIM_NONE;
	h->t = r->tmax;
	h->u = h->v = 0.0f;
	if (acc->nodes && acc->nnodes) {
		struct accel_rayx x;
		accel_rayx_init(&x, r);
		struct ray rr = *r;
		struct { uint32_t node; float t; } stack[ACCEL_STACK];
		int sp = 0;
		float tn;
		if (accel_box(&acc->nodes[0].box, &x, r->tmin, r->tmax, &tn))
			stack[sp++].node = 0, stack[sp - 1].t = tn;
		while (sp > 0) {
			--sp;
			/* equal entry t may still hold a lower-id tie: cull strictly */
			if (h->prim != PRIM_NONE && stack[sp].t > h->t)
				continue;
			const struct bvh_node2 *n = &acc->nodes[stack[sp].node];
			if (n->count) {
				for (uint32_t i = n->first; i < n->first + n->count; i++) {
					uint32_t k = acc->prim_index[i];
					float t, u, v;
					if (accel_tri_ref(s, &rr, k, &t, &u, &v) && accel_better(t, k, h)) {
						h->t = t; h->u = u; h->v = v; h->prim = k;
						rr.tmax = t;
					}
				}
				continue;
			}
			uint32_t near = n->first, far = n->first + 1;
			if (x.neg[n->axis]) { near = far; far = n->first; }
			float tnear, tfar;
			int hn = accel_box(&acc->nodes[near].box, &x, r->tmin, rr.tmax, &tnear);
			int hf = accel_box(&acc->nodes[far].box, &x, r->tmin, rr.tmax, &tfar);
			if (hf) { stack[sp].node = far; stack[sp].t = tfar; sp++; }
			if (hn) { stack[sp].node = near; stack[sp].t = tnear; sp++; }
		}
	}
	accel_shapes_intersect(s, r, h);
	if (h->prim == PRIM_NONE)
		h->t = r->tmax;
	return h->prim != PRIM_NONE;
}

int accel_ref_occluded(const struct accel *acc, const struct ray *r)
{
	const struct scene *s = acc->scene;
	if (acc->nodes && acc->nnodes) {
		struct accel_rayx x;
		accel_rayx_init(&x, r);
		uint32_t stack[ACCEL_STACK];
		int sp = 0;
		float tn;
		if (accel_box(&acc->nodes[0].box, &x, r->tmin, r->tmax, &tn))
			stack[sp++] = 0;
		while (sp > 0) {
			const struct bvh_node2 *n = &acc->nodes[stack[--sp]];
			if (n->count) {
				for (uint32_t i = n->first; i < n->first + n->count; i++) {
					float t, u, v;
					if (accel_tri_ref(s, r, acc->prim_index[i], &t, &u, &v))
						return 1;
				}
				continue;
			}
			if (accel_box(&acc->nodes[n->first + 1].box, &x, r->tmin, r->tmax, &tn))
				stack[sp++] = n->first + 1;
			if (accel_box(&acc->nodes[n->first].box, &x, r->tmin, r->tmax, &tn))
				stack[sp++] = n->first;
		}
	}
	return accel_shapes_occluded(s, r);
}
