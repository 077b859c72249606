/* merge.c - part files and `glint merge` (see merge.h for the manual). */
#include "merge.h"
#include "arena.h"
#include "../platform/plat.h"
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define PART_HEAD_MAX 96   /* "PF\n" + two sizes + scale: far below this */
#define PART_TRAILER_MAX 96
#define MERGE_DIM_MAX 65536

struct part {
	const char *path;
	int x0, y0, x1, y1, W, H;
	uint64_t data;    /* byte offset of the pixels */
	int swap;         /* file floats are of the other byte order */
};

static int host_little_endian(void)
{
	const uint16_t one = 1;
	unsigned char b;
	memcpy(&b, &one, 1);
	return b == 1;
}

/* --- tiny parsers (src/ has no strtol) --- */

static int is_space(char c)
{
	return c == ' ' || c == '\n' || c == '\r' || c == '\t';
}

/* Non-negative decimal int at *p (advanced); -1 when none or too large. */
static long parse_uint(const char **p)
{
	const char *s = *p;
	long v = 0;
	if (*s < '0' || *s > '9')
		return -1;
	while (*s >= '0' && *s <= '9') {
		v = v * 10 + (*s++ - '0');
		if (v > 1000000000L)
			return -1;
	}
	*p = s;
	return v;
}

/* PFM header in buf[0..n): "PF" ws W ws H ws SCALE, then exactly one
 * whitespace byte. Fills w, h, the sign of the scale and the header length. */
static int parse_pfm_head(const char *buf, size_t n, long *w, long *h, int *neg, size_t *len)
{
	char tmp[PART_HEAD_MAX + 1];
	if (n > PART_HEAD_MAX)
		n = PART_HEAD_MAX;
	memcpy(tmp, buf, n);
	tmp[n] = '\0';
	const char *p = tmp;
	if (p[0] != 'P' || p[1] != 'F' || !is_space(p[2]))
		return -1;
	p += 2;
	while (is_space(*p))
		p++;
	if ((*w = parse_uint(&p)) < 1 || !is_space(*p))
		return -1;
	while (is_space(*p))
		p++;
	if ((*h = parse_uint(&p)) < 1 || !is_space(*p))
		return -1;
	while (is_space(*p))
		p++;
	*neg = *p == '-';
	if (*p == '-' || *p == '+')
		p++;
	int digits = 0, nonzero = 0;
	while ((*p >= '0' && *p <= '9') || *p == '.') {
		digits += *p != '.';
		nonzero |= *p >= '1' && *p <= '9';
		p++;
	}
	if (!digits || !nonzero || !is_space(*p))
		return -1;
	*len = (size_t)(p - tmp) + 1;
	return 0;
}

