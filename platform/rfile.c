/* rfile.c - binary reads at offsets, for part files (merge).
 *
 * stdio with fseeko: the size is taken once at open, and a read is exact or
 * an error, so callers never see short reads. */
#define _POSIX_C_SOURCE 200809L
#include "plat.h"
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

int plat_rfile_open(struct plat_rfile *f, const char *path, struct rt_err *e)
{
	f->path = path;
	f->size = 0;
	FILE *fp = fopen(path, "rb");
	f->fp = fp;
	if (!fp)
		return rt_fail(e, "%s: cannot open: %s", path, strerror(errno));
	struct stat st;
	if (fstat(fileno(fp), &st) != 0 || !S_ISREG(st.st_mode)) {
		fclose(fp);
		f->fp = NULL;
		return rt_fail(e, "%s: not a regular file", path);
	}
	f->size = (uint64_t)st.st_size;
	return 0;
}

int plat_rfile_read(struct plat_rfile *f, uint64_t off, void *buf, size_t n, struct rt_err *e)
{
	if (off > f->size || n > f->size - off)
		return rt_fail(e, "%s: truncated (needs %llu bytes, has %llu)", f->path,
			       (unsigned long long)(off + n), (unsigned long long)f->size);
	if (fseeko(f->fp, (off_t)off, SEEK_SET) != 0 || fread(buf, 1, n, f->fp) != n)
		return rt_fail_rt(e, "%s: read error: %s", f->path, strerror(errno));
	return 0;
}

void plat_rfile_close(struct plat_rfile *f)
{
	if (f->fp)
		fclose(f->fp);
	f->fp = NULL;
}
