/* plan.c - the memory plan of plan.h. */
#include "plan.h"
#include "light.h"
#include "film.h"
#include "arena.h"
#include "load.h"

void plan_scene(struct plan *p, const struct scene_counts *c, int layout, enum accel_quality q)
{
	*p = (struct plan){ 0 };
	p->scene = load_bytes(c);
	p->accel = accel_layout_bytes(c, layout, q);
	p->scratch = accel_layout_scratch_bytes(c, layout, q);
	p->build = accel_layout_build_bytes(c, layout, q);
	p->slack = PLAN_SLACK;
}

void plan_render(struct plan *p, const struct scene_counts *c, int w, int h, int splat)
{
	p->lights = light_table_bytes(c->npoints + c->nemit_tris + c->nemit_shapes);
	p->film = film_bytes(w, h, splat);
	p->image = arena_need((size_t)w * (size_t)h * 3 * sizeof(float), 16);
}

void plan_add(struct plan *p, size_t bytes, size_t align)
{
	p->extra += arena_need(bytes, align);
}

void plan_threads(struct plan *p, int threads, size_t bytes_each)
{
	p->threads = threads > 0 ? (size_t)threads : 0;
	p->per_thread = bytes_each;
}

size_t plan_total(struct plan *p)
{
	size_t ws = p->threads * p->per_thread;   /* one 64-aligned piece (render_ws) */
	size_t after = p->lights + p->film + p->image + (ws ? arena_need(ws, 64) : 0) + p->extra;
	size_t above = p->keep_scratch ? p->scratch + after : p->scratch > after ? p->scratch : after;
	p->total = p->scene + p->accel + above + p->slack;
	size_t each = p->per_thread_least ? p->per_thread_least : p->per_thread;
	size_t after_least = p->lights + p->film + p->image + p->threads * each + p->extra;
	size_t least = p->scene > p->build ? p->scene : p->build;
	least = least > after_least ? least : after_least;
	p->least = least > PLAN_LEAST_SLACK ? least - PLAN_LEAST_SLACK : 0;
	return p->total;
}
