/* file.c - line reading, whole-file reads and atomic writes; the arena's block. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE   /* madvise */
/* 64-bit inode numbers and sizes on 32-bit targets too: without it, on armv7
 * readdir and stat fail with EOVERFLOW on a file system with large inode
 * numbers (seen under qemu-arm on the 64-bit host) */
#define _FILE_OFFSET_BITS 64
#include "plat.h"
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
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

/* --- Atomic writes ---
 *
 * The image goes to a temporary beside the target, DIR/.NAME.glint-PID-XXXXXX
 * (hidden; "glint" and the writer's pid make it recognisable, six random
 * characters make it unpredictable), created with O_CREAT | O_EXCL |
 * O_NOFOLLOW: an existing file or a planted symlink of that name is never
 * opened, so another user of a shared folder cannot aim the write at a file
 * of theirs choosing (the old PATH.tmp.PID opened with fopen followed such
 * a link and truncated its target). The temporary gets the target's
 * permission bits when the target exists (rewriting a private image keeps
 * it private), else 0666 less the umask, as fopen would. It is written with
 * write(2) from a buffer here (so ENOSPC, EIO and EFBIG reach us as errno,
 * not hidden in stdio), fsync'ed, then renamed over the target: after a
 * crash or power loss the name holds the old file or the whole new one,
 * never an empty or partial file (rename alone does not order the data
 * before the name on every file system; the fsync costs milliseconds once
 * per render, which on the SD cards of the boards glint targets is cheap
 * insurance). The folder is not fsync'ed: that only decides which of two
 * whole files survives a crash. Any failure removes the temporary and
 * leaves the target as it was.
 *
 * A temporary whose writer died without cleaning up (SIGKILL, power loss)
 * is removed by the next plat_check_writable of the same target: only names
 * of exactly this pattern for this target, regular files owned by us, whose
 * pid no longer runs (kill(pid, 0) says ESRCH) or is our own (a pid reused
 * after a reboot or in another container). A live writer's temporary, and
 * any other file, is never touched. */

#define TMP_TAG ".glint-"
#define TMP_RANDOM 6

struct plat_out {
	int fd;
	int err;                 /* first errno, 0 while all is well */
	size_t len;              /* bytes waiting in buf */
	unsigned char buf[1 << 16];
};

static int out_flush(struct plat_out *o)
{
	size_t at = 0;
	while (o->err == 0 && at < o->len) {
		ssize_t k = write(o->fd, o->buf + at, o->len - at);
		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			o->err = k < 0 ? errno : EIO;
		else
			at += (size_t)k;
	}
	o->len = 0;
	return o->err ? -1 : 0;
}

int plat_out_write(struct plat_out *o, const void *data, size_t n)
{
	const unsigned char *p = data;
	while (o->err == 0 && n > 0) {
		size_t room = sizeof o->buf - o->len;
		size_t k = n < room ? n : room;
		memcpy(o->buf + o->len, p, k);
		o->len += k, p += k, n -= k;
		if (o->len == sizeof o->buf)
			out_flush(o);
	}
	return o->err ? -1 : 0;
}

/* Splits path into its folder ("." when none) and its last name. */
static int split_path(const char *path, char *dir, size_t cap, const char **name)
{
	const char *slash = strrchr(path, '/');
	if (!slash) {
		*name = path;
		return snprintf(dir, cap, ".") >= (int)cap ? -1 : 0;
	}
	*name = slash + 1;
	size_t n = slash == path ? 1 : (size_t)(slash - path);
	if (n >= cap)
		return -1;
	memcpy(dir, path, n);
	dir[n] = '\0';
	return 0;
}

/* Random characters for a temporary's name: /dev/urandom, else the clock
 * and a counter (O_EXCL keeps a guessed name harmless either way). */
