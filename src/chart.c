/* chart.c - glint chart: how fast each method reaches a given error.
 *
 * For each scene: load and build once (setup.c), render a reference with the
 * scene's own method (its `method` line, else what auto picks) as two
 * independent halves with other seeds, then render every method that can
 * light the scene at equal wall-clock budgets (render_run's time_budget, the
 * pass count left open) and at equal sample counts, and compare each image
 * with the reference (metric.h: relMSE, Rousselle et al. 2011). The halves'
 * disagreement bounds the reference's own error: with halves of variance v
 * each, their difference has 2v and their average v/2, so the reference's
 * relMSE is about a quarter of the halves' relMSE against each other.
 *
 * Efficiency is 1/(relMSE x seconds) (Veach 1997, sec. 2.5.1: the inverse of
 * variance times cost), constant along a method's curve once its error is
 * variance-bound, so a ratio of efficiencies is a ratio of render times to
 * equal error. A biased method's relMSE levels off at its bias instead.
 *
 * Memory: per scene one block, planned by setup_plan with the chart's own
 * buffers (the reference, the second half, the strip) as its extra bytes.
 * The text files are composed in one static buffer. */
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include <math.h>
#include "chart.h"
#include "setup.h"
#include "render.h"
#include "metric.h"
#include "cli.h"
#include "../platform/plat.h"

#define CHART_SCENES_MAX 64
#define CHART_BUDGETS_MAX 8
#define CHART_ROWS_MAX (ITG_COUNT * 2 * CHART_BUDGETS_MAX)
#define CHART_SPP_OPEN (1 << 24)   /* a time budget's spp: the clock decides */
#define CHART_GAP 2                /* pixels between the strip's cells */

/* The suite `glint chart` runs with no SCENE named (from the source tree);
 * CHART_GENERATED stands for the one scene written by a generator instead
 * (chart_write_lights, into the output directory). */
#define CHART_GENERATED "fail_lights10k.scn"
static const char *const chart_suite[] = {
	"scenes/cornell.scn", "scenes/veach-mis.scn", "scenes/glossy.scn", "scenes/dof.scn",
	"scenes/motion.scn", "scenes/whitted.scn", "scenes/fail_caustic.scn",
	"scenes/fail_manylights.scn", "scenes/fail_mirror.scn", "scenes/fail_tinylight.scn",
	"scenes/fail_hiddenlight.scn", "scenes/fail_glossy2.scn", "scenes/fail_glasslight.scn",
	"scenes/fail_thin.scn", "scenes/fail_spherecap.scn", "scenes/fail_moire.scn",
	CHART_GENERATED,
};

/* --- the generated scene: 10^4 small lights --- */

/* A 100 x 100 grid of square lamps (0.01 a side, 0.1 apart, 1 above a
 * diffuse floor, emitting downwards only, so the camera above sees none of
 * them directly); every tenth lamp in both directions (100 of them) is 100x
 * brighter, so the bright hundredth carries half the power. Failure case:
 * uniform light selection gives the bright lamps 1 % of the shadow rays
 * where power selection (the alias table) gives them half; `all` traces
 * 10^4 shadow rays at every vertex (clean, and 10^4 times the cost); the
 * light table grows linearly with the count. The scene format has no loop,
 * so the scene is written by this generator instead of being kept as 10^4
 * lines in scenes/ (glint chart --write-lights FILE writes it). */
#define LIGHTS_SIDE 100

static int lights_writer(struct plat_out *o, void *ctx)
{
	(void)ctx;
	char line[512];
	int n = snprintf(line, sizeof line,
			 "# fail_lights10k.scn - written by glint chart --write-lights (src/chart.c): %d small lights\n"
			 "image 160 120\nspp 16\ndepth 2\ncamera eye 0 6 9 look 0 0 0 fov 45\n"
			 "material floor diffuse 0.7 0.7 0.7\nmaterial dim emit 100 100 100\n"
			 "material bright emit 10000 9500 8500\n"
			 "quad -6 0 -6   -6 0 6   6 0 6   6 0 -6   floor\n", LIGHTS_SIDE * LIGHTS_SIDE);
	if (plat_out_write(o, line, (size_t)n))
		return -1;
	for (int i = 0; i < LIGHTS_SIDE; i++)
		for (int j = 0; j < LIGHTS_SIDE; j++) {
			/* centres at -4.95 .. 4.95, corners 0.005 off, in thousandths so
			 * the text is exact; the corners turn clockwise seen from above
			 * (the front face looks down) */
			int x = 100 * i - 4950, z = 100 * j - 4950;
			char c[4][40];
			const int cx[4] = { x - 5, x + 5, x + 5, x - 5 }, cz[4] = { z - 5, z - 5, z + 5, z + 5 };
			for (int k = 0; k < 4; k++)
				snprintf(c[k], sizeof c[k], "%s%d.%03d 1 %s%d.%03d", cx[k] < 0 ? "-" : "", abs(cx[k]) / 1000,
					 abs(cx[k]) % 1000, cz[k] < 0 ? "-" : "", abs(cz[k]) / 1000, abs(cz[k]) % 1000);
			n = snprintf(line, sizeof line, "quad %s  %s  %s  %s %s\n", c[0], c[1], c[2], c[3],
				     i % 10 == 5 && j % 10 == 5 ? "bright" : "dim");
			if (plat_out_write(o, line, (size_t)n))
				return -1;
		}
	return 0;
}

