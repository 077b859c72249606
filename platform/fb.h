/* fb.h - the framebuffer sink: finished tiles straight to a screen.
 *
 * Three targets behind one API:
 *   - a Linux fbdev device (--fb /dev/fb0): geometry and pixel format from
 *     FBIOGET_VSCREENINFO / FBIOGET_FSCREENINFO (red/green/blue offset and
 *     length, so RGB565, 24-bit, XRGB8888 and the BGR orders all work),
 *     line_length stride, x/yoffset; mmap, or pwrite() when mmap fails;
 *     double buffering by FBIOPAN_DISPLAY when yres_virtual >= 2*yres and the
 *     driver pans, else single buffer; optional KD_GRAPHICS on /dev/tty0 so
 *     the text console does not draw over the picture;
 *   - a plain file standing in for one (--fb FILE --fb-geometry
 *     WxHxBPP[:STRIDE]): 16 = RGB565, 24 = B,G,R bytes (blue lowest),
 *     32 = XRGB8888 (blue lowest byte), little-endian, STRIDE bytes a line
 *     (default W*BPP/8). The file is created and grown as needed; a bad
 *     geometry fails before the file is touched;
 *   - caller memory (plat_fb_open_mem), for tests and embedders.
 *
 * Use from the render loop (tiles of the linear-radiance image, top row
 * first, as they finish; one thread at a time):
 *
 *   struct plat_fb fb;
 *   if (plat_fb_open(&fb, "/dev/fb0", NULL, 0, &e)) fail(e);       // exit e.code
 *   ... plat_fb_show(&fb, rgb, W, H, x0, y0, x1, y1);  // tile [x0,x1)x[y0,y1)
 *   ... plat_fb_present(&fb);                          // after each pass / at the end
 *   plat_fb_close(&fb);
 *
 * Placement: an image that fits is centred; a larger one is scaled down
 * (aspect kept, nearest sample at each screen pixel's centre, so every tile
 * maps to whole screen pixels) and centred. The rest of the screen is black.
 * Colour: plat_srgb8 (exactly the PPM's bytes, through the tables of
 * srgb.h built at open, so no powf per pixel), then each channel quantized
 * to its bit length by rounding, q = (c*(2^len-1) + 127) / 255 (identity
 * for 8 bits).
 * Memory: one block allocated at open (a line buffer and a 16 KB table for
 * the sRGB encoding); show and present allocate nothing.
 * Double buffering: until the first present, tiles are drawn where they are
 * seen (the first pass appears tile by tile); after it, show draws into the
 * hidden buffer and present pans to it and copies it into the other one, so
 * each later pass replaces the last at once, without tearing. Call present
 * after each pass and at the end. */
#ifndef GLINT_FB_H
#define GLINT_FB_H

#include <stddef.h>
#include <stdint.h>
#include "../src/err.h"

#define PLAT_FB_KDGRAPHICS 1 /* switch the console to KD_GRAPHICS while open */
#define PLAT_FB_NOMMAP 2     /* use pwrite() even when mmap would work (tests) */
#define PLAT_FB_SINGLE 4     /* never double-buffer */

#define PLAT_FB_MAX_DIM 16384 /* largest width or height a geometry may give */

struct plat_srgb;

struct plat_fb_format {
	int xres, yres;   /* visible pixels */
	int bpp;          /* bits per pixel: 16, 24 or 32 */
	int stride;       /* bytes per line, >= xres * bpp / 8 */
	int r_off, r_len; /* bit position and length of each channel (1..8) */
	int g_off, g_len;
	int b_off, b_len;
};

