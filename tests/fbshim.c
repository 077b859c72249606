/* fbshim.c - an LD_PRELOAD library that fakes a Linux framebuffer device.
 *
 * Opening FBSHIM_DEV (default /dev/fb0) opens FBSHIM_FILE instead (created
 * and sized to stride * yres_virtual); FBIOGET_VSCREENINFO/FSCREENINFO on it
 * answer from the environment, FBIOPAN_DISPLAY records the new yoffset, and
 * mmap fails with ENODEV when FBSHIM_NOMMAP=1 (to reach the pwrite path).
 * /dev/tty0 is faked too (backed by /dev/null) so KDGETMODE/KDSETMODE can be
 * observed. Events are appended to FBSHIM_LOG as lines "pan Y", "kd MODE".
 *
 *   FBSHIM_FORMAT  rgb565 | bgr565 | bgr24 (blue lowest byte) | rgb24 (red
 *                  lowest) | xrgb8888 | xbgr8888 | pal8      (default xrgb8888)
 *   FBSHIM_W, FBSHIM_H        visible size (default 64x48)
 *   FBSHIM_STRIDE             bytes per line (default W * bytes per pixel)
 *   FBSHIM_VIRT               virtual height in screens, 1 or 2 (default 1)
 *   FBSHIM_PANSTEP            ypanstep (default 1; 0 = cannot pan)
 *   FBSHIM_YOFFSET            initial yoffset (default 0)
 *
 * Built for the target like glint (Makefile: $(BUILD)/tests/fbshim.so) and
 * run natively with LD_PRELOAD, or under qemu-user with -E LD_PRELOAD=...:
 * the guest's loader preloads it, so the fake lives inside the emulated
 * process and qemu never sees an fb ioctl. Test-only code. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <linux/kd.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

static int fb_fd = -1, tty_fd = -1, kd_mode = KD_TEXT;
static struct fb_var_screeninfo var;
static struct fb_fix_screeninfo fix;

static long env_long(const char *name, long def)
{
	const char *s = getenv(name);
	return s && *s ? strtol(s, NULL, 10) : def;
}

static void logf_(const char *fmt, long v)
{
	const char *path = getenv("FBSHIM_LOG");
	if (!path)
		return;
	FILE *f = fopen(path, "a");
	if (f) {
		fprintf(f, fmt, v);
		fclose(f);
	}
}

static void setup(void)
{
	const char *fmt = getenv("FBSHIM_FORMAT");
	if (!fmt)
		fmt = "xrgb8888";
	memset(&var, 0, sizeof var);
	memset(&fix, 0, sizeof fix);
	int bpp = 32, ro = 16, go = 8, bo = 0, rl = 8, gl = 8, bl = 8;
	fix.visual = FB_VISUAL_TRUECOLOR;
	if (!strcmp(fmt, "rgb565"))
		bpp = 16, ro = 11, go = 5, bo = 0, rl = 5, gl = 6, bl = 5;
	else if (!strcmp(fmt, "bgr565"))
		bpp = 16, ro = 0, go = 5, bo = 11, rl = 5, gl = 6, bl = 5;
	else if (!strcmp(fmt, "bgr24"))
		bpp = 24, ro = 16, go = 8, bo = 0;
	else if (!strcmp(fmt, "rgb24"))
		bpp = 24, ro = 0, go = 8, bo = 16;
	else if (!strcmp(fmt, "xbgr8888"))
		ro = 0, go = 8, bo = 16;
	else if (!strcmp(fmt, "pal8"))
		bpp = 8, ro = go = bo = 0, fix.visual = FB_VISUAL_PSEUDOCOLOR;
	var.xres = var.xres_virtual = (unsigned)env_long("FBSHIM_W", 64);
	var.yres = (unsigned)env_long("FBSHIM_H", 48);
	var.yres_virtual = var.yres * (unsigned)env_long("FBSHIM_VIRT", 1);
	var.yoffset = (unsigned)env_long("FBSHIM_YOFFSET", 0);
	var.bits_per_pixel = (unsigned)bpp;
	var.red.offset = (unsigned)ro, var.red.length = (unsigned)rl;
	var.green.offset = (unsigned)go, var.green.length = (unsigned)gl;
	var.blue.offset = (unsigned)bo, var.blue.length = (unsigned)bl;
	if (bpp == 32)
		var.transp.offset = 24, var.transp.length = 0;
	fix.type = FB_TYPE_PACKED_PIXELS;
	fix.line_length = (unsigned)env_long("FBSHIM_STRIDE", (long)var.xres * bpp / 8);
	fix.smem_len = fix.line_length * var.yres_virtual;
	fix.ypanstep = (unsigned short)env_long("FBSHIM_PANSTEP", 1);
	snprintf(fix.id, sizeof fix.id, "fbshim");
}

static int is_dev(const char *path)
{
	const char *dev = getenv("FBSHIM_DEV");
	return strcmp(path, dev && *dev ? dev : "/dev/fb0") == 0;
}

typedef int (*open_fn)(const char *, int, ...);

static int fake_open(const char *path, int flags, mode_t mode, const char *real)
{
	open_fn next = (open_fn)dlsym(RTLD_NEXT, real);
	if (is_dev(path)) {
		const char *file = getenv("FBSHIM_FILE");
		if (!file) {
			errno = ENOENT;
			return -1;
		}
		setup();
		int fd = next(file, O_RDWR | O_CREAT | (flags & O_CLOEXEC), 0644);
		if (fd >= 0) {
			if (ftruncate(fd, (off_t)fix.smem_len) != 0) {
				close(fd);
				return -1;
			}
			fb_fd = fd;
		}
		return fd;
	}
	if (strcmp(path, "/dev/tty0") == 0) {
		int fd = next("/dev/null", O_RDWR | (flags & O_CLOEXEC), 0);
		if (fd >= 0)
			tty_fd = fd;
		return fd;
	}
	return next(path, flags, mode);
}

#define OPEN_WRAPPER(name)                                   \
	int name(const char *path, int flags, ...)           \
	{                                                    \
		mode_t mode = 0;                             \
		if (flags & (O_CREAT | O_TMPFILE)) {         \
			va_list ap;                          \
			va_start(ap, flags);                 \
			mode = (mode_t)va_arg(ap, int);      \
			va_end(ap);                          \
		}                                            \
		return fake_open(path, flags, mode, #name);  \
	}
OPEN_WRAPPER(open)
OPEN_WRAPPER(open64)

int __open_2(const char *path, int flags)
{
	return fake_open(path, flags, 0, "__open_2");
}

int __open64_2(const char *path, int flags)
{
	return fake_open(path, flags, 0, "__open64_2");
}

int openat(int dirfd, const char *path, int flags, ...)
{
	mode_t mode = 0;
	if (flags & (O_CREAT | O_TMPFILE)) {
		va_list ap;
		va_start(ap, flags);
		mode = (mode_t)va_arg(ap, int);
		va_end(ap);
	}
	if (is_dev(path) || strcmp(path, "/dev/tty0") == 0)
		return fake_open(path, flags, mode, "open");
	int (*next)(int, const char *, int, ...) = (int (*)(int, const char *, int, ...))dlsym(RTLD_NEXT, "openat");
	return next(dirfd, path, flags, mode);
}

int close(int fd)
{
	if (fd == fb_fd)
		fb_fd = -1;
	if (fd == tty_fd)
		tty_fd = -1;
	int (*next)(int) = (int (*)(int))dlsym(RTLD_NEXT, "close");
	return next(fd);
}

int ioctl(int fd, unsigned long req, ...)
{
	va_list ap;
	va_start(ap, req);
	void *arg = va_arg(ap, void *);
	va_end(ap);
	if (fd >= 0 && fd == fb_fd) {
		switch (req) {
		case FBIOGET_VSCREENINFO:
			memcpy(arg, &var, sizeof var);
			return 0;
		case FBIOGET_FSCREENINFO:
			memcpy(arg, &fix, sizeof fix);
			return 0;
		case FBIOPAN_DISPLAY: {
			const struct fb_var_screeninfo *v = arg;
			if (fix.ypanstep == 0 || v->yoffset % fix.ypanstep || v->yoffset + var.yres > var.yres_virtual) {
				errno = EINVAL;
				return -1;
			}
			var.yoffset = v->yoffset;
			logf_("pan %ld\n", (long)v->yoffset);
			return 0;
		}
		default:
			errno = ENOTTY;
			return -1;
		}
	}
	if (fd >= 0 && fd == tty_fd) {
		if (req == KDGETMODE) {
			*(int *)arg = kd_mode;
			return 0;
		}
		if (req == KDSETMODE) {
			kd_mode = (int)(long)arg;
			logf_("kd %ld\n", (long)kd_mode);
			return 0;
		}
		errno = ENOTTY;
		return -1;
	}
	int (*next)(int, unsigned long, ...) = (int (*)(int, unsigned long, ...))dlsym(RTLD_NEXT, "ioctl");
	return next(fd, req, arg);
}

typedef void *(*mmap_fn)(void *, size_t, int, int, int, off_t);

static void *fake_mmap(void *addr, size_t len, int prot, int flags, int fd, off_t off, const char *real)
{
	if (fd >= 0 && fd == fb_fd && env_long("FBSHIM_NOMMAP", 0)) {
		errno = ENODEV;
		return MAP_FAILED;
	}
	mmap_fn next = (mmap_fn)dlsym(RTLD_NEXT, real);
	return next(addr, len, prot, flags, fd, off);
}

void *mmap(void *addr, size_t len, int prot, int flags, int fd, off_t off)
{
	return fake_mmap(addr, len, prot, flags, fd, off, "mmap");
}

void *mmap64(void *addr, size_t len, int prot, int flags, int fd, off64_t off)
{
	if (fd >= 0 && fd == fb_fd && env_long("FBSHIM_NOMMAP", 0)) {
		errno = ENODEV;
		return MAP_FAILED;
	}
	void *(*next)(void *, size_t, int, int, int, off64_t) =
		(void *(*)(void *, size_t, int, int, int, off64_t))dlsym(RTLD_NEXT, "mmap64");
	return next(addr, len, prot, flags, fd, off);
}