static int chart_write_lights(const char *path, struct rt_err *e)
{
	return plat_write_atomic(path, lights_writer, NULL, e);
}

enum { MODE_TIME, MODE_SPP };
static const char *const mode_names[] = { "time", "spp" };

struct chart_cfg {
	int side;                      /* longest image side (a larger scene is scaled down) */
	double times[CHART_BUDGETS_MAX]; int ntimes;
	int spps[CHART_BUDGETS_MAX]; int nspps;
	double ref_half;               /* seconds for each half of the reference */
	int strip;                     /* index into times of the equal-time strip */
};

static const struct chart_cfg cfg_full = {
	256, { 0.25, 0.5, 1, 2, 4, 8 }, 6, { 1, 4, 16, 64, 256 }, 5, 32.0, 2,
};
static const struct chart_cfg cfg_quick = {
	64, { 0.1, 0.2, 0.4 }, 3, { 1, 4, 16 }, 3, 1.0, 1,
};

struct chart_row {
	int method, mode;
	double budget;                 /* seconds or spp */
	int spp;                       /* reached */
	double seconds;
	struct metric m;
	/* stability (see chart_stability) */
	uint64_t dropped;              /* samples the render counted as black: NaN or infinite */
	size_t fireflies;              /* pixels far above the reference's neighbourhood */
	double max_err;                /* largest per-pixel relative squared error */
};

/* What the index needs of a scene once its block is gone. */
struct chart_scene {
	char name[64], path[256];
	int width, height, ref_method, ref_spp;
	int generated;                 /* written into the output directory by the chart */
	double ref_halves_relmse;      /* the halves against each other */
	int methods[ITG_COUNT], nmethods;
	struct chart_row rows[CHART_ROWS_MAX];
	int nrows;
};

static struct chart_scene chart_scenes[CHART_SCENES_MAX];

/* --- text composed in a static buffer, written atomically --- */

static struct {
	char buf[1 << 18];
	size_t n;
	int overflow;
} tx;

static void tx_reset(void) { tx.n = 0, tx.overflow = 0; }

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
static void tx_printf(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	size_t room = sizeof tx.buf - tx.n;
	int k = vsnprintf(tx.buf + tx.n, room, fmt, ap);
	va_end(ap);
	if (k < 0 || (size_t)k >= room)
		tx.overflow = 1;
	else
		tx.n += (size_t)k;
}

static int tx_writer(struct plat_out *o, void *ctx)
{
	(void)ctx;
	return plat_out_write(o, tx.buf, tx.n);
}

static int tx_write(const char *path, struct rt_err *e)
{
	if (tx.overflow)
		return rt_fail_rt(e, "%s: internal: text longer than %zu bytes", path, sizeof tx.buf);
	return plat_write_atomic(path, tx_writer, NULL, e);
}

static int path_join(char *out, size_t cap, const char *dir, const char *name, const char *suffix,
		     struct rt_err *e)
{
	if (snprintf(out, cap, "%s/%s%s", dir, name, suffix) >= (int)cap)
		return rt_fail(e, "glint: chart: path too long: %s/%s%s", dir, name, suffix);
	return 0;
}

/* --- which methods can render a scene --- */

static int scene_has_light(const struct scene *s, int point)
{
	for (uint32_t i = 0; i < s->nlights; i++)
		if (light_is_delta(&s->lights[i]) == point)
			return 1;
	return 0;
}

/* Whitted's method lights only from point lights (an area emitter is just
 * seen), and BSDF sampling alone never hits a point light: each is left out
 * where it would draw nothing but emitters. */
static int method_fits(int m, const struct scene *s)
{
	if (m == ITG_WHITTED)
		return scene_has_light(s, 1);
	if (m == ITG_PATH_BSDF)
		return scene_has_light(s, 0) || s->env.x > 0.0f || s->env.y > 0.0f || s->env.z > 0.0f;
	return 1;
}

/* --- one render --- */

struct chart_run {
	struct setup *su;
	int threads;
};

static int chart_stop(void *p)
{
	(void)p;
	return plat_interrupted() != 0;
}

/* Renders method m into su->image: spp samples, or until `seconds` pass (spp 0). */
static int chart_render(struct chart_run *r, int m, uint32_t seed, int spp, double seconds,
			struct render_stats *st, struct rt_err *e)
{
	struct setup *su = r->su;
	struct cam cam;
	struct smp smp;
	struct itg_ctx ctx;
	int n = seconds > 0.0 ? CHART_SPP_OPEN : spp;
	setup_ctx(su, SMP_SOBOL, seed, n, LSEL_POWER, &cam, &smp, &ctx);
	struct film film = su->film;
	if (m != ITG_LIGHT)
		film.splat = NULL;   /* only particles splat: the camera methods resolve without it */
	film_clear(&film);
	struct render_opts ro;
	render_opts_default(&ro, su->s.width, su->s.height);
	ro.method = m;
	ro.spp = n;
	ro.threads = r->threads;
	ro.time_budget = seconds;
	ro.should_stop = chart_stop;
	ro.ws = su->ws, ro.ws_bytes = su->ws_bytes;
	if (render_run(&ctx, &ro, &film, su->image, st, e))
		return -1;
	if (st->stopped == 1)
		return rt_fail_rt(e, "glint: chart: interrupted");
	return 0;
}

/* The reference: two halves of ref_half seconds each with their own seeds,
 * averaged by sample count into ref; returns the halves' relMSE. */
