/* render.h - the render loop: progressive passes over tiles on worker threads.
 *
 * Each pass adds samples to every pixel of the region (the first pass one
 * sample, then doubling up to opts.spp). A tile is rendered by one thread and
 * a pixel's samples are added in sample order, so the same sample count gives
 * the same image bits for any thread count, tile order or pass split. After
 * every whole pass the image is resolved into `image`, so an interrupt or an
 * exhausted time budget leaves the last whole pass there. The time budget
 * never stops the first pass; an interrupt may, and then spp_done is 0 and
 * `image` holds nothing (the caller writes nothing).
 *
 *   struct render_opts o; render_opts_default(&o, width, height);
 *   o.ws = arena_alloc(&arena, o.ws_bytes = render_ws_plan(o.threads, method), 64);
 *   render_run(&ctx, &o, &film, image, &stats, &err);
 *
 * Every thread renders in a workspace of its own, taken from the arena at
 * start-up with everything else (setup.c plans and takes it), and hands it
 * down to the integrator (ctx->iws) and the accelerator: no thread keeps
 * state in thread-local storage, so the memory plan is the whole working
 * set but for the C stacks. (The accelerator's three thread-local statics
 * move into the slot kept for them when its accel_ws lands.)
 */
#ifndef GLINT_RENDER_H
#define GLINT_RENDER_H

#include "itg.h"

#define RENDER_TILE 16         /* tiles are RENDER_TILE x RENDER_TILE pixels */

struct render_opts {
	int method;            /* enum itg_method */
	int spp;               /* samples per pixel to reach */
	int threads;           /* worker threads (>= 1) */
	double time_budget;    /* seconds; 0 = none */
	int x0, y0, x1, y1;    /* region [x0,x1) x [y0,y1) of the image */
	float adaptive;        /* stop a pixel when its relative standard error < this; 0 = off */
	int adaptive_min;      /* samples before the adaptive test applies */
	int filter;            /* enum filter_kind (filter.h): where a pixel's samples fall */
	/* called (from worker threads, serialised) when a tile of a pass is done;
	 * fraction is the share of all samples done, rays the rays traced so far */
	void (*tile_done)(void *ctx, const struct film *f, int x0, int y0, int x1, int y1,
			  double fraction, uint64_t rays);
	/* called (main thread) after each whole pass, with the resolved image */
	void (*pass_done)(void *ctx, const float *image, int spp_done, double seconds, uint64_t rays);
	/* polled between tiles: non-zero stops the render (interrupt) */
	int (*should_stop)(void *ctx);
	void *cb_ctx;
	/* the threads' workspaces: ws_bytes >= render_ws_plan(threads, method)
	 * bytes, 64-byte aligned (render_run fails without them) */
	void *ws;
	size_t ws_bytes;
};

struct render_stats {
	int spp_done;          /* samples per pixel in the last whole pass */
	int passes;
	double seconds;
	uint64_t samples;      /* camera samples (or light paths) traced in whole passes */
	uint64_t rays;         /* rays traced, all passes */
	uint64_t shadow;       /* of them the path tracers' NEE shadow rays (all passes) */
	uint64_t occluded;     /* of those, the ones something blocked */
	uint64_t dropped;      /* samples of whole passes dropped (counted as black) because their
				* radiance was NaN or infinite; light tracing: splats that were, or
				* that the fixed-point film cannot hold (above 2^39) */
	int stopped;           /* 1 interrupted, 2 time budget reached */
	uint32_t dims;         /* the most sample dimensions one sample drew (camera and integrator) */
};

void render_opts_default(struct render_opts *o, int width, int height);
/* ctx is the template for the per-sample contexts (scene, accel, smp, cam,
 * lights, light_select, max_depth). image: 3 floats per film pixel. */
int render_run(const struct itg_ctx *ctx, const struct render_opts *o, struct film *f,
	       float *image, struct render_stats *st, struct rt_err *e);

/* Sample dimensions the camera takes before the integrator: 2 for the pixel,
 * 2 more with a lens aperture, 1 more with motion (only what the scene uses). */
uint32_t render_camera_dims(const struct scene *s);
/* A rendering thread's workspace: its batch of samples (camera rays, hits,
 * contexts, radiance), the integrator's (ctx->iws: the explicit stack or
 * the wavefront of the method in use) and the accelerator's (stream
 * traversal rays, octant sort). One piece of render_ws_bytes(method) bytes
 * each, the parts 64-byte aligned, laid out by render_ws_init. */
struct tile_batch;
struct render_ws {
	struct tile_batch *tb;     /* the batch of samples (render.c) */
	void *iws;                 /* itg_ws_bytes(method) bytes, or NULL when 0 */
	struct accel_ws *aws;      /* the accelerator's batch-query scratch (accel_ws_init) */
};
/* One thread's bytes: the sum of the parts' declared sizes (each rounded up
 * to 64): header + tile batch + itg_ws_bytes(method) + the accelerator's
 * (about 0.68 MiB for Whitted, 0.84 MiB for path tracing by default). A
 * method outside [0, ITG_COUNT) (ITG_AUTO) sizes for the largest. */
size_t render_ws_bytes(int method);
/* Lays a workspace out in mem (render_ws_bytes(method) bytes, 64-byte aligned). */
struct render_ws *render_ws_init(void *mem, int method);
/* The bytes of all `threads` workspaces, one after another (what render_opts.ws holds). */
size_t render_ws_plan(int threads, int method);

#endif
