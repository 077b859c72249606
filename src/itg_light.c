/* itg_light.c - light tracing: particles from the lights splatted onto the
 * sensor through the camera (the s >= 1, t = 1 strategies of bidirectional
 * path tracing; Veach 1997, ch. 10; Dutré et al., "Advanced Global
 * Illumination", ch. 5).
 *
 * Dimensions: light pick, time (with motion), 4 for the emission, 2 for the
 * lens point of the light vertex's connection, 8 for the camera side, then
 * per vertex 3 BSDF, 1 roulette, 2 lens.
 *
 * A particle picks a light (by power, or uniformly with LSEL_UNIFORM), a
 * point on it by area and a cosine-weighted direction (a point light: a
 * uniform direction), and carries beta = Le cos / (pdf_pos pdf_dir pmf). At
 * the light's own point and at every later vertex with a non-delta lobe it
 * is connected to the eye by a shadow ray and splatted into the pixel it
 * projects to with beta f cos_x W_e cos_cam / d^2 (cam_project). Then it
 * bounces by BSDF sampling in MAT_IMPORTANCE mode (no eta^2 radiance scaling
 * through glass), with Russian roulette as the path tracer.
 *
 * What reaches the eye, and who estimates it:
 *  - emitters seen directly: the light point itself is connected to the eye
 *    (a one-segment path), like every later vertex;
 *  - light reflected by diffuse/glossy surfaces: the connections above;
 *  - the uniform environment: particles enter from a disk of the bounding
 *    sphere's radius facing a uniform direction (the environment is picked
 *    beside the lights, by power pi L 4 pi R^2 or uniformly);
 *  - the environment seen directly, and emitters or environment seen through
 *    mirrors and glass (paths whose last vertex before the eye is a delta
 *    lobe, which no particle can be connected through): the camera side of
 *    the particle, one camera ray through pixel c->pixel followed through
 *    delta lobes only (camera_chain). It relies on the render loop giving
 *    every pixel the same number of particles, as light_tile does.
 * Not estimated: diffuse or glossy light seen through a delta chain (a
 * caustic or a lit wall in a mirror, L (D|G) S+ E). Point lights are never
 * seen directly (the path tracer cannot see them either). Shading normals
 * take Veach's adjoint correction (1997, sec. 5.3; mat.h): the BSDF of a
 * particle is f_s(wi, wo) with the roles of the directions swapped, which
 * with shading normals is not f_s(wo, wi) (mat_sn_sample's MAT_IMPORTANCE
 * weight, and the connection to the eye below). A thin lens is sampled at one
 * uniform lens point per connection (cam_project_lens), so depth of field
 * matches the camera side.
 *
 * Splats are added as 64-bit fixed point (FILM_SPLAT_ONE) with atomic
 * integer adds, which are associative: the image does not depend on the
 * thread count or order. The film divides by splat_paths (render.c counts).
 * A pixel's sum saturates below 2^63 rather than wrapping; splats refused so
 * (and NaN or infinite ones) are counted in ctx->dropped, which --stats
 * prints: light tracing holds per-pixel splat sums up to about 5.5e11. */
#include "itg_util.h"
#include <stdatomic.h>

static void splat(struct itg_ctx *ctx, struct film *f, float px, float py, v3 v)
{
	if (!(isfinite(v.x) && isfinite(v.y) && isfinite(v.z))) {
		ctx->dropped++;
		return;
	}
	int x = (int)px, y = (int)py;
	if (x < 0 || y < 0 || x >= f->width || y >= f->height)
		return;
	size_t i = 3 * ((size_t)y * (size_t)f->width + (size_t)x);
	float c[3] = { v.x, v.y, v.z };
	if (fmaxf(c[0], fmaxf(c[1], c[2])) * FILM_SPLAT_ONE > 9.0e18) {
		ctx->dropped++;   /* beyond the fixed-point film's int64 */
		return;
	}
	int full = 0;
	for (int k = 0; k < 3; k++) {
		double q = (double)c[k] * FILM_SPLAT_ONE + 0.5;
		if (!(q >= 1.0))
			continue;
		/* a compare-and-swap that refuses to wrap: a pixel's sum stops below
		 * 2^63 (radiance sums of 5.5e11) instead of turning negative, and
		 * the splat is counted as dropped. Below that, the sum is exact and
		 * the same in any order, as with a plain atomic add. */
		_Atomic int64_t *cell = (_Atomic int64_t *)&f->splat[i + k];
		int64_t add = (int64_t)q, cur = atomic_load_explicit(cell, memory_order_relaxed);
		do {
			if (cur > INT64_MAX - add) {
				full = 1;
				break;
			}
		} while (!atomic_compare_exchange_weak_explicit(cell, &cur, cur + add, memory_order_relaxed,
								memory_order_relaxed));
	}
	ctx->dropped += (uint64_t)full;
}