static int chart_reference(struct chart_run *r, struct chart_scene *cs, double half, float *ref,
			   float *other, struct rt_err *e)
{
	struct setup *su = r->su;
	size_t n = (size_t)su->s.width * (size_t)su->s.height * 3;
	struct render_stats a, b;
	if (chart_render(r, cs->ref_method, 7919, 0, half, &a, e))
		return -1;
	memcpy(other, su->image, n * sizeof *other);
	if (chart_render(r, cs->ref_method, 104729, 0, half, &b, e))
		return -1;
	struct metric m;
	metric_compare(other, su->image, su->s.width, su->s.height, &m);
	cs->ref_halves_relmse = m.relmse;
	double wa = a.spp_done + b.spp_done > 0 ? (double)a.spp_done / (a.spp_done + b.spp_done) : 0.5;
	for (size_t i = 0; i < n; i++)
		ref[i] = (float)(wa * other[i] + (1.0 - wa) * su->image[i]);
	cs->ref_spp = a.spp_done + b.spp_done;
	return 0;
}

/* --- the false-colour strip --- */

/* Relative squared error 1e-4 .. 1 on a log scale, dark blue through red to
 * pale yellow (display values, squared to be near linear for the sRGB
 * encode); NaN/Inf in bright green. */
static void false_colour(double err, float *out)
{
	static const float stops[5][3] = {
		{ 0.02f, 0.02f, 0.10f }, { 0.25f, 0.10f, 0.60f }, { 0.80f, 0.20f, 0.35f },
		{ 0.98f, 0.60f, 0.10f }, { 1.00f, 1.00f, 0.80f },
	};
	if (!isfinite(err)) {
		out[0] = 0.0f, out[1] = 1.0f, out[2] = 0.0f;
		return;
	}
	double t = err > 0.0 ? (log10(err) + 4.0) / 4.0 : 0.0;
	t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
	double x = t * 4.0;
	int k = x >= 4.0 ? 3 : (int)x;
	float f = (float)(x - k);
	for (int c = 0; c < 3; c++) {
		float v = stops[k][c] + f * (stops[k + 1][c] - stops[k][c]);
		out[c] = v * v;
	}
}

struct strip {
	float *px;
	int w, h;                      /* strip size */
	int cw, ch;                    /* cell size (the image's) */
};

static void strip_cell(struct strip *sp, int col, int row, const float *img, const float *ref)
{
	int ox = CHART_GAP + col * (sp->cw + CHART_GAP), oy = CHART_GAP + row * (sp->ch + CHART_GAP);
	for (int y = 0; y < sp->ch; y++)
		for (int x = 0; x < sp->cw; x++) {
			size_t i = 3 * ((size_t)y * sp->cw + x);
			float *d = sp->px + 3 * ((size_t)(oy + y) * sp->w + ox + x);
			if (!ref) {
				memcpy(d, img + i, 3 * sizeof *d);
				continue;
			}
			double err = 0.0;
			for (int c = 0; c < 3; c++) {
				double dv = (double)img[i + c] - ref[i + c];
				err += dv * dv / ((double)ref[i + c] * ref[i + c] + 1e-2) / 3.0;
			}
			false_colour(err, d);
		}
}

/* Under the reference: the colour scale, 1e-4 at the left to 1 at the right. */
static void strip_scale(struct strip *sp)
{
	int ox = CHART_GAP, oy = 2 * CHART_GAP + sp->ch;
	for (int y = 0; y < sp->ch; y++)
		for (int x = 0; x < sp->cw; x++)
			false_colour(pow(10.0, -4.0 + 4.0 * (x + 0.5) / sp->cw),
				     sp->px + 3 * ((size_t)(oy + y) * sp->w + ox + x));
}

/* --- the SVG chart --- */

static const char *const colours[ITG_COUNT] = { "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
						"#8c564b" };

/* A marker of shape k (by method) at (x, y); hollow for equal-sample points. */
static void svg_marker(int k, double x, double y, const char *c, int hollow)
{
	const char *fill = hollow ? "white" : c;
	switch (k % 6) {
	case 0: tx_printf("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\"", x, y); break;
	case 1: tx_printf("<rect x=\"%.1f\" y=\"%.1f\" width=\"7\" height=\"7\"", x - 3.5, y - 3.5); break;
	case 2: tx_printf("<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\"", x, y - 4.5, x + 4.5, y + 3.5,
			  x - 4.5, y + 3.5); break;
	case 3: tx_printf("<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f %.1f,%.1f\"", x, y - 5, x + 5, y,
			  x, y + 5, x - 5, y); break;
	case 4: tx_printf("<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\"", x, y + 4.5, x + 4.5, y - 3.5,
			  x - 4.5, y - 3.5); break;
	default: tx_printf("<rect x=\"%.1f\" y=\"%.1f\" width=\"8\" height=\"8\" transform=\"rotate(45 %.1f %.1f)\"",
			   x - 4, y - 4, x, y); break;
	}
	tx_printf(" fill=\"%s\" stroke=\"%s\" stroke-width=\"1.5\"/>\n", fill, c);
}

/* A budget that ended before one whole pass leaves a partial image (black
 * tiles): its error measures the clock, not the method, so it is in the CSV
 * (spp 0) but not on the chart or in the efficiency table. */
static int row_plottable(const struct chart_row *r)
{
	return r->spp > 0 && r->seconds > 0.0 && r->m.relmse > 0.0 && isfinite(r->m.relmse);
}

