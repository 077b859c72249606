/* file.c - line reading, whole-file reads and atomic writes; the arena's block. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE   /* madvise */
#include "plat.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

int plat_lines_open(struct plat_lines *l, const char *path, struct rt_err *e)
{
	struct stat st;
	l->lineno = 0;
	l->path = path;
	l->bytes = 0;
	l->pos = l->len = 0;
	l->eof = 0;
	l->fp = fopen(path, "rb");
	if (!l->fp)
		return rt_fail(e, "%s: cannot open: %s", path, strerror(errno));
	if (fstat(fileno(l->fp), &st) == 0) {
		const char *bad = S_ISDIR(st.st_mode) ? "is a directory" : NULL;
		if (S_ISREG(st.st_mode) && (uint64_t)st.st_size > PLAT_TEXT_MAX)
			bad = "larger than " PLAT_TEXT_MAX_TEXT;
		if (bad) {
			plat_lines_close(l);
			return rt_fail(e, "%s: cannot open: %s", path, bad);
		}
	}
	return 0;
}

/* Moves the unread bytes to the front and reads more behind them (always
 * leaving one byte free for the terminator of a last line without newline). */
static int lines_fill(struct plat_lines *l, struct rt_err *e)
{
	size_t have = l->len - l->pos;
	memmove(l->buf, l->buf + l->pos, have);
	l->pos = 0;
	l->len = have;
	size_t r = fread(l->buf + have, 1, sizeof l->buf - 1 - have, l->fp);
	l->len += r;
	l->bytes += r;
	if (l->bytes > PLAT_TEXT_MAX)
		return rt_fail(e, "%s:%d: file larger than " PLAT_TEXT_MAX_TEXT, l->path, l->lineno + 1);
	if (r == 0) {
		if (ferror((FILE *)l->fp))
			return rt_fail_rt(e, "%s:%d: read error: %s", l->path, l->lineno + 1, strerror(errno));
		l->eof = 1;
	}
	return 0;
}

/* The buffer holds two lines' worth, so a whole line (or the proof that it
 * is too long) is always in it after one fill. One pass over the bytes finds
 * the newline and refuses what a text file never holds: NUL (C strings end
 * there, so it would silently cut the line) and the other C0 controls except
 * tab, VT, FF and CR, and DEL. */
int plat_lines_next(struct plat_lines *l, const char **line, struct rt_err *e)
{
	for (;;) {
		char *s = l->buf + l->pos, *end = l->buf + l->len;
		size_t room = (size_t)(end - s) < PLAT_LINE_MAX ? (size_t)(end - s) : PLAT_LINE_MAX;
		char *p = s, *stop = s + room;
		for (; p < stop; p++) {
			unsigned char c = (unsigned char)*p;
			if (c >= 0x20 && c != 0x7f)
				continue;
			if (c == '\n')
				break;
			if (c == '\0')
				return rt_fail(e, "%s:%d: NUL byte", l->path, l->lineno + 1);
			if (c != '\t' && c != '\r' && c != '\v' && c != '\f')
				return rt_fail(e, "%s:%d: control byte 0x%02x (not a text file)", l->path,
					       l->lineno + 1, c);
		}
		size_t n = (size_t)(p - s);
		int nl = p < end && *p == '\n';
		if (n >= PLAT_LINE_MAX)
			return rt_fail(e, "%s:%d: line longer than %d bytes", l->path, l->lineno + 1, PLAT_LINE_MAX - 1);
		if (nl || l->eof) {
			if (!nl && n == 0)
				return 0;
			l->pos += n + (size_t)nl;
			l->lineno++;
			while (n > 0 && s[n - 1] == '\r')
				n--;
			s[n] = '\0';
			*line = s;
			return 1;
		}
		if (lines_fill(l, e))
			return -1;
	}
}

void plat_lines_close(struct plat_lines *l)
{
	if (l->fp)
		fclose(l->fp);
	l->fp = NULL;
}

int plat_file_size(const char *path, size_t *size, struct rt_err *e)
{
	struct stat st;
	if (stat(path, &st) != 0)
		return rt_fail(e, "%s: cannot open: %s", path, strerror(errno));
	if (!S_ISREG(st.st_mode))
		return rt_fail(e, "%s: not a regular file", path);
	*size = (size_t)st.st_size;
	return 0;
}

int plat_file_read(const char *path, void *buf, size_t cap, size_t *len, struct rt_err *e)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return rt_fail(e, "%s: cannot open: %s", path, strerror(errno));
	size_t n = fread(buf, 1, cap, f);
	int bad = ferror(f);
	int more = (n == cap) && fgetc(f) != EOF;
	fclose(f);
	if (bad)
		return rt_fail_rt(e, "%s: read error", path);
	if (more)
		return rt_fail(e, "%s: larger than %zu bytes", path, cap);
	*len = n;
	return 0;
}

struct plat_out {
	FILE *fp;
	int failed;
};

int plat_out_write(struct plat_out *o, const void *data, size_t n)
{
	if (o->failed || fwrite(data, 1, n, o->fp) != n)
		o->failed = 1;
	return o->failed ? -1 : 0;
}

int plat_write_atomic(const char *path, plat_writer fn, void *ctx, struct rt_err *e)
{
	char tmp[4096];
	if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof tmp)
		return rt_fail(e, "%s: path too long", path);
	struct plat_out o = { fopen(tmp, "wb"), 0 };
	if (!o.fp)
		return rt_fail(e, "%s: cannot write: %s", path, strerror(errno));
	int rc = fn(&o, ctx);
	int err = errno;
	if (fflush(o.fp) != 0 || ferror(o.fp))
		o.failed = 1, err = errno;
	if (fclose(o.fp) != 0)
		o.failed = 1, err = errno;
	if (rc != 0 || o.failed) {
		remove(tmp);
		return rt_fail_rt(e, "%s: write failed: %s", path, strerror(err));
	}
	if (rename(tmp, path) != 0) {
		err = errno;
		remove(tmp);
		return rt_fail(e, "%s: cannot write: %s", path, strerror(err));
	}
	return 0;
}

int plat_check_writable(const char *path, struct rt_err *e)
{
	char tmp[4096];
	if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof tmp)
		return rt_fail(e, "%s: path too long", path);
	FILE *f = fopen(tmp, "wb");
	if (!f)
		return rt_fail(e, "%s: cannot write: %s", path, strerror(errno));
	fclose(f);
	remove(tmp);
	return 0;
}

/* A block of 2 MiB or more is aligned to 2 MiB and offered to the kernel
 * for transparent huge pages (Linux's madvise; elsewhere, or where THP is
 * off, it stays a plain block): the BVH, the scene and the ray batches then
 * take a few TLB entries in place of hundreds. */
void *plat_mem_alloc(size_t size)
{
#ifdef MADV_HUGEPAGE
	const size_t huge = (size_t)2 << 20;
	if (size >= huge) {
		void *p;
		if (posix_memalign(&p, huge, size))
			return NULL;
		(void)madvise(p, size & ~(huge - 1), MADV_HUGEPAGE);   /* a hint: its failure changes nothing */
		return p;
	}
#endif
	return malloc(size ? size : 1);
}

void plat_mem_free(void *p)
{
	free(p);
}