/* Reads a part's header and trailer (not its pixels). */
static int part_read_head(struct part *pt, const char *path, struct rt_err *e)
{
	struct plat_rfile f;
	if (plat_rfile_open(&f, path, e))
		return -1;
	char head[PART_HEAD_MAX];
	size_t n = f.size < PART_HEAD_MAX ? (size_t)f.size : PART_HEAD_MAX;
	long w, h;
	int neg;
	size_t hl;
	if (plat_rfile_read(&f, 0, head, n, e) || parse_pfm_head(head, n, &w, &h, &neg, &hl)) {
		plat_rfile_close(&f);
		return rt_fail(e, "%s: not a colour PFM (a glint part file)", path);
	}
	if (w > MERGE_DIM_MAX || h > MERGE_DIM_MAX) {
		plat_rfile_close(&f);
		return rt_fail(e, "%s: %ldx%ld is larger than %d pixels a side", path, w, h, MERGE_DIM_MAX);
	}
	uint64_t data_end = (uint64_t)hl + 12u * (uint64_t)w * (uint64_t)h;
	if (f.size < data_end) {
		plat_rfile_close(&f);
		return rt_fail(e, "%s: truncated: %ldx%ld pixels need %llu bytes, file has %llu", path, w, h,
			       (unsigned long long)data_end, (unsigned long long)f.size);
	}
	pt->path = path;
	pt->data = hl;
	pt->swap = neg != host_little_endian();
	uint64_t tl = f.size - data_end;
	if (tl == 0) {
		/* a plain PFM: the whole image */
		pt->x0 = pt->y0 = 0;
		pt->x1 = pt->W = (int)w;
		pt->y1 = pt->H = (int)h;
		plat_rfile_close(&f);
		return 0;
	}
	char tr[PART_TRAILER_MAX + 1];
	if (tl > PART_TRAILER_MAX) {
		plat_rfile_close(&f);
		return rt_fail(e, "%s: %llu unexpected bytes after the pixels (not a glint part)", path,
			       (unsigned long long)tl);
	}
	int rc = plat_rfile_read(&f, data_end, tr, (size_t)tl, e);
	plat_rfile_close(&f);
	if (rc)
		return -1;
	tr[tl] = '\0';
	const char *p = tr;
	long v[6];
	int ok = strncmp(p, "GLINTPART ", 10) == 0 && memchr(tr, '\0', (size_t)tl) == NULL;
	p += 10;
	for (int i = 0; ok && i < 6; i++) {
		if (i > 0 && *p++ != ' ')
			ok = 0;
		else if ((v[i] = parse_uint(&p)) < 0)
			ok = 0;
	}
	if (ok && !(*p == '\0' || (p[0] == '\n' && p[1] == '\0')))
		ok = 0;
	if (!ok)
		return rt_fail(e, "%s: bad part trailer (want 'GLINTPART x0 y0 x1 y1 W H')", path);
	if (v[4] < 1 || v[5] < 1 || v[4] > MERGE_DIM_MAX || v[5] > MERGE_DIM_MAX || v[0] >= v[2] ||
	    v[1] >= v[3] || v[2] > v[4] || v[3] > v[5])
		return rt_fail(e, "%s: region %ld,%ld,%ld,%ld is not inside its %ldx%ld image", path, v[0], v[1],
			       v[2], v[3], v[4], v[5]);
	if (v[2] - v[0] != w || v[3] - v[1] != h)
		return rt_fail(e, "%s: region %ld,%ld,%ld,%ld is %ldx%ld but the PFM holds %ldx%ld", path, v[0],
			       v[1], v[2], v[3], v[2] - v[0], v[3] - v[1], w, h);
	pt->x0 = (int)v[0], pt->y0 = (int)v[1], pt->x1 = (int)v[2], pt->y1 = (int)v[3];
	pt->W = (int)v[4], pt->H = (int)v[5];
	return 0;
}

static int overlap(const struct part *a, const struct part *b)
{
	return a->x0 < b->x1 && b->x0 < a->x1 && a->y0 < b->y1 && b->y0 < a->y1;
}

static int covered(const struct part *pt, int n, int x, int y)
{
	for (int i = 0; i < n; i++)
		if (x >= pt[i].x0 && x < pt[i].x1 && y >= pt[i].y0 && y < pt[i].y1)
			return 1;
	return 0;
}

/* With no overlaps and too little area, the uncovered pixel first in row
 * order has a left neighbour that is covered (or x = 0) and a covered pixel
 * above it (or y = 0): so it is at x in {0, x1 of a part}, y in {0, y1 of a
 * part}. Candidates are tried up to a budget; 0 when found. */
static int find_hole(const struct part *pt, int n, int W, int H, int *hx, int *hy)
{
	long budget = 20000000L;
	for (int j = -1; j < n; j++) {
		int y = j < 0 ? 0 : pt[j].y1;
		if (y >= H)
			continue;
		for (int i = -1; i < n; i++) {
			int x = i < 0 ? 0 : pt[i].x1;
			if (x >= W)
				continue;
			if (!covered(pt, n, x, y)) {
				*hx = x, *hy = y;
				return 0;
			}
			if ((budget -= n) < 0)
				return -1;
		}
	}
	return -1;
}

static void swap4(float *v, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		unsigned char b[4], t;
		memcpy(b, &v[i], 4);
		t = b[0], b[0] = b[3], b[3] = t;
		t = b[1], b[1] = b[2], b[2] = t;
		memcpy(&v[i], b, 4);
	}
}

static int read_pixels(const struct part *pt, float *image, struct rt_err *e)
{
	struct plat_rfile f;
	if (plat_rfile_open(&f, pt->path, e))
		return -1;
	int w = pt->x1 - pt->x0, h = pt->y1 - pt->y0;
	size_t row = (size_t)12 * (size_t)w;
	for (int i = 0; i < h; i++) {
		/* PFM rows run bottom to top */
		int y = pt->y1 - 1 - i;
		float *dst = image + (size_t)3 * ((size_t)pt->W * (size_t)y + (size_t)pt->x0);
		if (plat_rfile_read(&f, pt->data + (uint64_t)row * (uint64_t)i, dst, row, e)) {
			plat_rfile_close(&f);
			return -1;
		}
		if (pt->swap)
			swap4(dst, (size_t)3 * (size_t)w);
	}
	plat_rfile_close(&f);
	return 0;
}

