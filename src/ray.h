/* ray.h - spawning secondary rays off a surface without self-intersection.
 *
 * The origin moves off the surface along the geometric normal, to the side
 * the new direction leaves through, by an offset that scales with the
 * magnitude of the hit point: float spacing grows with |p|, so a fixed
 * epsilon is either too small far from the origin or too large near it. */
#ifndef GLINT_RAY_H
#define GLINT_RAY_H

#include "vec.h"
#include "geom.h"

static inline float ray_eps(v3 p)
{
	float m = fmaxf(fabsf(p.x), fmaxf(fabsf(p.y), fabsf(p.z)));
	/* about 64 ulps of the largest coordinate, with a floor near the origin */
	return 1e-6f + 8e-6f * m;
}

static inline v3 ray_offset(const struct surf *sf, v3 dir)
{
	float e = ray_eps(sf->p);
	return v3_madd(sf->p, sf->ng, v3_dot(dir, sf->ng) >= 0.0f ? e : -e);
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

/* A shadow ray from sf towards point q, stopping just short of it. */
static inline struct ray ray_spawn_to(const struct surf *sf, v3 q, float time)
{
	v3 o = ray_offset(sf, v3_sub(q, sf->p));
	v3 d = v3_sub(q, o);
	float len = v3_len(d);
	struct ray r;
	r.o = o;
	r.d = v3_scale(d, 1.0f / len);
	r.tmin = 0.0f;
	r.tmax = len * (1.0f - 1e-4f);
	r.time = time;
	return r;
}

#endif
