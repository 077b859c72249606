/* geom.h - ray/primitive intersection and the surface record.
 *
 * These are the reference tests every accelerator must agree with: the
 * brute-force tracer in accel_ref.c calls them directly. */
#ifndef GLINT_GEOM_H
#define GLINT_GEOM_H

#include "vec.h"
#include "scene.h"

struct hit {
	float t;
	uint32_t prim;         /* triangle index, PRIM_SHAPE|shape, or PRIM_NONE */
	float u, v;            /* triangle barycentrics of v1 and v2 */
};

/* Möller & Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection".
 * Two-sided. Returns 1 and fills t,u,v when tmin <= t <= tmax. */
static inline int geom_tri(const struct ray *r, v3 p0, v3 p1, v3 p2, float *t, float *u, float *v)
{
	v3 e1 = v3_sub(p1, p0), e2 = v3_sub(p2, p0);
	v3 pv = v3_cross(r->d, e2);
	float det = v3_dot(e1, pv);
	if (det == 0.0f)
		return 0;
	float inv = 1.0f / det;
	v3 tv = v3_sub(r->o, p0);
	float uu = v3_dot(tv, pv) * inv;
	if (uu < 0.0f || uu > 1.0f)
		return 0;
	v3 qv = v3_cross(tv, e1);
	float vv = v3_dot(r->d, qv) * inv;
	if (vv < 0.0f || uu + vv > 1.0f)
		return 0;
	float tt = v3_dot(e2, qv) * inv;
	if (!(tt >= r->tmin && tt <= r->tmax))
		return 0;
	*t = tt; *u = uu; *v = vv;
	return 1;
}

/* Centre of a shape at the ray's time. */
static inline v3 geom_shape_centre(const struct shape *s, float time)
{
	return v3_madd(s->c, s->vel, time);
}

/* Sphere or disk; returns 1 and the nearest t in [tmin, tmax]. The sphere
 * test uses the numerically careful form (Haines et al., Ray Tracing Gems
 * ch. 7): b' = -d.f, discriminant from |f - (f.d)d|^2. */
static inline int geom_shape(const struct ray *r, const struct shape *s, float *t)
{
	v3 c = geom_shape_centre(s, r->time);
	if (s->kind == SHAPE_DISK) {
		float dn = v3_dot(r->d, s->n);
		if (dn == 0.0f)
			return 0;
		float tt = v3_dot(v3_sub(c, r->o), s->n) / dn;
		if (!(tt >= r->tmin && tt <= r->tmax))
			return 0;
		v3 q = v3_sub(v3_madd(r->o, r->d, tt), c);
		if (v3_dot(q, q) > s->r * s->r)
			return 0;
		*t = tt;
		return 1;
	}
	v3 f = v3_sub(r->o, c);
	float a = v3_dot(r->d, r->d);
	float b = -v3_dot(f, r->d);
	v3 l = v3_madd(f, r->d, b / a);
	float disc = s->r * s->r - v3_dot(l, l);
	if (disc < 0.0f)
		return 0;
	float sq = sqrtf(a * disc);
	float q = b + copysignf(sq, b);
	float t0 = q / a, t1 = (q != 0.0f) ? (v3_dot(f, f) - s->r * s->r) / q : t0;
	if (t0 > t1) { float tmp = t0; t0 = t1; t1 = tmp; }
	if (t0 >= r->tmin && t0 <= r->tmax) { *t = t0; return 1; }
	if (t1 >= r->tmin && t1 <= r->tmax) { *t = t1; return 1; }
	return 0;
}

/* What shading needs at a hit. */
struct surf {
	v3 p;                  /* hit point */
	v3 ng;                 /* unit geometric normal, facing the incoming ray */
	v3 ns;                 /* unit shading normal, same hemisphere as ng */
	int front;             /* 1 when the ray hit the primitive's front (outward) face */
	uint16_t mat;
	uint32_t prim;
};

/* Fills the surface record of hit h on ray r. */
void geom_surface(const struct scene *s, const struct ray *r, const struct hit *h, struct surf *out);

/* Brute force: every primitive, nearest hit. Returns 1 on a hit. The reference
 * for all accelerators; O(n) per ray. */
int geom_brute_intersect(const struct scene *s, const struct ray *r, struct hit *h);
int geom_brute_occluded(const struct scene *s, const struct ray *r);

#endif
