/* trnd.h - a test's own stream of random inputs: a PCG-style hash chain
 * seeded with TRND_SEED (define it before the include), uniform directions
 * and log-uniform magnitudes. The same seed gives the same inputs on every
 * target, so a failing case can be replayed. */
#ifndef GLINT_TESTS_TRND_H
#define GLINT_TESTS_TRND_H

#include <math.h>
#include <stdint.h>
#include "../src/vec.h"

static uint32_t rng = TRND_SEED;
static float rnd(void)   /* [0, 1) */
{
	rng = rng * 747796405u + 2891336453u;
	uint32_t x = ((rng >> ((rng >> 28) + 4)) ^ rng) * 277803737u;
	x = (x >> 22) ^ x;
	return (float)(x >> 8) * (1.0f / 16777216.0f);
}
static v3 rnd_dir(void)
{
	for (;;) {
		v3 v = v3_make(2 * rnd() - 1, 2 * rnd() - 1, 2 * rnd() - 1);
		float l = v3_dot(v, v);
		if (l > 1e-4f && l <= 1.0f)
			return v3_norm(v);
	}
}
static float rnd_log(float lo, float hi) { return powf(10.0f, lo + (hi - lo) * rnd()); }

#endif
