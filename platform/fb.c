/* fb.c - the framebuffer sink (see fb.h for the manual).
 *
 * The Linux fbdev interface is Documentation/fb/api.rst in the kernel: a
 * packed-pixel truecolour screen described by fb_var_screeninfo (visible and
 * virtual resolution, offsets, channel bitfields) and fb_fix_screeninfo
 * (line_length, smem_len, ypanstep). Pixels are little-endian words here, as
 * on every target glint builds for. */
#define _DEFAULT_SOURCE
#include "plat.h"
#include "fb.h"
#include "srgb.h"
#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <linux/kd.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

/* --- pixel formats and placement (pure, tested by test_fb) --- */

static int chan_ok(int off, int len, int bpp)
{
	return len >= 1 && len <= 8 && off >= 0 && off + len <= bpp;
}

static int format_ok(const struct plat_fb_format *f)
{
	if (f->bpp != 16 && f->bpp != 24 && f->bpp != 32)
		return 0;
	if (!chan_ok(f->r_off, f->r_len, f->bpp) || !chan_ok(f->g_off, f->g_len, f->bpp) ||
	    !chan_ok(f->b_off, f->b_len, f->bpp))
		return 0;
	return f->xres >= 1 && f->yres >= 1 && f->stride >= f->xres * (f->bpp / 8);
}

static uint32_t quant(unsigned c, int len)
{
	uint32_t maxv = (1u << len) - 1u;
	return ((uint32_t)c * maxv + 127u) / 255u;
}

uint32_t plat_fb_pack(const struct plat_fb_format *f, unsigned r, unsigned g, unsigned b)
{
	return quant(r, f->r_len) << f->r_off | quant(g, f->g_len) << f->g_off |
	       quant(b, f->b_len) << f->b_off;
}

void plat_fb_place(const struct plat_fb_format *f, int img_w, int img_h, int *dw, int *dh, int *ox,
		   int *oy)
{
	int w = img_w, h = img_h;
	if (w > f->xres || h > f->yres) {
		/* fit: the tighter axis fills the screen, the other keeps aspect */
		if ((int64_t)img_w * f->yres >= (int64_t)img_h * f->xres) {
			w = f->xres;
			h = (int)((int64_t)img_h * f->xres / img_w);
		} else {
			h = f->yres;
			w = (int)((int64_t)img_w * f->yres / img_h);
		}
		if (w < 1)
			w = 1;
		if (h < 1)
			h = 1;
	}
	*dw = w;
	*dh = h;
	*ox = (f->xres - w) / 2;
	*oy = (f->yres - h) / 2;
}

/* Source pixel sampled by screen pixel d of n_dst (its centre), n_src >= n_dst. */
static int src_of(int d, int n_src, int n_dst)
{
	return (int)(((int64_t)2 * d + 1) * n_src / ((int64_t)2 * n_dst));
}

/* First screen pixel whose source is >= a (n_dst when none). */
static int first_dst(int a, int n_src, int n_dst)
{
	if (n_src == n_dst)
		return a;
	int d = (int)((int64_t)a * n_dst / n_src);
	while (d > 0 && src_of(d - 1, n_src, n_dst) >= a)
		d--;
	while (d < n_dst && src_of(d, n_src, n_dst) < a)
		d++;
	return d;
}

int plat_fb_parse_geometry(const char *s, struct plat_fb_format *f, struct rt_err *e)
{
	long v[4] = { 0, 0, 0, -1 };
	const char *p = s;
	for (int i = 0; i < 4; i++) {
		if (i == 3) {
			if (*p == '\0')
				break;
			if (*p++ != ':')
				goto bad;
		} else if (i > 0 && *p++ != 'x') {
			goto bad;
		}
		if (*p < '0' || *p > '9')
			goto bad;
		v[i] = 0;
		while (*p >= '0' && *p <= '9') {
			v[i] = v[i] * 10 + (*p++ - '0');
			if (v[i] > 1000000000L)
				goto bad;
		}
	}
	if (*p != '\0')
		goto bad;
	if (v[0] < 1 || v[1] < 1 || v[0] > PLAT_FB_MAX_DIM || v[1] > PLAT_FB_MAX_DIM)
		return rt_fail(e, "--fb-geometry '%s': width and height must be 1..%d", s, PLAT_FB_MAX_DIM);
	if (v[2] != 16 && v[2] != 24 && v[2] != 32)
		return rt_fail(e, "--fb-geometry '%s': bits per pixel must be 16, 24 or 32, not %ld", s, v[2]);
	long minstride = v[0] * (v[2] / 8);
	if (v[3] < 0)
		v[3] = minstride;
	if (v[3] < minstride || v[3] > 4L * PLAT_FB_MAX_DIM + 4096)
		return rt_fail(e, "--fb-geometry '%s': stride %ld must be at least %ld bytes (width x %ld)", s,
			       v[3], minstride, v[2] / 8);
	memset(f, 0, sizeof *f);
	f->xres = (int)v[0];
	f->yres = (int)v[1];
	f->bpp = (int)v[2];
	f->stride = (int)v[3];
	if (f->bpp == 16) {
		f->r_off = 11, f->r_len = 5, f->g_off = 5, f->g_len = 6, f->b_off = 0, f->b_len = 5;
	} else {
		f->r_off = 16, f->r_len = 8, f->g_off = 8, f->g_len = 8, f->b_off = 0, f->b_len = 8;
	}
	return 0;
bad:
	return rt_fail(e, "--fb-geometry '%s': expected WIDTHxHEIGHTxBPP[:STRIDE], e.g. 640x480x32", s);
}

