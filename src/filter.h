/* filter.h - pixel reconstruction filters, by filter importance sampling.
 *
 * Instead of splatting each sample into its neighbours with a weight, the
 * sample positions of a pixel are drawn from the filter itself around the
 * pixel centre and every sample counts with weight 1 (Ernst, Stamminger,
 * Greiner 2006, "Filter Importance Sampling"; the scheme of pbrt-v4). For a
 * non-negative filter that is the same estimate, it keeps a pixel's samples
 * its own (no writes to neighbouring tiles, so threads never share a pixel
 * and images stay bit-identical for any thread count), and a constant image
 * stays exactly constant.
 *
 *   FILTER_BOX    the pixel square: a pixel is the mean radiance through it
 *   FILTER_TENT   separable triangle of radius 1 pixel
 *   FILTER_GAUSS  radially symmetric Gaussian, sigma 0.5 px, cut at 1.5 px
 *
 * filter_offset maps two sample values in [0,1) to an offset from the
 * pixel centre, in pixels. */
#ifndef GLINT_FILTER_H
#define GLINT_FILTER_H

#include <math.h>
#include <string.h>
#include "vec.h"

enum filter_kind { FILTER_BOX, FILTER_TENT, FILTER_GAUSS, FILTER_COUNT };

#define FILTER_GAUSS_SIGMA 0.5f
#define FILTER_GAUSS_RADIUS 1.5f

/* Inverse CDF of the triangle on [-1, 1]. */
static inline float filter_tent(float u)
{
	return u < 0.5f ? sqrtf(2.0f * u) - 1.0f : 1.0f - sqrtf(2.0f - 2.0f * u);
}

static inline void filter_offset(int kind, float u1, float u2, float *dx, float *dy)
{
	switch (kind) {
	case FILTER_TENT:
		*dx = filter_tent(u1);
		*dy = filter_tent(u2);
		return;
	case FILTER_GAUSS: {
		/* radius by the inverse CDF of the truncated 2D Gaussian's radius
		 * (Rayleigh), angle uniform */
		const float s2 = 2.0f * FILTER_GAUSS_SIGMA * FILTER_GAUSS_SIGMA;
		float tail = 1.0f - expf(-FILTER_GAUSS_RADIUS * FILTER_GAUSS_RADIUS / s2);
		float r = sqrtf(-s2 * logf(1.0f - u1 * tail));
		float phi = 2.0f * GL_PI * u2;
		*dx = r * cosf(phi);
		*dy = r * sinf(phi);
		return;
	}
	default:
		*dx = u1 - 0.5f;
		*dy = u2 - 0.5f;
		return;
	}
}

/* Name <-> kind for --filter (the name: for part trailers). */
static inline const char *filter_name(int kind)
{
	static const char *const names[FILTER_COUNT] = { "box", "tent", "gauss" };
	return kind >= 0 && kind < FILTER_COUNT ? names[kind] : "?";
}

static inline int filter_from_name(const char *name)
{
	for (int k = 0; k < FILTER_COUNT; k++)
		if (strcmp(name, filter_name(k)) == 0)
			return k;
	return -1;
}

#endif
