/* srgb.c - the exact sRGB encoding tables (see srgb.h). */
#include "plat.h"
#include "srgb.h"
#include <math.h>

void plat_srgb_init(struct plat_srgb *s)
{
	s->t[0] = 0.0f;
	for (int k = 1; k < 256; k++) {
		uint32_t lo = 0, hi = 0x3F800000u; /* srgb8(bits lo) < k <= srgb8(bits hi) */
		while (hi - lo > 1) {
			uint32_t mid = lo + (hi - lo) / 2;
			float v;
			memcpy(&v, &mid, sizeof v);
			if (plat_srgb8(v) >= k)
				hi = mid;
			else
				lo = mid;
		}
		memcpy(&s->t[k], &hi, sizeof hi);
	}
	s->t[256] = INFINITY; /* no code above 255 */
	for (uint32_t i = 0; i < PLAT_SRGB_BUCKETS; i++) {
		uint32_t bits = i << 16;
		float v;
		memcpy(&v, &bits, sizeof v);
		s->bucket[i] = plat_srgb8(v);
	}
}
