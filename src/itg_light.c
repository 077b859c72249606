/* itg_light.c - light tracing: particles from the lights splatted onto the
 * sensor through the camera (the s >= 1, t = 1 strategies of bidirectional
 * path tracing; Veach 1997, ch. 10; Dutré et al., "Advanced Global
 * Illumination", ch. 5).
 *
 * Dimensions: light pick, time (with motion), 4 for the emission, 2 for the
 * lens point of the light vertex's connection, then per vertex 3 BSDF,
 * 1 roulette, 2 lens.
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
 * Emitters seen directly by the camera are estimated by this tracer too:
 * the light point itself is connected to the eye (a one-segment path), so
 * `--method light` is a complete image alone and the camera side adds
 * nothing. Point lights are not connected directly (the path tracer cannot
 * see them either). Not estimated: paths whose last vertex before the eye is
 * a delta lobe (an emitter or caustic seen in a mirror or through glass),
 * which the camera cannot be connected through; the uniform environment,
 * which has no particles here. Shading normals are used as in the camera
 * direction without Veach's adjoint correction (the scenes glint ships use
 * flat normals). A thin lens is sampled at one uniform lens point per
 * connection (cam_project_lens), so depth of field matches the camera side.
 *
 * Splats are added as 64-bit fixed point (FILM_SPLAT_ONE) with atomic
 * integer adds, which are associative: the image does not depend on the
 * thread count or order. The film divides by splat_paths (render.c counts). */
#include "itg_util.h"
#include <stdatomic.h>

static void splat(struct film *f, float px, float py, v3 v)
{
	if (!(isfinite(v.x) && isfinite(v.y) && isfinite(v.z)))
		return;
	int x = (int)px, y = (int)py;
	if (x < 0 || y < 0 || x >= f->width || y >= f->height)
		return;
	size_t i = 3 * ((size_t)y * (size_t)f->width + (size_t)x);
	float c[3] = { v.x, v.y, v.z };
	for (int k = 0; k < 3; k++) {
		double q = (double)c[k] * FILM_SPLAT_ONE + 0.5;
		if (!(q >= 1.0) || q > 9.0e18)
			continue;
		atomic_fetch_add_explicit((_Atomic int64_t *)&f->splat[i + k], (int64_t)q, memory_order_relaxed);
	}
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

void itg_light_particle(struct itg_ctx *c, struct film *f)
{
	const struct scene *s = c->scene;
	if (s->nlights == 0 || !c->lights || !f->splat)
		return;
	int mode = c->light_select == LSEL_UNIFORM ? LSEL_UNIFORM : LSEL_POWER;
	float u0 = itg_next(c);
	float time = s->cam.shutter > 0.0f ? itg_next(c) : 0.0f;
	float u1 = itg_next(c), u2 = itg_next(c), u3 = itg_next(c), u4 = itg_next(c);
	float l1 = itg_next(c), l2 = itg_next(c);
	float pmf;
	uint32_t li = light_table_pick(c->lights, mode, u0, &pmf);
	const struct light *l = &s->lights[li];
	struct light_emit em;
	if (!(pmf > 0.0f) || !light_emit(s, l, time, u1, u2, u3, u4, &em))
		return;

	/* a surface record for the light point, so spawning offsets it the same way */
	struct surf sf;
	sf.p = em.p;
	sf.ng = sf.ns = em.n;
	sf.front = 1;
	sf.mat = 0;
	sf.prim = PRIM_NONE;
	if (!em.delta) {
		v3 w;
		float px, py, g;
		if (to_eye(c, &sf, time, l1, l2, &w, &px, &py, &g)) {
			v3 le = light_le(s, l, em.n, w);
			/* light_emit may have picked the back face of a two-sided light;
			 * the eye sees whichever face points to it */
			float cl = fabsf(v3_dot(em.n, w));
			splat(f, px, py, v3_scale(le, cl * g / (em.pdf_pos * pmf)));
		}
	}
	float cd = em.delta ? 1.0f : fabsf(v3_dot(em.n, em.d));
	v3 beta = v3_scale(em.Le, cd / (em.pdf_pos * em.pdf_dir * pmf));
	struct ray ray = ray_spawn(&sf, em.d, time);
	if (em.delta)
		ray.o = em.p;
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
		if (mat_lobes(m) & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY)) {
			v3 w;
			float px, py, g;
			if (to_eye(c, &sf, time, e1, e2, &w, &px, &py, &g) && v3_dot(w, sf.ng) > 0.0f) {
				v3 fv = mat_eval(m, w, wl, sf.ns);
				if (!v3_is_zero(fv))
					splat(f, px, py, v3_scale(v3_mul(beta, fv), fabsf(v3_dot(w, sf.ns)) * g));
			}
		}
		if (depth == cap)
			break;
		struct bsdf_sample bs;
		if (!mat_sample(m, wl, sf.ns, sf.front, MAT_IMPORTANCE, b1, b2, b3, &bs))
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