int merge_main(int argc, char **argv, struct rt_err *e)
{
	const char *out = NULL;
	int nparts = 0;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-o")) {
			if (i + 1 >= argc)
				return rt_fail(e, "glint merge: missing value for -o");
			out = argv[++i];
		} else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
			plat_printf("usage: glint merge PARTS... -o OUT   (OUT: .pfm, .ppm or .png)\n");
			return 0;
		} else if (argv[i][0] == '-' && argv[i][1] != '\0') {
			return rt_fail(e, "glint merge: unknown option: %s (usage: glint merge PARTS... -o OUT)",
				       argv[i]);
		} else {
			nparts++;
		}
	}
	if (!out)
		return rt_fail(e, "glint merge: no output given (usage: glint merge PARTS... -o OUT)");
	if (nparts == 0)
		return rt_fail(e, "glint merge: no parts given (usage: glint merge PARTS... -o OUT)");
	if (!plat_image_format_ok(out))
		return rt_fail(e, "%s: unsupported output format (use .pfm, .ppm or .png)", out);

	/* Pass 1: headers, to size the one block. */
	struct part first = { 0 };
	int W = 0, H = 0;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-o")) {
			i++;
			continue;
		}
		struct part pt;
		if (part_read_head(&pt, argv[i], e))
			return -1;
		if (W == 0) {
			first = pt;
			W = pt.W, H = pt.H;
		} else if (pt.W != W || pt.H != H) {
			return rt_fail(e, "%s: part of a %dx%d image, but %s is part of %dx%d", pt.path, pt.W, pt.H,
				       first.path, W, H);
		}
	}
	if (plat_check_writable(out, e))
		return -1;
	size_t table = sizeof(struct part) * (size_t)nparts;
	size_t pixels = (size_t)W * (size_t)H * 3 * sizeof(float);
	size_t size = arena_need(table, 16) + arena_need(pixels, 16);
	void *block = plat_mem_alloc(size);
	if (!block)
		return rt_fail_rt(e, "glint merge: cannot allocate %zu bytes for a %dx%d image", size, W, H);
	struct arena a;
	arena_init(&a, block, size);
	struct part *pt = arena_alloc(&a, table, 16);
	float *image = arena_alloc(&a, pixels, 16);
	int rc = -1;

	/* Pass 2: headers into the table; overlap and coverage. */
	int n = 0;
	uint64_t area = 0;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-o")) {
			i++;
			continue;
		}
		if (part_read_head(&pt[n], argv[i], e))
			goto out;
		if (pt[n].W != W || pt[n].H != H) {
			rt_fail(e, "%s: changed while merging", argv[i]);
			goto out;
		}
		for (int j = 0; j < n; j++)
			if (overlap(&pt[n], &pt[j])) {
				rt_fail(e, "%s: region overlaps %s", pt[n].path, pt[j].path);
				goto out;
			}
		area += (uint64_t)(pt[n].x1 - pt[n].x0) * (uint64_t)(pt[n].y1 - pt[n].y0);
		n++;
	}
	if (area != (uint64_t)W * (uint64_t)H) {
		int hx, hy;
		if (find_hole(pt, n, W, H, &hx, &hy) == 0)
			rt_fail(e, "glint merge: the parts cover %llu of %llu pixels of the %dx%d image; pixel %d,%d is in no part",
				(unsigned long long)area, (unsigned long long)W * (unsigned long long)H, W, H, hx, hy);
		else
			rt_fail(e, "glint merge: the parts cover %llu of %llu pixels of the %dx%d image",
				(unsigned long long)area, (unsigned long long)W * (unsigned long long)H, W, H);
		goto out;
	}
	for (int i = 0; i < n; i++)
		if (read_pixels(&pt[i], image, e))
			goto out;
	rc = plat_image_write(out, image, W, H, e);
out:
	plat_mem_free(block);
	return rc;
}

/* --- writing parts --- */

struct part_src {
	const float *rgb;
	size_t stride;    /* floats from one row to the next */
	int x0, y0, x1, y1, W, H;
};