/* --- screen memory access: mmap, or pread/pwrite on the fd --- */

static int line_of(const struct plat_fb *fb, int buffer, int y)
{
	int base = fb->buffers == 2 ? buffer * fb->fmt.yres : fb->yoff;
	return base + y;
}

static size_t byte_at(const struct plat_fb *fb, int line, int x)
{
	return (size_t)line * (size_t)fb->fmt.stride + (size_t)(fb->xoff + x) * (size_t)(fb->fmt.bpp / 8);
}

/* A write that fails is remembered (the first errno, in fb->err) and
 * reported by plat_fb_present / plat_fb_sync: a display that takes nothing
 * (`--fb /dev/full`) is an error, not a silent success. */
static void put_bytes(struct plat_fb *fb, size_t at, const unsigned char *src, size_t n)
{
	if (fb->mem) {
		memcpy(fb->mem + at, src, n);
		return;
	}
	while (n > 0 && fb->err == 0) {
		ssize_t k = pwrite(fb->fd, src, n, (off_t)at);
		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0) {
			fb->err = k < 0 ? errno : ENOSPC;   /* 0 bytes: past the end of the device */
			return;
		}
		src += k;
		at += (size_t)k;
		n -= (size_t)k;
	}
}

static int get_bytes(struct plat_fb *fb, size_t at, unsigned char *dst, size_t n)
{
	if (fb->mem) {
		memcpy(dst, fb->mem + at, n);
		return 0;
	}
	while (n > 0) {
		ssize_t k = pread(fb->fd, dst, n, (off_t)at);
		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0) {
			if (fb->err == 0)
				fb->err = k < 0 ? errno : EIO;
			return -1;
		}
		dst += k;
		at += (size_t)k;
		n -= (size_t)k;
	}
	return 0;
}

static void clear_buffer(struct plat_fb *fb, int buffer)
{
	size_t n = (size_t)fb->fmt.xres * (size_t)(fb->fmt.bpp / 8);
	memset(fb->row, 0, n);
	for (int y = 0; y < fb->fmt.yres; y++)
		put_bytes(fb, byte_at(fb, line_of(fb, buffer, y), 0), fb->row, n);
}

static void copy_buffer(struct plat_fb *fb, int from, int to)
{
	size_t n = (size_t)fb->fmt.xres * (size_t)(fb->fmt.bpp / 8);
	for (int y = 0; y < fb->fmt.yres; y++)
		if (get_bytes(fb, byte_at(fb, line_of(fb, from, y), 0), fb->row, n) == 0)
			put_bytes(fb, byte_at(fb, line_of(fb, to, y), 0), fb->row, n);
}

static void fb_init_common(struct plat_fb *fb)
{
	fb->img_w = fb->img_h = 0;
	fb->dw = fb->dh = fb->ox = fb->oy = 0;
	plat_srgb_init(fb->srgb);
	for (unsigned c = 0; c < 256; c++) {
		fb->lut[0][c] = plat_fb_pack(&fb->fmt, c, 0, 0);
		fb->lut[1][c] = plat_fb_pack(&fb->fmt, 0, c, 0);
		fb->lut[2][c] = plat_fb_pack(&fb->fmt, 0, 0, c);
	}
}

