/* itg_whitted.c - Whitted ray tracing (Whitted 1980, "An Improved
 * Illumination Model for Shaded Display").
 *
 * Point lights with hard shadows, Lambertian diffuse, perfect mirrors and
 * smooth dielectrics split by exact Fresnel into a reflected and a refracted
 * ray (total internal reflection sends everything back). Area emitters are
 * not sampled: they show their radiance when seen directly or in a mirror.
 * A glossy material is taken as its diffuse part plus a mirror reflection
 * weighted by ks, which is what Whitted's model does with a specular term.
 * Radiance along refracted rays is not rescaled by eta^2: every path that
 * enters a closed dielectric leaves it again, where the factors cancel.
 * c->max_depth is the most bounces (secondary rays in a chain), as in the
 * path tracers: 0 shows only what the camera ray hits. */
#include "itg_util.h"

static v3 direct_points(struct itg_ctx *c, const struct surf *sf, v3 kd, float time)
{
	const struct scene *s = c->scene;
	v3 L = v3_splat(0.0f);
	for (uint32_t i = 0; i < s->nlights; i++) {
		const struct light *lt = &s->lights[i];
		if (lt->kind != LIGHT_POINT)
			continue;
		v3 to = v3_sub(lt->p, sf->p);
		float d2 = v3_dot(to, to);
		float d = sqrtf(d2);
		v3 wi = v3_scale(to, 1.0f / d);
		/* the Lambertian lobe of shading normals, folded (mat.h): its
		 * f_s |wi.ng| is kd/pi times cos_s */
		struct mat_frame fr = { sf->ns, sf->ng };
		float cos_s = mat_sn_cos(wi, &fr);
		if (cos_s <= 0.0f || v3_dot(sf->ng, wi) <= 0.0f)
			continue;
		struct ray sh = ray_spawn_to(sf, lt->p, time);
		if (itg_occluded(c, &sh))
			continue;
		L = v3_add(L, v3_scale(v3_mul(kd, lt->intensity), GL_INV_PI * cos_s / d2));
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
	v3 L = itg_emitted(m, &sf);
	v3 wo = v3_neg(r->d);
	int deeper = c->max_depth < 0 || depth < c->max_depth;   /* max_depth counts bounces */

	switch (m->kind) {
	case MAT_DIFFUSE:
		return v3_add(L, direct_points(c, &sf, m->kd, r->time));
	case MAT_GLOSSY:
	case MAT_MIRROR:
		/* glossy: the diffuse part under the point lights, the specular as a mirror */
		if (m->kind == MAT_GLOSSY)
			L = v3_add(L, direct_points(c, &sf, m->kd, r->time));
		if (deeper && !v3_is_zero(m->ks)) {
			struct ray rr = ray_spawn(&sf, mat_reflect(wo, sf.ns), r->time);
			L = v3_add(L, v3_mul(m->ks, trace(c, &rr, depth + 1)));
		}
		return L;
	case MAT_GLASS: {
		if (!deeper)
			return L;
		/* sf.ns faces the incoming ray, so front tells which side we are on */
		float n_i = sf.front ? 1.0f : m->ior, n_t = sf.front ? m->ior : 1.0f;
		float cos_i = fminf(1.0f, v3_dot(wo, sf.ns));
		float F = mat_fresnel_dielectric(cos_i, n_i, n_t);
		struct ray rr = ray_spawn(&sf, mat_reflect(wo, sf.ns), r->time);
		L = v3_add(L, v3_scale(trace(c, &rr, depth + 1), F));
		v3 wt;
		if (F < 1.0f && mat_refract(wo, sf.ns, n_i / n_t, &wt)) {
			struct ray rt = ray_spawn(&sf, wt, r->time);
			L = v3_add(L, v3_scale(v3_mul(m->ks, trace(c, &rt, depth + 1)), 1.0f - F));
		}
		return L;
	}
	}
	return L;
}

v3 itg_whitted(struct itg_ctx *c, const struct ray *r)
{
	return trace(c, r, 0);
}
