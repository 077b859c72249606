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
 * path tracers: 0 shows only what the camera ray hits, shaded by the point
 * lights (shadow rays are not bounces).
 *
 * Whitted's model is recursive: a hit's radiance is its own plus its
 * children's, and glass has two children, so a camera ray grows a tree of
 * up to 2^depth rays. Here the recursion runs on an explicit stack of
 * ITG_STACK frames in the thread's workspace (c->iws, itg_ws_bytes), one per
 * hit whose children are still being traced, taken depth first and combined
 * in the order the recursive form adds them, so the result is the same to
 * the bit. A hit deeper than the stack holds (depth >= ITG_STACK, which only
 * a depth above ITG_STACK reaches) is followed as a chain instead: no more
 * splitting, glass follows its stronger branch (by its weight: F against
 * (1 - F) times the tint's largest component), the weaker one is dropped,
 * and the chain's radiance is summed with its throughput. Nothing here
 * recurses, so no depth the scene can ask for grows the C stack. */
#include "itg_util.h"

static v3 direct_points(struct itg_ctx *c, const struct surf *sf, v3 kd, float time)
{
	const struct scene *s = c->scene;
	v3 L = v3_splat(0.0f);
	for (uint32_t i = 0; i < s->nlights; i++) {
		v3 lp, I;
		if (!light_delta(&s->lights[i], sf->p, &lp, &I))
			continue;   /* area lights are only seen */
		v3 to = v3_sub(lp, sf->p);
		float d2 = v3_dot(to, to);
		float d = sqrtf(d2);
		v3 wi = v3_scale(to, 1.0f / d);
		/* the Lambertian lobe of shading normals, folded (mat.h): its
		 * f_s |wi.ng| is kd/pi times cos_s */
		struct mat_frame fr = { sf->ns, sf->ng };
		float cos_s = mat_sn_cos(wi, &fr);
		if (cos_s <= 0.0f || v3_dot(sf->ng, wi) <= 0.0f)
			continue;
		struct ray sh = ray_spawn_to(sf, lp, time);
		if (itg_occluded(c, &sh))
			continue;
		L = v3_add(L, v3_scale(v3_mul(kd, I), GL_INV_PI * cos_s / d2));
	}
	return L;
}

/* What a hit asks for beyond its own radiance. */
enum wt_kids {
	WT_NONE,          /* nothing: a leaf */
	WT_MIRROR,        /* rr, its radiance times ks */
	WT_GLASS,         /* rr times F */
	WT_GLASS_BOTH,    /* rr times F, then rt: (ks times its radiance) times (1 - F) */
	WT_REFRACTING     /* (a frame's state) WT_GLASS_BOTH with rr done, rt in flight */
};

struct wt_hit {
	v3 L;             /* emitted, plus the point lights on a diffuse part */
	int kids;         /* enum wt_kids */
	uint16_t mat;
	float F;          /* glass: Fresnel reflectance */
	struct ray rt;    /* WT_GLASS_BOTH: the refracted ray */
};

/* Shades the hit of ray r at bounce `depth` (`given` when it was traced
 * already, else NULL): h->L and what to trace next, the reflected ray in
 * *rr (not r). */
static void wt_shade(struct itg_ctx *c, const struct ray *r, const struct hit *given, int depth, struct wt_hit *h,
		     struct ray *rr)
{
	const struct scene *s = c->scene;
	struct hit hit;
	h->kids = WT_NONE;
	h->mat = 0;
	h->F = 0.0f;
	if (!itg_hit(c, r, given, &hit)) {
		h->L = s->env;
		return;
	}
	struct surf sf;
	geom_surface(s, r, &hit, &sf);
	const struct material *m = &s->mats[sf.mat];
	v3 wo = v3_neg(r->d);
	int deeper = depth < itg_depth_cap(c);   /* max_depth counts bounces */
	h->L = itg_emitted(m, &sf);
	h->mat = sf.mat;
	/* the material as Whitted's model takes it (mat.h): a glossy one is its
	 * diffuse part under the point lights and its specular part as a mirror */
	int lobes = mat_whitted_lobes(m);
	if (lobes & MAT_LOBE_DIFFUSE)
		h->L = v3_add(h->L, direct_points(c, &sf, m->kd, r->time));
	if (lobes & MAT_LOBE_REFRACT) {
		if (!deeper)
			return;
		/* sf.ns faces the incoming ray, so front tells which side we are on */
		float n_i = sf.front ? 1.0f : m->ior, n_t = sf.front ? m->ior : 1.0f;
		float cos_i = fminf(1.0f, v3_dot(wo, sf.ns));
		h->F = mat_fresnel_dielectric(cos_i, n_i, n_t);
		v3 wt;
		if (h->F < 1.0f && mat_refract(wo, sf.ns, n_i / n_t, &wt)) {
			h->rt = ray_spawn(&sf, wt, r->time);
			h->kids = WT_GLASS_BOTH;
		} else {
			h->kids = WT_GLASS;
		}
		*rr = ray_spawn(&sf, mat_reflect(wo, sf.ns), r->time);
		return;
	}
	if ((lobes & MAT_LOBE_MIRROR) && deeper && !v3_is_zero(m->ks)) {
		*rr = ray_spawn(&sf, mat_reflect(wo, sf.ns), r->time);
		h->kids = WT_MIRROR;
	}
}

/* The radiance along r from bounce `depth` on, without splitting: the
 * chain below a hit deeper than the stack. */
static v3 wt_chain(struct itg_ctx *c, struct ray r, int depth)
{
	v3 L = v3_splat(0.0f), beta = v3_splat(1.0f);
	for (;; depth++) {
		struct wt_hit h;
		struct ray rr;
		wt_shade(c, &r, NULL, depth, &h, &rr);
		L = v3_add(L, v3_mul(beta, h.L));
		if (h.kids == WT_NONE)
			return L;
		v3 ks = c->scene->mats[h.mat].ks;
		switch (h.kids) {
		case WT_MIRROR:
			beta = v3_mul(beta, ks);
			r = rr;
			break;
		case WT_GLASS:
			beta = v3_scale(beta, h.F);
			r = rr;
			break;
		default:   /* WT_GLASS_BOTH */
			if (h.F >= (1.0f - h.F) * v3_maxc(ks)) {
				beta = v3_scale(beta, h.F);
				r = rr;
			} else {
				beta = v3_scale(v3_mul(beta, ks), 1.0f - h.F);
				r = h.rt;
			}
			break;
		}
		if (v3_is_zero(beta))   /* nothing deeper can add to L */
			return L;
	}
}

/* A hit whose children are being traced: what it has so far, and how the
 * radiance of the child in flight joins it. */
struct wt_frame {
	v3 L;
	float F;
	uint16_t mat;
	uint16_t kids;    /* enum wt_kids: which child is in flight */
	struct ray rt;    /* WT_GLASS_BOTH: the refracted ray, traced after the reflected one */
};
_Static_assert(sizeof(struct wt_frame) == 56, "a Whitted frame is 56 bytes");

/* The stack is the thread's workspace (c->iws): 56 KiB, off the C stack. */
size_t itg_whitted_ws_bytes(void) { return ITG_STACK * sizeof(struct wt_frame); }

/* The radiance along camera ray r, whose hit is h0 (or NULL: traced here). */
static v3 wt_radiance(struct itg_ctx *c, const struct ray *r, const struct hit *h0)
{
	struct wt_frame *st = c->iws;
	const struct material *mats = c->scene->mats;
	/* the ray in flight at bounce n is r, a frame's rt or buf[(n - 1) & 1];
	 * its reflected child goes to buf[n & 1] */
	struct ray buf[2];
	const struct ray *ray = r;
	int n = 0;   /* frames in use: the ray in flight is at bounce n */
	for (;;) {
		v3 T;   /* the radiance along `ray` (the recursive form's return value) */
		if (n == ITG_STACK) {
			T = wt_chain(c, *ray, n);
		} else {
			struct wt_hit h;
			/* only the camera ray is at bounce 0 */
			wt_shade(c, ray, n == 0 ? h0 : NULL, n, &h, &buf[n & 1]);
			if (h.kids != WT_NONE) {
				struct wt_frame *f = &st[n];
				f->L = h.L;
				f->F = h.F;
				f->mat = h.mat;
				f->kids = (uint16_t)h.kids;
				if (h.kids == WT_GLASS_BOTH)
					f->rt = h.rt;
				ray = &buf[n & 1];
				n++;
				continue;
			}
			T = h.L;
		}
		/* T returns to the frames above, each adding it as the recursion did */
		for (;;) {
			if (n == 0)
				return T;
			struct wt_frame *f = &st[n - 1];
			v3 ks = mats[f->mat].ks;
			if (f->kids == WT_MIRROR) {
				T = v3_add(f->L, v3_mul(ks, T));
			} else if (f->kids == WT_GLASS_BOTH) {
				/* the reflected child is done: trace the refracted one */
				f->L = v3_add(f->L, v3_scale(T, f->F));
				f->kids = WT_REFRACTING;
				ray = &f->rt;
				break;
			} else if (f->kids == WT_GLASS) {
				T = v3_add(f->L, v3_scale(T, f->F));
			} else {   /* WT_REFRACTING */
				T = v3_add(f->L, v3_scale(v3_mul(ks, T), 1.0f - f->F));
			}
			n--;
		}
	}
}

v3 itg_whitted(struct itg_ctx *c, const struct ray *r) { return wt_radiance(c, r, NULL); }

void itg_whitted_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L)
{
	for (int i = 0; i < n; i++)
		L[i] = wt_radiance(&c[i], &r[i], h ? &h[i] : NULL);
}
