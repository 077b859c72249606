/* ioshim.c - an LD_PRELOAD library that makes output writes fail midway.
 *
 * Files opened for writing whose path contains IOSHIM_MATCH (default
 * ".glint-", the pattern of glint's temporaries) are watched: once
 * IOSHIM_BYTES bytes (default 0) have been written to them, write() writes
 * what still fits and then fails with IOSHIM_ERRNO (a name: ENOSPC, the
 * default, EIO or EFBIG), as a full disk or a dying card would. With
 * IOSHIM_FSYNC=EIO (or another name) fsync() on a watched file fails
 * instead, after every write succeeded (the error a disk reports at
 * write-back). With IOSHIM_HANG=1 the first write to a watched file
 * blocks for good, so a test can SIGKILL glint with its temporary on disk.
 * pwrite() counts and fails the same way. Other files, stderr included, are
 * untouched.
 *
 * glint writes its output with write(2) itself (platform/file.c), not
 * through stdio, whose internal writes an LD_PRELOAD library cannot see.
 * Built like fbshim.so (Makefile: $(BUILD)/tests/ioshim.so), run with
 * LD_PRELOAD or under qemu-user with -E LD_PRELOAD=...; test-only code. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAX_FD 1024

static unsigned char watched[MAX_FD];
static long long written;

static int errno_named(const char *s, int def)
{
	if (!s || !*s)
		return def;
	if (!strcmp(s, "ENOSPC"))
		return ENOSPC;
	if (!strcmp(s, "EIO"))
		return EIO;
	if (!strcmp(s, "EFBIG"))
		return EFBIG;
	if (!strcmp(s, "EDQUOT"))
		return EDQUOT;
	return def;
}

static void watch(int fd, const char *path, int flags)
{
	const char *m = getenv("IOSHIM_MATCH");
	if (fd >= 0 && fd < MAX_FD)
		watched[fd] = (flags & (O_WRONLY | O_RDWR)) && strstr(path, m && *m ? m : ".glint-") != NULL;
}

typedef int (*open_fn)(const char *, int, ...);
typedef ssize_t (*write_fn)(int, const void *, size_t);
typedef int (*fd_fn)(int);
typedef ssize_t (*pwrite_fn)(int, const void *, size_t, off_t);
/* the next definition of name (libc's), looked up once */
#define REAL(name, type) static type real_##name; if (!real_##name) real_##name = (type)dlsym(RTLD_NEXT, #name)

/* open and open64 alike: libc's real one, then the file is watched */
static int open_watched(open_fn real, const char *path, int flags, va_list ap)
{
	mode_t mode = (flags & O_CREAT) ? (mode_t)va_arg(ap, unsigned) : 0;
	int fd = real(path, flags, mode);
	watch(fd, path, flags);
	return fd;
}

int open(const char *path, int flags, ...)
{
	REAL(open, open_fn);
	va_list ap;
	va_start(ap, flags);
	int fd = open_watched(real_open, path, flags, ap);
	va_end(ap);
	return fd;
}

int open64(const char *path, int flags, ...)
{
	REAL(open64, open_fn);
	va_list ap;
	va_start(ap, flags);
	int fd = open_watched(real_open64, path, flags, ap);
	va_end(ap);
	return fd;
}

/* How much of an n-byte write to a watched file goes through: n, what
 * still fits, or -1 (errno set) once the budget is spent. */
static ssize_t allowed(size_t n)
{
	if (getenv("IOSHIM_HANG"))
		for (;;)
			pause();
	const char *lim = getenv("IOSHIM_BYTES");
	long long room = (lim && *lim ? atoll(lim) : 0) - written;
	if (getenv("IOSHIM_FSYNC") || room >= (long long)n)
		return (ssize_t)n;
	if (room > 0)   /* what fits, then the error on the next call */
		return (ssize_t)room;
	errno = errno_named(getenv("IOSHIM_ERRNO"), ENOSPC);
	return -1;
}

ssize_t write(int fd, const void *buf, size_t n)
{
	REAL(write, write_fn);
	if (fd < 0 || fd >= MAX_FD || !watched[fd])
		return real_write(fd, buf, n);
	ssize_t ok = allowed(n);
	if (ok < 0)
		return -1;
	ssize_t k = real_write(fd, buf, (size_t)ok);
	written += k > 0 ? k : 0;
	return k;
}

/* pwrite too: the framebuffer's path when mmap is refused (with fbshim.so
 * ahead of this library, the fake /dev/fb0's backing file is watched) */
ssize_t pwrite(int fd, const void *buf, size_t n, off_t at)
{
	REAL(pwrite, pwrite_fn);
	if (fd < 0 || fd >= MAX_FD || !watched[fd])
		return real_pwrite(fd, buf, n, at);
	ssize_t ok = allowed(n);
	if (ok < 0)
		return -1;
	ssize_t k = real_pwrite(fd, buf, (size_t)ok, at);
	written += k > 0 ? k : 0;
	return k;
}

int fsync(int fd)
{
	REAL(fsync, fd_fn);
	if (fd >= 0 && fd < MAX_FD && watched[fd] && getenv("IOSHIM_FSYNC")) {
		errno = errno_named(getenv("IOSHIM_FSYNC"), EIO);
		return -1;
	}
	return real_fsync(fd);
}

int close(int fd)
{
	REAL(close, fd_fn);
	if (fd >= 0 && fd < MAX_FD)
		watched[fd] = 0;
	return real_close(fd);
}
