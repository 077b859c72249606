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

/* Sphere or disk; returns 1 and the nearest t in [tmin, tmax].
 *
 * The sphere test is the one of Haines, Guenther and Akenine-Moeller 2019
 * ("Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems
 * ch. 7), in float. With f = o - c, the textbook discriminant b^2 - a c
 * subtracts two numbers of size |f|^2 that agree in most of their digits
 * when the sphere is small and far; here it is r^2 - |l|^2 with l = f -
 * (f.d/d.d) d the perpendicular from the centre to the line, which keeps
 * them. The root -b +- sqrt(..) that would cancel is never formed: q = b +
 * sign(b) sqrt(a disc) is a sum of like signs, one root is q/a and the other
 * c/q (c = |f|^2 - r^2). tests/test_geom.c holds it to a long-double
 * reference for radii 1e-3..1e6 and distances up to 1e6: it disagrees on
 * hit or miss only for rays that pass within 8 float ulps of the scale of
 * the inputs of grazing, and its t is within 16 such ulps elsewhere.
 *
 * What float cannot do is tell which side of the surface a point within
 * those ulps lies on (f = o - c alone rounds to ulps of |c|): spawned rays
 * clear that distance, the err of struct surf (ray.h). */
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

/* Larger of a and b, neither NaN: fmaxf is a call into libm on x86 (its NaN
 * rules), 15 of them per hit cost 3 % of a Cornell render's instructions. */
static inline float geom_max(float a, float b) { return a > b ? a : b; }
static inline float geom_min(float a, float b) { return a < b ? a : b; }

/* Largest coordinate magnitude of a. */
static inline float geom_absmax(v3 a) { return geom_max(fabsf(a.x), geom_max(fabsf(a.y), fabsf(a.z))); }

/* How far a point computed from a primitive whose coordinates reach
 * magnitude m may lie off its true surface, as the intersection tests see
 * it from an origin there: GEOM_ERR_ULPS float ulps (2^-24 relative) of m.
 * Every test (Moller-Trumbore, watertight, the sphere and disk tests) forms
 * differences such as o - p0 or o - c whose rounding is an ulp of m,
 * however small |p| is: a hit near the origin on a triangle with vertices
 * at 1e5, or on the near side of a sphere of radius 1e5 centred at 1e5, is
 * as uncertain as the vertices. Its own rounding is a few ulps (the
 * barycentric sum, o - c, |f|^2 - r^2); 16 leaves a margin of 3 to 4 over
 * that. tests/test_precision.c (spawned rays off primitives of size 1e-3..1e6
 * up to 1e6 from the origin, hits near the origin on primitives far larger)
 * finds no self-hit down to 0.25 ulps, and hundreds with none at all. */
#ifndef GEOM_ERR_ULPS
#define GEOM_ERR_ULPS 16.0f
#endif
static inline float geom_err(float m) { return GEOM_ERR_ULPS * 0x1p-24f * m; }

/* Error scale (geom_err's m) of shape s at centre c; of triangle p0 p1 p2.
 * A triangle's is its largest coordinate (where the hit point and the
 * origin round) plus its longest edge over the sine of its sharpest angle:
 * the tests divide by a determinant proportional to |e1 x e2|, so the
 * rounding of products of edges (relative to the edges) grows on a sliver
 * as L^2 / h. tests/test_precision.c met a sliver of 1 / sin = 495 that
 * found itself again at 2 ulps of its coordinates. */
static inline float geom_shape_scale(const struct shape *s, v3 c) { return geom_absmax(c) + s->r; }
/* The same from its parts, for a caller that has them (geom_surface): the
 * squared edges a = |p1-p0|^2, b = |p2-p0|^2, c = |p2-p1|^2 and cr =
 * |(p1-p0) x (p2-p0)|. */
static inline float geom_tri_scale_parts(v3 p0, v3 p1, v3 p2, float a, float b, float c, float cr)
{
	float lo = geom_min(a, geom_min(b, c)), hi = geom_max(a, geom_max(b, c));
	/* the two longest edges meet at the sharpest angle: 1/sin = |a||b| / |a x b| */
	float cond = cr > 0.0f ? geom_max(1.0f, sqrtf(a * b * c / lo) / cr) : 1.0f;
	return geom_max(geom_absmax(p0), geom_max(geom_absmax(p1), geom_absmax(p2))) + cond * sqrtf(hi);
}
static inline float geom_tri_scale(v3 p0, v3 p1, v3 p2)
{
	v3 e1 = v3_sub(p1, p0), e2 = v3_sub(p2, p0), e3 = v3_sub(p2, p1);
	return geom_tri_scale_parts(p0, p1, p2, v3_dot(e1, e1), v3_dot(e2, e2), v3_dot(e3, e3),
				    v3_len(v3_cross(e1, e2)));
}

/* What shading needs at a hit. */
struct surf {
	v3 p;                  /* hit point, on the surface to within err */
	float err;             /* geom_err of the primitive: the distance a spawned ray must clear */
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
