/* test_merge.c - part files and `glint merge` with synthetic parts.
 *
 * An image with awkward float bits (negative zero, subnormals, huge values)
 * is written whole, and in parts (bands from merge_tile_region, a grid of
 * --region rectangles, packed and whole-image writers, a big-endian part);
 * merging gives bytes identical to the whole PFM, and PPM/PNG outputs
 * identical to writing the image directly. A part is still a PFM other
 * readers load. Overlaps, holes, mismatched sizes, truncation, bad trailers
 * and bad flags are clear errors that write nothing. Parts whose recorded
 * settings differ in any one field are refused with that field named; NaN
 * and infinite pixels, old and future trailer versions, a header that
 * declares a huge image and a PFM of scale 0 are refused. (Before the
 * trailer recorded settings, the image here held NaN payloads and merged
 * them: merge now refuses non-finite pixels, so the NaNs became huge finite
 * values.) */
#define _POSIX_C_SOURCE 200809L
#include "t.h"
#include "../platform/plat.h"
#include "../src/merge.h"
#include <stdint.h>
#include <unistd.h>

#define W 53
#define H 37
static float img[3 * W * H], back[3 * W * H];
static unsigned char fa[1 << 16], fbuf[1 << 16];
static char dir[] = "/tmp/glint-test-merge-XXXXXX";

static const char *pth(const char *name)
{
	static char buf[8][300];
	static int k;
	k = (k + 1) % 8;
	snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
	return buf[k];
}

static int same_file(const char *a, const char *b)
{
	size_t na = 0, nb = 0;
	struct rt_err e;
	if (plat_file_read(a, fa, sizeof fa, &na, &e) || plat_file_read(b, fbuf, sizeof fbuf, &nb, &e))
		return 0;
	return na == nb && memcmp(fa, fbuf, na) == 0;
}

/* The settings every part below records, unless a test changes one. */
static struct merge_meta meta(void)
{
	struct merge_meta m = { 0 };
	m.scene = 0x0123456789abcdefull;
	m.method = "path";
	m.sampler = "sobol";
	m.light_select = "power";
	m.filter = "box";
	m.spp = 16;
	m.depth = 8;
	m.seed = 1;
	m.adaptive = 0.0f;
	m.version = "0.1.0";
	return m;
}

/* A file: PFM header with the given scale, w*h pixels of v, then trailer. */
static void write_raw(const char *path, int w, int h, const char *scale, float v, const char *trailer)
{
	FILE *f = fopen(path, "wb");
	fprintf(f, "PF\n%d %d\n%s\n", w, h, scale);
	for (int i = 0; i < 3 * w * h; i++)
		fwrite(&v, 4, 1, f);
	fputs(trailer, f);
	fclose(f);
}

static int run_merge(struct rt_err *e, int n, const char **args)
{
	char *argv[64];
	argv[0] = "merge";
	for (int i = 0; i < n; i++)
		argv[i + 1] = (char *)args[i];
	e->msg[0] = 0;
	e->code = 0;
	return merge_main(n + 1, argv, e);
}

