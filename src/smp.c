/* smp.c - sampler kinds. */
#include "smp.h"
#include <math.h>
#include <string.h>

static const char *const names[SMP_COUNT] = { "regular", "random", "jitter", "halton", "sobol", "blue" };

void smp_init(struct smp *s, int kind, uint32_t seed, uint32_t spp)
{
	s->kind = kind;
	s->seed = seed;
	s->spp = spp ? spp : 1;
}

int smp_kind_from_name(const char *name)
{
	for (int k = 0; k < SMP_COUNT; k++)
		if (strcmp(name, names[k]) == 0)
			return k;
	return -1;
}

const char *smp_kind_name(int kind)
{
	return kind >= 0 && kind < SMP_COUNT ? names[kind] : "?";
}

static uint32_t rnd(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim)
{
	return smp_hash(smp_hash(smp_hash(s->seed ^ 0x9e3779b9U) ^ pixel) ^ (index * 0x85ebca6bU) ^
			smp_hash(dim + 0x68e31da4U));
}

/* Regular grid: an n x m grid with n*m = spp as square as possible. */
static void grid_dims(uint32_t spp, uint32_t *nx, uint32_t *ny)
{
	uint32_t n = (uint32_t)sqrtf((float)spp);
	while (n > 1 && spp % n)
		n--;
	*ny = n;
	*nx = spp / n;
}

float smp_get(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim)
{
	uint32_t nx, ny;
	switch (s->kind) {
	case SMP_REGULAR:
	case SMP_JITTER:
		if (dim < 2) {
			grid_dims(s->spp, &nx, &ny);
			uint32_t i = index % s->spp;
			uint32_t cell = dim == 0 ? i % nx : i / nx;
			uint32_t n = dim == 0 ? nx : ny;
			float off = s->kind == SMP_REGULAR ? 0.5f : smp_to_float(rnd(s, pixel, index, dim));
			float u = ((float)cell + off) / (float)n;
			return u < 1.0f ? u : 0x1.fffffep-1f;
		}
		return smp_to_float(rnd(s, pixel, index, dim));
	default:
		return smp_to_float(rnd(s, pixel, index, dim));
	}
}
