/* test_fb.c - the framebuffer sink's packing, placement and file target.
 *
 * Every channel layout (RGB565, BGR565, RGB555, 24-bit BGR and RGB byte
 * orders, XRGB8888, XBGR8888) against a reference quantizer written here in
 * floating point; an image centred on a padded-stride screen (padding bytes
 * untouched, border black); tiles in any order equal one whole show; a
 * scale-down compared with nearest sampling computed here in doubles; the
 * geometry parser's accepted and rejected strings; the plain-file target
 * (mmap and pwrite paths give the same bytes; a bad geometry creates
 * nothing); clear errors for a missing device and a non-device. */
#define _POSIX_C_SOURCE 200809L
#include "t.h"
#include "../platform/plat.h"
#include "../platform/fb.h"
#include <stdint.h>
#include <unistd.h>

static struct plat_fb_format fmt(int w, int h, int bpp, int stride, int ro, int rl, int go, int gl, int bo,
				 int bl)
{
	struct plat_fb_format f = { w, h, bpp, stride, ro, rl, go, gl, bo, bl };
	return f;
}

static uint32_t ref_pack(const struct plat_fb_format *f, unsigned r, unsigned g, unsigned b)
{
	double c[3] = { r, g, b };
	int off[3] = { f->r_off, f->g_off, f->b_off }, len[3] = { f->r_len, f->g_len, f->b_len };
	uint32_t v = 0;
	for (int i = 0; i < 3; i++) {
		double maxv = (double)((1 << len[i]) - 1);
		v |= (uint32_t)floor(c[i] / 255.0 * maxv + 0.5) << off[i];
	}
	return v;
}

static uint32_t read_px(const unsigned char *p, int bytes)
{
	uint32_t v = 0;
	for (int k = 0; k < bytes; k++)
		v |= (uint32_t)p[k] << (8 * k);
	return v;
}

#define IW 40
#define IH 30
static float img[3 * IW * IH];
static unsigned char mem_a[64 * 64 * 4], mem_b[64 * 64 * 4];

static void make_image(int w, int h)
{
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			float *p = img + 3 * (w * y + x);
			p[0] = (float)x / (float)w;
			p[1] = (float)y / (float)h;
			p[2] = (float)((x * 7 + y * 13) % 11) / 5.0f; /* some above 1 */
		}
}

/* Screen pixel expected at (sx, sy) for an image w x h placed by the rule in
 * fb.h: centred, or scaled down by nearest sampling at pixel centres. */
static uint32_t expect(const struct plat_fb_format *f, int w, int h, int sx, int sy)
{
	int dw = w, dh = h;
	if (w > f->xres || h > f->yres) {
		double s = fmin((double)f->xres / w, (double)f->yres / h);
		dw = (int)floor(w * s + 1e-9);
		dh = (int)floor(h * s + 1e-9);
	}
	int ox = (f->xres - dw) / 2, oy = (f->yres - dh) / 2;
	int dx = sx - ox, dy = sy - oy;
	if (dx < 0 || dy < 0 || dx >= dw || dy >= dh)
		return 0;
	int ix = (int)floor((dx + 0.5) * w / dw), iy = (int)floor((dy + 0.5) * h / dh);
	const float *p = img + 3 * (w * iy + ix);
	return ref_pack(f, plat_srgb8(p[0]), plat_srgb8(p[1]), plat_srgb8(p[2]));
}

/* Mismatches between a screen and the expected placement; padding checked
 * to still hold 0xAA. */
static long compare(const unsigned char *mem, const struct plat_fb_format *f, int w, int h)
{
	long bad = 0;
	int bytes = f->bpp / 8;
	for (int y = 0; y < f->yres; y++) {
		for (int x = 0; x < f->xres; x++)
			bad += read_px(mem + (size_t)y * f->stride + (size_t)x * bytes, bytes) != expect(f, w, h, x, y);
		for (int k = f->xres * bytes; k < f->stride; k++)
			bad += mem[(size_t)y * f->stride + k] != 0xAA;
	}
	return bad;
}

