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
 * twice. c->max_depth bounds the recursion (bounces, as in itg_path): 0
 * shows what the camera ray hits, lit by the lights.
 *
 * No material has both a glossy and a delta lobe (mat_lobes), so a hit sends
 * at most one ray on and the recursion is a chain, L_k = a_k + w_k L_(k+1).
 * It runs on an explicit stack of ITG_STACK frames (a_k, w_k) in the
 * thread's workspace (c->iws, itg_ws_bytes) and is added back from the deepest
 * hit up, as the recursive form did, so the image is the same to the bit;
 * the samples are drawn in the same order. Past the stack (more than
 * ITG_STACK bounces), the rest of the chain is summed with its throughput,
 * which differs from the recursive form by rounding alone. */
#include "itg_util.h"
#include <assert.h>

static v3 direct(struct itg_ctx *c, const struct surf *sf, const struct material *m, v3 wo, float time)
{
	const struct scene *s = c->scene;
	v3 L = v3_splat(0.0f);
	uint32_t n = s->nlights;
	if (n == 0 || !c->lights)
		return L;
	float u0 = light_select_visits_all(c->light_select) ? 0.0f : itg_next(c);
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
		struct ray sh = itg_shadow_ray(sf, &ls, time);
		if (itg_occluded(c, &sh))
			continue;
		L = v3_add(L, v3_scale(v3_mul(f, ls.L), cs / (ls.pdf * pmf)));
	}
	return L;
}

/* Shades the hit of ray r at bounce `depth` (`given` when it was traced
 * already, else NULL): returns the radiance it adds itself in *a and, when a
 * ray goes on, 1 with that ray in *next and its weight in *w. */
static int ds_shade(struct itg_ctx *c, const struct ray *r, const struct hit *given, int depth, v3 *a, v3 *w,
		    struct ray *next)
{
	const struct scene *s = c->scene;
	struct hit h;
	if (!itg_hit(c, r, given, &h)) {
		*a = s->env;
		return 0;
	}
	struct surf sf;
	geom_surface(s, r, &h, &sf);
	const struct material *m = &s->mats[sf.mat];
	v3 wo = v3_neg(r->d);
	v3 L = itg_emitted(m, &sf);
	int lobes = mat_lobes(m);
	if (lobes & MAT_LOBE_DIFFUSE)
		L = v3_add(L, direct(c, &sf, m, wo, r->time));
	*a = L;
	if (depth >= itg_depth_cap(c))
		return 0;
	/* one ray for the glossy lobe or one for the delta lobes: never both */
	assert(!((lobes & MAT_LOBE_GLOSSY) && (lobes & MAT_LOBE_DELTA)));
	int group = (lobes & MAT_LOBE_GLOSSY) ? MAT_LOBE_GLOSSY : MAT_LOBE_DELTA;
	if (!(lobes & group))
		return 0;
	float u1 = itg_next(c), u2 = itg_next(c), u3 = itg_next(c);
	struct bsdf_sample bs;
	struct mat_frame fr = { sf.ns, sf.ng };
	if (!mat_sn_sample(m, group, wo, &fr, sf.front, MAT_RADIANCE, u1, u2, u3, &bs))
		return 0;
	/* restricted to one group, the weight is f cos / pdf of that group's
	 * lobes alone: exactly its share of the sum over lobes */
	float gn = v3_dot(bs.wi, sf.ng);
	if ((bs.lobe == MAT_LOBE_REFRACT) ? gn >= 0.0f : gn <= 0.0f)
		return 0;
	*w = bs.weight;
	*next = ray_spawn(&sf, bs.wi, r->time);
	return 1;
}

/* A hit whose ray on is in flight: its own radiance and that ray's weight. */
struct ds_frame {
	v3 a, w;
};
_Static_assert(sizeof(struct ds_frame) == 24, "a distribution frame is 24 bytes");

/* The stack is the thread's workspace (c->iws): 24 KiB, off the C stack. */
size_t itg_distrib_ws_bytes(void) { return ITG_STACK * sizeof(struct ds_frame); }

/* The radiance along camera ray r, whose hit is h0 (or NULL: traced here). */
static v3 ds_radiance(struct itg_ctx *c, const struct ray *r, const struct hit *h0)
{
	struct ds_frame *st = c->iws;
	struct ray buf[2];        /* the next ray is written into the one not in flight */
	const struct ray *ray = r;
	int n = 0;   /* frames in use: the ray in flight is at bounce n */
	v3 L;
	for (;;) {
		struct ray *next = &buf[n & 1];
		if (n == ITG_STACK) {
			/* past the stack: the rest of the chain with its throughput */
			v3 beta = v3_splat(1.0f), a, w;
			L = v3_splat(0.0f);
			for (int depth = n;; depth++) {
				next = &buf[depth & 1];
				int on = ds_shade(c, ray, NULL, depth, &a, &w, next);
				L = v3_add(L, v3_mul(beta, a));
				if (!on)
					break;
				beta = v3_mul(beta, w);
				if (v3_is_zero(beta))   /* nothing deeper can add to L */
					break;
				ray = next;
			}
			break;
		}
		/* only the camera ray is at bounce 0 */
		if (!ds_shade(c, ray, n == 0 ? h0 : NULL, n, &st[n].a, &st[n].w, next)) {
			L = st[n].a;   /* the chain ends at bounce n */
			break;
		}
		ray = next;
		n++;
	}
	/* back up the chain, as the recursion returned */
	while (n-- > 0)
		L = v3_add(st[n].a, v3_mul(st[n].w, L));
	return L;
}

v3 itg_distrib(struct itg_ctx *c, const struct ray *r) { return ds_radiance(c, r, NULL); }

void itg_distrib_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L)
{
	for (int i = 0; i < n; i++)
		L[i] = ds_radiance(&c[i], &r[i], h ? &h[i] : NULL);
}