/* The one allocation: the sRGB tables and a line buffer. */
static int fb_alloc(struct plat_fb *fb, struct rt_err *e)
{
	fb->srgb = malloc(sizeof *fb->srgb + (size_t)fb->fmt.stride);
	if (!fb->srgb)
		return rt_fail_rt(e, "%s: out of memory for a %d-byte line", fb->path, fb->fmt.stride);
	fb->row = (unsigned char *)(fb->srgb + 1);
	return 0;
}

int plat_fb_open_mem(struct plat_fb *fb, void *mem, const struct plat_fb_format *fmt, struct rt_err *e)
{
	memset(fb, 0, sizeof *fb);
	fb->fd = -1;
	fb->kd_fd = -1;
	fb->path = "memory";
	fb->tone = (struct plat_tone)PLAT_TONE_NONE;
	fb->fmt = *fmt;
	if (!format_ok(fmt))
		return rt_fail(e, "memory: unsupported pixel format: %d bpp", fmt->bpp);
	fb->mem = mem;
	fb->buffers = 1;
	if (fb_alloc(fb, e))
		return -1;
	fb_init_common(fb);
	clear_buffer(fb, 0);
	return 0;
}

static int open_file(struct plat_fb *fb, const char *path, const char *geometry, int flags,
		     struct rt_err *e)
{
	if (plat_fb_parse_geometry(geometry, &fb->fmt, e))
		return -1; /* before anything is touched */
	fb->fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
	if (fb->fd < 0)
		return rt_fail(e, "%s: cannot open: %s", path, strerror(errno));
	size_t need = (size_t)fb->fmt.stride * (size_t)fb->fmt.yres;
	struct stat st;
	/* blocks allocated now, not a sparse ftruncate: a full disk fails here
	 * with ENOSPC, where a store through the map would raise SIGBUS */
	int rc;
	if (fstat(fb->fd, &st) == 0 && S_ISREG(st.st_mode) && (rc = posix_fallocate(fb->fd, 0, (off_t)need)) != 0)
		return rt_fail_rt(e, "%s: cannot grow to %zu bytes: %s", path, need, strerror(rc));
	fb->buffers = 1;
	if (!(flags & PLAT_FB_NOMMAP)) {
		void *m = mmap(NULL, need, PROT_READ | PROT_WRITE, MAP_SHARED, fb->fd, 0);
		if (m != MAP_FAILED) {
			fb->map = m;
			fb->map_len = need;
			fb->mem = m;
		}
	}
	return 0;
}

