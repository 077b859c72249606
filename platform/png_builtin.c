/* png_builtin.c - PNG writer with no dependency (the default; PNG=1 swaps in
 * png_libpng.c instead, chosen by the Makefile).
 *
 * The file is PNG 1.2 / ISO 15948: signature, IHDR (8-bit RGB, no
 * interlace), sRGB (the pixels are IEC 61966-2-1 encoded, perceptual
 * intent), IDAT chunks, IEND. The image data is one zlib stream (RFC 1950)
 * whose deflate blocks (RFC 1951) are all "stored": no compression, which
 * keeps the writer tiny, exact and fast; every decoder reads it. Each IDAT
 * chunk carries one stored block of up to PNG_BLOCK bytes of filtered
 * scanlines (filter type 0, None), the zlib header riding in the first chunk
 * and the Adler-32 in the last. Samples are encoded by plat_srgb_enc (the
 * PPM's bytes exactly). Memory: fixed buffers on the stack (about 50 KB). */
#include "plat.h"
#include "srgb.h"
#include <string.h>

#define PNG_BLOCK 32768 /* raw bytes per stored block (the format allows 65535) */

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

/* Scanline producer: the filtered byte stream, one row after another. */
struct scan {
	const struct plat_srgb *srgb;
	const float *rgb;
	int w, h;
	int y;        /* current row */
	long col;     /* next byte in the row: 0 is the filter byte, then 3*w samples */
};

static size_t scan_fill(struct scan *s, unsigned char *dst, size_t cap)
{
	size_t n = 0;
	long row_bytes = 1 + 3L * s->w;
	while (n < cap && s->y < s->h) {
		if (s->col == 0) {
			dst[n++] = 0; /* filter: None */
			s->col = 1;
			continue;
		}
		const float *src = s->rgb + (size_t)3 * s->w * s->y + (size_t)(s->col - 1);
		long left = row_bytes - s->col;
		size_t k = cap - n < (size_t)left ? cap - n : (size_t)left;
		for (size_t i = 0; i < k; i++)
			dst[n + i] = plat_srgb_enc(s->srgb, src[i]);
		n += k;
		s->col += (long)k;
		if (s->col == row_bytes) {
			s->col = 0;
			s->y++;
		}
	}
	return n;
}

int plat_png_encode(struct plat_out *o, const float *rgb, int w, int h)
{
	static const unsigned char sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n' };
	if (w <= 0 || h <= 0 || plat_out_write(o, sig, 8))
		return -1;
	unsigned char ihdr[13];
	put32(ihdr, (uint32_t)w);
	put32(ihdr + 4, (uint32_t)h);
	ihdr[8] = 8;  /* bit depth */
	ihdr[9] = 2;  /* colour type: truecolour RGB */
	ihdr[10] = 0; /* deflate */
	ihdr[11] = 0; /* adaptive filtering (we use None) */
	ihdr[12] = 0; /* no interlace */
	const unsigned char intent[1] = { 0 }; /* sRGB rendering intent: perceptual */
	if (chunk(o, "IHDR", ihdr, sizeof ihdr) || chunk(o, "sRGB", intent, 1))
		return -1;

	/* 2 (zlib header) + 5 (stored block header) + data + 4 (Adler-32) */
	unsigned char buf[2 + 5 + PNG_BLOCK + 4];
	uint64_t total = (uint64_t)h * (1 + 3 * (uint64_t)w), done = 0;
	uint32_t adler = 1;
	struct plat_srgb srgb; /* 17 KB: plat_srgb8's bytes without a powf each */
	plat_srgb_init(&srgb);
	struct scan s = { &srgb, rgb, w, h, 0, 0 };
	int first = 1;
	while (done < total) {
		size_t at = 0;
		if (first) {
			/* CMF 0x78: deflate, 32 KB window; FLG 0x01: level 0, no
			 * dictionary, (CMF*256+FLG) % 31 == 0. */
			buf[at++] = 0x78;
			buf[at++] = 0x01;
			first = 0;
		}
		uint64_t left = total - done;
		size_t len = left < PNG_BLOCK ? (size_t)left : PNG_BLOCK;
		int last = (uint64_t)len == left;
		buf[at++] = (unsigned char)(last ? 1 : 0); /* BFINAL, BTYPE=00 stored */
		buf[at++] = (unsigned char)(len & 0xFF);   /* LEN, little-endian */
		buf[at++] = (unsigned char)(len >> 8);
		buf[at++] = (unsigned char)(~len & 0xFF);  /* NLEN = ~LEN */
		buf[at++] = (unsigned char)((~len >> 8) & 0xFF);
		size_t got = scan_fill(&s, buf + at, len);
		if (got != len)
			return -1;
		adler = plat_adler32(adler, buf + at, len);
		at += len;
		done += len;
		if (last) {
			put32(buf + at, adler);
			at += 4;
		}
		if (chunk(o, "IDAT", buf, at))
			return -1;
	}
	return chunk(o, "IEND", NULL, 0);
}