struct plat_fb {
	struct plat_fb_format fmt;
	const char *path;
	int fd;                /* -1 for caller memory */
	unsigned char *mem;    /* first byte of the screen memory; NULL: pwrite */
	unsigned char *map;    /* what mmap returned (to unmap), or NULL */
	size_t map_len;
	int xoff, yoff;        /* visible origin in the virtual screen, pixels */
	int buffers;           /* 1, or 2 when panning between two frames */
	int back;              /* the hidden buffer (0 or 1) when double */
	int live;              /* before the first present: draw where it is seen */
	int kd_fd, kd_mode;    /* console fd and its mode to restore, or -1 */
	int is_device;         /* a real fbdev (ioctls work) */
	int err;               /* first errno of a failed write or read, else 0 */
	unsigned char *row;    /* one line, fmt.stride bytes (in the srgb block) */
	int img_w, img_h;      /* placement of the last image shown */
	int dw, dh, ox, oy;
	struct plat_srgb *srgb; /* exact sRGB encoding tables (srgb.h), with row */
	struct plat_tone tone; /* exposure and curve before the sRGB encode (plat_fb_set_tone) */
	uint32_t lut[3][256];  /* r, g, b byte -> its bits of a pixel (plat_fb_pack) */
};

/* Parses "WxHxBPP[:STRIDE]" (BPP 16, 24 or 32) into the plain-file layouts. */
int plat_fb_parse_geometry(const char *s, struct plat_fb_format *f, struct rt_err *e);
/* Opens a device (geometry NULL) or a plain file (geometry given); flags are
 * PLAT_FB_*. Errors: "PATH: cannot open: REASON" and
 * "PATH: unsupported pixel format: N bpp" (code 2). The screen is cleared. */
int plat_fb_open(struct plat_fb *fb, const char *path, const char *geometry, int flags,
		 struct rt_err *e);
/* Caller memory of fmt->stride * fmt->yres bytes, single buffered. */
int plat_fb_open_mem(struct plat_fb *fb, void *mem, const struct plat_fb_format *fmt, struct rt_err *e);
/* Shows the tile [x0,x1) x [y0,y1) of the img_w x img_h image rgb (linear
 * float RGB, top row first; only the tile's pixels are read). */
void plat_fb_show(struct plat_fb *fb, const float *rgb, int img_w, int img_h, int x0, int y0, int x1,
		  int y1);
/* Same from a tile buffer: tile points at pixel (x0,y0), rows tile_stride
 * pixels apart (3 floats each); for renderers that resolve one tile into a
 * scratch buffer. The tile must lie inside the image. */
void plat_fb_show_tile(struct plat_fb *fb, const float *tile, int tile_stride, int img_w, int img_h,
		       int x0, int y0, int x1, int y1);
/* Makes what was shown visible (pans when double buffered); 0 ok, -1 once
 * any write to the screen has failed. */
int plat_fb_present(struct plat_fb *fb);
/* Writes and mmap: a mapping is used where mmap works, pwrite() where it
 * fails (a device or file without mmap is not an error). A pwrite or pread
 * that fails (ENOSPC on /dev/full, EIO), or a plain file's map that cannot
 * be written back (msync), is remembered: plat_fb_failed says so at once
 * (the render stops), plat_fb_sync writes a plain file's map back and fails
 * with "PATH: framebuffer write failed: REASON" (code 1). plat_fb_open
 * fails the same way when clearing the screen fails. */
int plat_fb_failed(const struct plat_fb *fb);
/* What the screen does to radiance before the sRGB encode: --exposure and
 * --tonemap (plat.h); none until set. */
void plat_fb_set_tone(struct plat_fb *fb, const struct plat_tone *t);
int plat_fb_sync(struct plat_fb *fb, struct rt_err *e);
void plat_fb_close(struct plat_fb *fb);

/* Exposed for tests: a pixel value from 8-bit sRGB, and where an image goes. */
uint32_t plat_fb_pack(const struct plat_fb_format *f, unsigned r, unsigned g, unsigned b);
void plat_fb_place(const struct plat_fb_format *f, int img_w, int img_h, int *dw, int *dh, int *ox,
		   int *oy);

#endif
