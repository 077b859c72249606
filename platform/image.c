/* image.c - image output by extension: PPM (P6, 8-bit sRGB), PFM (linear
 * float), PNG (png_builtin.c or png_libpng.c), OpenEXR (exr.c). */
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

/* x is name, in any case (name is lower case). */
static int name_is(const char *x, const char *name)
{
	size_t n = strlen(name);
	if (strlen(x) != n)
		return 0;
	for (size_t i = 0; i < n; i++)
		if ((x[i] | 0x20) != name[i])
			return 0;
	return 1;
}

int plat_image_format_name_ok(const char *x)
{
	return name_is(x, "ppm") || name_is(x, "pfm") || name_is(x, "png") || name_is(x, "exr");
}

int plat_image_format_ok(const char *path)
{
	return plat_image_format_name_ok(ext_of(path));
}

float plat_tone_map(const struct plat_tone *t, float v)
{
	v *= t->scale;
	if (!(v > 0.0f))
		return 0.0f;   /* negatives and NaN: black, as the sRGB encode makes them */
	switch (t->curve) {
	case PLAT_TONE_REINHARD:
		return v >= 1e30f ? 1.0f : v / (1.0f + v);   /* Inf / Inf would be NaN */
	case PLAT_TONE_ACES:
		return v >= 1e6f ? 1.0f : v * (2.51f * v + 0.03f) / (v * (2.43f * v + 0.59f) + 0.14f);
	default:
		return v;
	}
}

int plat_tone_from_name(const char *name)
{
	static const char *const names[] = { "clip", "reinhard", "aces" };
	for (int k = 0; k < 3; k++)
		if (strcmp(name, names[k]) == 0)
			return k;
	return -1;
}

int plat_image_is_pfm(const char *path)
{
	return name_is(ext_of(path), "pfm");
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
	const struct plat_image_opts *opts;
};