int main(void)
{
	struct plat_fb_format fmts[] = {
		fmt(13, 9, 16, 13 * 2, 11, 5, 5, 6, 0, 5),     /* RGB565 */
		fmt(13, 9, 16, 13 * 2 + 6, 0, 5, 5, 6, 11, 5), /* BGR565, padded */
		fmt(13, 9, 16, 13 * 2, 10, 5, 5, 5, 0, 5),     /* RGB555 */
		fmt(13, 9, 24, 13 * 3 + 5, 16, 8, 8, 8, 0, 8), /* BGR bytes, padded */
		fmt(13, 9, 24, 13 * 3, 0, 8, 8, 8, 16, 8),     /* RGB bytes */
		fmt(13, 9, 32, 13 * 4, 16, 8, 8, 8, 0, 8),     /* XRGB8888 */
		fmt(13, 9, 32, 13 * 4 + 12, 0, 8, 8, 8, 16, 8) /* XBGR8888, padded */
	};
	int nf = (int)(sizeof fmts / sizeof fmts[0]);

	/* Packing: every 8-bit value of every channel in every layout. */
	long bad = 0;
	for (int i = 0; i < nf; i++)
		for (unsigned c = 0; c < 256; c++) {
			bad += plat_fb_pack(&fmts[i], c, 0, 0) != ref_pack(&fmts[i], c, 0, 0);
			bad += plat_fb_pack(&fmts[i], 0, c, 0) != ref_pack(&fmts[i], 0, c, 0);
			bad += plat_fb_pack(&fmts[i], 0, 0, c) != ref_pack(&fmts[i], 0, 0, c);
			bad += plat_fb_pack(&fmts[i], c, 255 - c, c / 2) != ref_pack(&fmts[i], c, 255 - c, c / 2);
		}
	T_CHECK(bad == 0, "%ld packed values differ from the reference", bad);
	T_CHECK(plat_fb_pack(&fmts[0], 255, 0, 0) == 0xF800 && plat_fb_pack(&fmts[1], 255, 0, 0) == 0x001F &&
			plat_fb_pack(&fmts[5], 0x12, 0x34, 0x56) == 0x123456 &&
			plat_fb_pack(&fmts[6], 0x12, 0x34, 0x56) == 0x563412,
		"known layouts: red at the top of RGB565, BGR swaps");

	/* Centring on every layout, whole image in one show. */
	struct rt_err e = { { 0 }, 0 };
	make_image(7, 5);
	for (int i = 0; i < nf; i++) {
		memset(mem_a, 0xAA, sizeof mem_a);
		struct plat_fb fb;
		T_CHECK(plat_fb_open_mem(&fb, mem_a, &fmts[i], &e) == 0, "open_mem: %s", e.msg);
		plat_fb_show(&fb, img, 7, 5, 0, 0, 7, 5);
		T_CHECK(plat_fb_present(&fb) == 0, "present on a single buffer");
		long b = compare(mem_a, &fmts[i], 7, 5);
		T_CHECK(b == 0, "layout %d: 7x5 centred: %ld bad pixels/padding bytes", i, b);
		plat_fb_close(&fb);
	}

	/* Scale-down (40x30 onto 13x9 and onto 16x16) and tiles in any order
	 * equal one whole show. */
	make_image(IW, IH);
	struct plat_fb_format big[] = { fmt(13, 9, 32, 13 * 4 + 4, 16, 8, 8, 8, 0, 8),
					fmt(16, 16, 16, 16 * 2, 11, 5, 5, 6, 0, 5),
					fmt(64, 64, 24, 64 * 3, 16, 8, 8, 8, 0, 8) };
	for (int i = 0; i < 3; i++) {
		struct plat_fb fa, fb;
		memset(mem_a, 0xAA, sizeof mem_a);
		memset(mem_b, 0xAA, sizeof mem_b);
		plat_fb_open_mem(&fa, mem_a, &big[i], &e);
		plat_fb_open_mem(&fb, mem_b, &big[i], &e);
		plat_fb_show(&fa, img, IW, IH, 0, 0, IW, IH);
		/* uneven tiles, bottom-right first */
		const int xs[] = { 0, 3, 17, 18, 33, IW }, ys[] = { 0, 1, 12, 29, IH };
		for (int ty = 3; ty >= 0; ty--)
			for (int tx = 4; tx >= 0; tx--)
				plat_fb_show(&fb, img, IW, IH, xs[tx], ys[ty], xs[tx + 1], ys[ty + 1]);
		long b = compare(mem_a, &big[i], IW, IH);
		T_CHECK(b == 0, "%dx%d screen: 40x30 placed: %ld bad", big[i].xres, big[i].yres, b);
		/* the same through tile scratch buffers (resolved tile, own stride) */
		{
			struct plat_fb fc;
			static unsigned char mem_c[sizeof mem_a];
			static float tile[3 * 16 * 16];
			memset(mem_c, 0xAA, sizeof mem_c);
			plat_fb_open_mem(&fc, mem_c, &big[i], &e);
			for (int y0 = 0; y0 < IH; y0 += 16)
				for (int x0 = 0; x0 < IW; x0 += 16) {
					int x1 = x0 + 16 < IW ? x0 + 16 : IW, y1 = y0 + 16 < IH ? y0 + 16 : IH;
					for (int y = y0; y < y1; y++)
						memcpy(tile + 3 * 16 * (y - y0), img + 3 * (IW * y + x0),
						       sizeof(float) * 3 * (size_t)(x1 - x0));
					plat_fb_show_tile(&fc, tile, 16, IW, IH, x0, y0, x1, y1);
				}
			T_CHECK(memcmp(mem_a, mem_c, sizeof mem_a) == 0, "%dx%d: show_tile from scratch equals show",
				big[i].xres, big[i].yres);
			plat_fb_close(&fc);
		}
		T_CHECK(memcmp(mem_a, mem_b, sizeof mem_a) == 0, "%dx%d: tiles equal one whole show",
			big[i].xres, big[i].yres);
		int dw, dh, ox, oy;
		plat_fb_place(&big[i], IW, IH, &dw, &dh, &ox, &oy);
		int fits = IW <= big[i].xres && IH <= big[i].yres;
		T_CHECK(fits ? dw == IW && dh == IH && ox == (big[i].xres - IW) / 2 :
			       dw <= big[i].xres && dh <= big[i].yres && (dw == big[i].xres || dh == big[i].yres) &&
				       abs(dw * IH - dh * IW) <= IW + IH,
			"placement %dx%d+%d+%d fills one axis, keeps aspect", dw, dh, ox, oy);
		plat_fb_close(&fa);
		plat_fb_close(&fb);
	}

	/* The sRGB bytes on screen are plat_srgb8's exactly: a sweep of float
	 * bit patterns over [0, 1] plus +-2 ulps around every step of the
	 * encoding (found here by bisection with plat_srgb8), shown 1:1 on a
	 * 32-bit screen whose channels are all 8 bits. */
	{
		enum { SW = 512, SH = 64 };
		static float sweep[3 * SW * SH];
		static unsigned char scr[4 * SW * SH];
		int n = 0;
		for (int k = 1; k < 256; k++) {
			uint32_t lo = 0, hi = 0x3F800000u;
			while (hi - lo > 1) {
				uint32_t mid = lo + (hi - lo) / 2;
				float v;
				memcpy(&v, &mid, 4);
				if (plat_srgb8(v) >= k)
					hi = mid;
				else
					lo = mid;
			}
			for (uint32_t b = hi - 2; b <= hi + 2; b++)
				memcpy(&sweep[n++], &b, 4);
		}
		float specials[] = { 0.0f, -0.0f, -1.0f, 1.0f, 1.0000001f, 1e30f, 1e-45f, NAN, -NAN, INFINITY };
		for (size_t i = 0; i < sizeof specials / sizeof specials[0]; i++)
			sweep[n++] = specials[i];
		for (uint32_t i = 0; n < 3 * SW * SH; i++, n++) {
			uint32_t b = (uint32_t)((uint64_t)i * 0x3F800000u / (uint64_t)(3 * SW * SH));
			memcpy(&sweep[n], &b, 4);
		}
		struct plat_fb_format f = fmt(SW, SH, 32, 4 * SW, 16, 8, 8, 8, 0, 8);
		struct plat_fb fs;
		plat_fb_open_mem(&fs, scr, &f, &e);
		plat_fb_show(&fs, sweep, SW, SH, 0, 0, SW, SH);
		long off = 0;
		for (int i = 0; i < SW * SH; i++) {
			off += scr[4 * i + 2] != plat_srgb8(sweep[3 * i]);
			off += scr[4 * i + 1] != plat_srgb8(sweep[3 * i + 1]);
			off += scr[4 * i + 0] != plat_srgb8(sweep[3 * i + 2]);
		}
		T_CHECK(off == 0, "%ld of %d channel bytes differ from plat_srgb8", off, 3 * SW * SH);
		plat_fb_close(&fs);
	}

	/* Geometry strings. */
	struct plat_fb_format g;
	T_CHECK(plat_fb_parse_geometry("640x480x32", &g, &e) == 0 && g.xres == 640 && g.yres == 480 &&
			g.stride == 2560 && g.b_off == 0 && g.r_off == 16,
		"640x480x32: XRGB8888, blue lowest");
	T_CHECK(plat_fb_parse_geometry("10x4x24:40", &g, &e) == 0 && g.stride == 40 && g.b_off == 0,
		"10x4x24:40: BGR bytes, stride 40");
	T_CHECK(plat_fb_parse_geometry("3x2x16", &g, &e) == 0 && g.stride == 6 && g.r_off == 11 && g.g_len == 6,
		"3x2x16: RGB565");
	const char *bad_geo[] = { "640x480", "640x480x8", "0x10x16", "10x10x16:5", "axbxc", "10x10x32:",
				  "10x10x32:40x", "x10x16", "10x10x16 ", "99999999999x1x16", "20000x10x32", "" };
	int rejected = 0, named = 0;
	for (size_t i = 0; i < sizeof bad_geo / sizeof bad_geo[0]; i++) {
		e.msg[0] = 0;
		e.code = 0;
		if (plat_fb_parse_geometry(bad_geo[i], &g, &e) != 0 && e.code == 2)
			rejected++;
		named += strstr(e.msg, "--fb-geometry '") != NULL;
	}
	T_CHECK(rejected == 12 && named == 12, "bad geometries rejected as input errors: %d/12 (%d named)", rejected,
		named);

	/* Plain file: created, sized, same bytes through mmap and pwrite;
	 * a bad geometry leaves nothing behind. */
	char dir[] = "/tmp/glint-test-fb-XXXXXX";
	if (!mkdtemp(dir)) {
		T_SKIP("no temporary directory");
		return t_done();
	}
	char pa[256], pb[256];
	snprintf(pa, sizeof pa, "%s/a.fb", dir);
	snprintf(pb, sizeof pb, "%s/b.fb", dir);
	struct plat_fb fa, fb;
	T_CHECK(plat_fb_open(&fa, pa, "20x12x24:64", 0, &e) == 0, "file fb: %s", e.msg);
	T_CHECK(plat_fb_open(&fb, pb, "20x12x24:64", PLAT_FB_NOMMAP, &e) == 0, "file fb, pwrite: %s", e.msg);
	T_CHECK(fa.mem != NULL && fb.mem == NULL, "mmap used unless NOMMAP");
	plat_fb_show(&fa, img, IW, IH, 0, 0, IW, IH);
	plat_fb_show(&fb, img, IW, IH, 0, 0, IW / 2, IH);
	plat_fb_show(&fb, img, IW, IH, IW / 2, 0, IW, IH);
	plat_fb_close(&fa);
	plat_fb_close(&fb);
	size_t na = 0, nb = 0;
	plat_file_read(pa, mem_a, sizeof mem_a, &na, &e);
	plat_file_read(pb, mem_b, sizeof mem_b, &nb, &e);
	T_CHECK(na == 64 * 12 && nb == na && memcmp(mem_a, mem_b, na) == 0, "mmap and pwrite files equal (%zu, %zu)",
		na, nb);
	{
		struct plat_fb_format f;
		plat_fb_parse_geometry("20x12x24:64", &f, &e);
		/* the file's padding was zero-filled by the growth, not 0xAA */
		long b = 0;
		for (int y = 0; y < f.yres; y++)
			for (int x = 0; x < f.xres; x++)
				b += read_px(mem_a + y * 64 + 3 * x, 3) != expect(&f, IW, IH, x, y);
		T_CHECK(b == 0, "file fb holds the placed image: %ld bad", b);
	}
	char pc[256];
	snprintf(pc, sizeof pc, "%s/c.fb", dir);
	T_CHECK(plat_fb_open(&fa, pc, "20x12x12", 0, &e) != 0 && e.code == 2 && access(pc, F_OK) != 0,
		"bad geometry fails before creating the file: %s", e.msg);
	T_CHECK(plat_fb_open(&fa, "/nonexistent-dir/fb0", NULL, 0, &e) != 0 && e.code == 2 &&
			strcmp(e.msg, "/nonexistent-dir/fb0: cannot open: No such file or directory") == 0,
		"missing device: %s", e.msg);
	T_CHECK(plat_fb_open(&fa, pa, NULL, 0, &e) != 0 && e.code == 2 && strstr(e.msg, "not a framebuffer") != NULL,
		"a plain file without geometry: %s", e.msg);
	remove(pa);
	remove(pb);
	rmdir(dir);
	return t_done();
}
