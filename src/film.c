/* film.c - accumulation and resolve. */
#include "film.h"
#include <string.h>

size_t film_bytes(int width, int height, int with_splat)
{
	size_t n = (size_t)width * (size_t)height;
	size_t b = arena_need(3 * n * sizeof(float), 16) + arena_need(n * sizeof(float), 16) +
		   arena_need(n * sizeof(uint32_t), 16);
	if (with_splat)
		b += arena_need(3 * n * sizeof(int64_t), 16);
	return b;
}

int film_init(struct film *f, int width, int height, int with_splat, struct arena *a, struct rt_err *e)
{
	size_t n = (size_t)width * (size_t)height;
	f->width = width;
	f->height = height;
	f->clamp = 0.0f;
	f->sum = arena_alloc(a, 3 * n * sizeof(float), 16);
	f->sum2 = arena_alloc(a, n * sizeof(float), 16);
	f->count = arena_alloc(a, n * sizeof(uint32_t), 16);
	f->splat = with_splat ? arena_alloc(a, 3 * n * sizeof(int64_t), 16) : NULL;
	if (!f->sum || !f->sum2 || !f->count || (with_splat && !f->splat))
		return rt_fail_rt(e, "film: %dx%d image does not fit the memory budget", width, height);
	film_clear(f);
	return 0;
}

void film_clear(struct film *f)
{
	size_t n = (size_t)f->width * (size_t)f->height;
	memset(f->sum, 0, 3 * n * sizeof(float));
	memset(f->sum2, 0, n * sizeof(float));
	memset(f->count, 0, n * sizeof(uint32_t));
	if (f->splat)
		memset(f->splat, 0, 3 * n * sizeof(int64_t));
	f->splat_paths = 0;
}

/* The pixel estimate: the camera samples' mean plus the light paths' splats. */
static void resolve_pixel(const struct film *f, size_t i, double inv_paths, float *out)
{
	float inv = f->count[i] ? 1.0f / (float)f->count[i] : 0.0f;
	for (int c = 0; c < 3; c++) {
		float v = f->sum[3 * i + c] * inv;
		if (f->splat)
			v += (float)((double)f->splat[3 * i + c] * inv_paths);
		out[c] = v;
	}
}

static double splat_scale(const struct film *f)
{
	return f->splat_paths ? 1.0 / ((double)f->splat_paths * FILM_SPLAT_ONE) : 0.0;
}

void film_resolve_tile(const struct film *f, float *tile, int x0, int y0, int x1, int y1)
{
	double inv_paths = splat_scale(f);
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++)
			resolve_pixel(f, (size_t)y * (size_t)f->width + (size_t)x, inv_paths,
				      tile + 3 * ((size_t)(y - y0) * (size_t)(x1 - x0) + (size_t)(x - x0)));
}

void film_resolve(const struct film *f, float *out)
{
	double inv_paths = splat_scale(f);
	size_t n = (size_t)f->width * (size_t)f->height;
	for (size_t i = 0; i < n; i++)
		resolve_pixel(f, i, inv_paths, out + 3 * i);
}

float film_stderr(const struct film *f, size_t i)
{
	uint32_t n = f->count[i];
	if (n < 2)
		return 0.0f;
	float mean = v3_lum(v3_make(f->sum[3 * i], f->sum[3 * i + 1], f->sum[3 * i + 2])) / (float)n;
	float var = (f->sum2[i] / (float)n - mean * mean) * (float)n / (float)(n - 1);
	return var > 0.0f ? sqrtf(var / (float)n) : 0.0f;
}