static void svg_chart(const struct chart_scene *cs)
{
	enum { W = 720, H = 440, L = 70, R = 170, T = 40, B = 50 };
	double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
	for (int i = 0; i < cs->nrows; i++) {
		const struct chart_row *r = &cs->rows[i];
		if (!row_plottable(r))
			continue;
		x0 = fmin(x0, log10(r->seconds)), x1 = fmax(x1, log10(r->seconds));
		y0 = fmin(y0, log10(r->m.relmse)), y1 = fmax(y1, log10(r->m.relmse));
	}
	double bound = cs->ref_halves_relmse / 4.0;
	if (bound > 0.0)
		y0 = fmin(y0, log10(bound));
	if (x0 > x1)
		x0 = -1, x1 = 0, y0 = -1, y1 = 0;
	x0 = floor(x0), x1 = ceil(x1), y0 = floor(y0), y1 = ceil(y1);
	if (x1 <= x0) x1 = x0 + 1;
	if (y1 <= y0) y1 = y0 + 1;
#define PX(s) (L + (log10(s) - x0) / (x1 - x0) * (W - L - R))
#define PY(v) (H - B - (log10(v) - y0) / (y1 - y0) * (H - B - T))
	tx_printf("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
		  "font-family=\"sans-serif\" font-size=\"12\">\n", W, H);
	tx_printf("<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", W, H);
	tx_printf("<text x=\"%d\" y=\"20\" font-size=\"14\">%s %dx%d: relMSE against a %s reference (%d spp)</text>\n",
		  L, cs->name, cs->width, cs->height, itg_method_name(cs->ref_method), cs->ref_spp);
	for (double k = x0; k <= x1; k++) {
		double X = PX(pow(10.0, k));
		tx_printf("<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#ddd\"/>\n", X, T, X, H - B);
		tx_printf("<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%g s</text>\n", X, H - B + 16, pow(10.0, k));
	}
	for (double k = y0; k <= y1; k++) {
		double Y = PY(pow(10.0, k));
		tx_printf("<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", L, Y, W - R, Y);
		tx_printf("<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">1e%d</text>\n", L - 6, Y + 4, (int)k);
	}
	tx_printf("<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">render time (s)</text>\n", (W - R + L) / 2, H - 12);
	tx_printf("<text x=\"16\" y=\"%d\" transform=\"rotate(-90 16 %d)\" text-anchor=\"middle\">relMSE</text>\n",
		  H / 2, H / 2);
	if (bound > 0.0) {
		double Y = PY(bound);
		tx_printf("<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>\n",
			  L, Y, W - R, Y);
		tx_printf("<text x=\"%d\" y=\"%.1f\" fill=\"#666\" text-anchor=\"end\">reference error</text>\n",
			  W - R - 4, Y - 4);
	}
	for (int k = 0; k < cs->nmethods; k++) {
		int m = cs->methods[k];
		const char *c = colours[m];
		tx_printf("<polyline class=\"method\" data-method=\"%s\" fill=\"none\" stroke=\"%s\" stroke-width=\"2\" points=\"",
			  itg_method_name(m), c);
		for (int i = 0; i < cs->nrows; i++) {
			const struct chart_row *r = &cs->rows[i];
			if (r->method == m && r->mode == MODE_TIME && row_plottable(r))
				tx_printf("%.1f,%.1f ", PX(r->seconds), PY(r->m.relmse));
		}
		tx_printf("\"/>\n");
		for (int i = 0; i < cs->nrows; i++) {
			const struct chart_row *r = &cs->rows[i];
			if (r->method == m && row_plottable(r))
				svg_marker(m, PX(r->seconds), PY(r->m.relmse), c, r->mode == MODE_SPP);
		}
		/* the legend: the line's colour and marker, then the name */
		double ly = T + 10 + 20 * k, lx = W - R + 16;
		tx_printf("<g class=\"legend\"><line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
			  "stroke-width=\"2\"/>\n", lx, ly, lx + 28, ly, c);
		svg_marker(m, lx + 14, ly, c, 0);
		tx_printf("<text x=\"%.1f\" y=\"%.1f\">%s</text></g>\n", lx + 36, ly + 4, itg_method_name(m));
	}
	double ny = T + 20 + 20 * cs->nmethods;
	tx_printf("<text x=\"%d\" y=\"%.1f\" font-size=\"11\" fill=\"#444\">filled: equal time</text>\n", W - R + 16, ny);
	tx_printf("<text x=\"%d\" y=\"%.1f\" font-size=\"11\" fill=\"#444\">hollow: equal samples</text>\n", W - R + 16,
		  ny + 15);
	tx_printf("</svg>\n");
#undef PX
#undef PY
}

/* --- one scene --- */

static void scene_name(const char *path, char *out, size_t cap)
{
	const char *b = strrchr(path, '/');
	b = b ? b + 1 : path;
	size_t n = strlen(b);
	const char *dot = strrchr(b, '.');
	if (dot && dot != b)
		n = (size_t)(dot - b);
	snprintf(out, cap, "%.*s", (int)n, b);
}

/* Stability beside the average error: a method can reach a fair relMSE and
 * still show a few blinding pixels. A firefly is a pixel whose luminance is
 * more than CHART_FIREFLY times the brightest of the reference's 3x3
 * neighbourhood around it (plus 0.01, relMSE's own floor, so that a dark
 * region's noise is not one); the largest error is the largest per-pixel
 * term of relMSE (its mean over the channels; NaN/Inf pixels are counted
 * apart, by metric_compare). */
#define CHART_FIREFLY 10.0

static double lum3(const float *p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

static void chart_stability(const float *img, const float *ref, int w, int h, struct chart_row *r)
{
	r->fireflies = 0, r->max_err = 0.0;
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			const float *p = img + 3 * ((size_t)y * w + x), *q = ref + 3 * ((size_t)y * w + x);
			if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])))
				continue;
			double err = 0.0;
			for (int c = 0; c < 3; c++)
				err += ((double)p[c] - q[c]) * ((double)p[c] - q[c]) / ((double)q[c] * q[c] + 1e-2) / 3.0;
			r->max_err = fmax(r->max_err, err);
			double top = 0.0;
			for (int dy = -1; dy <= 1; dy++)
				for (int dx = -1; dx <= 1; dx++) {
					int u = x + dx, v = y + dy;
					if (u >= 0 && v >= 0 && u < w && v < h)
						top = fmax(top, lum3(ref + 3 * ((size_t)v * w + u)));
				}
			r->fireflies += lum3(p) > CHART_FIREFLY * (top + 0.01);
		}
}

