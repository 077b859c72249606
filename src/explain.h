/* explain.h - glint --explain: what the scene needs and what glint chose
 * for it, said before rendering (with -n instead of rendering): the method
 * and why, the sample dimensions a sample draws and those left out, the
 * memory plan item by item, the BVH and which query serves which rays, and
 * what this build leaves out. Plain text, a few dozen lines.
 *
 *   struct explain_run r = { method_flag, sampler, sampler_flag, light_select, filter, seed, spp, threads };
 *   explain_print(&su, &r, to_stderr);   // after setup_build: the method is resolved
 *
 * Everything is read from what the render will use (the setup's plan and
 * BVH, render_camera_dims); the integrators' per-vertex dimension blocks are
 * the one figure explain says on its own, and tests/cli_explain.sh checks it
 * against the highest dimension the render draws (glint --stats). */
#ifndef GLINT_EXPLAIN_H
#define GLINT_EXPLAIN_H

#include "setup.h"

struct explain_run {
	int method_flag;        /* --method as given; ITG_AUTO when it was not */
	int sampler;            /* enum smp_kind, resolved */
	int sampler_flag;       /* 1: --sampler chose it */
	int light_select;       /* enum light_select */
	int filter;             /* enum filter_kind */
	uint32_t seed;
	int spp, threads;
};

/* Sample dimensions one sample of `method` draws at most in scene s: the
 * camera's (render_camera_dims) and, for the path tracers, a fixed block
 * per vertex up to the depth cap. *exact: 1 when some sample of a scene
 * whose paths reach the cap draws exactly that many (whitted, the path
 * tracers), 0 when it is a bound (distrib and light tracing draw per light
 * and per hit). 0 with *exact 0: unbounded (no depth cap). */
uint32_t explain_dims(const struct scene *s, int method, int light_select, int *exact);
/* The report, on stdout (or stderr when stdout carries the image). */
void explain_print(const struct setup *su, const struct explain_run *r, int to_stderr);

#endif