static int open_device(struct plat_fb *fb, const char *path, int flags, struct rt_err *e)
{
	fb->fd = open(path, O_RDWR | O_CLOEXEC);
	if (fb->fd < 0)
		return rt_fail(e, "%s: cannot open: %s", path, strerror(errno));
	struct fb_var_screeninfo var;
	struct fb_fix_screeninfo fix;
	memset(&var, 0, sizeof var);
	memset(&fix, 0, sizeof fix);
	if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &var) != 0 || ioctl(fb->fd, FBIOGET_FSCREENINFO, &fix) != 0)
		return rt_fail(e, "%s: not a framebuffer device (%s); for a plain file give --fb-geometry WxHxBPP",
			       path, strerror(errno));
	fb->is_device = 1;
	struct plat_fb_format *f = &fb->fmt;
	f->xres = (int)var.xres;
	f->yres = (int)var.yres;
	f->bpp = (int)var.bits_per_pixel;
	f->r_off = (int)var.red.offset, f->r_len = (int)var.red.length;
	f->g_off = (int)var.green.offset, f->g_len = (int)var.green.length;
	f->b_off = (int)var.blue.offset, f->b_len = (int)var.blue.length;
	f->stride = fix.line_length ? (int)fix.line_length : (int)(var.xres_virtual * var.bits_per_pixel / 8);
	if (fix.type != FB_TYPE_PACKED_PIXELS || fix.visual != FB_VISUAL_TRUECOLOR || var.grayscale ||
	    var.red.msb_right || var.green.msb_right || var.blue.msb_right || !format_ok(f)) {
		if (f->bpp != 16 && f->bpp != 24 && f->bpp != 32)
			return rt_fail(e, "%s: unsupported pixel format: %d bpp", path, f->bpp);
		return rt_fail(e, "%s: unsupported pixel format: %d bpp, visual %u, red %d@%d green %d@%d blue %d@%d",
			       path, f->bpp, fix.visual, f->r_len, f->r_off, f->g_len, f->g_off, f->b_len, f->b_off);
	}
	fb->xoff = (int)var.xoffset;
	fb->yoff = (int)var.yoffset;
	size_t len = fix.smem_len ? fix.smem_len : (size_t)f->stride * var.yres_virtual;
	if ((size_t)f->stride < (size_t)(fb->xoff + f->xres) * (size_t)(f->bpp / 8) ||
	    (size_t)f->stride * (size_t)(fb->yoff + f->yres) > len)
		return rt_fail(e, "%s: visible area %dx%d at +%d+%d lies outside the %zu-byte screen memory",
			       path, f->xres, f->yres, fb->xoff, fb->yoff, len);
	fb->buffers = 1;
	/* Two frames at lines 0 and yres; the display must be showing one of
	 * them (else we stay single-buffered where it looks). */
	if (!(flags & PLAT_FB_SINGLE) && var.yres_virtual >= 2 * var.yres && fix.ypanstep > 0 &&
	    var.yres % fix.ypanstep == 0 && (size_t)f->stride * 2 * var.yres <= len &&
	    (var.yoffset == 0 || var.yoffset == var.yres)) {
		/* Probe: panning to where we are must work, or the driver
		 * cannot pan and we stay single-buffered. */
		struct fb_var_screeninfo v = var;
		if (ioctl(fb->fd, FBIOPAN_DISPLAY, &v) == 0) {
			fb->buffers = 2;
			fb->back = var.yoffset >= var.yres ? 0 : 1;
			fb->live = 1;
		}
	}
	if (!(flags & PLAT_FB_NOMMAP)) {
		long page = sysconf(_SC_PAGESIZE);
		size_t lead = page > 0 ? (size_t)(fix.smem_start & (unsigned long)(page - 1)) : 0;
		void *m = mmap(NULL, len + lead, PROT_READ | PROT_WRITE, MAP_SHARED, fb->fd, 0);
		if (m != MAP_FAILED) {
			fb->map = m;
			fb->map_len = len + lead;
			fb->mem = (unsigned char *)m + lead;
		}
	}
	if (flags & PLAT_FB_KDGRAPHICS) {
		int t = open("/dev/tty0", O_RDWR | O_CLOEXEC);
		int mode = 0;
		if (t >= 0 && ioctl(t, KDGETMODE, &mode) == 0 && ioctl(t, KDSETMODE, KD_GRAPHICS) == 0) {
			fb->kd_fd = t;
			fb->kd_mode = mode;
		} else if (t >= 0) {
			close(t);
		}
	}
	return 0;
}

int plat_fb_open(struct plat_fb *fb, const char *path, const char *geometry, int flags,
		 struct rt_err *e)
{
	memset(fb, 0, sizeof *fb);
	fb->fd = -1;
	fb->kd_fd = -1;
	fb->path = path;
	fb->tone = (struct plat_tone)PLAT_TONE_NONE;
	int rc = geometry ? open_file(fb, path, geometry, flags, e) : open_device(fb, path, flags, e);
	if (rc == 0 && (rc = fb_alloc(fb, e)) == 0)
		fb_init_common(fb); /* the tables need the format */
	if (rc != 0) {
		plat_fb_close(fb);
		return -1;
	}
	for (int b = 0; b < fb->buffers; b++)
		clear_buffer(fb, b);
	if (plat_fb_sync(fb, e)) {
		plat_fb_close(fb);
		return -1;
	}
	return 0;
}

void plat_fb_set_tone(struct plat_fb *fb, const struct plat_tone *t)
{
	fb->tone = *t;
}

int plat_fb_failed(const struct plat_fb *fb)
{
	return fb->err != 0;
}

int plat_fb_sync(struct plat_fb *fb, struct rt_err *e)
{
	/* a plain file's map is written back now, so an I/O error is seen; a
	 * device's map is the screen itself (and fbdev may not implement
	 * fsync, where msync says EINVAL) */
	if (fb->err == 0 && fb->map && !fb->is_device && msync(fb->map, fb->map_len, MS_SYNC) != 0)
		fb->err = errno;
	if (fb->err)
		return rt_fail_rt(e, "%s: framebuffer write failed: %s", fb->path, strerror(fb->err));
	return 0;
}