static void add_row(struct chart_scene *cs, int m, int mode, double budget, const struct render_stats *st,
		    const float *img, const float *ref)
{
	struct chart_row *r = &cs->rows[cs->nrows++];
	r->method = m, r->mode = mode, r->budget = budget;
	r->spp = st->spp_done, r->seconds = st->seconds;
	r->dropped = st->dropped;
	metric_compare(img, ref, cs->width, cs->height, &r->m);
	chart_stability(img, ref, cs->width, cs->height, r);
}

static int chart_scene_run(const char *path, const char *dir, const struct chart_cfg *cfg, int threads,
			   const struct cli_shared *shared, struct chart_scene *cs, struct rt_err *e)
{
	memset(cs, 0, sizeof *cs);
	snprintf(cs->path, sizeof cs->path, "%s", path);
	scene_name(path, cs->name, sizeof cs->name);
	struct setup su;
	struct setup_opts so = SETUP_OPTS_DEFAULT;
	so.scene = path;
	so.splat = 1;   /* light tracing is among the methods */
	so.threads = threads;
	so.layout = shared->layout, so.quality = shared->quality;
	so.any_method = 1;   /* so are all the others: workspaces for the largest */
	/* a first count for the image size, which then sets the chart's size */
	if (setup_plan(&su, &so, e))
		return -1;
	int w = su.width, h = su.height;
	if (w > cfg->side || h > cfg->side) {
		double k = (double)cfg->side / (w > h ? w : h);
		w = (int)fmax(1.0, floor(w * k + 0.5)), h = (int)fmax(1.0, floor(h * k + 0.5));
	}
	int nm = ITG_COUNT;   /* at most: the strip's width */
	int sw = CHART_GAP + (nm + 1) * (w + CHART_GAP), sh = CHART_GAP + 2 * (h + CHART_GAP);
	size_t img = (size_t)w * (size_t)h * 3 * sizeof(float);
	so.width = w, so.height = h;
	so.extra = 2 * arena_need(img, 16) + arena_need((size_t)sw * (size_t)sh * 3 * sizeof(float), 16);
	if (setup_plan(&su, &so, e))
		return -1;
	int rc = -1;
	if (setup_open(&su, e))
		goto out;
	su.s.width = w, su.s.height = h;
	if (setup_build(&su, e))
		goto out;
	cs->width = w, cs->height = h;
	int scene_method = itg_method_from_name(su.counts.method_name);   /* -1 for none, ITG_AUTO for auto */
	cs->ref_method = scene_method >= 0 ? scene_method : itg_method_auto(&su.s);
	float *ref = arena_alloc(&su.arena, img, 16);
	float *other = arena_alloc(&su.arena, img, 16);
	struct strip strip = { arena_zalloc(&su.arena, (size_t)sw * sh * 3 * sizeof(float), 16), sw, sh, w, h };
	if (!ref || !other || !strip.px) {
		rt_fail_rt(e, "%s: internal: chart buffers exceed the plan", path);
		goto out;
	}
	for (size_t i = 0; i < (size_t)sw * sh * 3; i++)
		strip.px[i] = 0.18f;   /* mid grey between the cells */
	struct chart_run run = { &su, threads };
	plat_eprintf("chart: %s %dx%d: reference %s, 2 x %.1f s\n", cs->name, w, h, itg_method_name(cs->ref_method),
		     cfg->ref_half);
	if (chart_reference(&run, cs, cfg->ref_half, ref, other, e))
		goto out;
	strip_cell(&strip, 0, 0, ref, NULL);
	strip_scale(&strip);
	for (int m = 0; m < ITG_COUNT; m++) {
		if (!method_fits(m, &su.s))
			continue;
		int col = 1 + cs->nmethods;
		cs->methods[cs->nmethods++] = m;
		struct render_stats st;
		for (int b = 0; b < cfg->ntimes; b++) {
			if (chart_render(&run, m, 1, 0, cfg->times[b], &st, e))
				goto out;
			add_row(cs, m, MODE_TIME, cfg->times[b], &st, su.image, ref);
			if (b == cfg->strip) {
				strip_cell(&strip, col, 0, su.image, NULL);
				strip_cell(&strip, col, 1, su.image, ref);
			}
		}
		for (int b = 0; b < cfg->nspps; b++) {
			if (chart_render(&run, m, 1, cfg->spps[b], 0.0, &st, e))
				goto out;
			add_row(cs, m, MODE_SPP, cfg->spps[b], &st, su.image, ref);
		}
		const struct chart_row *last = &cs->rows[cs->nrows - cfg->nspps - 1];
		plat_eprintf("chart: %s %-9s %5d spp in %.2f s: relMSE %.3g\n", cs->name, itg_method_name(m), last->spp,
			     last->seconds, last->m.relmse);
	}
	/* the files: CSV, SVG, strip, reference */
	char file[4096];
	tx_reset();
	tx_printf("method,mode,budget,spp,seconds,relmse,rmse,mean,mean_ref,nonfinite,dropped,fireflies,max_err\n");
	for (int i = 0; i < cs->nrows; i++) {
		const struct chart_row *r = &cs->rows[i];
		tx_printf("%s,%s,%g,%d,%.4f,%.6g,%.6g,%.6g,%.6g,%zu,%llu,%zu,%.6g\n", itg_method_name(r->method),
			  mode_names[r->mode], r->budget, r->spp, r->seconds, r->m.relmse, r->m.rmse, r->m.mean,
			  r->m.mean_ref, r->m.nonfinite, (unsigned long long)r->dropped, r->fireflies, r->max_err);
	}
	if (path_join(file, sizeof file, dir, cs->name, ".csv", e) || tx_write(file, e))
		goto out;
	tx_reset();
	svg_chart(cs);
	if (path_join(file, sizeof file, dir, cs->name, ".svg", e) || tx_write(file, e))
		goto out;
	/* only the cells of the methods run (the strip was laid out for all) */
	struct strip used = strip;
	used.w = CHART_GAP + (cs->nmethods + 1) * (w + CHART_GAP);
	for (int y = 0; y < sh; y++)   /* repack the rows to the narrower width */
		memmove(strip.px + 3 * (size_t)y * used.w, strip.px + 3 * (size_t)y * sw, 3 * (size_t)used.w * sizeof(float));
	if (path_join(file, sizeof file, dir, cs->name, "-strip.png", e) ||
	    plat_image_write(file, strip.px, used.w, sh, e))
		goto out;
	if (path_join(file, sizeof file, dir, cs->name, "-ref.pfm", e) || plat_image_write(file, ref, w, h, e))
		goto out;
	rc = 0;
out:
	setup_free(&su);
	return rc;
}

