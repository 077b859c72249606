/* metric.c - image error against a reference. */
#include "err.h"
#include "metric.h"
#include "arena.h"
#include "../platform/plat.h"
#include <math.h>
#include <string.h>

void metric_compare(const float *img, const float *ref, int w, int h, struct metric *m)
{
	size_t n = (size_t)w * (size_t)h * 3, finite = 0;
	double se = 0.0, rel = 0.0, sum = 0.0, sum_ref = 0.0;
	memset(m, 0, sizeof *m);
	for (size_t i = 0; i < n; i++) {
		double x = img[i], r = ref[i];
		sum_ref += r;
		if (!isfinite(x)) {
			m->nonfinite++;
			continue;
		}
		double d = x - r;
		se += d * d;
		rel += d * d / (r * r + 1e-2);
		sum += x;
		finite++;
	}
	m->rmse = finite ? sqrt(se / (double)finite) : INFINITY;
	m->relmse = finite ? rel / (double)finite : INFINITY;
	m->mean = finite ? sum / (double)finite : NAN;
	m->mean_ref = n ? sum_ref / (double)n : 0.0;
}

double metric_patch_mean(const float *img, int w, int x0, int y0, int x1, int y1, int c)
{
	double s = 0.0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++)
			s += img[3 * ((size_t)y * (size_t)w + (size_t)x) + (size_t)c];
	return s / ((double)(x1 - x0) * (double)(y1 - y0));
}

/* Reads a PFM into the arena: header first for the size. */
static int load(const char *path, struct arena *a, float **px, int *w, int *h, struct rt_err *e)
{
	size_t size;
	if (plat_file_size(path, &size, e))
		return -1;
	size_t cap = size / 12 + 1;
	*px = arena_alloc(a, (size_t)cap * 12, 16);
	if (!*px)
		return rt_fail_rt(e, "%s: does not fit the memory block", path);
	return plat_pfm_read(path, *px, cap, w, h, e);
}

int metric_main(int argc, char **argv, struct rt_err *e)
{
	if (argc != 3)
		return rt_fail(e, "usage: glint diff IMAGE.pfm REFERENCE.pfm");
	size_t s1, s2;
	if (plat_file_size(argv[1], &s1, e) || plat_file_size(argv[2], &s2, e))
		return -1;
	size_t need = s1 + s2 + 64;
	void *block = plat_mem_alloc(need);
	if (!block)
		return rt_fail_rt(e, "glint diff: cannot allocate %zu bytes", need);
	struct arena a;
	arena_init(&a, block, need);
	float *img, *ref;
	int w1, h1, w2, h2, rc = -1;
	if (load(argv[1], &a, &img, &w1, &h1, e) || load(argv[2], &a, &ref, &w2, &h2, e))
		goto out;
	if (w1 != w2 || h1 != h2) {
		rt_fail(e, "%s: %dx%d image, but %s is %dx%d", argv[1], w1, h1, argv[2], w2, h2);
		goto out;
	}
	struct metric m;
	metric_compare(img, ref, w1, h1, &m);
	plat_printf("DIFF rmse=%.6g relmse=%.6g mean=%.6g mean_ref=%.6g nonfinite=%zu\n", m.rmse, m.relmse,
		    m.mean, m.mean_ref, m.nonfinite);
	rc = 0;
out:
	plat_mem_free(block);
	return rc;
}
