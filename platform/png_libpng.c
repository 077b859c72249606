/* png_libpng.c - PNG writer through libpng (built with `make PNG=1`, which
 * finds libpng by pkg-config; the Makefile then leaves png_builtin.c out).
 *
 * Same image as the built-in writer: 8-bit sRGB RGB, sRGB chunk, pixels from
 * plat_srgb8 (through plat_srgb_enc), but compressed by zlib with libpng's
 * adaptive filters. Bytes go through plat_out_write, so the file is still
 * written atomically. libpng reports errors by longjmp; the one block (the
 * sRGB tables and a row) is allocated before setjmp and freed on both paths. */
#include "plat.h"
#include "srgb.h"
#include <png.h>
#include <stdlib.h>

struct sink {
	struct plat_out *o;
	int failed;
};

static void sink_write(png_structp png, png_bytep data, png_size_t n)
{
	struct sink *s = png_get_io_ptr(png);
	if (plat_out_write(s->o, data, n))
		s->failed = 1;
}

static void sink_flush(png_structp png)
{
	(void)png;
}

int plat_png_encode(struct plat_out *o, const float *rgb, int w, int h, const struct plat_tone *tone)
{
	if (w <= 0 || h <= 0)
		return -1;
	/* one block: the sRGB tables, then a row */
	struct plat_srgb *volatile srgb = malloc(sizeof(struct plat_srgb) + (size_t)3 * (size_t)w);
	if (!srgb)
		return -1;
	plat_srgb_init(srgb);
	unsigned char *row = (unsigned char *)(srgb + 1);
	struct sink s = { o, 0 };
	png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
	png_infop info = png ? png_create_info_struct(png) : NULL;
	if (!png || !info) {
		png_destroy_write_struct(&png, &info);
		free(srgb);
		return -1;
	}
	if (setjmp(png_jmpbuf(png))) {
		png_destroy_write_struct(&png, &info);
		free(srgb);
		return -1;
	}
	png_set_write_fn(png, &s, sink_write, sink_flush);
	png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
		     PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
	png_write_info(png, info);
	for (int y = 0; y < h && !s.failed; y++) {
		const float *src = rgb + (size_t)3 * (size_t)w * (size_t)y;
		for (size_t i = 0; i < (size_t)3 * (size_t)w; i++)
			row[i] = plat_srgb_enc(srgb, plat_tone_map(tone, src[i]));
		png_write_row(png, row);
	}
	if (!s.failed)
		png_write_end(png, info);
	png_destroy_write_struct(&png, &info);
	free(srgb);
	return s.failed ? -1 : 0;
}
