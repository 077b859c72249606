/* test_itg_stack.c - Whitted and distribution ray tracing on their explicit
 * stacks against the recursive forms they replaced (kept here as the
 * reference, as they were in src/ before): the same radiance to the bit, the
 * same rays traced and the same sample dimensions drawn, for every pixel of
 * the shipped scenes at depths 0..12 and of deep scenes (the camera inside
 * a mirror and inside a glass sphere) up to the stack's ITG_STACK frames;
 * past it, the same radiance to rounding where no glass splits. The batch
 * entries the render loop calls, handed the camera ray's hit, give the
 * one-sample form's bits, rays and dimensions. */
#include "tscene.h"
#include "../src/itg_util.h"
#include "../src/load.h"

/* ---- the reference: the recursive integrators as they were ---- */

static v3 ref_direct_points(struct itg_ctx *c, const struct surf *sf, v3 kd, float time)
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
		float cos_s = v3_dot(sf->ns, wi);
		if (cos_s <= 0.0f || v3_dot(sf->ng, wi) <= 0.0f)
			continue;
		struct ray sh = ray_spawn_to(sf, lt->p, time);
		if (itg_occluded(c, &sh))
			continue;
		L = v3_add(L, v3_scale(v3_mul(kd, lt->intensity), GL_INV_PI * cos_s / d2));
	}
	return L;
}

static v3 ref_whitted(struct itg_ctx *c, const struct ray *r, int depth)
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
	int deeper = c->max_depth < 0 || depth < c->max_depth;
	switch (m->kind) {
	case MAT_DIFFUSE:
		return v3_add(L, ref_direct_points(c, &sf, m->kd, r->time));
	case MAT_GLOSSY:
	case MAT_MIRROR:
		if (m->kind == MAT_GLOSSY)
			L = v3_add(L, ref_direct_points(c, &sf, m->kd, r->time));
		if (deeper && !v3_is_zero(m->ks)) {
			struct ray rr = ray_spawn(&sf, mat_reflect(wo, sf.ns), r->time);
			L = v3_add(L, v3_mul(m->ks, ref_whitted(c, &rr, depth + 1)));
		}
		return L;
	case MAT_GLASS: {
		if (!deeper)
			return L;
		float n_i = sf.front ? 1.0f : m->ior, n_t = sf.front ? m->ior : 1.0f;
		float cos_i = fminf(1.0f, v3_dot(wo, sf.ns));
		float F = mat_fresnel_dielectric(cos_i, n_i, n_t);
		struct ray rr = ray_spawn(&sf, mat_reflect(wo, sf.ns), r->time);
		L = v3_add(L, v3_scale(ref_whitted(c, &rr, depth + 1), F));
		v3 wt;
		if (F < 1.0f && mat_refract(wo, sf.ns, n_i / n_t, &wt)) {
			struct ray rt = ray_spawn(&sf, wt, r->time);
			L = v3_add(L, v3_scale(v3_mul(m->ks, ref_whitted(c, &rt, depth + 1)), 1.0f - F));
		}
		return L;
	}
	}
	return L;
}

static v3 ref_direct(struct itg_ctx *c, const struct surf *sf, const struct material *m, v3 wo, float time)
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
		float cs = v3_dot(ls.wi, sf->ns);
		if (cs <= 0.0f || v3_dot(ls.wi, sf->ng) <= 0.0f)
			continue;
		v3 f = mat_eval_lobes(m, MAT_LOBE_DIFFUSE, wo, ls.wi, sf->ns);
		if (v3_is_zero(f))
			continue;
		struct ray sh = ray_spawn_to(sf, ls.p, time);
		if (itg_occluded(c, &sh))
			continue;
		L = v3_add(L, v3_scale(v3_mul(f, ls.L), cs / (ls.pdf * pmf)));
	}
	return L;
}

static v3 ref_distrib(struct itg_ctx *c, const struct ray *r, int depth)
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
		L = v3_add(L, ref_direct(c, &sf, m, wo, r->time));
	if (depth >= itg_depth_cap(c))
		return L;
	const int groups[2] = { MAT_LOBE_GLOSSY, MAT_LOBE_DELTA };
	for (int g = 0; g < 2; g++) {
		if (!(lobes & groups[g]))
			continue;
		float u1 = itg_next(c), u2 = itg_next(c), u3 = itg_next(c);
		struct bsdf_sample bs;
		if (!mat_sample_lobes(m, groups[g], wo, sf.ns, sf.front, MAT_RADIANCE, u1, u2, u3, &bs))
			continue;
		float gn = v3_dot(bs.wi, sf.ng);
		if ((bs.lobe == MAT_LOBE_REFRACT) ? gn >= 0.0f : gn <= 0.0f)
			continue;
		struct ray rr = ray_spawn(&sf, bs.wi, r->time);
		L = v3_add(L, v3_mul(bs.weight, ref_distrib(c, &rr, depth + 1)));
	}
	return L;
}

/* ---- the comparison ---- */

struct tally {
	long n, bits, rays, dims;   /* samples; differing radiance bits, ray counts, dimensions */
	long batch;                 /* samples whose batch entry differs from the one-sample form */
	double rel;                 /* largest relative difference of a channel */
};