int main(void)
{
	if (!mkdtemp(dir)) {
		T_SKIP("no temporary directory");
		return t_done();
	}
	uint32_t s = 12345;
	for (int i = 0; i < 3 * W * H; i++) {
		s = s * 1664525u + 1013904223u;
		uint32_t bits = s;
		if (i % 5 == 0)
			bits = 0x80000000u;                 /* -0 */
		else if (i % 7 == 0)
			bits = s & 0x007FFFFFu;             /* subnormal */
		else if (i % 11 == 0)
			bits = 0x7F000000u | (s & 0x807FFFFFu); /* huge, either sign */
		if ((bits & 0x7F800000u) == 0x7F800000u)
			bits ^= 0x00800000u;                /* finite: merge refuses NaN and Inf */
		memcpy(&img[i], &bits, 4);
	}
	struct rt_err e = { { 0 }, 0 };
	const struct merge_meta M = meta();
	char ref[300];
	snprintf(ref, sizeof ref, "%s", pth("ref.pfm"));
	T_CHECK(plat_image_write(ref, img, W, H, &e) == 0, "reference: %s", e.msg);

	/* Bands: every N from 1 to H cover the image exactly, in order. */
	int band_bad = 0;
	for (int n = 1; n <= H; n++) {
		int prev = 0;
		for (int k = 1; k <= n; k++) {
			int x0, y0, x1, y1;
			if (merge_tile_region(k, n, W, H, &x0, &y0, &x1, &y1) || x0 != 0 || x1 != W || y0 != prev ||
			    y1 <= y0)
				band_bad++;
			prev = y1;
		}
		band_bad += prev != H;
	}
	int x0, y0, x1, y1;
	T_CHECK(band_bad == 0, "bands: %d defects over N = 1..H", band_bad);
	T_CHECK(merge_tile_region(0, 3, W, H, &x0, &y0, &x1, &y1) == -1 &&
			merge_tile_region(4, 3, W, H, &x0, &y0, &x1, &y1) == -1 &&
			merge_tile_region(1, H + 1, W, H, &x0, &y0, &x1, &y1) == -1,
		"invalid K/N refused");

	/* Bands of N = 1, 3, 7 written as parts and merged: bit-identical. */
	const int ns[] = { 1, 3, 7 };
	for (int t = 0; t < 3; t++) {
		int n = ns[t];
		const char *args[40];
		char names[8][64];
		for (int k = 1; k <= n; k++) {
			merge_tile_region(k, n, W, H, &x0, &y0, &x1, &y1);
			snprintf(names[k - 1], sizeof names[k - 1], "%s", pth("band0.pfm"));
			names[k - 1][strlen(names[k - 1]) - 5] = (char)('0' + k);
			T_CHECK(merge_write_part_image(names[k - 1], img, x0, y0, x1, y1, W, H, &M, &e) == 0, "part: %s", e.msg);
			args[n - k] = names[k - 1]; /* reverse order: merge does not care */
		}
		args[n] = "-o";
		args[n + 1] = pth("out.pfm");
		T_CHECK(run_merge(&e, n + 2, args) == 0, "merge %d bands: %s", n, e.msg);
		T_CHECK(same_file(pth("out.pfm"), ref), "%d bands merge bit-identical to the whole PFM", n);
		if (n == 3) {
			/* A part is an ordinary PFM to other readers. */
			int pw, ph;
			merge_tile_region(2, 3, W, H, &x0, &y0, &x1, &y1);
			T_CHECK(plat_pfm_read(names[1], back, W * H, &pw, &ph, &e) == 0 && pw == W && ph == y1 - y0 &&
					memcmp(back, img + 3 * W * y0, sizeof(float) * 3 * W * (size_t)ph) == 0,
				"part 2/3 reads as a %dx%d PFM of its band: %s", W, y1 - y0, e.msg);
			/* PPM and PNG outputs equal direct writes. */
			const char *a2[] = { names[0], names[1], names[2], "-o", pth("m.ppm") };
			T_CHECK(run_merge(&e, 5, a2) == 0 && plat_image_write(pth("d.ppm"), img, W, H, &e) == 0 &&
					same_file(pth("m.ppm"), pth("d.ppm")),
				"merge to .ppm equals the direct PPM");
			a2[4] = pth("m.png");
			T_CHECK(run_merge(&e, 5, a2) == 0 && plat_image_write(pth("d.png"), img, W, H, &e) == 0 &&
					same_file(pth("m.png"), pth("d.png")),
				"merge to .png equals the direct PNG");
			/* Errors. */
			const char *ov[] = { names[0], names[1], names[2], names[1], "-o", pth("bad.pfm") };
			char want[700];
			snprintf(want, sizeof want, "%s: region overlaps %s", names[1], names[1]);
			T_CHECK(run_merge(&e, 6, ov) != 0 && e.code == 2 && strcmp(e.msg, want) == 0,
				"duplicate part: %s", e.msg);
			const char *hole[] = { names[0], names[2], "-o", pth("bad.pfm") };
			T_CHECK(run_merge(&e, 4, hole) != 0 && e.code == 2 && strstr(e.msg, "is in no part") != NULL,
				"missing band: %s", e.msg);
			{
				/* the named pixel really is the first uncovered one */
				char buf[32];
				snprintf(buf, sizeof buf, "pixel 0,%d is in no part", y0);
				T_CHECK(strstr(e.msg, buf) != NULL, "hole names pixel 0,%d: %s", y0, e.msg);
			}
			T_CHECK(access(pth("bad.pfm"), F_OK) != 0, "nothing written on error");
		}
	}

	/* A grid of regions, packed writer, one big-endian part. */
	{
		const int xs[] = { 0, 10, 11, 40, W }, ys[] = { 0, 5, 36, H };
		const char *args[20];
		char names[12][64];
		int np = 0;
		for (int j = 0; j < 3; j++)
			for (int i = 0; i < 4; i++) {
				int rw = xs[i + 1] - xs[i], rh = ys[j + 1] - ys[j];
				for (int y = 0; y < rh; y++)
					memcpy(back + 3 * rw * y, img + 3 * (W * (ys[j] + y) + xs[i]), sizeof(float) * 3 * (size_t)rw);
				snprintf(names[np], sizeof names[np], "%s/g%d.pfm", dir, np);
				T_CHECK(merge_write_part(names[np], back, xs[i], ys[j], xs[i + 1], ys[j + 1], W, H, &M, &e) == 0,
					"grid part: %s", e.msg);
				args[np] = names[np];
				np++;
			}
		/* rewrite part 5 big-endian by hand: positive scale, swapped floats */
		{
			size_t n = 0;
			plat_file_read(names[5], fa, sizeof fa, &n, &e);
			unsigned char *p = memchr(fa + 3, '\n', 20);
			p = p ? memchr(p + 1, '\n', 20) : NULL; /* end of the scale line */
			if (p && p[-4] == '-') {
				size_t head = (size_t)(p + 1 - fa);
				memmove(fa + head - 5, fa + head - 4, n - head + 4);
				n--;
				head--;
				size_t rw = (size_t)(xs[2] - xs[1]), rh = (size_t)(ys[2] - ys[1]);
				for (size_t k = 0; k < 3 * rw * rh; k++) {
					unsigned char *q = fa + head + 4 * k, t;
					t = q[0], q[0] = q[3], q[3] = t;
					t = q[1], q[1] = q[2], q[2] = t;
				}
				FILE *f = fopen(names[5], "wb");
				fwrite(fa, 1, n, f);
				fclose(f);
			}
		}
		args[np] = "-o";
		args[np + 1] = pth("grid.pfm");
		T_CHECK(run_merge(&e, np + 2, args) == 0, "merge grid: %s", e.msg);
		T_CHECK(same_file(pth("grid.pfm"), ref), "12-part grid (one big-endian) bit-identical");

		/* plain PFM as the whole image */
		const char *one[] = { ref, "-o", pth("conv.pfm") };
		T_CHECK(run_merge(&e, 3, one) == 0 && same_file(pth("conv.pfm"), ref), "plain PFM merges as a whole: %s",
			e.msg);

		/* mismatched image sizes */
		T_CHECK(merge_write_part(pth("other.pfm"), back, 0, 0, 1, 1, W + 1, H, &M, &e) == 0, "odd part");
		const char *mis[] = { names[0], pth("other.pfm"), "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 4, mis) != 0 && e.code == 2 && strstr(e.msg, "54x37") && strstr(e.msg, "53x37"),
			"mismatched sizes: %s", e.msg);
		/* truncated part */
		size_t n = 0;
		plat_file_read(names[0], fa, sizeof fa, &n, &e);
		FILE *f = fopen(pth("trunc.pfm"), "wb");
		fwrite(fa, 1, n / 2, f);
		fclose(f);
		const char *tr[] = { pth("trunc.pfm"), "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 3, tr) != 0 && e.code == 2 && strstr(e.msg, "truncated"), "truncated: %s", e.msg);
		/* bad trailer: the last field's value broken by a space */
		f = fopen(pth("trail.pfm"), "wb");
		fwrite(fa, 1, n - 3, f);
		fputs(" x\n", f);
		fclose(f);
		const char *bt[] = { pth("trail.pfm"), "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 3, bt) != 0 && e.code == 2 && strstr(e.msg, "trailer"), "bad trailer: %s", e.msg);
		const char *np1[] = { "tests/t.h", "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 3, np1) != 0 && e.code == 2 && strstr(e.msg, "tests/t.h: not a colour PFM"),
			"not a PFM: %s", e.msg);
		const char *miss[] = { pth("nope.pfm"), "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 3, miss) != 0 && e.code == 2 && strstr(e.msg, "No such file"), "missing: %s",
			e.msg);
		const char *noo[] = { names[0] };
		T_CHECK(run_merge(&e, 1, noo) != 0 && e.code == 2 && strstr(e.msg, "no output"), "no -o: %s", e.msg);
		const char *fmt[] = { names[0], "-o", pth("x.jpg") };
		T_CHECK(run_merge(&e, 3, fmt) != 0 && e.code == 2 && strstr(e.msg, "format"), "bad format: %s", e.msg);
		T_CHECK(access(pth("bad.pfm"), F_OK) != 0, "nothing written on any error");
		T_CHECK(merge_write_part(pth("r.pfm"), back, 5, 5, 5, 9, W, H, &M, &e) != 0 && e.code == 2,
			"empty region refused: %s", e.msg);
	}

	/* Recorded settings: parts that differ in any one field are refused,
	 * naming it, this part's value first; in either order. */
	{
		int ya0, ya1, yb0, yb1;
		merge_tile_region(1, 2, W, H, &x0, &ya0, &x1, &ya1);
		merge_tile_region(2, 2, W, H, &x0, &yb0, &x1, &yb1);
		char pa[300], pb[300];
		snprintf(pa, sizeof pa, "%s", pth("fa.pfm"));
		snprintf(pb, sizeof pb, "%s", pth("fb.pfm"));
		T_CHECK(merge_write_part_image(pa, img, 0, ya0, W, ya1, W, H, &M, &e) == 0, "part a: %s", e.msg);
		static const char *const fields[] = { "image", "scene", "method", "spp", "seed", "sampler", "depth",
						      "light-select", "filter", "adaptive", "version", "grid" };
		int nf = (int)(sizeof fields / sizeof fields[0]), named = 0, swapped = 0, unwritten = 0;
		for (int c = 0; c < nf; c++) {
			struct merge_meta m = M;
			int w = W;
			const char *mine = "", *theirs = "";
			switch (c) {
			case 0: w = W + 1, mine = "54x37", theirs = "53x37"; break;
			case 1: m.scene ^= 1, mine = "0123456789abcdee", theirs = "0123456789abcdef"; break;
			case 2: m.method = "whitted", mine = "whitted", theirs = "path"; break;
			case 3: m.spp = 15, mine = "15", theirs = "16"; break;
			case 4: m.seed = 2, mine = "2", theirs = "1"; break;
			case 5: m.sampler = "halton", mine = "halton", theirs = "sobol"; break;
			case 6: m.depth = 7, mine = "7", theirs = "8"; break;
			case 7: m.light_select = "uniform", mine = "uniform", theirs = "power"; break;
			case 8: m.filter = "tent", mine = "tent", theirs = "box"; break;
			case 9: m.adaptive = 0.01f, mine = "0.00999999978", theirs = "0"; break;
			case 10: m.version = "0.2.0", mine = "0.2.0", theirs = "0.1.0"; break;
			case 11: m.grid = 16, mine = "16", theirs = "(none)"; break;
			}
			T_CHECK(merge_write_part(pb, img + 3 * W * yb0, 0, yb0, W, yb1, w, H, &m, &e) == 0, "part b: %s",
				e.msg);
			char want[800];
			const char *ab[] = { pa, pb, "-o", pth("bad.pfm") }, *ba[] = { pb, pa, "-o", pth("bad.pfm") };
			snprintf(want, sizeof want, "%s: part differs from %s in %s: %s vs %s", pb, pa, fields[c], mine, theirs);
			if (run_merge(&e, 4, ab) != 0 && e.code == 2 && !strcmp(e.msg, want))
				named++;
			else
				printf("  %s: got '%s'\n  want '%s'\n", fields[c], e.msg, want);
			snprintf(want, sizeof want, "%s: part differs from %s in %s: %s vs %s", pa, pb, fields[c], theirs, mine);
			swapped += run_merge(&e, 4, ba) != 0 && e.code == 2 && !strcmp(e.msg, want);
			unwritten += access(pth("bad.pfm"), F_OK) != 0;
		}
		T_CHECK(named == nf, "parts differing in one field refused naming it: %d of %d", named, nf);
		T_CHECK(swapped == nf, "and in the other order: %d of %d", swapped, nf);
		T_CHECK(unwritten == nf, "nothing written: %d of %d", unwritten, nf);

		/* the same settings merge, bit for bit */
		T_CHECK(merge_write_part_image(pb, img, 0, yb0, W, yb1, W, H, &M, &e) == 0, "part b: %s", e.msg);
		const char *ok2[] = { pb, pa, "-o", pth("ab.pfm") };
		T_CHECK(run_merge(&e, 4, ok2) == 0 && same_file(pth("ab.pfm"), ref), "matching parts merge: %s", e.msg);

		/* non-finite pixels: NaN, then -Inf, named by their image position */
		const float bad[2] = { NAN, -INFINITY };
		const int bx[2] = { 5, W - 1 }, by[2] = { 2, 0 };
		for (int k = 0; k < 2; k++) {
			memcpy(back, img, sizeof back);
			back[3 * (W * (yb0 + by[k]) + bx[k]) + 1 + k] = bad[k];
			T_CHECK(merge_write_part_image(pb, back, 0, yb0, W, yb1, W, H, &M, &e) == 0, "part b: %s", e.msg);
			char want[400];
			snprintf(want, sizeof want, "%s: pixel %d,%d is not finite", pb, bx[k], yb0 + by[k]);
			T_CHECK(run_merge(&e, 4, ok2) != 0 && e.code == 2 && !strcmp(e.msg, want) &&
					access(pth("ab2.pfm"), F_OK) != 0,
				"%s pixel refused: %s", k ? "-Inf" : "NaN", e.msg);
		}

		/* a plain PFM is a whole image and merges alone */
		const char *pl[] = { pa, ref, "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 4, pl) != 0 && e.code == 2 && strstr(e.msg, "plain PFM") && strstr(e.msg, ref),
			"plain PFM with a part: %s", e.msg);

		/* settings that cannot be written as a field are refused, nothing written */
		struct merge_meta m = M;
		m.method = "two words";
		T_CHECK(merge_write_part(pth("sp.pfm"), img, 0, 0, W, 1, W, H, &m, &e) != 0 && e.code == 1 &&
				access(pth("sp.pfm"), F_OK) != 0,
			"a value with a space is not written: %s", e.msg);
	}

	/* Trailer versions and fields, on hand-made 1x1 parts. */
	{
#define TAIL "scene=0123456789abcdef method=path spp=16 seed=1 sampler=sobol depth=8 light-select=power " \
	     "filter=box adaptive=0 version=0.1.0"
		static const struct {
			const char *trailer, *want;
		} tc[] = {
			{ "GLINTPART v2 region=0,0,1,1 image=1x1 " TAIL "\n", NULL },
			{ "GLINTPART v2 region=0,0,1,1 image=1x1 " TAIL, NULL },
			{ "GLINTPART 0 0 1 1 1 1\n", "part trailer v1 records no scene or settings" },
			{ "GLINTPART v3 region=0,0,1,1 image=1x1 " TAIL "\n", "part trailer v3: this glint reads v2 only" },
			{ "GLINTPART v2 region=0,0,1,1 image=1x1 scene=0123456789abcdef method=path spp=16 sampler=sobol "
			  "depth=8 light-select=power filter=box adaptive=0 version=0.1.0\n", "part trailer has no seed" },
			{ "GLINTPART v2 region=0,0,1,1 image=1x1 spp=2 " TAIL "\n", "spp given twice" },
			{ "GLINTPART v2 region=0,0,1,1 image=1x1 " TAIL " \n", "is not KEY=VALUE" },
			{ "GLINTPART v2 region=0,0,1,1 image=1x1  " TAIL "\n", "is not KEY=VALUE" },
			{ "GLINTPART v2 region=0,0,1,1 image=1x1 " TAIL " lens=\x1b[2J\n", "lens wants a value" },
			{ "GLINTPART v2 region=0,0,1 image=1x1 " TAIL "\n", "region wants x0,y0,x1,y1" },
			{ "GLINTPART v2 region=0,0,1,1 image=1 " TAIL "\n", "image wants WxH" },
			{ "GLINTPART v2 region=0,0,1,1 image=1x0 " TAIL "\n", "not inside its 1x0 image" },
			{ "GLINTPART v2 region=0,0,1,2 image=1x2 " TAIL "\n", "is 1x2 but the PFM holds 1x1" },
			{ "GLINTPART x\n", "bad part trailer" },
			{ "GLINTPART v2\n", "bad part trailer" },
			{ "P6 junk\n", "not a glint part trailer" },
		};
		int nt = (int)(sizeof tc / sizeof tc[0]), good = 0;
		for (int i = 0; i < nt; i++) {
			write_raw(pth("t1.pfm"), 1, 1, "-1.0", 0.5f, tc[i].trailer);
			const char *a1[] = { pth("t1.pfm"), "-o", pth("t1out.pfm") };
			int rc = run_merge(&e, 3, a1);
			int ok = tc[i].want ? rc != 0 && e.code == 2 && strstr(e.msg, tc[i].want) != NULL &&
						      strchr(e.msg, '\x1b') == NULL && access(pth("t1out.pfm"), F_OK) != 0
					    : rc == 0;
			if (!ok)
				printf("  trailer %d: rc %d '%s'\n", i, rc, e.msg);
			good += ok;
			remove(pth("t1out.pfm"));
		}
		T_CHECK(good == nt, "trailer versions and fields: %d of %d as they should be", good, nt);

		/* a field this glint does not know is compared all the same */
		write_raw(pth("k1.pfm"), 1, 1, "-1.0", 0.5f, "GLINTPART v2 region=0,0,1,1 image=2x1 " TAIL " lens=thin\n");
		write_raw(pth("k2.pfm"), 1, 1, "-1.0", 0.5f, "GLINTPART v2 region=1,0,2,1 image=2x1 " TAIL " lens=thick\n");
		const char *kk[] = { pth("k1.pfm"), pth("k2.pfm"), "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 4, kk) != 0 && e.code == 2 && strstr(e.msg, "in lens: thick vs thin"),
			"unknown field compared: %s", e.msg);

		/* a 1x1 part claiming a 65536x65536 image: refused from the headers
		 * (cli_merge.sh runs this under ulimit -v to show nothing big is
		 * taken) */
		write_raw(pth("huge.pfm"), 1, 1, "-1.0", 0.5f, "GLINTPART v2 region=0,0,1,1 image=65536x65536 " TAIL "\n");
		const char *hg[] = { pth("huge.pfm"), "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 3, hg) != 0 && e.code == 2 &&
				strstr(e.msg, "cover 1 of 4294967296 pixels of the 65536x65536 image; pixel 1,0 is in no part"),
			"huge image from a 1x1 part: %s", e.msg);
		write_raw(pth("big.pfm"), 1, 1, "-1.0", 0.5f, "GLINTPART v2 region=0,0,1,1 image=65537x1 " TAIL "\n");
		const char *bg[] = { pth("big.pfm"), "-o", pth("bad.pfm") };
		T_CHECK(run_merge(&e, 3, bg) != 0 && e.code == 2 && strstr(e.msg, "not inside its 65537x1 image"),
			"image side over the limit: %s", e.msg);
#undef TAIL
	}

	/* The one PFM reader: scale 0 names no byte order and is refused by
	 * merge and by plat_pfm_read (diff); other scales read. */
	{
		static const char *const zero[] = { "0", "-0.0", "+0.000", "0e5" };
		int refused = 0;
		for (int i = 0; i < 4; i++) {
			write_raw(pth("z.pfm"), 1, 1, zero[i], 0.5f, "");
			const char *zz[] = { pth("z.pfm"), "-o", pth("bad.pfm") };
			int pw = 0, ph = 0;
			refused += run_merge(&e, 3, zz) != 0 && e.code == 2 && strstr(e.msg, "scale is 0") &&
				   plat_pfm_read(pth("z.pfm"), back, 1, &pw, &ph, &e) != 0 && e.code == 2 &&
				   strstr(e.msg, "scale is 0");
		}
		T_CHECK(refused == 4, "scale 0 refused by merge and the reader: %d of 4", refused);
		int pw = 0, ph = 0;
		write_raw(pth("z.pfm"), 1, 1, "-1e0", 0.25f, "");
		T_CHECK(plat_pfm_read(pth("z.pfm"), back, 1, &pw, &ph, &e) == 0 && pw == 1 && ph == 1 && back[0] == 0.25f,
			"scale -1e0 reads little-endian: %s", e.msg);
		static const char *const junk[] = { "nan", "-inf", "-", "1.0.0", "e5", "-1x" };
		int nj = 0;
		for (int i = 0; i < 6; i++) {
			write_raw(pth("z.pfm"), 1, 1, junk[i], 0.5f, "");
			nj += plat_pfm_read(pth("z.pfm"), back, 1, &pw, &ph, &e) != 0 && e.code == 2 &&
			      strstr(e.msg, "not a colour PFM");
		}
		T_CHECK(nj == 6, "scales that are not numbers refused: %d of 6", nj);
	}

	/* Flag parsers. */
	T_CHECK(merge_parse_tile("2/4", 10, 8, &x0, &y0, &x1, &y1, &e) == 0 && y0 == 2 && y1 == 4 && x1 == 10,
		"--tile 2/4 of 10x8");
	T_CHECK(merge_parse_region("1,2,10,8", 10, 8, &x0, &y0, &x1, &y1, &e) == 0 && x0 == 1 && y1 == 8,
		"--region 1,2,10,8");
	const char *bt[] = { "2", "0/4", "5/4", "1/9", "a/b", "2/4x", "" };
	int ok = 0;
	for (int i = 0; i < 7; i++)
		ok += merge_parse_tile(bt[i], 10, 8, &x0, &y0, &x1, &y1, &e) != 0 && e.code == 2 &&
		      strstr(e.msg, "--tile") != NULL;
	T_CHECK(ok == 7, "bad --tile values refused: %d/7", ok);
	const char *br[] = { "1,2,3", "0,0,11,8", "3,0,3,8", "0,0,10,8,1", "-1,0,5,5", "a,b,c,d" };
	ok = 0;
	for (int i = 0; i < 6; i++)
		ok += merge_parse_region(br[i], 10, 8, &x0, &y0, &x1, &y1, &e) != 0 && e.code == 2 &&
		      strstr(e.msg, "--region") != NULL;
	T_CHECK(ok == 6, "bad --region values refused: %d/6", ok);

	char cmd[400];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	T_CHECK(system(cmd) == 0, "cleanup");
	return t_done();
}
