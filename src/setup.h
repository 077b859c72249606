/* setup.h - what a render needs before render_run: the memory plan, the one
 * block and its arena, the loaded scene, its BVH, light table, film and
 * image, and the per-sample context. The command line (main.c) and the
 * speed/accuracy charts (chart.c) both start a render this way.
 *
 *   struct setup su; struct setup_opts so = SETUP_OPTS_DEFAULT; so.scene = path;
 *   setup_plan(&su, &so, &e);       // pass 1: count, decide size/method, plan
 *   setup_open(&su, &e);            // the block, pass 2: load
 *   ...override su.s (size, spp, depth) as the flags say...
 *   setup_build(&su, &e);           // BVH, lights, film, image
 *   setup_ctx(&su, sampler, seed, spp, light_select, &cam, &smp, &ctx);
 *   ...render_run...; setup_free(&su);
 */
#ifndef GLINT_SETUP_H
#define GLINT_SETUP_H

#include "arena.h"
#include "load.h"
#include "accel.h"
#include "light.h"
#include "film.h"
#include "itg.h"
#include "plan.h"

struct setup_opts {
	const char *scene;
	int width, height;     /* 0: the scene's `image` line, else the default */
	int method;            /* ITG_AUTO: the scene's `method` line, else decided after loading */
	int splat;             /* plan a film with a splat buffer even when method is not light */
	int layout, quality;   /* enum accel_layout, enum accel_quality */
	size_t mem;            /* budget; 0: the plan's total */
	size_t extra;          /* bytes the caller takes from the arena after setup_build */
	int threads;           /* rendering threads: one workspace each (render_ws) */
	int any_method;        /* workspaces any method can render in (glint chart), not only su->method's */
	struct load_extra lights;  /* --light: lights added to the scene (load.h) */
};
#define SETUP_OPTS_DEFAULT { NULL, 0, 0, ITG_AUTO, 0, ACCEL_FAST, ACCEL_QUALITY_HIGH, 0, 0, 1, 0, { NULL, 0 } }

struct setup {
	struct setup_opts o;
	struct scene_counts counts;
	int width, height;     /* planned image size */
	int method;            /* resolved: ITG_AUTO only between setup_plan and setup_build */
	struct plan plan;      /* every byte of the block, item by item (plan.h) */
	size_t budget;         /* bytes of the block */
	void *block;
	struct arena arena;
	struct scene s;
	struct accel acc;
	struct light_table lights;
	struct film film;
	float *image;          /* 3 floats per pixel */
	void *ws;              /* the threads' workspaces (render_opts.ws), ws_bytes bytes */
	size_t ws_bytes;
	double t_build;        /* seconds the BVH took */
};

/* Counts the scene and plans its memory; nothing is allocated. */
int setup_plan(struct setup *su, const struct setup_opts *o, struct rt_err *e);
/* Takes the block (fails when the budget is under the least the run takes,
 * plan.least; a budget under the plan's total is tried) and loads the scene. */
int setup_open(struct setup *su, struct rt_err *e);
/* Resolves an automatic method, checks the size against the plan, builds the
 * BVH, the light table, the film, the image and the threads' workspaces. */
int setup_build(struct setup *su, struct rt_err *e);
/* Camera, sampler (kind, seed, the spp a grid sampler lays out) and the
 * per-sample context template render_run takes. */
void setup_ctx(const struct setup *su, int sampler, uint32_t seed, int spp, int light_select,
	       struct cam *cam, struct smp *smp, struct itg_ctx *ctx);
/* Of n rays from p, spread evenly over the band of directions with |y| <
 * ymax (a Fibonacci spiral; ymax 1: the whole sphere, 0.5: within 30
 * degrees of the horizontal), how many hit a triangle's front face
 * (counter-clockwise seen from p, as OBJ winds a face towards its viewer):
 * nearly all when walls close p in, few when p is inside a closed solid
 * (whose faces turn away from p) or where the walls are open. After
 * setup_build. */
int setup_rays_facing(const struct setup *su, v3 p, int n, double ymax);
void setup_free(struct setup *su);

#endif