static int same_bits(float a, float b) { return memcmp(&a, &b, sizeof a) == 0; }

static double rel_diff(float a, float b)
{
	double d = fabs((double)a - (double)b), m = fmax(fabs((double)a), fabs((double)b));
	return m > 0.0 ? d / m : 0.0;
}

static int same_v3(v3 a, v3 b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

/* Every pixel's centre ray (and a second sample for distrib), by both forms,
 * and by the batch entry given the camera ray's hit. */
static void compare(const struct itg_ctx *tmpl, int method, int w, int h, int depth, struct tally *t)
{
	memset(t, 0, sizeof *t);
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			for (uint32_t k = 0; k < (method == ITG_DISTRIB ? 2u : 1u); k++) {
				struct itg_ctx a = *tmpl, b = *tmpl;
				a.max_depth = b.max_depth = depth;
				a.pixel = b.pixel = (uint32_t)(y * w + x);
				a.index = b.index = k;
				a.dim = b.dim = 2;
				struct itg_ctx bc = a;
				struct ray r = cam_ray(tmpl->cam, (float)x + 0.5f, (float)y + 0.5f, 0.5f, 0.5f, 0.0f);
				v3 La = method == ITG_WHITTED ? itg_whitted(&a, &r) : itg_distrib(&a, &r);
				v3 Lb = method == ITG_WHITTED ? ref_whitted(&b, &r, 0) : ref_distrib(&b, &r, 0);
				struct hit h0;
				memset(&h0, 0, sizeof h0);
				if (!accel_intersect(tmpl->accel, &r, &h0))
					h0.prim = PRIM_NONE;
				v3 Lc;
				(method == ITG_WHITTED ? itg_whitted_batch : itg_distrib_batch)(&bc, &r, &h0, 1, &Lc);
				t->n++;
				t->bits += !same_v3(La, Lb);
				t->batch += !same_v3(La, Lc) || bc.rays != a.rays || bc.dim != a.dim;
				t->rays += a.rays != b.rays;
				t->dims += a.dim != b.dim;
				t->rel = fmax(t->rel, fmax(rel_diff(La.x, Lb.x), fmax(rel_diff(La.y, Lb.y), rel_diff(La.z, Lb.z))));
			}
}

static const char *method_name(int m) { return m == ITG_WHITTED ? "whitted" : "distrib"; }

/* A scene file loaded into one block, with its accelerator and lights. */
static struct {
	struct scene s;
	struct scene_counts c;
	struct arena a;
	struct accel acc;
	struct light_table lt;
	struct smp smp;
	struct cam cam;
	void *block;
} sf;

static int load_file(const char *path, int w, int h, int sampler, struct itg_ctx *c)
{
	struct rt_err e;
	if (load_count(path, NULL, &sf.c, &e))
		return -1;
	uint32_t nl = sf.c.npoints + sf.c.nemit_tris + sf.c.nemit_shapes;
	size_t bytes = load_bytes(&sf.c) + accel_bytes(&sf.c, ACCEL_QUALITY_HIGH) +
		       accel_scratch_bytes(&sf.c, ACCEL_QUALITY_HIGH) + light_table_bytes(nl) + 4096;
	free(sf.block);
	sf.block = malloc(bytes);
	arena_init(&sf.a, sf.block, bytes);
	if (load_store(path, NULL, &sf.c, &sf.a, &sf.s, &e) || accel_build(&sf.acc, &sf.s, &sf.a, &e) ||
	    light_table_build(&sf.lt, &sf.s, &sf.a, &e)) {
		printf("%s: %s\n", path, e.msg);
		return -1;
	}
	sf.s.width = w, sf.s.height = h;
	cam_init(&sf.cam, &sf.s.cam, w, h);
	smp_init(&sf.smp, sampler, 1, 2);
	memset(c, 0, sizeof *c);
	c->scene = &sf.s;
	c->accel = &sf.acc;
	c->smp = &sf.smp;
	c->cam = &sf.cam;
	c->lights = &sf.lt;
	c->light_select = LSEL_POWER;
	c->iws = tsc_iws();
	return 0;
}

/* The shipped scenes, depths 0..12: bit for bit (within the stack, which
 * a build may shrink with -DITG_STACK=N to try the chain past it). */
static void shipped(void)
{
	static const char *const scenes[] = { "scenes/whitted.scn", "scenes/cornell.scn", "scenes/veach-mis.scn",
					      "scenes/fail_mirror.scn", "scenes/fail_caustic.scn" };
	int w = t_emulated() ? 12 : 40, h = t_emulated() ? 9 : 30;
	for (size_t i = 0; i < sizeof scenes / sizeof *scenes; i++)
		for (int method = ITG_WHITTED; method <= ITG_DISTRIB; method++) {
			struct itg_ctx c;
			if (load_file(scenes[i], w, h, method == ITG_WHITTED ? SMP_REGULAR : SMP_SOBOL, &c)) {
				T_CHECK(0, "%s loads", scenes[i]);
				continue;
			}
			long bits = 0, rays = 0, dims = 0, n = 0, batch = 0;
			int top = ITG_STACK < 12 ? ITG_STACK : 12;
			for (int depth = 0; depth <= top; depth++) {
				struct tally t;
				compare(&c, method, w, h, depth, &t);
				bits += t.bits, rays += t.rays, dims += t.dims, n += t.n, batch += t.batch;
			}
			T_CHECK(batch == 0, "%s, %s, depths 0..%d: the batch entry differs from the one-sample form in "
				"%ld of %ld samples", scenes[i], method_name(method), top, batch, n);
			T_CHECK(bits == 0 && rays == 0 && dims == 0,
				"%s, %s, depths 0..%d: %ld of %ld samples differ from the recursion (radiance bits), "
				"%ld in rays traced, %ld in dimensions drawn", scenes[i], method_name(method), top, bits, n,
				rays, dims);
		}
	free(sf.block);
	sf.block = NULL;
}

/* The camera off centre inside a sphere of `shell` (a mirror tinted 0.9, or
 * tinted glass), with a lit diffuse ball, a glossy ball and a lamp inside. */
static void inside(int shell, struct itg_ctx *c, int sampler)
{
	tsc_begin();
	int sh = shell == MAT_MIRROR ? tsc_mat(MAT_MIRROR, v3_splat(0), v3_splat(0.9f), v3_splat(0))
				     : tsc_mat(MAT_GLASS, v3_splat(0), v3_make(0.95f, 0.9f, 0.85f), v3_splat(0));
	int red = tsc_mat(MAT_DIFFUSE, v3_make(0.8f, 0.1f, 0.1f), v3_splat(0), v3_splat(0));
	int gl = tsc_mat(MAT_GLOSSY, v3_splat(0.2f), v3_splat(0.7f), v3_splat(0));
	tsc.mats[gl].exponent = 200.0f;
	int lamp = tsc_mat(MAT_DIFFUSE, v3_splat(0), v3_splat(0), v3_splat(4));
	tsc_shape(SHAPE_SPHERE, v3_make(0, 0, 0), 2.0f, v3_splat(0), sh);
	tsc_shape(SHAPE_SPHERE, v3_make(0.5f, -0.6f, -0.8f), 0.3f, v3_splat(0), red);
	tsc_shape(SHAPE_SPHERE, v3_make(-0.5f, -0.5f, 0.5f), 0.3f, v3_splat(0), gl);
	tsc_shape(SHAPE_SPHERE, v3_make(-0.6f, 0.7f, 0.6f), 0.2f, v3_splat(0), lamp);
	tsc_point(v3_make(0, 0.5f, 0), 10.0f);
	tsc.s.env = v3_make(0.2f, 0.3f, 0.4f);
	tsc.s.width = 8, tsc.s.height = 6;
	tsc.s.cam.eye = v3_make(0.2f, 0.1f, 0);
	tsc.s.cam.look = v3_make(0, 0, -1);
	tsc.s.cam.vfov = 60.0f;
	tsc_end(c, sampler, 1);
}

/* Deep chains: bit for bit up to the stack's depth, to rounding past it. */
static void deep(void)
{
	static const int depths[] = { ITG_STACK / 10, ITG_STACK / 2, ITG_STACK - 1, ITG_STACK };
	for (int shell = 0; shell < 2; shell++)
		for (int method = ITG_WHITTED; method <= ITG_DISTRIB; method++) {
			struct itg_ctx c;
			int kind = shell ? MAT_GLASS : MAT_MIRROR;
			inside(kind, &c, method == ITG_WHITTED ? SMP_REGULAR : SMP_SOBOL);
			const char *what = shell ? "glass" : "mirror";
			for (size_t i = 0; i < sizeof depths / sizeof *depths; i++) {
				struct tally t;
				compare(&c, method, tsc.s.width, tsc.s.height, depths[i], &t);
				T_CHECK(t.bits == 0 && t.rays == 0 && t.dims == 0,
					"inside %s, %s, depth %d: %ld of %ld samples differ (radiance bits), %ld in rays, "
					"%ld in dimensions", what, method_name(method), depths[i], t.bits, t.n, t.rays, t.dims);
				T_CHECK(t.batch == 0, "inside %s, %s, depth %d: the batch entry differs from the one-sample "
					"form in %ld of %ld samples", what, method_name(method), depths[i], t.batch, t.n);
			}
			/* past the stack a Whitted glass hit keeps its stronger branch
			 * only, so compare it there only where nothing splits (mirror) */
			if (kind == MAT_GLASS && method == ITG_WHITTED)
				continue;
			struct tally t;
			compare(&c, method, tsc.s.width, tsc.s.height, ITG_STACK + 500, &t);
			T_CHECK(t.rays == 0 && t.dims == 0 && t.rel < 1e-5 && t.batch == 0,
				"inside %s, %s, depth %d (past the stack): %ld of %ld samples differ in rays, %ld in "
				"dimensions, largest relative difference %.3g; batch entry differs in %ld",
				what, method_name(method), ITG_STACK + 500, t.rays, t.n, t.dims, t.rel, t.batch);
		}
}

int main(void)
{
	shipped();
	deep();
	return t_done();
}