/* --- the index --- */

/* Seconds method m takes to reach relMSE `goal` along its equal-time
 * points, interpolated on the log-log chart between the two budgets that
 * bracket it, written into buf; "< T" when the first whole-pass budget is
 * already below, "> T" when the largest is not. */
static void time_to(const struct chart_scene *cs, int m, double goal, char *buf, size_t cap)
{
	const struct chart_row *prev = NULL;
	snprintf(buf, cap, "-");
	for (int i = 0; i < cs->nrows; i++) {
		const struct chart_row *r = &cs->rows[i];
		if (r->method != m || r->mode != MODE_TIME || !row_plottable(r))
			continue;
		if (r->m.relmse <= goal) {
			if (!prev) {
				snprintf(buf, cap, "< %.3g s", r->seconds);
			} else {
				double f = log(prev->m.relmse / goal) / log(prev->m.relmse / r->m.relmse);
				snprintf(buf, cap, "%.3g s", exp(log(prev->seconds) + f * log(r->seconds / prev->seconds)));
			}
			return;
		}
		prev = r;
		snprintf(buf, cap, "> %.3g s", r->seconds);
	}
}

/* Whitted's and Cook's methods leave out light (indirect diffuse; glossy and
 * area lighting beyond their sampling) and converge to something else: their
 * mean bias, (mean - reference mean) / reference mean, at the largest
 * equal-sample budget, where noise is least (the image is the one
 * `glint SCENE --size WxH --method M --spp N --sampler sobol --seed 1`
 * renders, so `glint diff IMAGE NAME-ref.pfm` gives the same means). The
 * chart renders without --clamp, so no clamped row has a bias to state. */
static int method_biased(int m) { return m == ITG_WHITTED || m == ITG_DISTRIB; }

static void index_bias(const struct chart_scene *cs, const struct chart_cfg *cfg)
{
	int spp = cfg->spps[cfg->nspps - 1], n = 0;
	for (int i = 0; i < cs->nrows; i++) {
		const struct chart_row *r = &cs->rows[i];
		if (!method_biased(r->method) || r->mode != MODE_SPP || r->budget != spp)
			continue;
		if (!n++)
			tx_printf("Mean bias of the biased methods, (mean - reference mean) / reference mean at %d spp "
				  "(Sobol, seed 1):", spp);
		if (r->m.mean_ref > 0.0 && isfinite(r->m.mean))
			tx_printf(" %s %+.6f,", itg_method_name(r->method), (r->m.mean - r->m.mean_ref) / r->m.mean_ref);
		else
			tx_printf(" %s -,", itg_method_name(r->method));   /* a black reference: no ratio */
	}
	if (n) {
		tx.n--;   /* the last comma */
		tx_printf(" (the image's noise adds to it: the bias is what stays as the samples grow).\n\n");
	}
}

