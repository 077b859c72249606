/* exr.c - OpenEXR output: one part, scanlines, channels B, G, R (the
 * format keeps them in name order), half or 32-bit float, uncompressed or
 * ZIP.
 *
 * The layout follows the OpenEXR file-layout document: the magic number
 * 20000630 and version 2 with no flags, the header's attributes (channels,
 * compression, dataWindow, displayWindow, lineOrder increasing y,
 * pixelAspectRatio, screenWindowCenter, screenWindowWidth), a table of each
 * block's file offset, then the blocks: y of the first line, the data's
 * size, the data. Everything little-endian. An uncompressed block is one
 * line; a ZIP block is 16 lines whose bytes are split into even and odd
 * halves, turned into differences from the byte before (plus 128) and
 * deflated as one zlib stream (deflate.h), or kept raw where that is not
 * smaller, as the format allows. The offsets come before the blocks, so each
 * ZIP block is compressed twice, once to count its bytes and once to write
 * them: the same input gives the same bytes, and nothing is buffered.
 *
 * Memory: on the stack, the deflate state (290 KiB) and the block sizes. */
#include "plat.h"
#include "deflate.h"
#include <string.h>

enum { EXR_ZIP_LINES = 16, EXR_MAX_H = 16384, EXR_PIECE = 4096 };

uint16_t plat_half(float f)
{
	uint32_t x;
	memcpy(&x, &f, sizeof x);
	uint16_t sign = (uint16_t)((x >> 16) & 0x8000u);
	uint32_t e = (x >> 23) & 0xFFu, m = x & 0x7FFFFFu;
	if (e == 0xFF)   /* Inf stays Inf; a NaN stays a (quiet) NaN */
		return (uint16_t)(sign | 0x7C00u | (m ? 0x200u | (m >> 13) : 0u));
	int he = (int)e - 127 + 15;
	if (he >= 31)
		return (uint16_t)(sign | 0x7C00u);   /* past 65504 (rounded): Inf, as IEEE rounding says */
	if (he <= 0) {   /* a half subnormal, or zero */
		if (he < -10)
			return sign;
		m |= 0x800000u;
		int shift = 14 - he;
		uint32_t hm = m >> shift, rem = m & ((1u << shift) - 1), half_ulp = 1u << (shift - 1);
		if (rem > half_ulp || (rem == half_ulp && (hm & 1u)))
			hm++;
		return (uint16_t)(sign | hm);
	}
	uint32_t h = (uint32_t)sign | (uint32_t)he << 10 | m >> 13, rem = m & 0x1FFFu;
	if (rem > 0x1000u || (rem == 0x1000u && (h & 1u)))
		h++;   /* a carry into the exponent is right, up to Inf */
	return (uint16_t)h;
}

struct exr {
	struct plat_out *o;
	const float *rgb;
	int w, h, bytes;   /* bytes per value: 2 or 4 */
	uint64_t count;    /* bytes a counting sink has seen */
};

static void le32(unsigned char *p, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		p[i] = (unsigned char)(v >> 8 * i);
}

/* The little-endian bytes of the value of channel c (0 B, 1 G, 2 R) at x, y. */
static void value_bytes(const struct exr *x, int px, int py, int c, unsigned char out[4])
{
	float v = x->rgb[((size_t)py * (size_t)x->w + (size_t)px) * 3 + (size_t)(2 - c)];
	if (x->bytes == 2) {
		uint16_t hv = plat_half(v);
		out[0] = (unsigned char)hv;
		out[1] = (unsigned char)(hv >> 8);
	} else {
		uint32_t u;
		memcpy(&u, &v, sizeof u);
		le32(out, u);
	}
}

/* A block's raw bytes: each line, each channel, each x. Returns 0 or -1. */
static int write_raw(const struct exr *x, int y0, int y1)
{
	unsigned char piece[EXR_PIECE];
	size_t n = 0;
	for (int y = y0; y < y1; y++)
		for (int c = 0; c < 3; c++)
			for (int px = 0; px < x->w; px++) {
				value_bytes(x, px, y, c, piece + n);
				n += (size_t)x->bytes;
				if (n + 4 > sizeof piece) {
					if (plat_out_write(x->o, piece, n))
						return -1;
					n = 0;
				}
			}
	return n ? plat_out_write(x->o, piece, n) : 0;
}

/* The ZIP block's stream before deflate: the raw bytes at even offsets, then
 * those at odd ones (each value starts at an even offset, so bytes 0 and 2
 * of each value, then 1 and 3), each as its difference from the byte before
 * plus 128 (OpenEXR's predictor). */
static void feed_zip(const struct exr *x, int y0, int y1, struct plat_deflate *d)
{
	unsigned char piece[EXR_PIECE];
	size_t n = 0;
	int prev = -1;
	for (int odd = 0; odd < 2; odd++)
		for (int y = y0; y < y1; y++)
			for (int c = 0; c < 3; c++)
				for (int px = 0; px < x->w; px++) {
					unsigned char b[4];
					value_bytes(x, px, y, c, b);
					for (int k = odd; k < x->bytes; k += 2) {
						int t = b[k];
						piece[n++] = prev < 0 ? (unsigned char)t : (unsigned char)(t - prev + 128);
						prev = t;
					}
					if (n + 4 > sizeof piece) {
						plat_deflate_feed(d, piece, n);
						n = 0;
					}
				}
	if (n)
		plat_deflate_feed(d, piece, n);
}

