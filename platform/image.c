/* image.c - PPM (P6, 8-bit sRGB) and PFM (linear float) output, by extension. */
#define _POSIX_C_SOURCE 200809L
#include "plat.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *ext_of(const char *path)
{
	const char *dot = strrchr(path, '.');
	const char *slash = strrchr(path, '/');
	return (dot && (!slash || dot > slash)) ? dot + 1 : "";
}

static int ext_is(const char *path, const char *ext)
{
	const char *x = ext_of(path);
	size_t n = strlen(ext);
	if (strlen(x) != n)
		return 0;
	for (size_t i = 0; i < n; i++)
		if ((x[i] | 0x20) != ext[i])
			return 0;
	return 1;
}

int plat_image_format_ok(const char *path)
{
	return ext_is(path, "ppm") || ext_is(path, "pfm") || ext_is(path, "png");
}

int plat_image_is_pfm(const char *path)
{
	return ext_is(path, "pfm");
}

/* IEC 61966-2-1 sRGB transfer, clamped to [0,1], rounded to nearest. Shared
 * by every 8-bit sink (PPM, PNG, framebuffer) so they agree byte for byte. */
unsigned char plat_srgb8(float v)
{
	if (!(v > 0.0f))
		return 0;
	if (v >= 1.0f)
		return 255;
	float s = v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.0f / 2.4f) - 0.055f;
	return (unsigned char)(s * 255.0f + 0.5f);
}

struct img {
	const float *rgb;
	int w, h;
};

static int write_ppm(struct plat_out *o, void *ctx)
{
	const struct img *im = ctx;
	char head[64];
	int n = snprintf(head, sizeof head, "P6\n%d %d\n255\n", im->w, im->h);
	if (plat_out_write(o, head, (size_t)n))
		return -1;
	unsigned char row[3 * 1024];
	for (int y = 0; y < im->h; y++) {
		const float *src = im->rgb + (size_t)3 * im->w * y;
		for (int x0 = 0; x0 < im->w; x0 += 1024) {
			int cnt = im->w - x0 < 1024 ? im->w - x0 : 1024;
			for (int i = 0; i < 3 * cnt; i++)
				row[i] = plat_srgb8(src[3 * x0 + i]);
			if (plat_out_write(o, row, (size_t)(3 * cnt)))
				return -1;
		}
	}
	return 0;
}

static int host_little_endian(void)
{
	const uint16_t one = 1;
	return *(const unsigned char *)&one == 1;
}

static int write_pfm(struct plat_out *o, void *ctx)
{
	const struct img *im = ctx;
	char head[64];
	/* negative scale: little-endian floats */
	int n = snprintf(head, sizeof head, "PF\n%d %d\n%s\n", im->w, im->h,
			 host_little_endian() ? "-1.0" : "1.0");
	if (plat_out_write(o, head, (size_t)n))
		return -1;
	for (int y = im->h - 1; y >= 0; y--)
		if (plat_out_write(o, im->rgb + (size_t)3 * im->w * y, sizeof(float) * 3 * (size_t)im->w))
			return -1;
	return 0;
}

static int write_png(struct plat_out *o, void *ctx)
{
	const struct img *im = ctx;
	return plat_png_encode(o, im->rgb, im->w, im->h);
}

int plat_image_write(const char *path, const float *rgb, int w, int h, struct rt_err *e)
{
	struct img im = { rgb, w, h };
	if (ext_is(path, "ppm"))
		return plat_write_atomic(path, write_ppm, &im, e);
	if (ext_is(path, "pfm"))
		return plat_write_atomic(path, write_pfm, &im, e);
	if (ext_is(path, "png"))
		return plat_write_atomic(path, write_png, &im, e);
	return rt_fail(e, "%s: unknown image format '.%s' (use .ppm, .pfm or .png)", path, ext_of(path));
}

int plat_pfm_read(const char *path, float *rgb, int cap_pixels, int *w, int *h, struct rt_err *e)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return rt_fail(e, "%s: cannot open", path);
	char tag[3] = { 0 };
	float scale;
	int ww, hh;
	if (fscanf(f, "%2s %d %d %f", tag, &ww, &hh, &scale) != 4 || strcmp(tag, "PF") != 0 ||
	    fgetc(f) == EOF || ww <= 0 || hh <= 0) {
		fclose(f);
		return rt_fail(e, "%s:1: not a colour PFM", path);
	}
	if ((long)ww * hh > cap_pixels) {
		fclose(f);
		return rt_fail(e, "%s: %dx%d image larger than %d pixels", path, ww, hh, cap_pixels);
	}
	int swap = (scale < 0.0f) != host_little_endian();
	for (int y = hh - 1; y >= 0; y--) {
		float *row = rgb + (size_t)3 * ww * y;
		if (fread(row, sizeof(float), (size_t)3 * ww, f) != (size_t)3 * ww) {
			fclose(f);
			return rt_fail(e, "%s: truncated PFM", path);
		}
		if (swap)
			for (int i = 0; i < 3 * ww; i++) {
				unsigned char *b = (unsigned char *)&row[i], t;
				t = b[0]; b[0] = b[3]; b[3] = t;
				t = b[1]; b[1] = b[2]; b[2] = t;
			}
	}
	fclose(f);
	*w = ww;
	*h = hh;
	return 0;
}