static int write_part(struct plat_out *o, void *ctx)
{
	const struct part_src *s = ctx;
	int w = s->x1 - s->x0, h = s->y1 - s->y0;
	char line[128];
	int n = snprintf(line, sizeof line, "PF\n%d %d\n%s\n", w, h, host_little_endian() ? "-1.0" : "1.0");
	if (plat_out_write(o, line, (size_t)n))
		return -1;
	for (int y = h - 1; y >= 0; y--)
		if (plat_out_write(o, s->rgb + s->stride * (size_t)y, sizeof(float) * 3 * (size_t)w))
			return -1;
	n = snprintf(line, sizeof line, "GLINTPART %d %d %d %d %d %d\n", s->x0, s->y0, s->x1, s->y1, s->W, s->H);
	return plat_out_write(o, line, (size_t)n);
}

static int check_region(const char *path, int x0, int y0, int x1, int y1, int W, int H, struct rt_err *e)
{
	if (W < 1 || H < 1 || W > MERGE_DIM_MAX || H > MERGE_DIM_MAX || x0 < 0 || y0 < 0 || x0 >= x1 ||
	    y0 >= y1 || x1 > W || y1 > H)
		return rt_fail(e, "%s: region %d,%d,%d,%d is not inside the %dx%d image", path, x0, y0, x1, y1, W, H);
	return 0;
}

int merge_write_part(const char *path, const float *rgb_region, int x0, int y0, int x1, int y1, int W,
		     int H, struct rt_err *e)
{
	if (check_region(path, x0, y0, x1, y1, W, H, e))
		return -1;
	struct part_src s = { rgb_region, (size_t)3 * (size_t)(x1 - x0), x0, y0, x1, y1, W, H };
	return plat_write_atomic(path, write_part, &s, e);
}

int merge_write_part_image(const char *path, const float *image, int x0, int y0, int x1, int y1, int W,
			   int H, struct rt_err *e)
{
	if (check_region(path, x0, y0, x1, y1, W, H, e))
		return -1;
	struct part_src s = { image + (size_t)3 * ((size_t)W * (size_t)y0 + (size_t)x0), (size_t)3 * (size_t)W,
			      x0, y0, x1, y1, W, H };
	return plat_write_atomic(path, write_part, &s, e);
}

/* --- regions --- */

int merge_tile_region(int k, int n, int W, int H, int *x0, int *y0, int *x1, int *y1)
{
	if (n < 1 || k < 1 || k > n || n > H || W < 1)
		return -1;
	*x0 = 0;
	*x1 = W;
	*y0 = (int)((int64_t)(k - 1) * H / n);
	*y1 = (int)((int64_t)k * H / n);
	return 0;
}

int merge_parse_tile(const char *s, int W, int H, int *x0, int *y0, int *x1, int *y1, struct rt_err *e)
{
	const char *p = s;
	long k = parse_uint(&p), n = -1;
	if (k >= 0 && *p == '/') {
		p++;
		n = parse_uint(&p);
	}
	if (k < 0 || n < 0 || *p != '\0')
		return rt_fail(e, "glint: --tile wants K/N (part K of N, 1-based), got: %s", s);
	if (k < 1 || k > n)
		return rt_fail(e, "glint: --tile %s: K must be 1..N", s);
	if (merge_tile_region((int)k, (int)n, W, H, x0, y0, x1, y1))
		return rt_fail(e, "glint: --tile %s: N may not exceed the image height %d", s, H);
	return 0;
}

int merge_parse_region(const char *s, int W, int H, int *x0, int *y0, int *x1, int *y1, struct rt_err *e)
{
	const char *p = s;
	long v[4];
	for (int i = 0; i < 4; i++) {
		if (i > 0 && *p++ != ',')
			goto bad;
		if ((v[i] = parse_uint(&p)) < 0)
			goto bad;
	}
	if (*p != '\0')
		goto bad;
	if (v[0] >= v[2] || v[1] >= v[3] || v[2] > W || v[3] > H)
		return rt_fail(e, "glint: --region %s is not inside the %dx%d image (want 0 <= X0 < X1 <= W, 0 <= Y0 < Y1 <= H)",
			       s, W, H);
	*x0 = (int)v[0], *y0 = (int)v[1], *x1 = (int)v[2], *y1 = (int)v[3];
	return 0;
bad:
	return rt_fail(e, "glint: --region wants X0,Y0,X1,Y1 (pixels, X1 and Y1 exclusive), got: %s", s);
}