static void random_chars(char *out, int n)
{
	static const char set[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
	static unsigned counter;
	unsigned char r[16] = { 0 };
	int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
	ssize_t got = fd >= 0 ? read(fd, r, sizeof r) : -1;
	if (fd >= 0)
		close(fd);
	if (got != (ssize_t)sizeof r) {
		struct timespec ts;
		clock_gettime(CLOCK_REALTIME, &ts);
		uint64_t x = (uint64_t)ts.tv_nsec ^ (uint64_t)ts.tv_sec << 30 ^ (uint64_t)getpid() << 40 ^ ++counter;
		for (int i = 0; i < (int)sizeof r; i++) {
			x ^= x >> 12, x ^= x << 25, x ^= x >> 27;   /* xorshift64* (Vigna 2016) */
			r[i] = (unsigned char)((x * 0x2545F4914F6CDD1Dull) >> 56);
		}
	}
	for (int i = 0; i < n; i++)
		out[i] = set[r[i] % (sizeof set - 1)];
	out[n] = '\0';
}

/* Creates the temporary for path: its name in tmp, an fd open for writing,
 * or -1 with errno set. */
static int tmp_create(const char *path, char *tmp, size_t cap)
{
	char dir[4096];
	const char *name;
	if (split_path(path, dir, sizeof dir, &name) != 0 || !*name) {
		errno = ENAMETOOLONG;
		return -1;
	}
	struct stat st;
	int keep_mode = stat(path, &st) == 0 && S_ISREG(st.st_mode);
	for (int attempt = 0; attempt < 100; attempt++) {
		char rnd[TMP_RANDOM + 1];
		random_chars(rnd, TMP_RANDOM);
		if (snprintf(tmp, cap, "%s/.%s" TMP_TAG "%ld-%s", dir, name, (long)getpid(), rnd) >= (int)cap) {
			errno = ENAMETOOLONG;
			return -1;
		}
		int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
		if (fd < 0 && errno == EEXIST)
			continue;
		if (fd >= 0 && keep_mode && fchmod(fd, st.st_mode & 0777) != 0) {
			int err = errno;
			close(fd);
			unlink(tmp);
			errno = err;
			return -1;
		}
		return fd;
	}
	errno = EEXIST;
	return -1;
}

/* 1 when entry is a temporary of target_name (.NAME.glint-PID-XXXXXX), its
 * writer's pid in *pid. */
static int tmp_match(const char *entry, const char *target_name, long *pid)
{
	size_t n = strlen(target_name), tag = strlen(TMP_TAG);
	if (entry[0] != '.' || strncmp(entry + 1, target_name, n) != 0 || strncmp(entry + 1 + n, TMP_TAG, tag) != 0)
		return 0;
	const char *p = entry + 1 + n + tag;
	long v = 0;
	int digits = 0;
	while (*p >= '0' && *p <= '9' && digits < 10)
		v = v * 10 + (*p++ - '0'), digits++;
	if (digits == 0 || *p++ != '-' || strlen(p) != TMP_RANDOM)
		return 0;
	for (; *p; p++)
		if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9')))
			return 0;
	*pid = v;
	return 1;
}

int plat_tmp_is_stale(const char *entry, const char *target_name)
{
	long pid;
	if (!tmp_match(entry, target_name, &pid))
		return 0;
	if (pid == (long)getpid())
		return 1;
	return pid <= 0 || (kill((pid_t)pid, 0) != 0 && errno == ESRCH);
}

/* Removes the stale temporaries of path (see above); best effort. */
static void tmp_clean(const char *path)
{
	char dir[4096], full[8192];
	const char *name;
	if (split_path(path, dir, sizeof dir, &name) != 0 || !*name)
		return;
	DIR *d = opendir(dir);
	if (!d)
		return;
	struct dirent *de;
	while ((de = readdir(d)) != NULL) {
		if (!plat_tmp_is_stale(de->d_name, name))
			continue;
		struct stat st;
		if (snprintf(full, sizeof full, "%s/%s", dir, de->d_name) >= (int)sizeof full)
			continue;
		if (lstat(full, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == geteuid())
			unlink(full);
	}
	closedir(d);
}

int plat_stdout_is_tty(void)
{
	return isatty(1);
}

/* Standard output: no temporary, the bytes go as they come. */
static int write_stdout(plat_writer fn, void *ctx, struct plat_out *o, struct rt_err *e)
{
	o->fd = 1;
	o->err = 0;
	o->len = 0;
	int rc = fn(o, ctx);
	out_flush(o);
	if (rc != 0 || o->err)
		return rt_fail_rt(e, "standard output: write failed: %s", strerror(o->err ? o->err : EIO));
	return 0;
}

int plat_write_atomic(const char *path, plat_writer fn, void *ctx, struct rt_err *e)
{
	char tmp[8192];
	static struct plat_out o;   /* 64 KiB: off the stack; writes happen on one thread */
	if (strcmp(path, PLAT_STDOUT) == 0)
		return write_stdout(fn, ctx, &o, e);
	o.fd = tmp_create(path, tmp, sizeof tmp);
	if (o.fd < 0)
		return rt_fail_rt(e, "%s: cannot write: %s", path, strerror(errno));
	o.err = 0;
	o.len = 0;
	int rc = fn(&o, ctx);
	if (out_flush(&o) == 0 && fsync(o.fd) != 0 && errno != EINVAL)
		o.err = errno;   /* EINVAL: a file system that cannot sync; nothing to wait for */
	if (close(o.fd) != 0 && o.err == 0 && errno != EINTR)
		o.err = errno;
	if (rc != 0 || o.err) {
		unlink(tmp);
		return rt_fail_rt(e, "%s: write failed: %s", path, strerror(o.err ? o.err : EIO));
	}
	if (rename(tmp, path) != 0) {
		int err = errno;
		unlink(tmp);
		return rt_fail_rt(e, "%s: cannot write: %s", path, strerror(err));
	}
	return 0;
}

int plat_check_writable(const char *path, struct rt_err *e)
{
	struct stat st;
	if (strcmp(path, PLAT_STDOUT) == 0)
		return fcntl(1, F_GETFL) == -1 ? rt_fail(e, "standard output: cannot write: it is closed") : 0;
	if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
		return rt_fail(e, "%s: cannot write: is a directory", path);
	/* the rename would put a plain file in place of a device or a pipe
	 * (as root, /dev/null itself) */
	if (stat(path, &st) == 0 && !S_ISREG(st.st_mode))
		return rt_fail(e, "%s: cannot write: not a regular file", path);
	tmp_clean(path);
	char tmp[8192];
	int fd = tmp_create(path, tmp, sizeof tmp);
	if (fd < 0)
		return rt_fail(e, "%s: cannot write: %s", path, strerror(errno));
	close(fd);
	unlink(tmp);
	return 0;
}

void plat_io_init(void)
{
	/* over RLIMIT_FSIZE a write then fails with EFBIG, which is reported and
	 * cleaned up, where SIGXFSZ's default action would kill glint and leave
	 * the temporary behind */
	signal(SIGXFSZ, SIG_IGN);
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