static void index_scene(const struct chart_scene *cs, const struct chart_cfg *cfg)
{
	tx_printf("## %s\n\n", cs->name);
	tx_printf("`%s` at %dx%d. Reference: `%s`, %d spp in two independent halves (seeds 7919, 104729) "
		  "whose relMSE against each other is %.3g, so the reference's own relMSE is about %.3g "
		  "(a quarter of that): errors below it are not resolved.\n\n",
		  cs->path, cs->width, cs->height, itg_method_name(cs->ref_method), cs->ref_spp, cs->ref_halves_relmse,
		  cs->ref_halves_relmse / 4.0);
	tx_printf("[CSV](%s.csv) · [chart](%s.svg) · [equal-time strip](%s-strip.png) · [reference](%s-ref.pfm)",
		  cs->name, cs->name, cs->name, cs->name);
	if (cs->generated)
		tx_printf(" · [scene](%s.scn) (written by glint chart --write-lights)", cs->name);
	tx_printf("\n\n");
	tx_printf("![%s: relMSE against seconds](%s.svg)\n\n", cs->name, cs->name);
	tx_printf("Efficiency 1/(relMSE x seconds) at each equal-time budget (higher is better; "
		  "spp and relMSE at the largest budget; the time to relMSE 1e-3 interpolated between budgets; "
		  "- where the budget ended before one whole pass). Stability at the largest budget: fireflies are "
		  "pixels brighter than %g x (the reference's brightest in their 3x3 neighbourhood + 0.01), max err "
		  "the largest per-pixel relative squared error, dropped the NaN/Inf samples the renders counted as "
		  "black (summed over all of the method's renders, equal time and equal samples):\n\n"
		  "| method | spp | relMSE | mean/ref | to 1e-3 | dropped | fireflies | max err |", CHART_FIREFLY);
	for (int b = 0; b < cfg->ntimes; b++)
		tx_printf(" %g s |", cfg->times[b]);
	tx_printf("\n|---|---|---|---|---|---|---|---|");
	for (int b = 0; b < cfg->ntimes; b++)
		tx_printf("---|");
	tx_printf("\n");
	for (int k = 0; k < cs->nmethods; k++) {
		int m = cs->methods[k];
		const struct chart_row *last = NULL;
		for (int i = 0; i < cs->nrows; i++)
			if (cs->rows[i].method == m && cs->rows[i].mode == MODE_TIME)
				last = &cs->rows[i];
		if (!last)
			continue;
		char to[32];
		time_to(cs, m, 1e-3, to, sizeof to);
		unsigned long long dropped = 0;
		for (int i = 0; i < cs->nrows; i++)
			if (cs->rows[i].method == m)
				dropped += cs->rows[i].dropped;
		tx_printf("| %s | %d | %.3g | %.4f | %s | %llu | %zu | %.3g |", itg_method_name(m), last->spp,
			  last->m.relmse, last->m.mean_ref > 0.0 ? last->m.mean / last->m.mean_ref : 0.0, to, dropped,
			  last->fireflies, last->max_err);
		for (int i = 0; i < cs->nrows; i++) {
			const struct chart_row *r = &cs->rows[i];
			if (r->method != m || r->mode != MODE_TIME)
				continue;
			if (row_plottable(r))
				tx_printf(" %.3g |", 1.0 / (r->m.relmse * r->seconds));
			else
				tx_printf(" - |");   /* not one whole pass in the budget */
		}
		tx_printf("\n");
	}
	tx_printf("\n");
	index_bias(cs, cfg);
	tx_printf("Equal time, %g s each: the reference, then each method in the order above; below each, its "
		  "relative squared error per pixel on a log scale from 1e-4 (dark blue) to 1 (pale yellow), "
		  "the scale itself under the reference; green marks NaN/Inf.\n\n![%s equal-time strip](%s-strip.png)\n\n",
		  cfg->times[cfg->strip], cs->name, cs->name);
}

static int chart_index(const char *dir, int argc, char **argv, int nscenes, const struct chart_cfg *cfg,
		       int threads, const char *version, struct rt_err *e)
{
	char machine[512], file[4096];
	plat_machine(machine, sizeof machine);
	tx_reset();
	tx_printf("# glint chart: speed against accuracy\n\n");
	tx_printf("Made by `glint");
	for (int i = 0; i < argc; i++)
		tx_printf(" %s", argv[i]);
	tx_printf("` with glint %s on %s, %d threads.\n\n", version, machine, threads);
	tx_printf("Each method renders each scene at equal wall-clock budgets (");
	for (int b = 0; b < cfg->ntimes; b++)
		tx_printf("%s%g", b ? ", " : "", cfg->times[b]);
	tx_printf(" s; the clock alone decides the samples) and at equal samples (");
	for (int b = 0; b < cfg->nspps; b++)
		tx_printf("%s%d", b ? ", " : "", cfg->spps[b]);
	tx_printf(" spp), Sobol sampler, seed 1, and is compared with the scene's reference (relMSE: "
		  "mean of (x-r)^2/(r^2+0.01) over pixels and channels). Timing on a loaded machine is noise; "
		  "the equal-sample rows are reproducible bit for bit. Whitted's method is charted only where "
		  "there are point lights, path-bsdf only where there is an area light or a sky.\n\n");
	for (int i = 0; i < nscenes; i++)
		tx_printf("- [%s](#%s): [CSV](%s.csv), [chart](%s.svg), [strip](%s-strip.png)\n", chart_scenes[i].name,
			  chart_scenes[i].name, chart_scenes[i].name, chart_scenes[i].name, chart_scenes[i].name);
	tx_printf("\n");
	for (int i = 0; i < nscenes; i++)
		index_scene(&chart_scenes[i], cfg);
	return path_join(file, sizeof file, dir, "index", ".md", e) || tx_write(file, e) ? -1 : 0;
}

