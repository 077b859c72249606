/* itg_util.h - what the integrators share: emission at a hit, the power
 * heuristic, Russian roulette and the depth cap. (Ray queries are itg.h's
 * itg_intersect / itg_occluded, which count rays.) */
#ifndef GLINT_ITG_UTIL_H
#define GLINT_ITG_UTIL_H

#include "itg.h"
#include "light.h"
#include "mat.h"
#include "ray.h"

/* Radiance the surface emits towards the viewer of the hit: ke on the front
 * face, or on both for a two-sided material. */
static inline v3 itg_emitted(const struct material *m, const struct surf *sf)
{
	return (sf->front || m->twosided) ? m->ke : v3_splat(0.0f);
}

/* The shadow ray from sf to light sample ls: to a point light's position,
 * or to an area light's point offset off that light by its own error. */
static inline struct ray itg_shadow_ray(const struct surf *sf, const struct light_sample *ls, float time)
{
	return ls->delta ? ray_spawn_to(sf, ls->p, time) : ray_spawn_to_surface(sf, ls->p, ls->n, ls->err, time);
}

/* The lights next-event estimation visits: all of them (pmf 1), or the one
 * the selection strategy picks with u (pmf its probability). [k0, k1). */
static inline void itg_light_range(const struct itg_ctx *c, float u, uint32_t *k0, uint32_t *k1, float *pmf)
{
	light_table_range(c->lights, c->light_select, u, k0, k1, pmf);
}

/* Power heuristic, beta = 2 (Veach & Guibas 1995). */
static inline float itg_power(float a, float b)
{
	float a2 = a * a, b2 = b * b;
	return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

/* Russian roulette: survival probability for throughput beta after
 * `depth` bounces (none for the first three). */
static inline float itg_survive(v3 beta, int depth)
{
	if (depth < 3)
		return 1.0f;
	return fminf(0.95f, v3_maxc(beta));
}

/* Max bounces; < 0 means unlimited (Russian roulette alone ends paths). */
static inline int itg_depth_cap(const struct itg_ctx *c)
{
	return c->max_depth < 0 ? 1 << 30 : c->max_depth;
}

#endif
