/* plan.h - the memory plan: every byte a run will take from its one block,
 * item by item, decided from the scene's counts (pass 1) before anything is
 * loaded. The renderer (setup.c, for glint and glint chart) and glint bench
 * both size their block this way; each item is a sum of arena_need()s, so
 * the plan is never short.
 *
 *   struct plan p;
 *   plan_scene(&p, &counts, layout, quality); // the scene, its BVH, the build scratch
 *   plan_render(&p, &counts, w, h, splat);    // a render's lights, film and image
 *   plan_add(&p, n * sizeof *rays, 64);       // the caller's own buffers (bench's rays)
 *   plan_threads(&p, threads, bytes_each);    // per-thread workspaces from the arena
 *   size_t bytes = plan_total(&p);
 *
 * The block, bottom up: the scene, the BVH, then the build's scratch, which
 * is released after the build; what is taken after the build (lights, film,
 * image, the per-thread and the caller's buffers) reuses the scratch's room
 * unless the plan keeps it (bench times builds in turn and plans them apart). */
#ifndef GLINT_PLAN_H
#define GLINT_PLAN_H

#include <stddef.h>
#include "scene.h"
#include "accel.h"

#define PLAN_SLACK 256   /* bytes over the items, so that rounding never decides a fit */
#define PLAN_LEAST_SLACK 1024   /* bytes under the least, the items' alignment slack */

struct plan {
	size_t scene;            /* the loaded scene (load_bytes) */
	size_t accel;            /* the BVH it keeps */
	size_t scratch;          /* the BVH build's temporaries */
	size_t lights, film, image;   /* a render's, taken after the build */
	size_t threads, per_thread;   /* worker threads and each one's arena workspace */
	size_t per_thread_least;      /* the least a workspace may take (0: per_thread) */
	size_t extra;            /* the caller's own buffers, taken after the build */
	size_t slack;            /* PLAN_SLACK unless the caller wants more */
	int keep_scratch;        /* 1: the scratch is not reused after the build */
	size_t build;            /* the build's own scratch: what every build takes */
	size_t total;            /* plan_total's sum */
	size_t least;            /* what the run takes at the least (plan_total) */
};

/* Starts a plan with the scene and its BVH of layout (enum accel_layout, or
 * ACCEL_ANY_LAYOUT for a caller that builds several) at quality q; zero for
 * the rest. */
void plan_scene(struct plan *p, const struct scene_counts *c, int layout, enum accel_quality q);
/* A render's items: the light table, the film (with a splat buffer for
 * light tracing) and the w x h RGB float image. */
void plan_render(struct plan *p, const struct scene_counts *c, int w, int h, int splat);
/* One more buffer of `bytes` at `align`, taken after the build. */
void plan_add(struct plan *p, size_t bytes, size_t align);
/* `threads` workspaces of `bytes_each`, taken after the build. */
void plan_threads(struct plan *p, int threads, size_t bytes_each);
/* Sums the items into p->total (and returns it), and sets p->least: the
 * largest of the scene, the build's own scratch and the items after the
 * build (the workspaces at per_thread_least), each of which a run reaches
 * alone, less PLAN_LEAST_SLACK for their alignment. The total is an upper bound (the BVH's part assumes the worst
 * tree its counts allow); a budget between the two may fit (the tree is
 * smaller than the worst) and is tried: what then does not fit fails before
 * rendering. Below the least, nothing can fit. */
size_t plan_total(struct plan *p);

static inline double plan_mib(size_t b) { return (double)b / (1024.0 * 1024.0); }

#endif
