/* geom.c - the surface record and the brute-force reference tracer. */
#include "geom.h"

/* Barycentrics (b0, b1, b2) of a hit moved, when it lies within err of an
 * edge, to err inside the triangle (twice its area: a2). A hit that close to
 * an edge may be computed on the far side of a wall meeting the triangle
 * there (a concave corner: the point of a floor by a wall, rounded to just
 * behind the wall), and no offset along this triangle's normal brings it
 * back: tests/test_corner.c counted 850 of 24k rays spawned near the edges
 * of a closed room escaping it before this. The distance to the edge
 * opposite vertex i is b_i a2 / |edge i|; the point goes into the triangle
 * inset by err, the same map for all three: across the edge by err, along
 * it by a fraction of that. A triangle too narrow for that (sum of the
 * insets over half the triangle: 295 of sponza's 66k slivers, 0.2 % of
 * its area) keeps its points, and hits further in keep their bits. */
static void tri_inset(float len0, float len1, float len2, float a2, float err, float *b0, float *b1, float *b2)
{
	if (!(a2 > 0.0f))
		return;
	float k = err / a2;
	float d0 = k * len0, d1 = k * len1, d2 = k * len2;
	if (*b0 >= d0 && *b1 >= d1 && *b2 >= d2)
		return;
	float dsum = d0 + d1 + d2;
	if (dsum > 0.5f)
		return;   /* a sliver narrower than a few err: moving in would move it along */
	float s0 = geom_max(*b0 - d0, 0.0f), s1 = geom_max(*b1 - d1, 0.0f), s2 = geom_max(*b2 - d2, 0.0f);
	float ssum = s0 + s1 + s2, f = ssum > 0.0f ? (1.0f - dsum) / ssum : 0.0f;
	if (!(ssum > 0.0f))
		s0 = s1 = s2 = f = (1.0f - dsum) / 3.0f, f = 1.0f;
	*b0 = d0 + s0 * f;
	*b1 = d1 + s1 * f;
	*b2 = d2 + s2 * f;
}

/* The hit point is computed from the primitive, not as o + t d, whose error
 * grows with |o| and t: from the barycentrics on a triangle (an affine
 * combination of the vertices, off their plane by ulps of the vertices) and
 * reprojected onto a sphere or a disk's plane, the forms Waechter and Binder
 * (Ray Tracing Gems ch. 6) and pbrt-v4 (section 6.8) assume: then its error
 * is set by the primitive's own magnitudes, which err bounds. */
void geom_surface(const struct scene *s, const struct ray *r, const struct hit *h, struct surf *out)
{
	out->prim = h->prim;
	if (h->prim & PRIM_SHAPE) {
		const struct shape *sh = &s->shapes[h->prim & ~PRIM_SHAPE];
		v3 c = geom_shape_centre(sh, r->time);
		v3 p = v3_madd(r->o, r->d, h->t);
		out->mat = sh->mat;
		if (sh->kind == SHAPE_DISK) {
			out->ng = sh->n;
			p = v3_madd(p, sh->n, -v3_dot(v3_sub(p, c), sh->n));
		} else {
			v3 v = v3_sub(p, c);
			float l = v3_len(v);
			out->ng = l > 0.0f ? v3_scale(v, 1.0f / l) : v3_neg(r->d);
			p = v3_madd(c, out->ng, sh->r);
		}
		out->p = p;
		out->err = geom_err(geom_shape_scale(sh, c));
		out->ns = out->ng;
	} else {
		uint32_t k = h->prim;
		const uint32_t *t = s->tri + 3 * k;
		v3 p0 = s->pos[t[0]], p1 = s->pos[t[1]], p2 = s->pos[t[2]];
		/* the edges, their squares, the normal and its length once, for
		 * the error scale, the inset and the normal alike */
		v3 e1 = v3_sub(p1, p0), e2 = v3_sub(p2, p0), e3 = v3_sub(p2, p1);
		float a = v3_dot(e1, e1), b = v3_dot(e2, e2), c = v3_dot(e3, e3);
		v3 n = v3_cross(e1, e2);
		float nl = v3_len(n);
		float w = 1.0f - h->u - h->v, b1 = h->u, b2 = h->v;
		out->err = s->tri_err ? s->tri_err[k] : geom_err(geom_tri_scale_parts(p0, p1, p2, a, b, c, nl));
		tri_inset(sqrtf(c), sqrtf(b), sqrtf(a), nl, out->err, &w, &b1, &b2);
		out->p = v3_add(v3_scale(p0, w), v3_add(v3_scale(p1, b1), v3_scale(p2, b2)));
		out->mat = s->tri_mat[k];
		/* an OBJ may hold a triangle whose float cross product vanishes
		 * though the traversal's test found it: face the ray, as a sphere's
		 * centre hit does, rather than a NaN normal */
		out->ng = nl > 0.0f && nl < GL_INF ? v3_scale(n, 1.0f / nl) : v3_neg(r->d);
		out->ns = out->ng;
		if (s->tri_nrm && s->tri_nrm[3 * k] != PRIM_NONE) {
			const uint32_t *nk = s->tri_nrm + 3 * k;
			v3 ns = v3_add(v3_scale(s->nrm[nk[0]], 1.0f - h->u - h->v),
				       v3_add(v3_scale(s->nrm[nk[1]], h->u), v3_scale(s->nrm[nk[2]], h->v)));
			float l = v3_len(ns);
			if (l > 0.0f) {
				ns = v3_scale(ns, 1.0f / l);
				out->ns = v3_dot(ns, out->ng) < 0.0f ? v3_neg(ns) : ns;
			}
		}
	}
	out->front = v3_dot(out->ng, r->d) < 0.0f;
	if (!out->front) {
		out->ng = v3_neg(out->ng);
		out->ns = v3_neg(out->ns);
	}
}

int geom_brute_intersect(const struct scene *s, const struct ray *r, struct hit *h)
{
	struct ray rr = *r;
	h->prim = PRIM_NONE;
	h->t = r->tmax;
	for (uint32_t k = 0; k < s->ntris; k++) {
		const uint32_t *t = s->tri + 3 * k;
		float tt, u, v;
		if (geom_tri(&rr, s->pos[t[0]], s->pos[t[1]], s->pos[t[2]], &tt, &u, &v)) {
			/* keep the first of equal t: ties on coincident triangles go to the lower id */
			if (h->prim == PRIM_NONE || tt < h->t) {
				h->t = tt; h->u = u; h->v = v; h->prim = k;
				rr.tmax = tt;
			}
		}
	}
	for (uint32_t k = 0; k < s->nshapes; k++) {
		float tt;
		if (geom_shape(&rr, &s->shapes[k], &tt) && (h->prim == PRIM_NONE || tt < h->t)) {
			h->t = tt; h->u = h->v = 0.0f; h->prim = PRIM_SHAPE | k;
			rr.tmax = tt;
		}
	}
	return h->prim != PRIM_NONE;
}

int geom_brute_occluded(const struct scene *s, const struct ray *r)
{
	for (uint32_t k = 0; k < s->ntris; k++) {
		const uint32_t *t = s->tri + 3 * k;
		float tt, u, v;
		if (geom_tri(r, s->pos[t[0]], s->pos[t[1]], s->pos[t[2]], &tt, &u, &v))
			return 1;
	}
	for (uint32_t k = 0; k < s->nshapes; k++) {
		float tt;
		if (geom_shape(r, &s->shapes[k], &tt))
			return 1;
	}
	return 0;
}
