/* test_exr.c - the EXR writer's half conversion, against a decode of every
 * half written out from the IEEE 754 definition: each of the 65536 bit
 * patterns comes back from its own value; the midpoint between any two
 * neighbouring halves goes to the even one and the floats beside it to the
 * nearer; past the largest half (65504) rounding reaches Inf as IEEE says.
 * (The file layout is checked by tests/exr_decode.py and oiiotool in
 * tests/cli_exr.sh.) */
#include "t.h"
#include "../platform/plat.h"
#include <math.h>
#include <stdint.h>

/* value of a half from its fields: (-1)^s 2^(e-15) (1 + m/1024), subnormals
 * 2^-14 m/1024 */
static float half_value(uint16_t h)
{
	int s = h >> 15, e = (h >> 10) & 31, m = h & 1023;
	float v = e == 0 ? ldexpf((float)m, -24) : e == 31 ? (m ? NAN : INFINITY) : ldexpf((float)(1024 + m), e - 25);
	return s ? -v : v;
}

int main(void)
{
	int roundtrip_bad = 0, nan_bad = 0, tie_bad = 0, near_bad = 0;
	for (uint32_t h = 0; h < 65536; h++) {
		float v = half_value((uint16_t)h);
		uint16_t got = plat_half(v);
		if (isnan(v)) {
			nan_bad += (got & 0x7C00) != 0x7C00 || (got & 0x3FF) == 0;
			continue;
		}
		roundtrip_bad += got != h;
		/* h and h + 1 neighbour each other when both are finite and of one sign
		 * (the tie at 65520, between 65504 and Inf, is checked below) */
		uint16_t next = (uint16_t)(h + 1);
		if ((h & 0x7FFF) >= 0x7C00 || (next & 0x7FFF) >= 0x7C00 || (next >> 15) != (h >> 15))
			continue;
		float a = v, b = half_value(next), mid = 0.5f * (a + b);   /* exact: halves have 11 bits */
		uint16_t even = (h & 1) ? next : (uint16_t)h;
		tie_bad += plat_half(mid) != even;
		near_bad += plat_half(nextafterf(mid, a)) != h;
		near_bad += plat_half(nextafterf(mid, b)) != next;
	}
	T_CHECK(roundtrip_bad == 0, "%d of the finite halves do not come back from their value", roundtrip_bad);
	T_CHECK(nan_bad == 0, "%d NaNs do not stay NaN", nan_bad);
	T_CHECK(tie_bad == 0, "%d midpoints not rounded to the even half", tie_bad);
	T_CHECK(near_bad == 0, "%d floats beside a midpoint not rounded to the nearer half", near_bad);
	T_CHECK(plat_half(65504.0f) == 0x7BFF && plat_half(65519.0f) == 0x7BFF, "65504 and just below the tie stay the largest half");
	T_CHECK(plat_half(65520.0f) == 0x7C00 && plat_half(1e30f) == 0x7C00 && plat_half(-1e30f) == 0xFC00,
		"past 65504's rounding range: Inf of the sign");
	T_CHECK(plat_half(0x1p-25f) == 0 && plat_half(0x1.000002p-25f) == 1 && plat_half(-0.0f) == 0x8000,
		"below half the least subnormal: zero; just above: the least subnormal; -0 keeps its sign");
	return t_done();
}
