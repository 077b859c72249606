/* setup.c - plan, block, load, build: the start of every render (setup.h).
 * Moved out of main.c so that glint chart starts its renders the same way. */
#include "setup.h"
#include <math.h>
#include "render.h"
#include "../platform/plat.h"

/* The workspaces' method: any (the largest) for a caller that renders them
 * all, else the method, or the largest while it is not decided yet. */
static int ws_method(const struct setup *su) { return su->o.any_method ? ITG_AUTO : su->method; }

int setup_plan(struct setup *su, const struct setup_opts *o, struct rt_err *e)
{
	*su = (struct setup){ 0 };
	su->o = *o;
	if (load_count(o->scene, &su->o.lights, &su->counts, e))
		return -1;
	/* the film is planned from the flag, else the scene's `image` line */
	struct scene defaults;
	load_defaults(&defaults);
	su->width = o->width ? o->width : su->counts.width ? (int)su->counts.width : defaults.width;
	su->height = o->height ? o->height : su->counts.height ? (int)su->counts.height : defaults.height;
	/* the command line's method, else the scene's, else what the scene needs */
	su->method = o->method;
	if (su->method == ITG_AUTO && su->counts.method_name[0]) {
		su->method = itg_method_from_name(su->counts.method_name);
		if (su->method == -1)   /* SCENE_METHOD_NAMES and the method table disagree (test_scene) */
			return rt_fail_rt(e, "%s: internal: method '%s' has no integrator", o->scene,
					  su->counts.method_name);
	}
	struct plan *p = &su->plan;
	plan_scene(p, &su->counts, o->layout, (enum accel_quality)o->quality);
	plan_render(p, &su->counts, su->width, su->height, o->splat || su->method == ITG_LIGHT);
	/* one workspace per thread (render_ws), taken as one 64-aligned piece */
	plan_threads(p, o->threads > 1 ? o->threads : 1, render_ws_bytes(ws_method(su)));
	/* the least: the smallest method's, while the method is not decided */
	p->per_thread_least = p->per_thread;
	for (int m = 0; ws_method(su) == ITG_AUTO && m < ITG_COUNT; m++)
		if (render_ws_bytes(m) < p->per_thread_least)
			p->per_thread_least = render_ws_bytes(m);
	p->extra = o->extra;   /* the caller's own sum of arena_need()s */
	plan_total(p);
	su->budget = o->mem ? o->mem : su->plan.total;
	return 0;
}

int setup_open(struct setup *su, struct rt_err *e)
{
	/* under the plan's bound but over the least the run takes: tried (the
	 * BVH, the one item planned for its worst case, is usually far smaller) */
	if (su->plan.least > su->budget)
		return rt_fail(e, "%s: scene needs %.1f MiB, budget is %.1f MiB (%.1f MiB at the least)",
			       su->o.scene, plan_mib(su->plan.total), plan_mib(su->budget), plan_mib(su->plan.least));
	su->block = plat_mem_alloc(su->budget);
	if (!su->block)
		return rt_fail_rt(e, "glint: cannot allocate %.1f MiB", plan_mib(su->budget));
	arena_init(&su->arena, su->block, su->budget);
	return load_store(su->o.scene, &su->o.lights, &su->counts, &su->arena, &su->s, e);
}

int setup_build(struct setup *su, struct rt_err *e)
{
	struct scene *s = &su->s;
	if (su->method == ITG_AUTO)
		su->method = itg_method_auto(s);   /* never light tracing, so the plan holds */
	if (s->width != su->width || s->height != su->height)
		return rt_fail_rt(e, "%s: internal: planned %dx%d, scene is %dx%d", su->o.scene, su->width,
				  su->height, s->width, s->height);
	double t = plat_now();
	if (accel_build_layout(&su->acc, s, (enum accel_layout)su->o.layout, (enum accel_quality)su->o.quality,
			       &su->arena, e))
		return -1;
	su->t_build = plat_now() - t;
	if (light_table_build(&su->lights, s, &su->arena, e))
		return -1;
	if (film_init(&su->film, s->width, s->height, su->o.splat || su->method == ITG_LIGHT, &su->arena, e))
		return -1;
	su->image = arena_alloc(&su->arena, (size_t)s->width * (size_t)s->height * 3 * sizeof(float), 16);
	if (!su->image)
		return rt_fail_rt(e, "glint: image does not fit the memory budget");
	su->ws_bytes = render_ws_plan(su->o.threads, ws_method(su));   /* at most the planned */
	su->ws = arena_alloc(&su->arena, su->ws_bytes, 64);
	if (!su->ws)
		return rt_fail_rt(e, "glint: the threads' workspaces do not fit the memory budget");
	return 0;
}

void setup_ctx(const struct setup *su, int sampler, uint32_t seed, int spp, int light_select,
	       struct cam *cam, struct smp *smp, struct itg_ctx *ctx)
{
	cam_init(cam, &su->s.cam, su->s.width, su->s.height);
	smp_init(smp, sampler, seed, (uint32_t)spp);
	smp_set_width(smp, (uint32_t)su->s.width);   /* blue noise tiles over the image */
	*ctx = (struct itg_ctx){ 0 };
	ctx->scene = &su->s;
	ctx->accel = &su->acc;
	ctx->smp = smp;
	ctx->cam = cam;
	ctx->lights = &su->lights;
	ctx->light_select = light_select;
	ctx->max_depth = su->s.max_depth;
}

int setup_rays_facing(const struct setup *su, v3 p, int n, double ymax)
{
	const struct scene *s = &su->s;
	const double golden = 2.39996322972865332;   /* pi (3 - sqrt 5): the golden angle */
	int facing = 0;
	for (int i = 0; i < n; i++) {
		/* y uniform in (-ymax, ymax) is uniform over the band's area (Archimedes) */
		double y = ymax * (1.0 - (2.0 * i + 1.0) / n), r = sqrt(1.0 - y * y), phi = golden * i;
		struct ray ray = { p, 0.0f, v3_make((float)(r * cos(phi)), (float)y, (float)(r * sin(phi))), INFINITY, 0.0f };
		struct hit h;
		if (!accel_intersect(&su->acc, &ray, &h) || (h.prim & PRIM_SHAPE))
			continue;
		const uint32_t *t = &s->tri[3 * (size_t)h.prim];
		v3 a = s->pos[t[0]], b = s->pos[t[1]], c = s->pos[t[2]];
		facing += v3_dot(v3_cross(v3_sub(b, a), v3_sub(c, a)), ray.d) < 0.0f;
	}
	return facing;
}

void setup_free(struct setup *su)
{
	plat_mem_free(su->block);
	su->block = NULL;
}