void plat_fb_show_tile(struct plat_fb *fb, const float *tile, int tile_stride, int img_w, int img_h,
		       int x0, int y0, int x1, int y1)
{
	if (!fb->row || img_w < 1 || img_h < 1)
		return;
	if (img_w != fb->img_w || img_h != fb->img_h) {
		plat_fb_place(&fb->fmt, img_w, img_h, &fb->dw, &fb->dh, &fb->ox, &fb->oy);
		fb->img_w = img_w;
		fb->img_h = img_h;
	}
	if (x0 < 0 || y0 < 0 || x1 > img_w || y1 > img_h || x0 >= x1 || y0 >= y1)
		return;
	int dx0 = first_dst(x0, img_w, fb->dw), dx1 = first_dst(x1, img_w, fb->dw);
	int dy0 = first_dst(y0, img_h, fb->dh), dy1 = first_dst(y1, img_h, fb->dh);
	int bpp = fb->fmt.bpp / 8;
	int buffer = fb->buffers == 2 ? (fb->live ? 1 - fb->back : fb->back) : 0;
	for (int dy = dy0; dy < dy1; dy++) {
		int sy = fb->dh == img_h ? dy : src_of(dy, img_h, fb->dh);
		const float *src = tile + (size_t)3 * (size_t)tile_stride * (size_t)(sy - y0);
		unsigned char *o = fb->row;
		for (int dx = dx0; dx < dx1; dx++) {
			int sx = fb->dw == img_w ? dx : src_of(dx, img_w, fb->dw);
			const float *p = src + 3 * (sx - x0);
			const struct plat_tone *t = &fb->tone;
			uint32_t v = fb->lut[0][plat_srgb_enc(fb->srgb, plat_tone_map(t, p[0]))] |
				     fb->lut[1][plat_srgb_enc(fb->srgb, plat_tone_map(t, p[1]))] |
				     fb->lut[2][plat_srgb_enc(fb->srgb, plat_tone_map(t, p[2]))];
			for (int k = 0; k < bpp; k++)
				*o++ = (unsigned char)(v >> (8 * k));
		}
		put_bytes(fb, byte_at(fb, line_of(fb, buffer, fb->oy + dy), fb->ox + dx0), fb->row,
			  (size_t)(o - fb->row));
	}
}

void plat_fb_show(struct plat_fb *fb, const float *rgb, int img_w, int img_h, int x0, int y0, int x1,
		  int y1)
{
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 > img_w ? img_w : x1;
	y1 = y1 > img_h ? img_h : y1;
	if (x0 >= x1 || y0 >= y1)
		return;
	plat_fb_show_tile(fb, rgb + (size_t)3 * ((size_t)img_w * (size_t)y0 + (size_t)x0), img_w, img_w, img_h,
			  x0, y0, x1, y1);
}

int plat_fb_present(struct plat_fb *fb)
{
	if (fb->err)
		return -1;
	if (fb->buffers != 2)
		return 0;
	if (fb->live) {
		/* First frame was drawn where it is seen; from now on frames are
		 * drawn hidden and flipped, so the back buffer starts as a copy. */
		copy_buffer(fb, 1 - fb->back, fb->back);
		fb->live = 0;
		return 0;
	}
	struct fb_var_screeninfo var;
	memset(&var, 0, sizeof var);
	int ok = ioctl(fb->fd, FBIOGET_VSCREENINFO, &var) == 0;
	if (ok) {
		var.xoffset = (unsigned)fb->xoff;
		var.yoffset = (unsigned)(fb->back * fb->fmt.yres);
		ok = ioctl(fb->fd, FBIOPAN_DISPLAY, &var) == 0;
	}
	if (!ok) {
		/* The driver stopped panning: fall back to drawing in the
		 * visible buffer, starting from the frame just finished. */
		int front = 1 - fb->back;
		copy_buffer(fb, fb->back, front);
		fb->yoff = front * fb->fmt.yres;
		fb->buffers = 1;
		return 0;
	}
	copy_buffer(fb, fb->back, 1 - fb->back);
	fb->back = 1 - fb->back;
	return fb->err ? -1 : 0;
}

void plat_fb_close(struct plat_fb *fb)
{
	if (fb->kd_fd >= 0) {
		ioctl(fb->kd_fd, KDSETMODE, fb->kd_mode);
		close(fb->kd_fd);
		fb->kd_fd = -1;
	}
	if (fb->map) {
		msync(fb->map, fb->map_len, MS_SYNC);
		munmap(fb->map, fb->map_len);
	}
	fb->map = NULL;
	fb->mem = NULL;
	if (fb->fd >= 0)
		close(fb->fd);
	fb->fd = -1;
	free(fb->srgb);
	fb->srgb = NULL;
	fb->row = NULL;
}
