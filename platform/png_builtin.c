/* png_builtin.c - PNG writer with no dependency (the default; PNG=1 swaps in
 * png_libpng.c instead, chosen by the Makefile).
 *
 * The file is PNG 1.2 / ISO 15948: signature, IHDR (8-bit RGB, no
 * interlace), sRGB (the pixels are IEC 61966-2-1 encoded, perceptual
 * intent), IDAT chunks, IEND. Samples are encoded by plat_srgb_enc (the
 * PPM's bytes exactly).
 *
 * Each scanline takes the filter (None, Sub, Up, Average, Paeth) whose bytes,
 * read as signed, have the least sum of magnitudes: the heuristic of the PNG
 * specification's section 12.8, which libpng uses by default for truecolour.
 * The filtered stream is one zlib stream (deflate.h), whose bytes go out as
 * IDAT chunks of up to PLAT_DEFLATE_OUT bytes.
 *
 * Memory: on the stack, about 400 KiB: the deflate state (290 KiB) and two
 * rows of the widest image (96 KiB); the encoder runs once, on the main
 * thread, after the render. */
#include "plat.h"
#include "srgb.h"
#include "deflate.h"
#include <string.h>

enum { PNG_MAX_W = 16384 };   /* the CLI's largest width */

static void put32(unsigned char *p, uint32_t v)
{
	p[0] = (unsigned char)(v >> 24);
	p[1] = (unsigned char)(v >> 16);
	p[2] = (unsigned char)(v >> 8);
	p[3] = (unsigned char)v;
}

/* A chunk: length, type, data, CRC over type and data. */
static int chunk(struct plat_out *o, const char type[4], const unsigned char *data, size_t n)
{
	unsigned char head[8], tail[4];
	put32(head, (uint32_t)n);
	memcpy(head + 4, type, 4);
	uint32_t crc = plat_crc32(0, head + 4, 4);
	crc = plat_crc32(crc, data, n);
	put32(tail, crc);
	if (plat_out_write(o, head, 8) || (n && plat_out_write(o, data, n)) || plat_out_write(o, tail, 4))
		return -1;
	return 0;
}

/* The deflate stream's pieces, one IDAT chunk each. */
static int idat_sink(void *ctx, const unsigned char *bytes, size_t n)
{
	return chunk(ctx, "IDAT", bytes, n);
}

/* ---- scanline filters ---- */

static int paeth(int a, int b, int c)
{
	int p = a + b - c, pa = p > a ? p - a : a - p, pb = p > b ? p - b : b - p, pc = p > c ? p - c : c - p;
	return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

static unsigned char filt(int type, const unsigned char *cur, const unsigned char *up, long i)
{
	int a = i >= 3 ? cur[i - 3] : 0, b = up[i], c = i >= 3 ? up[i - 3] : 0, x = cur[i];
	switch (type) {
	case 1: return (unsigned char)(x - a);
	case 2: return (unsigned char)(x - b);
	case 3: return (unsigned char)(x - ((a + b) >> 1));
	case 4: return (unsigned char)(x - paeth(a, b, c));
	default: return (unsigned char)x;
	}
}

/* The filter whose output has the least sum of |signed byte|. */
static int pick_filter(const unsigned char *cur, const unsigned char *up, long n)
{
	int best = 0;
	uint64_t best_sum = UINT64_MAX;
	for (int t = 0; t < 5; t++) {
		uint64_t sum = 0;
		for (long i = 0; i < n && sum < best_sum; i++) {
			unsigned v = filt(t, cur, up, i);
			sum += v < 128 ? v : 256 - v;   /* |v| read as a signed byte */
		}
		if (sum < best_sum)
			best_sum = sum, best = t;
	}
	return best;
}

int plat_png_encode(struct plat_out *o, const float *rgb, int w, int h, const struct plat_tone *tone)
{
	static const unsigned char sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n' };
	if (w <= 0 || h <= 0 || w > PNG_MAX_W || plat_out_write(o, sig, 8))
		return -1;
	unsigned char ihdr[13];
	put32(ihdr, (uint32_t)w);
	put32(ihdr + 4, (uint32_t)h);
	ihdr[8] = 8;  /* bit depth */
	ihdr[9] = 2;  /* colour type: truecolour RGB */
	ihdr[10] = 0; /* deflate */
	ihdr[11] = 0; /* adaptive filtering, a filter type per row */
	ihdr[12] = 0; /* no interlace */
	const unsigned char intent[1] = { 0 }; /* sRGB rendering intent: perceptual */
	if (chunk(o, "IHDR", ihdr, sizeof ihdr) || chunk(o, "sRGB", intent, 1))
		return -1;

	struct plat_deflate d;
	plat_deflate_begin(&d, idat_sink, o);

	struct plat_srgb srgb; /* 17 KB: plat_srgb8's bytes without a powf each */
	plat_srgb_init(&srgb);
	unsigned char rows[2][3 * PNG_MAX_W], part[4096];
	long n = 3L * w;
	memset(rows[1], 0, (size_t)n);   /* the row above the first is zeros */
	for (int y = 0; y < h && !d.err; y++) {
		unsigned char *cur = rows[y & 1], *up = rows[(y & 1) ^ 1];
		const float *src = rgb + (size_t)n * (size_t)y;
		for (long i = 0; i < n; i++)
			cur[i] = plat_srgb_enc(&srgb, plat_tone_map(tone, src[i]));
		int t = pick_filter(cur, up, n);
		part[0] = (unsigned char)t;
		long k = 1;
		for (long i = 0; i < n; i++) {
			part[k++] = filt(t, cur, up, i);
			if (k == (long)sizeof part || i == n - 1) {
				plat_deflate_feed(&d, part, (size_t)k);
				k = 0;
			}
		}
	}
	if (plat_deflate_end(&d))
		return -1;
	return chunk(o, "IEND", NULL, 0);
}
