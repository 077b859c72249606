/* smp.h - samplers: stateless, deterministic sample values.
 *
 *   float u = smp_get(&smp, pixel, index, dim);   // in [0,1)
 *
 * pixel is the pixel's linear index, index the sample number within the
 * pixel, dim the dimension (0,1 pixel area; then lens, time if the scene uses
 * them; then the integrator's). The same (seed, pixel, index, dim) always
 * gives the same value, whatever the thread or pass order. */
#ifndef GLINT_SMP_H
#define GLINT_SMP_H

#include <stdint.h>

enum smp_kind {
	SMP_REGULAR,     /* regular grid over the first two dimensions */
	SMP_RANDOM,      /* uniform random (hashed) */
	SMP_JITTER,      /* stratified: jittered grid over the first two dimensions */
	SMP_HALTON,      /* low discrepancy */
	SMP_SOBOL,       /* Owen-scrambled Sobol */
	SMP_BLUE,        /* blue noise */
	SMP_COUNT
};

struct smp {
	int kind;        /* enum smp_kind */
	uint32_t seed;
	uint32_t spp;    /* samples per pixel (regular and jittered grids need it) */
	uint32_t width;  /* image width for the blue-noise dither (0: unknown; smp_set_width) */
};

void smp_init(struct smp *s, int kind, uint32_t seed, uint32_t spp);
/* Image width, so blue noise can lay its dither out in 2D (call after smp_init). */
void smp_set_width(struct smp *s, uint32_t width);
float smp_get(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim);
/* out[k] = smp_get(s, pixel, index, dim + k) for k < n, bit for bit; Sobol and
 * blue noise compute four dimensions at a time in vector lanes (smp.c). */
void smp_fill(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim, uint32_t n, float *out);
/* Name <-> kind for --sampler; -1 when unknown. */
int smp_kind_from_name(const char *name);
const char *smp_kind_name(int kind);

/* 32-bit integer hash (a PCG-style permutation), the randomness behind all kinds. */
static inline uint32_t smp_hash(uint32_t x)
{
	x ^= x >> 16; x *= 0x7feb352dU;
	x ^= x >> 15; x *= 0x846ca68bU;
	x ^= x >> 16;
	return x;
}

/* u32 -> [0,1): top 24 bits, so the result is < 1 in float. */
static inline float smp_to_float(uint32_t x) { return (float)(x >> 8) * (1.0f / 16777216.0f); }

#endif
