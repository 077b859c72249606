/* itg_distrib.c - distribution ray tracing (Cook, Porter, Carpenter 1984,
 * "Distributed Ray Tracing").
 *
 * Whitted's recursion with every integral sampled instead of point-sampled:
 * the pixel area, lens and shutter time come from the render loop's sample
 * dimensions; here, the area of the lights (one point per light, or one
 * light chosen by c->light_select, soft shadows) for the diffuse part, and
 * the glossy lobe by importance sampling one reflected ray (the "glossy cone"
 * of Cook et al.) whose radiance, emitters included, is traced recursively.
 * Mirrors and glass recurse through their delta lobes, glass choosing
 * reflection or refraction by the exact Fresnel term. Diffuse
 * interreflection is not estimated (that is the rendering equation's job:
 * --method path), nor is the environment's light on diffuse surfaces; an
 * emitter counts fully wherever a ray hits it, since the diffuse lobe never
 * sends rays and the glossy lobe never samples lights, so nothing is counted
 * twice. c->max_depth bounds the recursion (bounces, as in itg_path). */
#include "itg_util.h"

static v3 direct(struct itg_ctx *c, const struct surf *sf, const struct material *m, v3 wo, float time)
{
	const struct scene *s = c->scene;
	v3 L = v3_splat(0.0f);
	uint32_t n = s->nlights;
	if (n == 0 || !c->lights)
		return L;
	float u0 = c->light_select == LSEL_ALL ? 0.0f : itg_next(c);
	uint32_t k0, k1;
	float pmf;
	itg_light_range(c, u0, &k0, &k1, &pmf);
	for (uint32_t k = k0; k < k1; k++) {
		float u1 = itg_next(c), u2 = itg_next(c);
		struct light_sample ls;
		if (!light_sample(s, &s->lights[k], sf->p, time, u1, u2, &ls))
			continue;
		struct mat_frame fr = { sf->ns, sf->ng };
		float cs;
		v3 f = mat_sn_eval(m, MAT_LOBE_DIFFUSE, wo, ls.wi, &fr, &cs);
		if (cs <= 0.0f || v3_dot(ls.wi, sf->ng) <= 0.0f || v3_is_zero(f))
			continue;
		struct ray sh = ray_spawn_to(sf, ls.p, time);
		if (itg_occluded(c, &sh))
			continue;
		L = v3_add(L, v3_scale(v3_mul(f, ls.L), cs / (ls.pdf * pmf)));
	}
	return L;
}

static v3 trace(struct itg_ctx *c, const struct ray *r, int depth)
{
	const struct scene *s = c->scene;
	struct hit h;
	if (!itg_intersect(c, r, &h))
		return s->env;
	struct surf sf;
	geom_surface(s, r, &h, &sf);
	const struct material *m = &s->mats[sf.mat];
	v3 wo = v3_neg(r->d);
	v3 L = itg_emitted(m, &sf);
	int lobes = mat_lobes(m);
	if (lobes & MAT_LOBE_DIFFUSE)
		L = v3_add(L, direct(c, &sf, m, wo, r->time));
	if (depth >= itg_depth_cap(c))
		return L;
	/* one ray for the glossy lobe, one for the delta lobes, each on its own */
	const int groups[2] = { MAT_LOBE_GLOSSY, MAT_LOBE_DELTA };
	for (int g = 0; g < 2; g++) {
		if (!(lobes & groups[g]))
			continue;
		float u1 = itg_next(c), u2 = itg_next(c), u3 = itg_next(c);
		struct bsdf_sample bs;
		struct mat_frame fr = { sf.ns, sf.ng };
		if (!mat_sn_sample(m, groups[g], wo, &fr, sf.front, MAT_RADIANCE, u1, u2, u3, &bs))
			continue;
		/* restricted to one group, the weight is f cos / pdf of that group's
		 * lobes alone: exactly its share of the sum over lobes */
		v3 wgt = bs.weight;
		float gn = v3_dot(bs.wi, sf.ng);
		if ((bs.lobe == MAT_LOBE_REFRACT) ? gn >= 0.0f : gn <= 0.0f)
			continue;
		struct ray rr = ray_spawn(&sf, bs.wi, r->time);
		L = v3_add(L, v3_mul(wgt, trace(c, &rr, depth + 1)));
	}
	return L;
}

v3 itg_distrib(struct itg_ctx *c, const struct ray *r)
{
	return trace(c, r, 0);
}
