/* itg_path.c - path tracing (Kajiya 1986, "The Rendering Equation").
 *
 * itg_path: at every vertex with a non-delta lobe, next-event estimation (a
 * point on a light chosen by c->light_select, one shadow ray) and a BSDF
 * sample that continues the path; an emitter the BSDF sample hits is counted
 * with the power-heuristic weight against the light sampling that could have
 * found it (Veach & Guibas 1995, "Optimally Combining Sampling Techniques
 * for Monte Carlo Rendering"). After delta lobes (mirror, glass) and for the
 * camera ray, emission counts fully. Point lights are found only by NEE.
 * The uniform environment is found only by BSDF sampling (weight 1).
 *
 * itg_path_bsdf: BSDF sampling alone, emission counted wherever a path hits
 * it. No point lights (they cannot be hit). The reference.
 *
 * Both: c->max_depth is the most bounces (scattering events) a path may
 * have: max_depth 0 shows emitters only, 1 direct light; < 0 is unlimited.
 * Russian roulette from the fourth vertex on, survival min(0.95, max beta).
 * Each vertex takes a fixed block of sample dimensions (whatever branches
 * run), so low-discrepancy samplers stay aligned across paths:
 * 1 light pick + 2 light point (x n lights, at most 64, for LSEL_ALL) + 3 BSDF +
 * 1 roulette. */
#include "itg_util.h"

/* LSEL_ALL: sample pairs per vertex; lights past this many reuse them (k % NEE_PAIRS) */
#define NEE_PAIRS 64

/* NEE at sf with the sample numbers u[0] (pick), u[1..2] (point) or, for
 * LSEL_ALL, u[1+2k..2+2k] per light. */
static v3 nee(struct itg_ctx *c, const struct surf *sf, const struct material *m, v3 wo, float time,
	      const float *u)
{
	const struct scene *s = c->scene;
	v3 L = v3_splat(0.0f);
	uint32_t n = s->nlights;
	if (n == 0 || !c->lights)
		return L;
	int all = c->light_select == LSEL_ALL;
	uint32_t k0, k1;
	float pmf;
	itg_light_range(c, u[0], &k0, &k1, &pmf);
	for (uint32_t k = k0; k < k1; k++) {
		const struct light *l = &s->lights[k];
		const float *uu = all ? u + 1 + 2 * (k % NEE_PAIRS) : u + 1;
		struct light_sample ls;
		if (!light_sample(s, l, sf->p, time, uu[0], uu[1], &ls))
			continue;
		float cs = v3_dot(ls.wi, sf->ns);
		if (cs <= 0.0f || v3_dot(ls.wi, sf->ng) <= 0.0f)
			continue;
		v3 f = mat_eval(m, wo, ls.wi, sf->ns);
		if (v3_is_zero(f))
			continue;
		struct ray sh = ray_spawn_to(sf, ls.p, time);
		if (itg_occluded(c, &sh))
			continue;
		float pl = ls.pdf * pmf;
		float w = ls.delta ? 1.0f : itg_power(pl, mat_pdf(m, wo, ls.wi, sf->ns));
		L = v3_add(L, v3_scale(v3_mul(f, ls.L), cs * w / pl));
	}
	return L;
}

static v3 trace(struct itg_ctx *c, const struct ray *r0, int use_nee)
{
	const struct scene *s = c->scene;
	int cap = itg_depth_cap(c);
	uint32_t nl = s->nlights;
	uint32_t nee_dims = c->light_select == LSEL_ALL ? 1 + 2 * (nl < NEE_PAIRS ? nl : NEE_PAIRS) : 3;
	v3 L = v3_splat(0.0f), beta = v3_splat(1.0f);
	struct ray ray = *r0;
	int specular = 1;
	float pdf_prev = 0.0f;
	v3 x_prev = ray.o;
	for (int depth = 0;; depth++) {
		struct hit h;
		if (!itg_intersect(c, &ray, &h)) {
			L = v3_add(L, v3_mul(beta, s->env));
			break;
		}
		struct surf sf;
		geom_surface(s, &ray, &h, &sf);
		const struct material *m = &s->mats[sf.mat];
		v3 wo = v3_neg(ray.d);
		v3 le = itg_emitted(m, &sf);
		if (!v3_is_zero(le)) {
			float w = 1.0f;
			if (use_nee && !specular && c->lights) {
				uint32_t li = light_table_find(c->lights, sf.prim);
				if (li != UINT32_MAX) {
					float pl = light_table_pmf(c->lights, c->light_select, li) *
						   light_pdf(s, &s->lights[li], x_prev, sf.p, sf.ng, ray.time);
					w = itg_power(pdf_prev, pl);
				}
			}
			L = v3_add(L, v3_scale(v3_mul(beta, le), w));
		}
		if (depth >= cap)
			break;
		/* this vertex's sample numbers, drawn whatever is used */
		float u[1 + 2 * NEE_PAIRS + 4];
		uint32_t nd = use_nee ? nee_dims : 0;
		for (uint32_t k = 0; k < nd + 4; k++)
			u[k] = itg_next(c);
		int lobes = mat_lobes(m);
		if (use_nee && (lobes & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY))) {
			L = v3_add(L, v3_mul(beta, nee(c, &sf, m, wo, ray.time, u)));
		}
		struct bsdf_sample bs;
		if (!mat_sample(m, wo, sf.ns, sf.front, MAT_RADIANCE, u[nd], u[nd + 1], u[nd + 2], &bs))
			break;
		/* a sample through the geometric surface from the wrong side leaks light */
		float gn = v3_dot(bs.wi, sf.ng);
		if ((bs.lobe == MAT_LOBE_REFRACT) ? gn >= 0.0f : gn <= 0.0f)
			break;
		beta = v3_mul(beta, bs.weight);
		specular = bs.delta;
		pdf_prev = bs.pdf;
		x_prev = sf.p;
		float q = itg_survive(beta, depth + 1);
		if (q < 1.0f) {
			if (u[nd + 3] >= q)
				break;
			beta = v3_scale(beta, 1.0f / q);
		}
		if (v3_is_zero(beta))
			break;
		ray = ray_spawn(&sf, bs.wi, ray.time);
	}
	return L;
}

v3 itg_path(struct itg_ctx *c, const struct ray *r)
{
	return trace(c, r, 1);
}

v3 itg_path_bsdf(struct itg_ctx *c, const struct ray *r)
{
	return trace(c, r, 0);
}
