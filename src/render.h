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
 *   render_run(&ctx, &o, &film, image, &stats, &err);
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
};

struct render_stats {
	int spp_done;          /* samples per pixel in the last whole pass */
	int passes;
	double seconds;
	uint64_t samples;      /* camera samples (or light paths) traced in whole passes */
	uint64_t rays;         /* rays traced, all passes */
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
/* Bytes each rendering thread keeps in static thread-local storage, outside
 * the memory block: its batch of samples, the path tracer's wavefront and
 * the block traversal's rays and its octant sort (about 0.53 MiB by default). */
size_t render_thread_bytes(void);

#endif