static const char *const chart_usage[] = {
	"usage: glint chart [options] [SCENE...]\n"
	"  render every method that can light each SCENE (default: the suite in scenes/)\n"
	"  at equal time budgets and equal samples against a reference; write per scene\n"
	"  NAME.csv, NAME.svg, NAME-strip.png, NAME-ref.pfm and an index.md into DIR\n"
	"  -o, --output DIR     output directory (default chart; created)\n"
	"  --quick              budgets 0.1-0.4 s and 1-16 spp at 64 pixels a side (a first\n"
	"                       look, CI)\n"
	"  -j, --threads N      worker threads, 1..256 (default: online CPUs)\n"
	"  --bvh L              BVH leaf layout: fast, compact or ref (the pixels are the same)\n"
	"  --bvh-quality Q      high or medium\n"
	"  --write-lights FILE  write the suite's generated scene (10^4 small lights)\n"
	"                       to FILE and render nothing\n"
	"  -h, --help           this text\n"
	"  options as rendering takes them: --opt VALUE, --opt=VALUE, -j2; -- ends them\n"
	"  (a SCENE after it may start with -)\n",
	NULL
};

struct chart_opts {
	const char *dir;
	const char *scenes[CHART_SCENES_MAX];
	int nscenes;
	const struct chart_cfg *cfg;
	const char *write_lights;      /* --write-lights FILE: write it, render nothing */
};

static struct chart_opts *chart_opts(struct cli *c) { return c->own; }

static int take_scene(struct cli *c, const char *word)
{
	struct chart_opts *o = chart_opts(c);
	if (o->nscenes == CHART_SCENES_MAX) {
		char msg[64];
		snprintf(msg, sizeof msg, "more than %d scenes, got another", CHART_SCENES_MAX);
		return cli_bad(c, msg, word);
	}
	o->scenes[o->nscenes++] = word;
	return 0;
}

static int take_dir(struct cli *c, const char *const *val) { chart_opts(c)->dir = val[0]; return 0; }
static int take_quick(struct cli *c, const char *const *val) { (void)val; chart_opts(c)->cfg = &cfg_quick; return 0; }
static int take_write_lights(struct cli *c, const char *const *val) { chart_opts(c)->write_lights = val[0]; return 0; }

/* The shared camera options would move every scene's camera: refused. */
static int take_camera(struct cli *c, const char *const *val)
{
	(void)val;
	char msg[96];
	snprintf(msg, sizeof msg, "%s does not apply: each scene keeps its own camera", c->name);
	return cli_bad(c, msg, NULL);
}

static const struct cli_opt chart_opts_table[] = {
	{ "--output", "-o", 1, take_dir },
	{ "--quick", NULL, 0, take_quick },
	{ "--write-lights", NULL, 1, take_write_lights },
	{ "--eye", NULL, 3, take_camera },
	{ "--look", NULL, 3, take_camera },
	{ "--up", NULL, 3, take_camera },
	{ "--fov", NULL, 1, take_camera },
	{ NULL, NULL, 0, NULL }
};

int chart_main(int argc, char **argv, const char *version, struct rt_err *e)
{
	struct chart_opts o = { .dir = "chart", .cfg = &cfg_full };
	struct cli_shared sh;
	cli_shared_default(&sh);
	struct cli c = { "glint chart", chart_usage, chart_opts_table, &o, &sh, take_scene, e, NULL };
	int rc = cli_parse(&c, argc, argv, 1);
	if (rc)
		return rc > 0 ? 0 : -1;
	if (o.write_lights)
		return chart_write_lights(o.write_lights, e);
	const char *dir = o.dir;
	const char **scenes = o.scenes;
	int nscenes = o.nscenes, threads = sh.threads;
	const struct chart_cfg *cfg = o.cfg;
	static char generated[4096];
	int gen = -1;   /* which of scenes is written by chart_write_lights */
	if (!nscenes)
		for (size_t i = 0; i < sizeof chart_suite / sizeof *chart_suite; i++) {
			if (!strcmp(chart_suite[i], CHART_GENERATED)) {
				if (path_join(generated, sizeof generated, dir, CHART_GENERATED, "", e))
					return -1;
				gen = nscenes;
				scenes[nscenes++] = generated;
				continue;
			}
			scenes[nscenes++] = chart_suite[i];
		}
	/* every scene must parse before an hour of rendering starts */
	for (int i = 0; i < nscenes; i++) {
		struct scene_counts counts;
		if (i != gen && load_count(scenes[i], NULL, &counts, e))
			return -1;
	}
	if (plat_mkdir(dir, e))
		return -1;
	if (gen >= 0 && chart_write_lights(generated, e))
		return -1;
	plat_interrupt_install();
	double t0 = plat_now();
	for (int i = 0; i < nscenes; i++) {
		if (chart_scene_run(scenes[i], dir, cfg, threads, &sh, &chart_scenes[i], e))
			return plat_interrupted() ? (plat_eprintf("%s\n", e->msg), 130) : -1;
		chart_scenes[i].generated = i == gen;
	}
	if (chart_index(dir, argc, argv, nscenes, cfg, threads, version, e))
		return -1;
	plat_eprintf("chart: %d scenes in %.0f s; wrote %s/index.md\n", nscenes, plat_now() - t0, dir);
	return 0;
}
