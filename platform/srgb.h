/* srgb.h - plat_srgb8 without a powf per sample, byte for byte the same.
 *
 *   struct plat_srgb *s = ...;  plat_srgb_init(s);   // ~24k plat_srgb8 calls, once
 *   unsigned char b = plat_srgb_enc(s, v);           // == plat_srgb8(v), always
 *
 * plat_srgb8 (image.c) is monotonic in v, so plat_srgb8(v) = k exactly when
 * t[k] <= v < t[k+1], t[k] being the smallest float it maps to k or more.
 * init finds each t[k] by bisection over float bit patterns (positive floats
 * order like their bits) with plat_srgb8 itself, so nothing is approximated.
 * A bucket table indexed by the top 16 bits of the float (8 exponent and 7
 * mantissa bits: 1/128 of an octave, over which the curve moves by about one
 * code at most) gives a starting k, and a compare or two finish. 17 KB; used
 * by the framebuffer sink and the PNG writers. */
#ifndef GLINT_SRGB_H
#define GLINT_SRGB_H

#include <stdint.h>
#include <string.h>

#define PLAT_SRGB_BUCKETS (0x3F800000u >> 16) /* buckets of the floats in [0, 1) */

struct plat_srgb {
	float t[257];                          /* t[k]: first float encoded as >= k; t[256] = inf */
	unsigned char bucket[PLAT_SRGB_BUCKETS]; /* plat_srgb8 of each bucket's first float */
};

void plat_srgb_init(struct plat_srgb *s);

static inline unsigned char plat_srgb_enc(const struct plat_srgb *s, float v)
{
	if (!(v > 0.0f))
		return 0; /* also NaN, as plat_srgb8 */
	if (v >= 1.0f)
		return 255;
	uint32_t bits;
	memcpy(&bits, &v, sizeof bits);
	unsigned k = s->bucket[bits >> 16];
	while (v >= s->t[k + 1])
		k++;
	return (unsigned char)k;
}

#endif