static int count_sink(void *ctx, const unsigned char *bytes, size_t n)
{
	(void)bytes;
	((struct exr *)ctx)->count += n;
	return 0;
}

static int out_sink(void *ctx, const unsigned char *bytes, size_t n)
{
	return plat_out_write(((struct exr *)ctx)->o, bytes, n);
}

/* The header's bytes, counted as they go out (the offsets follow them). */
struct head {
	struct plat_out *o;
	uint64_t n;
};

static int put(struct head *hd, const void *v, size_t n)
{
	hd->n += n;
	return plat_out_write(hd->o, v, n);
}

/* One attribute: name, type, size, value. */
static int attr(struct head *hd, const char *name, const char *type, const void *v, uint32_t n)
{
	unsigned char size[4];
	le32(size, n);
	if (put(hd, name, strlen(name) + 1) || put(hd, type, strlen(type) + 1) || put(hd, size, 4) ||
	    put(hd, v, n))
		return -1;
	return 0;
}

int plat_exr_encode(struct plat_out *o, const float *rgb, int w, int h, int half, int zip)
{
	if (w <= 0 || h <= 0 || h > EXR_MAX_H)
		return -1;
	struct exr x = { o, rgb, w, h, half ? 2 : 4, 0 };
	int lines = zip ? EXR_ZIP_LINES : 1, nblocks = (h + lines - 1) / lines;
	uint64_t raw_size = (uint64_t)lines * 3 * (uint64_t)w * (uint64_t)x.bytes;
	if (raw_size > 0x7FFFFFFFu)
		return -1;
	static const unsigned char magic[8] = { 0x76, 0x2F, 0x31, 0x01, 2, 0, 0, 0 };
	unsigned char ch[3 * 18 + 1], box[16], one[4], centre[8] = { 0 };
	for (int c = 0; c < 3; c++) {
		unsigned char *p = ch + 18 * c;
		p[0] = (unsigned char)"BGR"[c];
		p[1] = 0;
		le32(p + 2, half ? 1u : 2u);   /* pixel type: HALF 1, FLOAT 2 */
		memset(p + 6, 0, 4);           /* pLinear, reserved */
		le32(p + 10, 1);               /* x sampling */
		le32(p + 14, 1);               /* y sampling */
	}
	ch[54] = 0;
	le32(box, 0);
	le32(box + 4, 0);
	le32(box + 8, (uint32_t)(w - 1));
	le32(box + 12, (uint32_t)(h - 1));
	float f1 = 1.0f;
	uint32_t f1_bits;
	memcpy(&f1_bits, &f1, sizeof f1_bits);
	le32(one, f1_bits);
	const unsigned char comp = zip ? 3 : 0, order = 0;   /* ZIP_COMPRESSION; INCREASING_Y */
	const unsigned char end = 0;
	struct head hd = { o, 0 };
	if (put(&hd, magic, 8) || attr(&hd, "channels", "chlist", ch, sizeof ch) ||
	    attr(&hd, "compression", "compression", &comp, 1) || attr(&hd, "dataWindow", "box2i", box, 16) ||
	    attr(&hd, "displayWindow", "box2i", box, 16) || attr(&hd, "lineOrder", "lineOrder", &order, 1) ||
	    attr(&hd, "pixelAspectRatio", "float", one, 4) ||
	    attr(&hd, "screenWindowCenter", "v2f", centre, 8) ||
	    attr(&hd, "screenWindowWidth", "float", one, 4) || put(&hd, &end, 1))
		return -1;

	/* every block's data size, then the offsets */
	uint32_t size[EXR_MAX_H];
	struct plat_deflate d;
	for (int b = 0; b < nblocks; b++) {
		int y0 = b * lines, y1 = y0 + lines < h ? y0 + lines : h;
		uint64_t raw = (uint64_t)(y1 - y0) * 3 * (uint64_t)w * (uint64_t)x.bytes;
		if (zip) {
			x.count = 0;
			plat_deflate_begin(&d, count_sink, &x);
			feed_zip(&x, y0, y1, &d);
			plat_deflate_end(&d);
			size[b] = (uint32_t)(x.count < raw ? x.count : raw);
		} else {
			size[b] = (uint32_t)raw;
		}
	}
	uint64_t at = hd.n + 8 * (uint64_t)nblocks;
	for (int b = 0; b < nblocks; b++) {
		unsigned char off[8];
		le32(off, (uint32_t)at);
		le32(off + 4, (uint32_t)(at >> 32));
		if (plat_out_write(o, off, 8))
			return -1;
		at += 8 + size[b];
	}
	for (int b = 0; b < nblocks; b++) {
		int y0 = b * lines, y1 = y0 + lines < h ? y0 + lines : h;
		uint64_t raw = (uint64_t)(y1 - y0) * 3 * (uint64_t)w * (uint64_t)x.bytes;
		unsigned char head[8];
		le32(head, (uint32_t)y0);
		le32(head + 4, size[b]);
		if (plat_out_write(o, head, 8))
			return -1;
		if (zip && size[b] < raw) {
			plat_deflate_begin(&d, out_sink, &x);
			feed_zip(&x, y0, y1, &d);
			if (plat_deflate_end(&d))
				return -1;
		} else if (write_raw(&x, y0, y1)) {
			return -1;
		}
	}
	return 0;
}