static int write_ppm(struct plat_out *o, void *ctx)
{
	const struct img *im = ctx;
	char head[64];
	int n = snprintf(head, sizeof head, "P6\n%d %d\n255\n", im->w, im->h);
	if (plat_out_write(o, head, (size_t)n))
		return -1;
	unsigned char row[3 * 1024];
	const struct plat_tone *t = &im->opts->tone;
	for (int y = 0; y < im->h; y++) {
		const float *src = im->rgb + (size_t)3 * im->w * y;
		for (int x0 = 0; x0 < im->w; x0 += 1024) {
			int cnt = im->w - x0 < 1024 ? im->w - x0 : 1024;
			for (int i = 0; i < 3 * cnt; i++)
				row[i] = plat_srgb8(plat_tone_map(t, src[3 * x0 + i]));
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
	return plat_png_encode(o, im->rgb, im->w, im->h, &im->opts->tone);
}

static int write_exr(struct plat_out *o, void *ctx)
{
	const struct img *im = ctx;
	return plat_exr_encode(o, im->rgb, im->w, im->h, im->opts->exr_half, im->opts->exr_zip);
}

int plat_image_write(const char *path, const float *rgb, int w, int h, struct rt_err *e)
{
	static const struct plat_image_opts defaults = PLAT_IMAGE_OPTS_DEFAULT;
	return plat_image_write_opts(path, rgb, w, h, &defaults, e);
}

int plat_image_write_opts(const char *path, const float *rgb, int w, int h,
			  const struct plat_image_opts *opts, struct rt_err *e)
{
	struct img im = { rgb, w, h, opts };
	const char *x = opts->format ? opts->format : ext_of(path);
	if (name_is(x, "ppm"))
		return plat_write_atomic(path, write_ppm, &im, e);
	if (name_is(x, "pfm"))
		return plat_write_atomic(path, write_pfm, &im, e);
	if (name_is(x, "png"))
		return plat_write_atomic(path, write_png, &im, e);
	if (name_is(x, "exr"))
		return plat_write_atomic(path, write_exr, &im, e);
	return rt_fail(e, "%s: unknown image format '.%s' (use .ppm, .pfm, .png or .exr)", path, x);
}

/* --- the one PFM reader (merge's parts and diff's images) --- */

#define PFM_HEAD_MAX 128   /* "PF\n65536 65536\n-1.0\n" is 21 bytes */

static int pfm_space(char c)
{
	return c == ' ' || c == '\n' || c == '\r' || c == '\t';
}

long plat_parse_uint(const char **p)
{
	const char *s = *p;
	long v = 0;
	if (*s < '0' || *s > '9')
		return -1;
	while (*s >= '0' && *s <= '9') {
		v = v * 10 + (*s++ - '0');
		if (v > PLAT_UINT_MAX)
			return -2;
	}
	*p = s;
	return v;
}

/* Decimal side length at *p (advanced), 1..PLAT_PFM_SIDE_MAX; -1 otherwise
 * (-2 when it has digits but is too large). */
static long pfm_side(const char **p)
{
	long v = plat_parse_uint(p);
	return v < 0 ? v : v < 1 ? -1 : v > PLAT_PFM_SIDE_MAX ? -2 : v;
}

/* The scale: [+-] digits [. digits] [(e|E) [+-] digits]. Only its sign is
 * used (negative: little-endian); 1 when the mantissa is zero (a zero scale
 * names no byte order), -1 when it is not a number, 0 ok. */
static int pfm_scale(const char **p, int *neg)
{
	const char *s = *p;
	*neg = *s == '-';
	if (*s == '-' || *s == '+')
		s++;
	int digits = 0, nonzero = 0, dot = 0;
	for (; (*s >= '0' && *s <= '9') || (*s == '.' && !dot); s++) {
		dot |= *s == '.';
		digits += *s != '.';
		nonzero |= *s >= '1' && *s <= '9';
	}
	if (!digits)
		return -1;
	if (*s == 'e' || *s == 'E') {
		s++;
		if (*s == '-' || *s == '+')
			s++;
		if (*s < '0' || *s > '9')
			return -1;
		while (*s >= '0' && *s <= '9')
			s++;
	}
	*p = s;
	return nonzero ? 0 : 1;
}

int plat_pfm_head(struct plat_rfile *f, struct plat_pfm *pfm, struct rt_err *e)
{
	char buf[PFM_HEAD_MAX + 1];
	size_t n = f->size < PFM_HEAD_MAX ? (size_t)f->size : PFM_HEAD_MAX;
	if (plat_rfile_read(f, 0, buf, n, e))
		return -1;
	buf[n] = '\0';   /* a NUL inside stops the parse like any other bad byte */
	const char *p = buf;
	long w = -1, h = -1;
	int neg = 0, sc = -1;
	if (p[0] == 'P' && p[1] == 'F' && pfm_space(p[2])) {
		p += 2;
		while (pfm_space(*p))
			p++;
		w = pfm_side(&p);
		if (w > 0 && pfm_space(*p)) {
			while (pfm_space(*p))
				p++;
			h = pfm_side(&p);
			if (h > 0 && pfm_space(*p)) {
				while (pfm_space(*p))
					p++;
				sc = pfm_scale(&p, &neg);
			}
		}
	}
	if (w == -2 || h == -2)
		return rt_fail(e, "%s: PFM larger than %d pixels a side", f->path, PLAT_PFM_SIDE_MAX);
	if (sc == 1)
		return rt_fail(e, "%s: PFM scale is 0, which names no byte order (-1: little-endian, 1: big-endian)",
			       f->path);
	if (sc != 0 || !pfm_space(*p))
		return rt_fail(e, "%s: not a colour PFM (want PF, width, height, scale)", f->path);
	pfm->w = (int)w;
	pfm->h = (int)h;
	pfm->swap = neg != host_little_endian();
	pfm->data = (uint64_t)(p - buf) + 1;
	pfm->end = pfm->data + 12u * (uint64_t)w * (uint64_t)h;
	if (f->size < pfm->end)
		return rt_fail(e, "%s: truncated: %ldx%ld pixels need %llu bytes, file has %llu", f->path, w, h,
			       (unsigned long long)pfm->end, (unsigned long long)f->size);
	return 0;
}

int plat_pfm_row(struct plat_rfile *f, const struct plat_pfm *pfm, int i, float *dst, struct rt_err *e)
{
	size_t row = (size_t)12 * (size_t)pfm->w;
	if (plat_rfile_read(f, pfm->data + (uint64_t)row * (uint64_t)i, dst, row, e))
		return -1;
	if (pfm->swap)
		for (size_t k = 0; k < (size_t)3 * (size_t)pfm->w; k++) {
			unsigned char b[4], t;
			memcpy(b, &dst[k], 4);
			t = b[0], b[0] = b[3], b[3] = t;
			t = b[1], b[1] = b[2], b[2] = t;
			memcpy(&dst[k], b, 4);
		}
	return 0;
}

int plat_pfm_read(const char *path, float *rgb, size_t cap_pixels, int *w, int *h, struct rt_err *e)
{
	struct plat_rfile f;
	struct plat_pfm pfm;
	if (plat_rfile_open(&f, path, e))
		return -1;
	int rc = plat_pfm_head(&f, &pfm, e);
	if (rc == 0 && (uint64_t)pfm.w * (uint64_t)pfm.h > cap_pixels)
		rc = rt_fail(e, "%s: %dx%d image larger than %zu pixels", path, pfm.w, pfm.h, cap_pixels);
	/* PFM rows run bottom to top */
	for (int i = 0; rc == 0 && i < pfm.h; i++)
		rc = plat_pfm_row(&f, &pfm, i, rgb + (size_t)3 * (size_t)pfm.w * (size_t)(pfm.h - 1 - i), e);
	plat_rfile_close(&f);
	if (rc)
		return -1;
	*w = pfm.w;
	*h = pfm.h;
	return 0;
}
