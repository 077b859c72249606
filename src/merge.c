/* merge.c - part files and `glint merge` (see merge.h for the manual). */
#include "merge.h"
#include "arena.h"
#include "../platform/plat.h"
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define MERGE_KEYS_MAX 32    /* fields in one trailer */
#define MERGE_VALUE_MAX 64   /* bytes in one value, so a message can quote two */

/* The keys every v2 trailer carries (merge.h). */
static const char *const required_keys[] = { "region", "image", "scene", "method", "spp", "seed", "sampler",
					     "depth", "light-select", "filter", "adaptive", "version" };

struct part {
	const char *path;
	int x0, y0, x1, y1, W, H;
	int plain;          /* a PFM with no trailer: the whole image */
	struct plat_pfm pfm;
};

/* A trailer split into fields: key[i] and val[i] are offsets of
 * NUL-terminated strings in text. */
struct part_meta {
	char text[MERGE_TRAILER_MAX + 1];
	int n;
	uint16_t key[MERGE_KEYS_MAX], val[MERGE_KEYS_MAX];
};

static int host_little_endian(void)
{
	const uint16_t one = 1;
	unsigned char b;
	memcpy(&b, &one, 1);
	return b == 1;
}

/* --- tiny parsers (digits only: no sign, no space, as the PFM header reads them) --- */

/* Non-negative decimal int at *p (advanced); -1 when none or too large. */
static long parse_uint(const char **p)
{
	long v = plat_parse_uint(p);
	return v < 0 ? -1 : v;
}

/* n numbers at s separated by sep, nothing after; 0 ok. */
static int parse_list(const char *s, char sep, long *v, int n)
{
	for (int i = 0; i < n; i++) {
		if (i > 0 && *s++ != sep)
			return -1;
		if ((v[i] = parse_uint(&s)) < 0)
			return -1;
	}
	return *s == '\0' ? 0 : -1;
}

static const char *meta_get(const struct part_meta *m, const char *key)
{
	for (int i = 0; i < m->n; i++)
		if (!strcmp(m->text + m->key[i], key))
			return m->text + m->val[i];
	return NULL;
}

static int key_char(char c)
{
	return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
}

/* Splits a v2 trailer's fields (the text after "GLINTPART v2 ", NUL-ended,
 * newline removed) in place; 0 ok, else a message in e. */
static int meta_split(struct part_meta *m, size_t at, const char *path, struct rt_err *e)
{
	char *t = m->text;
	m->n = 0;
	for (;;) {
		size_t k = at;
		while (key_char(t[at]))
			at++;
		if (at == k || t[at] != '=')
			return rt_fail(e, "%s: bad part trailer: field %d is not KEY=VALUE", path, m->n + 1);
		t[at++] = '\0';
		size_t v = at;
		while (t[at] > ' ' && t[at] < 127)
			at++;
		if (at == v || at - v > MERGE_VALUE_MAX || (t[at] != ' ' && t[at] != '\0'))
			return rt_fail(e, "%s: bad part trailer: %s wants a value of 1..%d printable characters", path,
				       t + k, MERGE_VALUE_MAX);
		int last = t[at] == '\0';
		t[at++] = '\0';
		if (meta_get(m, t + k))
			return rt_fail(e, "%s: bad part trailer: %s given twice", path, t + k);
		if (m->n == MERGE_KEYS_MAX)
			return rt_fail(e, "%s: bad part trailer: more than %d fields", path, MERGE_KEYS_MAX);
		m->key[m->n] = (uint16_t)k;
		m->val[m->n] = (uint16_t)v;
		m->n++;
		if (last)
			return 0;
	}
}

