/* film.h - the sensor: per-pixel radiance sums, sample counts and the
 * luminance second moment (variance for adaptive sampling and error bars).
 *
 * A pixel stores radiance (box filter): its value is sum / count. Samples of
 * one pixel are added in sample order by one thread, so the same samples give
 * the same bits however tiles, passes or threads were arranged. Light tracing
 * splats into `splat` (fixed point, 64-bit integer adds are associative, so
 * the sum does not depend on thread order), scaled by 1/splat_paths. */
#ifndef GLINT_FILM_H
#define GLINT_FILM_H

#include <stdint.h>
#include "vec.h"
#include "arena.h"
#include "err.h"

struct film {
	int width, height;
	float *sum;            /* 3 per pixel */
	float *sum2;           /* luminance^2 sum per pixel */
	uint32_t *count;       /* samples per pixel */
	int64_t *splat;        /* 3 per pixel, fixed point FILM_SPLAT_ONE, or NULL */
	uint64_t splat_paths;  /* light paths traced (the splat estimator's N) */
	float clamp;           /* > 0: a camera sample's largest channel is scaled down to this
				* (--clamp: no fireflies, a biased image); 0 = off */
};

#define FILM_SPLAT_ONE 16777216.0   /* 2^24: fixed-point scale of splat */

size_t film_bytes(int width, int height, int with_splat);
int film_init(struct film *f, int width, int height, int with_splat, struct arena *a, struct rt_err *e);
void film_clear(struct film *f);
/* --clamp: scaled, not cut per channel, so the sample keeps its hue. */
static inline v3 film_clamp(v3 L, float c)
{
	float peak = L.x > L.y ? L.x : L.y;
	peak = peak > L.z ? peak : L.z;
	return peak > c ? v3_scale(L, c / peak) : L;
}
static inline void film_add(struct film *f, int x, int y, v3 L)
{
	size_t i = (size_t)y * (size_t)f->width + (size_t)x;
	if (f->clamp > 0.0f)
		L = film_clamp(L, f->clamp);
	f->sum[3 * i] += L.x;
	f->sum[3 * i + 1] += L.y;
	f->sum[3 * i + 2] += L.z;
	float l = v3_lum(L);
	f->sum2[i] += l * l;
	f->count[i]++;
}
/* Radiance image (3 floats per pixel, top row first) into out. */
void film_resolve(const struct film *f, float *out);
/* The same for the pixels of [x0,x1) x [y0,y1) only, into a tile buffer of
 * (x1-x0) x (y1-y0) pixels. */
void film_resolve_tile(const struct film *f, float *tile, int x0, int y0, int x1, int y1);
/* Standard error of the mean luminance of pixel i (0 with < 2 samples). */
float film_stderr(const struct film *f, size_t i);

#endif
