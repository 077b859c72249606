/* ray.h - spawning secondary rays off a surface without self-intersection.
 *
 * Waechter and Binder 2019 ("A Fast and Robust Method for Avoiding
 * Self-Intersection", Ray Tracing Gems ch. 6): the origin moves along the
 * geometric normal, to the side the new direction leaves through, by a
 * number of ulps of each coordinate counted in integer space, so that the
 * step follows the float spacing of the point at any magnitude, with no
 * epsilon in scene units. Near zero, where the spacing turns denormal and an
 * integer step could cross zero, a fixed floor applies instead; it is 2^-100
 * here, far below any scene (theirs, 1/65536 under 1/32, would be 1.5 % of
 * a scene 10^-3 across).
 *
 * Their method assumes that the hit point is off the surface by ulps of
 * itself. That holds when the primitive's coordinates are of the size of
 * the point, but not on the near side of a sphere of radius 1e5 centred at
 * 1e5, nor near the origin on a triangle with vertices at 1e5: there the
 * intersection tests misplace the surface by ulps of those larger
 * magnitudes. So the point first moves along the normal by the surface's
 * err (geom.h: ulps of the primitive's magnitude, as pbrt-v4's
 * OffsetRayOrigin moves by its error bounds), and the integer step on top
 * covers the rounding of that move and of the point itself.
 *
 * Shadow rays end short of their target the same way: a point on a surface
 * (an area light's sample) moves towards the origin by its own err (or by
 * the err of the origin's magnitude, which the test rounds with), and
 * tmax drops RAY_TMAX_ULPS ulps of the length (over the cosine at the
 * target) for the rounding of t: a float-precision margin, where it was 1e-4
 * of the length whatever the angle, so that occluders within 1e-4 d of a
 * light were ignored (10 units for a light 1e5 away), while a light seen at
 * a grazing angle from far could still occlude itself. */
#ifndef GLINT_RAY_H
#define GLINT_RAY_H

#include <string.h>
#include "vec.h"
#include "geom.h"

#ifndef RAY_ULPS
#define RAY_ULPS      16.0f        /* integer-space step, ulps times the normal's component */
#endif
#define RAY_FLOOR_AT  0x1p-100f    /* below this magnitude the step is absolute... */
#define RAY_FLOOR     0x1p-100f    /* ...and this long (times the normal's component) */
#define RAY_TMAX_ULPS 64.0f        /* a shadow ray stops this many ulps of its length short... */
#define RAY_COS_MIN   0x1p-10f     /* ...over the cosine at its end, at most 2^10 */

/* x moved by RAY_ULPS * n ulps (n in [-1, 1]) towards the sign of n. */
static inline float ray_nudge(float x, float n)
{
	if (fabsf(x) < RAY_FLOOR_AT)
		return x + RAY_FLOOR * n;
	int32_t k = (int32_t)(RAY_ULPS * n), i;
	memcpy(&i, &x, sizeof i);
	i += x < 0.0f ? -k : k;    /* sign-magnitude: a step up on a negative float shrinks it */
	memcpy(&x, &i, sizeof x);
	return x;
}

/* p (within err of its surface, unit geometric normal n) moved off the
 * surface to the side of dir. */
static inline v3 ray_offset_point(v3 p, v3 n, float err, v3 dir)
{
	if (v3_dot(dir, n) < 0.0f)
		n = v3_neg(n);
	v3 q = v3_madd(p, n, err);
	return v3_make(ray_nudge(q.x, n.x), ray_nudge(q.y, n.y), ray_nudge(q.z, n.z));
}

static inline v3 ray_offset(const struct surf *sf, v3 dir)
{
	return ray_offset_point(sf->p, sf->ng, sf->err, dir);
}

/* A ray leaving sf in direction d (unit). */
static inline struct ray ray_spawn(const struct surf *sf, v3 d, float time)
{
	struct ray r;
	r.o = ray_offset(sf, d);
	r.d = d;
	r.tmin = 0.0f;
	r.tmax = GL_INF;
	r.time = time;
	return r;
}

/* A shadow ray from origin o to q, stopping short by the rounding of t:
 * RAY_TMAX_ULPS ulps of the length, over the cosine at a surface at q (a
 * test's t error grows as 1/cos there: its determinant is proportional to
 * the cosine), which is 1 for a point in free space. */
static inline struct ray ray_between(v3 o, v3 q, v3 nq, float time)
{
	v3 d = v3_sub(q, o);
	float len = v3_len(d);
	struct ray r;
	r.o = o;
	r.d = v3_scale(d, 1.0f / len);
	float cq = v3_is_zero(nq) ? 1.0f : geom_max(fabsf(v3_dot(nq, r.d)), RAY_COS_MIN);
	r.tmin = 0.0f;
	r.tmax = len * (1.0f - RAY_TMAX_ULPS * 0x1p-24f / cq);
	r.time = time;
	return r;
}

/* A shadow ray from sf towards q in free space (a point light, a lens point). */
static inline struct ray ray_spawn_to(const struct surf *sf, v3 q, float time)
{
	return ray_between(ray_offset(sf, v3_sub(q, sf->p)), q, v3_splat(0.0f), time);
}

/* A shadow ray from sf towards q on a surface (unit normal nq, error qerr:
 * an area light's point), offset at both ends. */
static inline struct ray ray_spawn_to_surface(const struct surf *sf, v3 q, v3 nq, float qerr, float time)
{
	v3 o = ray_offset(sf, v3_sub(q, sf->p));
	/* a test from o rounds o - p0 (or o - c) to ulps of |o|: that too
	 * misplaces the light's surface as the ray sees it */
	float e = geom_max(qerr, geom_err(geom_absmax(o)));
	return ray_between(o, ray_offset_point(q, nq, e, v3_sub(o, q)), nq, time);
}

#endif
