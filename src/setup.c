/* setup.c - plan, block, load, build: the start of every render (setup.h).
 * Moved out of main.c so that glint chart starts its renders the same way. */
#include "setup.h"
#include "render.h"
#include "../platform/plat.h"

/* The workspaces' method: any (the largest) for a caller that renders them
 * all, else the method, or the largest while it is not decided yet. */
static int ws_method(const struct setup *su) { return su->o.any_method ? ITG_AUTO : su->method; }

static void make_plan(struct setup_plan *p, const struct scene_counts *c, int w, int h, int splat,
		      int quality, size_t ws, size_t extra)
{
	p->scene = scene_bytes(c);
	p->accel = accel_bytes(c, (enum accel_quality)quality);
	p->scratch = accel_scratch_bytes(c, (enum accel_quality)quality);
	p->lights = light_table_bytes(c->npoints + c->nemit_tris + c->nemit_shapes);
	p->film = film_bytes(w, h, splat);
	p->image = arena_need((size_t)w * (size_t)h * 3 * sizeof(float), 16);
	p->ws = arena_need(ws, 64);
	p->extra = extra;
	/* the build scratch is released before the lights, film, image and
	 * workspaces are taken, so those reuse it */
	size_t after = p->lights + p->film + p->image + p->ws + p->extra;
	p->total = p->scene + p->accel + (p->scratch > after ? p->scratch : after) + 256;
}

int setup_plan(struct setup *su, const struct setup_opts *o, struct rt_err *e)
{
	*su = (struct setup){ 0 };
	su->o = *o;
	if (scene_count(o->scene, &su->counts, e))
		return -1;
	/* the film is planned from the flag, else the scene's `image` line */
	struct scene defaults;
	scene_defaults(&defaults);
	su->width = o->width ? o->width : su->counts.width ? (int)su->counts.width : defaults.width;
	su->height = o->height ? o->height : su->counts.height ? (int)su->counts.height : defaults.height;
	/* the command line's method, else the scene's, else what the scene needs */
	su->method = o->method;
	if (su->method == ITG_AUTO && su->counts.has_method)
		su->method = su->counts.method;
	make_plan(&su->plan, &su->counts, su->width, su->height, o->splat || su->method == ITG_LIGHT,
		  o->quality, render_ws_plan(o->threads, ws_method(su)), o->extra);
	su->budget = o->mem ? o->mem : su->plan.total;
	return 0;
}

int setup_open(struct setup *su, struct rt_err *e)
{
	if (su->plan.total > su->budget)
		return rt_fail(e, "%s: scene needs %.1f MiB, budget is %.1f MiB", su->o.scene,
			       setup_mib(su->plan.total), setup_mib(su->budget));
	su->block = plat_mem_alloc(su->budget);
	if (!su->block)
		return rt_fail_rt(e, "glint: cannot allocate %.1f MiB", setup_mib(su->budget));
	arena_init(&su->arena, su->block, su->budget);
	return scene_load(su->o.scene, &su->counts, &su->arena, &su->s, e);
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

void setup_free(struct setup *su)
{
	plat_mem_free(su->block);
	su->block = NULL;
}