/* Reads the trailer's version line into m and the region into pt. */
static int parse_trailer(struct part *pt, struct part_meta *m, size_t len, const char *path, struct rt_err *e)
{
	char *t = m->text;
	t[len] = '\0';
	if (len > 0 && t[len - 1] == '\n')
		t[--len] = '\0';
	if (memchr(t, '\0', len) != NULL || strncmp(t, "GLINTPART ", 10) != 0)
		return rt_fail(e, "%s: the %zu bytes after the pixels are not a glint part trailer", path, len);
	if (t[10] >= '0' && t[10] <= '9')
		return rt_fail(e, "%s: part trailer v1 records no scene or settings to check: render the part again "
			       "with this glint", path);
	const char *p = t + 11;
	long ver = t[10] == 'v' ? parse_uint(&p) : -1;
	if (ver < 0 || *p != ' ')
		return rt_fail(e, "%s: bad part trailer (want 'GLINTPART v2 KEY=VALUE ...')", path);
	if (ver != 2)
		return rt_fail(e, "%s: part trailer v%ld: this glint reads v2 only", path, ver);
	if (meta_split(m, (size_t)(p + 1 - t), path, e))
		return -1;
	for (size_t i = 0; i < sizeof required_keys / sizeof required_keys[0]; i++)
		if (!meta_get(m, required_keys[i]))
			return rt_fail(e, "%s: part trailer has no %s", path, required_keys[i]);
	long r[4], wh[2];
	if (parse_list(meta_get(m, "region"), ',', r, 4))
		return rt_fail(e, "%s: part trailer: region wants x0,y0,x1,y1, got %s", path, meta_get(m, "region"));
	if (parse_list(meta_get(m, "image"), 'x', wh, 2))
		return rt_fail(e, "%s: part trailer: image wants WxH, got %s", path, meta_get(m, "image"));
	if (wh[0] < 1 || wh[1] < 1 || wh[0] > PLAT_PFM_SIDE_MAX || wh[1] > PLAT_PFM_SIDE_MAX || r[0] >= r[2] ||
	    r[1] >= r[3] || r[2] > wh[0] || r[3] > wh[1])
		return rt_fail(e, "%s: region %ld,%ld,%ld,%ld is not inside its %ldx%ld image", path, r[0], r[1], r[2],
			       r[3], wh[0], wh[1]);
	if (r[2] - r[0] != pt->pfm.w || r[3] - r[1] != pt->pfm.h)
		return rt_fail(e, "%s: region %ld,%ld,%ld,%ld is %ldx%ld but the PFM holds %dx%d", path, r[0], r[1],
			       r[2], r[3], r[2] - r[0], r[3] - r[1], pt->pfm.w, pt->pfm.h);
	pt->x0 = (int)r[0], pt->y0 = (int)r[1], pt->x1 = (int)r[2], pt->y1 = (int)r[3];
	pt->W = (int)wh[0], pt->H = (int)wh[1];
	return 0;
}

/* Reads a part's header and trailer (not its pixels). */
static int part_read_head(struct part *pt, struct part_meta *m, const char *path, struct rt_err *e)
{
	struct plat_rfile f;
	memset(pt, 0, sizeof *pt);
	pt->path = path;
	m->n = 0;
	if (plat_rfile_open(&f, path, e))
		return -1;
	int rc = plat_pfm_head(&f, &pt->pfm, e);
	uint64_t tl = rc ? 0 : f.size - pt->pfm.end;
	if (rc == 0 && tl > MERGE_TRAILER_MAX)
		rc = rt_fail(e, "%s: %llu unexpected bytes after the pixels (not a glint part)", path,
			     (unsigned long long)tl);
	if (rc == 0 && tl > 0)
		rc = plat_rfile_read(&f, pt->pfm.end, m->text, (size_t)tl, e);
	plat_rfile_close(&f);
	if (rc)
		return -1;
	if (tl == 0) {
		pt->plain = 1;
		pt->x0 = pt->y0 = 0;
		pt->x1 = pt->W = pt->pfm.w;
		pt->y1 = pt->H = pt->pfm.h;
		return 0;
	}
	return parse_trailer(pt, m, (size_t)tl, path, e);
}

/* Every field but region the same in both trailers; else names the first
 * that differs (in the first part's order, then fields only pt has). */