/* Connects the point of sf to the camera (a lens point from lu, lv for a
 * thin lens); *w is the unit direction to it, *g = W_e cos_cam / d^2. */
static int to_eye(struct itg_ctx *c, const struct surf *sf, float time, float lu, float lv, v3 *w, float *px,
		  float *py, float *g)
{
	const struct cam *cam = c->cam;
	float we;
	v3 o;
	if (!cam_project_lens(cam, sf->p, lu, lv, px, py, &we, &o))
		return 0;
	v3 d = v3_sub(o, sf->p);
	float d2 = v3_dot(d, d);
	*w = v3_scale(d, 1.0f / sqrtf(d2));
	struct ray sh = ray_spawn_to(sf, o, time);
	if (itg_occluded(c, &sh))
		return 0;
	*g = we / d2;
	return 1;
}

/* The camera side of a particle: one camera ray through pixel c->pixel,
 * followed through delta lobes only; it adds the environment where the chain
 * escapes (after any number of delta bounces, none included) and emission
 * where it ends on an emitter after at least one (emitters seen directly are
 * the light vertex's connection). The splat is scaled by the pixel count:
 * the render loop gives every pixel the same number of particles, so each
 * pixel's share of the N particles is N / (W H). */
static void camera_chain(struct itg_ctx *c, struct film *f, float time, const float *u)
{
	const struct scene *s = c->scene;
	const struct cam *cam = c->cam;
	uint32_t npix = (uint32_t)f->width * (uint32_t)f->height;
	if (c->pixel >= npix)
		return;
	float px = (float)(c->pixel % (uint32_t)f->width) + u[0];
	float py = (float)(c->pixel / (uint32_t)f->width) + u[1];
	struct ray ray = cam_ray(cam, px, py, u[2], u[3], time);
	v3 beta = v3_splat((float)npix);
	int cap = itg_depth_cap(c);
	for (int depth = 0; depth <= cap; depth++) {
		struct hit h;
		if (!itg_intersect(c, &ray, &h)) {
			splat(c, f, px, py, v3_mul(beta, s->env));
			return;
		}
		struct surf sf;
		geom_surface(s, &ray, &h, &sf);
		const struct material *m = &s->mats[sf.mat];
		if (depth > 0)
			splat(c, f, px, py, v3_mul(beta, itg_emitted(m, &sf)));
		int lobes = mat_lobes(m);
		if (depth == cap || !(lobes & MAT_LOBE_DELTA) || (lobes & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY)))
			return;
		struct bsdf_sample bs;
		struct mat_frame fr = { sf.ns, sf.ng };
		if (!mat_sn_sample(m, MAT_LOBE_ALL, v3_neg(ray.d), &fr, sf.front, MAT_RADIANCE, u[4 + depth % 4], 0.5f,
				   0.5f, &bs))
			return;
		beta = v3_mul(beta, bs.weight);
		ray = ray_spawn(&sf, bs.wi, time);
	}
}