static int meta_agree(const struct part_meta *m, const char *path, const struct part_meta *first,
		      const char *first_path, struct rt_err *e)
{
	for (int pass = 0; pass < 2; pass++) {
		const struct part_meta *a = pass ? m : first, *b = pass ? first : m;
		for (int i = 0; i < a->n; i++) {
			const char *key = a->text + a->key[i];
			const char *va = a->text + a->val[i], *vb = meta_get(b, key);
			if (!strcmp(key, "region") || (vb && !strcmp(va, vb)))
				continue;
			const char *mine = pass ? va : vb, *theirs = pass ? vb : va;
			return rt_fail(e, "%s: part differs from %s in %s: %s vs %s", path, first_path, key,
				       mine ? mine : "(none)", theirs ? theirs : "(none)");
		}
	}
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

/* A part's pixels into their place in the W x H image; every float finite. */
static int read_pixels(const struct part *pt, float *image, struct rt_err *e)
{
	struct plat_rfile f;
	if (plat_rfile_open(&f, pt->path, e))
		return -1;
	int w = pt->x1 - pt->x0, h = pt->y1 - pt->y0, rc = 0;
	if (f.size < pt->pfm.end)
		rc = rt_fail(e, "%s: changed while merging", pt->path);
	for (int i = 0; rc == 0 && i < h; i++) {
		/* PFM rows run bottom to top */
		int y = pt->y1 - 1 - i;
		float *dst = image + (size_t)3 * ((size_t)pt->W * (size_t)y + (size_t)pt->x0);
		rc = plat_pfm_row(&f, &pt->pfm, i, dst, e);
		for (int k = 0; rc == 0 && k < 3 * w; k++)
			if (!isfinite(dst[k]))
				rc = rt_fail(e, "%s: pixel %d,%d is not finite", pt->path, pt->x0 + k / 3, y);
	}
	plat_rfile_close(&f);
	return rc;
}

/* The parts' paths are argv's words other than -o and its value. */
static int next_part(int argc, char **argv, int i)
{
	for (i++; i < argc; i++) {
		if (!strcmp(argv[i], "-o"))
			i++;
		else
			return i;
	}
	return argc;
}

/* Pass 1, before any memory is taken: every header and trailer, the fields
 * against the first part's, the sum of the regions' areas. */
static int check_heads(int argc, char **argv, int nparts, int *W, int *H, uint64_t *area, struct rt_err *e)
{
	struct part first = { 0 }, pt;
	struct part_meta first_meta, meta;
	*area = 0;
	for (int i = next_part(argc, argv, 0), n = 0; i < argc; i = next_part(argc, argv, i), n++) {
		struct part *p = n == 0 ? &first : &pt;
		struct part_meta *m = n == 0 ? &first_meta : &meta;
		if (part_read_head(p, m, argv[i], e))
			return -1;
		if (p->plain && nparts > 1)
			return rt_fail(e, "%s: a plain PFM (no part trailer) is a whole image and merges alone", p->path);
		if (n > 0 && meta_agree(m, p->path, &first_meta, first.path, e))
			return -1;
		*area += (uint64_t)(p->x1 - p->x0) * (uint64_t)(p->y1 - p->y0);
	}
	*W = first.W, *H = first.H;
	return 0;
}

static int hole_message(const struct part *pt, int n, int W, int H, uint64_t area, struct rt_err *e)
{
	int hx, hy;
	unsigned long long all = (unsigned long long)W * (unsigned long long)H;
	if (area < all && find_hole(pt, n, W, H, &hx, &hy) == 0)
		return rt_fail(e, "glint merge: the parts cover %llu of %llu pixels of the %dx%d image; pixel %d,%d is in no part",
			       (unsigned long long)area, all, W, H, hx, hy);
	return rt_fail(e, "glint merge: the parts cover %llu of %llu pixels of the %dx%d image",
		       (unsigned long long)area, all, W, H);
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

	int W = 0, H = 0;
	uint64_t area = 0;
	if (check_heads(argc, argv, nparts, &W, &H, &area, e) || plat_check_writable(out, e))
		return -1;
	/* The image is taken only when the regions add up to it: then the
	 * parts' files, each checked to hold its pixels, hold that many bytes,
	 * so no header can ask for more memory than the parts' bytes. */
	int whole = area == (uint64_t)W * (uint64_t)H;
	if (whole && (uint64_t)W * (uint64_t)H * 12u > (uint64_t)(SIZE_MAX / 2))
		return rt_fail_rt(e, "glint merge: a %dx%d image is too large for this machine", W, H);
	size_t table = sizeof(struct part) * (size_t)nparts;
	size_t pixels = (size_t)W * (size_t)H * 3 * sizeof(float);
	size_t size = arena_need(table, 16) + (whole ? arena_need(pixels, 16) : 0);
	void *block = plat_mem_alloc(size);
	if (!block)
		return rt_fail_rt(e, "glint merge: cannot allocate %zu bytes for a %dx%d image", size, W, H);
	struct arena a;
	arena_init(&a, block, size);
	struct part *pt = arena_alloc(&a, table, 16);
	float *image = whole ? arena_alloc(&a, pixels, 16) : NULL;
	int rc = -1;

	/* Pass 2: headers into the table; overlap, then coverage. */
	int n = 0;
	for (int i = next_part(argc, argv, 0); i < argc; i = next_part(argc, argv, i)) {
		struct part_meta meta;
		if (part_read_head(&pt[n], &meta, argv[i], e))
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
		n++;
	}
	if (!whole) {
		hole_message(pt, n, W, H, area, e);
		goto out;
	}
	/* no overlap and the whole area: every pixel is in exactly one part */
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
	int x0, y0, x1, y1;
	const char *trailer;
};

static int write_part(struct plat_out *o, void *ctx)
{
	const struct part_src *s = ctx;
	int w = s->x1 - s->x0, h = s->y1 - s->y0;
	char line[64];
	int n = snprintf(line, sizeof line, "PF\n%d %d\n%s\n", w, h, host_little_endian() ? "-1.0" : "1.0");
	if (plat_out_write(o, line, (size_t)n))
		return -1;
	for (int y = h - 1; y >= 0; y--)
		if (plat_out_write(o, s->rgb + s->stride * (size_t)y, sizeof(float) * 3 * (size_t)w))
			return -1;
	return plat_out_write(o, s->trailer, strlen(s->trailer));
}

static int check_region(const char *path, int x0, int y0, int x1, int y1, int W, int H, struct rt_err *e)
{
	if (W < 1 || H < 1 || W > PLAT_PFM_SIDE_MAX || H > PLAT_PFM_SIDE_MAX || x0 < 0 || y0 < 0 || x0 >= x1 ||
	    y0 >= y1 || x1 > W || y1 > H)
		return rt_fail(e, "%s: region %d,%d,%d,%d is not inside the %dx%d image", path, x0, y0, x1, y1, W, H);
	return 0;
}

/* A name the trailer can carry as a value: 1..MERGE_VALUE_MAX printable
 * characters, no space. */
static int token_ok(const char *v)
{
	size_t n = v ? strlen(v) : 0;
	for (size_t i = 0; i < n; i++)
		if (v[i] <= ' ' || v[i] >= 127)
			return 0;
	return n >= 1 && n <= MERGE_VALUE_MAX;
}

/* The v2 trailer line (merge.h) into buf. */
static int format_trailer(char *buf, size_t cap, int x0, int y0, int x1, int y1, int W, int H,
			  const struct merge_meta *m, const char *path, struct rt_err *e)
{
	if (!token_ok(m->method) || !token_ok(m->sampler) || !token_ok(m->light_select) || !token_ok(m->filter) ||
	    !token_ok(m->version) || m->spp < 0 || m->depth < 0 || m->grid < 0 || !(m->adaptive >= 0.0f))
		return rt_fail_rt(e, "%s: internal: part settings cannot be written to its trailer", path);
	int n = snprintf(buf, cap,
			 "GLINTPART v2 region=%d,%d,%d,%d image=%dx%d scene=%016llx method=%s spp=%d seed=%lu "
			 "sampler=%s depth=%d light-select=%s filter=%s adaptive=%.9g version=%s",
			 x0, y0, x1, y1, W, H, (unsigned long long)m->scene, m->method, m->spp,
			 (unsigned long)m->seed, m->sampler, m->depth, m->light_select, m->filter,
			 (double)m->adaptive, m->version);
	if (n > 0 && m->grid > 0 && (size_t)n < cap)
		n += snprintf(buf + n, cap - (size_t)n, " grid=%d", m->grid);
	if (n > 0 && (size_t)n < cap)
		n += snprintf(buf + n, cap - (size_t)n, "\n");
	if (n <= 0 || (size_t)n >= cap)
		return rt_fail_rt(e, "%s: internal: part trailer longer than %zu bytes", path, cap - 1);
	return 0;
}

/* rgb: the region's top-left pixel; stride: floats from one row to the next. */
static int write_part_from(const char *path, const float *rgb, size_t stride, int x0, int y0, int x1, int y1,
			   int W, int H, const struct merge_meta *m, struct rt_err *e)
{
	char trailer[MERGE_TRAILER_MAX + 1];
	if (format_trailer(trailer, sizeof trailer, x0, y0, x1, y1, W, H, m, path, e))
		return -1;
	struct part_src s = { rgb, stride, x0, y0, x1, y1, trailer };
	return plat_write_atomic(path, write_part, &s, e);
}

int merge_write_part(const char *path, const float *rgb_region, int x0, int y0, int x1, int y1, int W,
		     int H, const struct merge_meta *m, struct rt_err *e)
{
	if (check_region(path, x0, y0, x1, y1, W, H, e))
		return -1;
	return write_part_from(path, rgb_region, (size_t)3 * (size_t)(x1 - x0), x0, y0, x1, y1, W, H, m, e);
}

int merge_write_part_image(const char *path, const float *image, int x0, int y0, int x1, int y1, int W,
			   int H, const struct merge_meta *m, struct rt_err *e)
{
	if (check_region(path, x0, y0, x1, y1, W, H, e))
		return -1;
	return write_part_from(path, image + (size_t)3 * ((size_t)W * (size_t)y0 + (size_t)x0),
			       (size_t)3 * (size_t)W, x0, y0, x1, y1, W, H, m, e);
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
	if (parse_list(p, ',', v, 4))
		goto bad;
	if (v[0] >= v[2] || v[1] >= v[3] || v[2] > W || v[3] > H)
		return rt_fail(e, "glint: --region %s is not inside the %dx%d image (want 0 <= X0 < X1 <= W, 0 <= Y0 < Y1 <= H)",
			       s, W, H);
	*x0 = (int)v[0], *y0 = (int)v[1], *x1 = (int)v[2], *y1 = (int)v[3];
	return 0;
bad:
	return rt_fail(e, "glint: --region wants X0,Y0,X1,Y1 (pixels, X1 and Y1 exclusive), got: %s", s);
}