void itg_light_particle(struct itg_ctx *c, struct film *f)
{
	const struct scene *s = c->scene;
	if (!f->splat)
		return;
	int mode = c->light_select;   /* one light per particle: LSEL_ALL picks as LSEL_POWER */
	int have_lights = s->nlights > 0 && c->lights;
	int have_env = !v3_is_zero(s->env);
	float u0 = itg_next(c);
	float time = s->cam.shutter > 0.0f ? itg_next(c) : 0.0f;
	float u1 = itg_next(c), u2 = itg_next(c), u3 = itg_next(c), u4 = itg_next(c);
	float l1 = itg_next(c), l2 = itg_next(c);
	float uc[8];
	for (int k = 0; k < 8; k++)
		uc[k] = itg_next(c);
	camera_chain(c, f, time, uc);

	/* the environment as a light: particles enter from a disk of radius R
	 * (the bounding sphere's) facing a uniform direction, Sample_Le of an
	 * infinite light in pbrt: power pi L 4 pi R^2 */
	float R = 0.0f;
	v3 centre = v3_splat(0.0f);
	if (have_env && s->bounds.lo.x <= s->bounds.hi.x) {
		centre = box3_centre(s->bounds);
		R = 0.5f * v3_len(v3_sub(s->bounds.hi, s->bounds.lo)) * 1.01f + 1e-4f;
	}
	float p_env = 0.0f;
	if (R > 0.0f) {
		double pe = (double)v3_lum(s->env) * 4.0 * GL_PI * GL_PI * (double)R * (double)R;
		p_env = have_lights ? light_table_extra_pmf(c->lights, mode, pe) : 1.0f;
	}
	if (!have_lights && p_env == 0.0f)
		return;
	struct light_emit em;
	const struct light *l = NULL;
	float pmf;
	if (u0 < p_env) {
		float z = 1.0f - 2.0f * u1, sr = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * GL_PI * u2;
		v3 w = v3_make(sr * cosf(phi), sr * sinf(phi), z), tt, bb;
		v3_basis(w, &tt, &bb);
		float r = sqrtf(u3), a = 2.0f * GL_PI * u4;
		em.p = v3_add(v3_madd(centre, w, R), v3_add(v3_scale(tt, R * r * cosf(a)), v3_scale(bb, R * r * sinf(a))));
		em.d = v3_neg(w);
		em.n = em.d;
		em.err = 0.0f;
		em.Le = s->env;
		em.pdf_pos = 1.0f / (GL_PI * R * R);
		em.pdf_dir = 0.25f * GL_INV_PI;
		em.delta = 1;   /* no connection of the start point (it is at infinity) */
		pmf = p_env;
	} else {
		float uu = p_env > 0.0f ? (u0 - p_env) / (1.0f - p_env) : u0;
		if (uu >= 1.0f)
			uu = 0x1.fffffep-1f;
		uint32_t li = light_table_pick(c->lights, mode, uu, &pmf);
		pmf *= 1.0f - p_env;
		l = &s->lights[li];
		if (!(pmf > 0.0f) || !light_emit(s, l, time, u1, u2, u3, u4, &em))
			return;
	}

	/* a surface record for the light point, so spawning offsets it the same way */
	struct surf sf;
	sf.p = em.p;
	sf.err = em.err;
	sf.ng = sf.ns = em.n;
	sf.front = 1;
	sf.mat = 0;
	sf.prim = PRIM_NONE;
	if (!em.delta && l) {
		v3 w;
		float px, py, g;
		if (to_eye(c, &sf, time, l1, l2, &w, &px, &py, &g)) {
			v3 le = light_le(s, l, em.n, w);
			/* light_emit may have picked the back face of a two-sided light;
			 * the eye sees whichever face points to it */
			float cl = fabsf(v3_dot(em.n, w));
			splat(c, f, px, py, v3_scale(le, cl * g / (em.pdf_pos * pmf)));
		}
	}
	float cd = em.delta ? 1.0f : fabsf(v3_dot(em.n, em.d));
	v3 beta = v3_scale(em.Le, cd / (em.pdf_pos * em.pdf_dir * pmf));
	struct ray ray = ray_spawn(&sf, em.d, time);
	if (em.delta)
		ray.o = em.p;   /* point lights and environment particles start in free space */
	int cap = itg_depth_cap(c);
	for (int depth = 1; depth <= cap; depth++) {
		float b1 = itg_next(c), b2 = itg_next(c), b3 = itg_next(c), rr = itg_next(c);
		float e1 = itg_next(c), e2 = itg_next(c);
		struct hit h;
		if (!itg_intersect(c, &ray, &h))
			break;
		geom_surface(s, &ray, &h, &sf);
		const struct material *m = &s->mats[sf.mat];
		v3 wl = v3_neg(ray.d);   /* towards where the particle came from */
		struct mat_frame fr = { sf.ns, sf.ng };
		if (mat_lobes(m) & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY)) {
			v3 w;
			float px, py, g;
			if (to_eye(c, &sf, time, e1, e2, &w, &px, &py, &g) && v3_dot(w, sf.ng) > 0.0f) {
				/* the eye sees f_s(w, wl) |w.ng|: with shading normals
				 * f_s(w, wl) = F(w, wl) / |wl.ng| (mat.h), the adjoint
				 * factor; flat, f(w, wl) and |w.ns| = |w.ng| */
				float cl;
				v3 fv = mat_sn_eval(m, MAT_LOBE_ALL, w, wl, &fr, &cl);
				if (!v3_is_zero(fv))
					splat(c, f, px, py, v3_scale(v3_mul(beta, fv), fabsf(v3_dot(w, sf.ng)) * g));
			}
		}
		if (depth == cap)
			break;
		struct bsdf_sample bs;
		if (!mat_sn_sample(m, MAT_LOBE_ALL, wl, &fr, sf.front, MAT_IMPORTANCE, b1, b2, b3, &bs))
			break;
		float gn = v3_dot(bs.wi, sf.ng);
		if ((bs.lobe == MAT_LOBE_REFRACT) ? gn >= 0.0f : gn <= 0.0f)
			break;
		beta = v3_mul(beta, bs.weight);
		float q = itg_survive(beta, depth);
		if (q < 1.0f) {
			if (rr >= q)
				break;
			beta = v3_scale(beta, 1.0f / q);
		}
		if (v3_is_zero(beta))
			break;
		ray = ray_spawn(&sf, bs.wi, time);
	}
}

void itg_light_batch(struct itg_ctx *c, int n, struct film *f)
{
	for (int i = 0; i < n; i++)
		itg_light_particle(&c[i], f);
}
