/* main.c - the glint command line.
 *
 *   glint [options] SCENE            render SCENE (.scn or .obj)
 *   glint bench MESH.obj [...]       ray-tracing benchmark (bench.c)
 *   glint merge PARTS... -o OUT      assemble farm-rendered parts (merge.c)
 *
 * Start-up: parse the flags, count the scene (pass 1), plan the memory, take
 * the one block, load (pass 2), build the BVH, render, write. Exit 0 ok,
 * 1 runtime failure, 2 usage or input error; nothing is written on failure.
 * 130: interrupted (SIGINT/SIGTERM); the last whole pass is written, or
 * nothing when the first pass was not whole (the old file stays). */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include "../platform/plat.h"
#include "arena.h"
#include "scene.h"
#include "accel.h"
#include "cam.h"
#include "smp.h"
#include "film.h"
#include "itg.h"
#include "render.h"
#include "filter.h"
#include "bench.h"
#include "light.h"
#include "merge.h"
#include "opt.h"
#include "metric.h"
#include "setup.h"
#include "chart.h"
#include "../platform/fb.h"

#define GLINT_VERSION "0.1.0"

/* The most samples a pixel takes: the --spp limit, and the count a render
 * with --time and no --spp aims at, so that the budget, not the scene's spp
 * line, decides when it stops. */
#define SPP_UNTIL_TIME (1 << 24)

static const char usage_text[] =
	"usage: glint [options] SCENE          render a .scn scene or an .obj model\n"
	"       glint bench MESH.obj [options]  benchmark ray tracing (glint bench --help)\n"
	"       glint merge PARTS... -o OUT     assemble parts rendered with --tile/--region\n"
	"       glint diff IMAGE.pfm REF.pfm    error of an image against a reference\n"
	"       glint chart [-o DIR] [--quick] [SCENE...]  every method's error against time\n"
	"                                       (glint chart --help)\n"
	"options:\n"
	"  -o, --output FILE   output image: .ppm (8-bit sRGB), .pfm (linear radiance), .png,\n"
	"                      .exr (OpenEXR, linear radiance) (default glint.ppm); - for\n"
	"                      standard output; none to write nothing (benchmark runs: the\n"
	"                      timing is still printed)\n"
	"  --format F          with -o -: ppm (default), pfm, png or exr\n"
	"  --exposure EV       scale 8-bit outputs (PPM, PNG, framebuffer) by 2^EV (default 0)\n"
	"  --tonemap T         8-bit outputs' curve: clip (default), reinhard or aces\n"
	"  --exr half|float    EXR pixel type (default float)\n"
	"  --exr-compression zip|none  EXR blocks (default zip)\n"
	"  --size WxH          image size (overrides the scene)\n"
	"  --spp N             samples per pixel (overrides the scene)\n"
	"  --method M          auto | whitted | distrib | path | path-bsdf | path-nee | light\n"
	"                      (default auto: whitted for point lights, mirrors and glass; path when\n"
	"                      the scene has area emitters or glossy materials)\n"
	"  --sampler S         regular | random | jitter | halton | sobol | blue (default:\n"
	"                      regular for whitted without --time, sobol otherwise)\n"
	"  --light-select S    all | uniform | power (default power)\n"
	"  --depth N           most bounces a path may take, 0..1048576 (overrides the\n"
	"                      scene; 0: only what the camera ray hits)\n"
	"  --adaptive T        stop sampling a pixel when its relative std. error < T\n"
	"  --clamp L           scale each camera sample down to radiance L in its largest\n"
	"                      channel: no fireflies, but biased (default off; not light)\n"
	"  --filter F          pixel filter: box (default: a pixel is radiance), tent, gauss\n"
	"  --seed N            sampler seed (default 1)\n"
	"  -j, --threads N     worker threads (default: online CPUs)\n"
	"  --eye X,Y,Z, --look X,Y,Z, --up X,Y,Z, --fov DEG\n"
	"                      the camera, over the scene's (or X Y Z as three words)\n"
	"  --aperture R, --focus D   a thin lens of radius R focused at distance D\n"
	"  --sky R,G,B         uniform environment radiance, over the scene's env\n"
	"  --time SECONDS      render until a wall-clock budget is spent (whole passes);\n"
	"                      with --spp, until either is reached\n"
	"  --mem SIZE          memory budget, e.g. 64M (default: what the scene needs)\n"
	"  --bvh L             BVH leaf layout: fast (precomputed triangles), compact\n"
	"                      (indices into the mesh), ref (binary tree, the reference)\n"
	"  --bvh-quality Q     high (binned SAH with spatial splits, default) or medium\n"
	"                      (binned SAH only: about half the build time)\n"
	"  --stats             print the memory plan and use, and render statistics\n"
	"  -q, --quiet         no progress output\n"
	"  --tile K/N          render band K of N (1-based) to a part file for glint merge\n"
	"  --region X0,Y0,X1,Y1  render only [X0,X1) x [Y0,Y1) to a part file\n"
	"  --fb DEVICE         show tiles on a Linux framebuffer as they finish (/dev/fb0)\n"
	"  --fb-console        switch the console to graphics mode (KD_GRAPHICS) meanwhile\n"
	"  --fb-geometry G     DEVICE is a plain file laid out as WxHxBPP[:STRIDE]\n"
	"                      (16 = RGB565, 24 = BGR bytes, 32 = XRGB8888, little-endian)\n"
	"  -h, --help, --version\n"
	"Options take their value as --opt VALUE or --opt=VALUE (short ones as -j 2 or\n"
	"-j2; flags bundle: -qj2); -- ends the options.\n";
_Static_assert(SCENE_DEPTH_MAX == 1048576, "usage_text gives --depth's range");

struct options {
	const char *scene, *out;
	int width, height, spp, depth, method, sampler, light_select, threads;
	uint32_t seed;
	double time_budget;
	float adaptive, clamp;
	size_t mem;
	int stats, quiet, layout, quality, fb_console, filter;
	const char *fb, *fb_geometry;
	const char *tile, *region;   /* farm rendering: checked once the image size is known */
	int out_given;
	struct plat_image_opts image;   /* EXR pixel type and compression */
	int discard;                    /* -o none: render, time, write nothing */
	/* the camera and sky from the command line, over the scene's */
	v3 eye, look, up, sky;
	float fov, aperture, focus;
	unsigned cam_set;               /* CAM_* bits of what was given */
};

enum { CAM_EYE = 1, CAM_LOOK = 2, CAM_UP = 4, CAM_FOV = 8, CAM_APERTURE = 16, CAM_FOCUS = 32, CAM_SKY = 64 };

/* What -o names, for messages. */
static const char *out_name(const struct options *o)
{
	return strcmp(o->out, PLAT_STDOUT) == 0 ? "standard output" : o->out;
}

static int parse_int(const char *s, int lo, int hi, int *out)
{
	char *end;
	long v = strtol(s, &end, 10);
	if (end == s || *end || v < lo || v > hi)
		return -1;
	*out = (int)v;
	return 0;
}

/* strtod takes "nan", "inf" and hex floats: only a decimal number passes. */
static int decimal_start(const char *s)
{
	if (*s == '+' || *s == '-')
		s++;
	if (*s == '.')
		s++;
	return *s >= '0' && *s <= '9' && !(s[0] == '0' && (s[1] == 'x' || s[1] == 'X'));
}

/* A finite decimal number and nothing after it. */
static int parse_real(const char *s, double *out)
{
	char *end;
	if (!decimal_start(s))
		return -1;
	double v = strtod(s, &end);
	if (*end || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

/* Three numbers: a point within the coordinate bound, or (colour) a
 * radiance >= 0. */
static int parse_v3(const char *const *val, int colour, v3 *out)
{
	double d[3];
	for (int k = 0; k < 3; k++)
		if (parse_real(val[k], &d[k]) || !(fabs(d[k]) <= SCENE_COORD_MAX) || (colour && d[k] < 0.0))
			return -1;
	*out = v3_make((float)d[0], (float)d[1], (float)d[2]);
	return 0;
}

static int parse_size(const char *s, size_t *out)
{
	char *end;
	if (!decimal_start(s))
		return -1;
	double v = strtod(s, &end);
	double m = 1.0;
	if (!(v >= 0.0 && v <= 1e15))   /* also refuses NaN, which compares false */
		return -1;
	switch (*end) {
	case 'k': case 'K': m = 1024.0; end++; break;
	case 'm': case 'M': m = 1024.0 * 1024.0; end++; break;
	case 'g': case 'G': m = 1024.0 * 1024.0 * 1024.0; end++; break;
	default: break;
	}
	if (*end == 'i' && m > 1.0)
		end++;
	if (*end == 'B' || *end == 'b')
		end++;
	if (*end || !(v * m <= 1e15))
		return -1;
	*out = (size_t)(v * m);
	return 0;
}

static int usage_err(struct rt_err *e, const char *msg, const char *arg)
{
	return rt_fail(e, "glint: %s%s%s (see glint --help)", msg, arg ? ": " : "", arg ? arg : "");
}

/* Every option of a render: its spelling and how many values it takes. */
static const struct opt_spec render_spec[] = {
	{ "--help", 0 }, { "-h", 0 }, { "--version", 0 }, { "--stats", 0 }, { "--quiet", 0 }, { "-q", 0 },
	{ "--fb-console", 0 }, { "-o", 1 }, { "--output", 1 }, { "--filter", 1 }, { "--bvh", 1 },
	{ "--bvh-quality", 1 }, { "--exposure", 1 }, { "--tonemap", 1 }, { "--format", 1 }, { "--exr", 1 },
	{ "--exr-compression", 1 }, { "--tile", 1 }, { "--region", 1 }, { "--fb", 1 }, { "--fb-geometry", 1 },
	{ "--size", 1 }, { "--spp", 1 }, { "--depth", 1 }, { "-j", 1 }, { "--threads", 1 }, { "--seed", 1 },
	{ "--method", 1 }, { "--sampler", 1 }, { "--light-select", 1 }, { "--time", 1 }, { "--adaptive", 1 },
	{ "--clamp", 1 }, { "--mem", 1 }, { "--eye", 3 }, { "--look", 3 }, { "--up", 3 }, { "--fov", 1 },
	{ "--aperture", 1 }, { "--focus", 1 }, { "--sky", 3 }, { NULL, 0 }
};

/* Returns 0 to go on, 1 when --help/--version answered, -1 on a usage error. */
static int parse_args(int argc, char **argv, struct options *o, struct rt_err *e)
{
	*o = (struct options){ 0 };
	o->out = "glint.ppm";
	o->image = (struct plat_image_opts)PLAT_IMAGE_OPTS_DEFAULT;
	o->method = ITG_AUTO;
	o->sampler = -1;
	o->light_select = LSEL_POWER;
	o->layout = ACCEL_FAST;
	o->quality = ACCEL_QUALITY_HIGH;
	o->threads = plat_ncpu();
	o->seed = 1;
	o->depth = -1;   /* not given: the scene's */
	struct opt_iter it = opt_begin(argc, argv, 1);
	const char *a;
	const char *const *val;
	int k;
	while ((k = opt_next(&it, render_spec, &a, &val, e)) > 0) {
		const char *v = val[0];
		if (k == OPT_OPERAND) {
			if (o->scene)
				return usage_err(e, "more than one scene given", v);
			o->scene = v;
		} else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
			plat_printf("%s", usage_text);
			return 1;
		} else if (!strcmp(a, "--version")) {
			plat_printf("glint %s\n", GLINT_VERSION);
			return 1;
		} else if (!strcmp(a, "--stats")) {
			o->stats = 1;
		} else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
			o->quiet = 1;
		} else if (!strcmp(a, "--fb-console")) {
			o->fb_console = 1;
		} else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
			o->out = v;
			o->out_given = 1;
		} else if (!strcmp(a, "--filter")) {
			if ((o->filter = filter_from_name(v)) < 0)
				return usage_err(e, "--filter wants box, tent or gauss, got", v);
		} else if (!strcmp(a, "--bvh")) {
			if ((o->layout = accel_layout_parse(v)) < 0)
				return usage_err(e, "--bvh wants fast, compact or ref, got", v);
		} else if (!strcmp(a, "--bvh-quality")) {
			if ((o->quality = accel_quality_parse(v)) < 0)
				return usage_err(e, "--bvh-quality wants high or medium, got", v);
		} else if (!strcmp(a, "--exposure")) {
			double ev;
			if (parse_real(v, &ev) || !(ev >= -64.0 && ev <= 64.0))
				return usage_err(e, "--exposure wants stops in -64..64, got", v);
			o->image.tone.scale = (float)exp2(ev);
		} else if (!strcmp(a, "--tonemap")) {
			if ((o->image.tone.curve = plat_tone_from_name(v)) < 0)
				return usage_err(e, "--tonemap wants clip, reinhard or aces, got", v);
		} else if (!strcmp(a, "--eye") || !strcmp(a, "--look") || !strcmp(a, "--up") || !strcmp(a, "--sky")) {
			int sky = a[2] == 's';
			v3 *dst = sky ? &o->sky : a[2] == 'e' ? &o->eye : a[2] == 'l' ? &o->look : &o->up;
			if (parse_v3(val, sky, dst))
				return rt_fail(e, "glint: %s wants %s, got: %s,%s,%s (see glint --help)", a,
					       sky ? "R,G,B radiance >= 0" : "X,Y,Z within +-" SCENE_COORD_MAX_TEXT,
					       val[0], val[1], val[2]);
			o->cam_set |= sky ? CAM_SKY : a[2] == 'e' ? CAM_EYE : a[2] == 'l' ? CAM_LOOK : CAM_UP;
		} else if (!strcmp(a, "--fov") || !strcmp(a, "--aperture") || !strcmp(a, "--focus")) {
			double d;
			int fov = !strcmp(a, "--fov");
			if (parse_real(v, &d) || !(fov ? d > 0.0 && d < 180.0 : d >= 0.0 && d <= SCENE_COORD_MAX))
				return usage_err(e, fov ? "--fov wants degrees in (0, 180), got"
						  : "--aperture and --focus want a length >= 0, got", v);
			if (fov)
				o->fov = (float)d, o->cam_set |= CAM_FOV;
			else if (a[2] == 'a')
				o->aperture = (float)d, o->cam_set |= CAM_APERTURE;
			else
				o->focus = (float)d, o->cam_set |= CAM_FOCUS;
		} else if (!strcmp(a, "--format")) {
			if (!plat_image_format_name_ok(v))
				return usage_err(e, "--format wants ppm, pfm, png or exr, got", v);
			o->image.format = v;
		} else if (!strcmp(a, "--exr")) {
			if (strcmp(v, "half") && strcmp(v, "float"))
				return usage_err(e, "--exr wants half or float, got", v);
			o->image.exr_half = !strcmp(v, "half");
		} else if (!strcmp(a, "--exr-compression")) {
			if (strcmp(v, "zip") && strcmp(v, "none"))
				return usage_err(e, "--exr-compression wants zip or none, got", v);
			o->image.exr_zip = !strcmp(v, "zip");
		} else if (!strcmp(a, "--tile")) {
			o->tile = v;
		} else if (!strcmp(a, "--region")) {
			o->region = v;
		} else if (!strcmp(a, "--fb")) {
			o->fb = v;
		} else if (!strcmp(a, "--fb-geometry")) {
			o->fb_geometry = v;
		} else if (!strcmp(a, "--size")) {
			char *x;
			long w = strtol(v, &x, 10), h = 0;
			if (*x == 'x' || *x == 'X')
				h = strtol(x + 1, &x, 10);
			if (*x || w < 1 || h < 1 || w > 16384 || h > 16384)
				return usage_err(e, "--size wants WxH with 1..16384 each, got", v);
			o->width = (int)w, o->height = (int)h;
		} else if (!strcmp(a, "--spp")) {
			if (parse_int(v, 1, SPP_UNTIL_TIME, &o->spp))
				return usage_err(e, "--spp wants a count >= 1, got", v);
		} else if (!strcmp(a, "--depth")) {
			if (parse_int(v, 0, SCENE_DEPTH_MAX, &o->depth))
				return rt_fail(e, "glint: --depth wants 0..%d bounces, got: %s (see glint --help)",
					       SCENE_DEPTH_MAX, v);
		} else if (!strcmp(a, "-j") || !strcmp(a, "--threads")) {
			if (parse_int(v, 1, 256, &o->threads))
				return usage_err(e, "-j wants 1..256 threads, got", v);
		} else if (!strcmp(a, "--seed")) {
			int s;
			if (parse_int(v, 0, 0x7fffffff, &s))
				return usage_err(e, "--seed wants a non-negative integer, got", v);
			o->seed = (uint32_t)s;
		} else if (!strcmp(a, "--method")) {
			if ((o->method = itg_method_from_name(v)) == -1)
				return usage_err(e, "unknown --method", v);
		} else if (!strcmp(a, "--sampler")) {
			if ((o->sampler = smp_kind_from_name(v)) < 0)
				return usage_err(e, "unknown --sampler", v);
		} else if (!strcmp(a, "--light-select")) {
			if (!strcmp(v, "all")) o->light_select = LSEL_ALL;
			else if (!strcmp(v, "uniform")) o->light_select = LSEL_UNIFORM;
			else if (!strcmp(v, "power")) o->light_select = LSEL_POWER;
			else return usage_err(e, "--light-select wants all, uniform or power, got", v);
		} else if (!strcmp(a, "--time")) {
			if (parse_real(v, &o->time_budget) || !(o->time_budget > 0.0 && o->time_budget <= 1e9))
				return usage_err(e, "--time wants seconds in (0, 1e9], got", v);
		} else if (!strcmp(a, "--adaptive")) {
			double t;
			if (parse_real(v, &t) || !(t > 0.0 && t <= 1e6))
				return usage_err(e, "--adaptive wants a threshold in (0, 1e6], got", v);
			o->adaptive = (float)t;
		} else if (!strcmp(a, "--clamp")) {
			double c;
			if (parse_real(v, &c) || !(c > 0.0 && c <= 1e30))
				return usage_err(e, "--clamp wants a radiance in (0, 1e30], got", v);
			o->clamp = (float)c;
		} else if (!strcmp(a, "--mem")) {
			if (parse_size(v, &o->mem) || o->mem == 0)
				return usage_err(e, "--mem wants a size such as 64M, got", v);
		} else {
			return usage_err(e, "unknown option", a);   /* in render_spec, not handled here */
		}
	}
	if (k < 0)
		return -1;
	if (!o->scene)
		return usage_err(e, "no scene given", NULL);
	if (o->fb_geometry && !o->fb)
		return usage_err(e, "--fb-geometry needs --fb", NULL);
	if (o->tile && o->region)
		return usage_err(e, "--tile and --region exclude each other", NULL);
	if ((o->tile || o->region) && o->clamp > 0.0f)   /* a part's header does not record it */
		return usage_err(e, "--clamp does not go with --tile or --region", NULL);
	if ((o->tile || o->region) && !plat_image_is_pfm(o->out))
		return usage_err(e, "a part (--tile/--region) is written as .pfm, not", o->out);
	o->discard = !strcmp(o->out, "none");
	if (!strcmp(o->out, PLAT_STDOUT)) {
		if (!o->image.format)
			o->image.format = "ppm";
		if (!o->tile && !o->region && plat_stdout_is_tty())
			return usage_err(e, "-o - writes an image to standard output, which is a terminal: redirect it",
					 NULL);
		return 0;
	}
	if (o->image.format)
		return usage_err(e, "--format goes with -o - (a file's format is its extension), not", o->out);
	if (!o->discard && !plat_image_format_ok(o->out))
		return usage_err(e, "unsupported output format (use .ppm, .pfm, .png or .exr)", o->out);
	return 0;
}

/* --eye, --look, --up, --fov, --aperture, --focus and --sky over the
 * scene's; the camera is checked as the scene's camera line is. */
static int apply_camera(const struct options *o, struct scene *s, struct rt_err *e)
{
	struct camera c = s->cam;
	int moved = o->cam_set & (CAM_EYE | CAM_LOOK);
	if (o->cam_set & CAM_EYE) c.eye = o->eye;
	if (o->cam_set & CAM_LOOK) c.look = o->look;
	if (o->cam_set & CAM_UP) c.up = o->up;
	if (o->cam_set & CAM_FOV) c.vfov = o->fov;
	if (o->cam_set & CAM_APERTURE) c.aperture = o->aperture;
	if (o->cam_set & CAM_FOCUS) c.focus = o->focus;
	else if (moved) c.focus = v3_len(v3_sub(c.look, c.eye));   /* focus at the new look-at point */
	if (o->cam_set & CAM_SKY) s->env = o->sky;
	const char *bad = cam_check(&c);
	if (bad)
		return rt_fail(e, "glint: the camera from --eye/--look/--up/--fov: %s", bad);
	s->cam = c;
	return 0;
}

static double mib(size_t b) { return setup_mib(b); }

/* What the user sees while it renders: the framebuffer and the progress bar. */
struct ui {
	struct plat_fb *fb;
	float tile[3 * RENDER_TILE * RENDER_TILE];   /* a resolved tile for the framebuffer */
	int progress;            /* draw the bar */
	double start;
	int spp;                 /* samples per pixel of the last whole pass */
	atomic_int fb_failed;    /* a screen write failed (set under the tile lock, read by every worker) */
};

static void ui_tile(void *p, const struct film *f, int x0, int y0, int x1, int y1, double fraction,
		    uint64_t rays)
{
	struct ui *u = p;
	if (u->fb) {
		film_resolve_tile(f, u->tile, x0, y0, x1, y1);
		plat_fb_show_tile(u->fb, u->tile, x1 - x0, f->width, f->height, x0, y0, x1, y1);
		if (plat_fb_failed(u->fb))
			atomic_store(&u->fb_failed, 1);
	}
	if (u->progress) {
		double t = plat_now() - u->start;
		plat_progress(fraction, t > 0.0 ? (double)rays / t * 1e-6 : 0.0,
			      fraction > 0.0 ? t * (1.0 - fraction) / fraction : -1.0, u->spp);
	}
}

static void ui_pass(void *p, const float *image, int spp, double seconds, uint64_t rays)
{
	struct ui *u = p;
	(void)image, (void)seconds, (void)rays;
	u->spp = spp;   /* the bar shows what --adaptive and --time reach */
	if (u->fb && plat_fb_present(u->fb))
		atomic_store(&u->fb_failed, 1);
}

/* An interrupt, or a framebuffer that stopped taking writes, stops the render. */
static int ui_stop(void *p)
{
	struct ui *u = p;
	return plat_interrupted() != 0 || atomic_load(&u->fb_failed);
}

/* What a part file records of its render: every setting, resolved, that
 * changes its pixels (merge.h), so that merge refuses parts that disagree. */
static void part_meta(struct merge_meta *m, const struct options *o, const struct scene *s,
		      const struct render_opts *ro, int sampler, int spp_done)
{
	static const char *const lsel_names[LSEL_COUNT] = { [LSEL_ALL] = "all", [LSEL_UNIFORM] = "uniform",
							     [LSEL_POWER] = "power" };
	*m = (struct merge_meta){ 0 };
	m->scene = s->hash;
	m->method = itg_method_name(ro->method);
	m->sampler = smp_kind_name(sampler);
	m->light_select = o->light_select >= 0 && o->light_select < LSEL_COUNT ? lsel_names[o->light_select] : "?";
	m->filter = filter_name(ro->filter);
	m->spp = spp_done;
	/* a grid sampler lays its grid for the count asked, which --time may not reach */
	m->grid = sampler == SMP_REGULAR || sampler == SMP_JITTER ? ro->spp : 0;
	m->depth = s->max_depth;
	m->seed = o->seed;
	m->adaptive = ro->adaptive;
	m->version = GLINT_VERSION;
}

static int render_main(int argc, char **argv, struct rt_err *e)
{
	struct options o;
	int rc = parse_args(argc, argv, &o, e);
	if (rc)
		return rc > 0 ? 0 : -1;
	if (!o.discard && plat_check_writable(o.out, e))
		return -1;

	/* plan, block and load, then the flags' overrides, then the build (setup.c) */
	struct setup su;
	struct setup_opts so = SETUP_OPTS_DEFAULT;
	so.scene = o.scene;
	so.width = o.width, so.height = o.height;
	so.method = o.method;
	so.layout = o.layout, so.quality = o.quality;
	so.mem = o.mem;
	if (setup_plan(&su, &so, e))
		return -1;
	const struct setup_plan *pl = &su.plan;
	if (o.stats)
		plat_eprintf("memory plan: scene %.2f MiB, bvh %.2f MiB, then %.2f MiB of build scratch reused "
			     "by lights %.2f MiB, film %.2f MiB, image %.2f MiB: %.2f MiB; budget %.2f MiB\n",
			     mib(pl->scene), mib(pl->accel), mib(pl->scratch), mib(pl->lights),
			     mib(pl->film), mib(pl->image), mib(pl->total), mib(su.budget));
	struct scene *sp = &su.s;
	struct plat_fb fb;
	static struct ui ui;
	int fb_open = 0;
	rc = -1;
	if (setup_open(&su, e))
		goto out;
	if (o.cam_set && apply_camera(&o, sp, e))
		goto out;
	int verdict = scene_check(sp, o.scene, e);
	if (verdict < 0)
		goto out;
	if (verdict > 0)
		plat_eprintf("%s\n", e->msg);
	if (o.width) sp->width = o.width, sp->height = o.height;
	if (o.spp) sp->spp = o.spp;
	else if (o.time_budget > 0.0) sp->spp = SPP_UNTIL_TIME;   /* --time alone: the clock governs */
	if (o.depth >= 0) sp->max_depth = o.depth;
	if (setup_build(&su, e))
		goto out;
	o.method = su.method;
	if (o.fb) {
		if (plat_fb_open(&fb, o.fb, o.fb_geometry, o.fb_console ? PLAT_FB_KDGRAPHICS : 0, e))
			goto out;
		fb_open = 1;
		plat_fb_set_tone(&fb, &o.image.tone);
		ui.fb = &fb;
	}
	ui.progress = !o.quiet && plat_stderr_is_tty();
	ui.start = plat_now();
	plat_interrupt_install();

	struct cam cam;
	struct smp smp;
	struct itg_ctx ctx;
	/* a regular grid needs its final count up front, which --time does not know */
	int sampler = o.sampler >= 0 ? o.sampler
				     : (o.method == ITG_WHITTED && o.time_budget == 0.0 ? SMP_REGULAR : SMP_SOBOL);
	setup_ctx(&su, sampler, o.seed, sp->spp, o.light_select, &cam, &smp, &ctx);

	struct render_opts ro;
	render_opts_default(&ro, sp->width, sp->height);
	ro.method = o.method;
	ro.spp = sp->spp;
	ro.threads = o.threads;
	ro.time_budget = o.time_budget;
	ro.adaptive = o.adaptive;
	ro.filter = o.filter;
	if ((o.tile || o.region) && o.method == ITG_LIGHT) {
		/* particles splat anywhere on the sensor, so a part is not a region */
		rt_fail(e, "glint: --method light cannot render a --tile or --region part");
		goto out;
	}
	if (o.tile && merge_parse_tile(o.tile, sp->width, sp->height, &ro.x0, &ro.y0, &ro.x1, &ro.y1, e))
		goto out;
	if (o.region && merge_parse_region(o.region, sp->width, sp->height, &ro.x0, &ro.y0, &ro.x1, &ro.y1, e))
		goto out;
	ro.tile_done = ui_tile;
	ro.pass_done = ui_pass;
	ro.should_stop = ui_stop;
	ro.cb_ctx = &ui;
	struct render_stats st;
	su.film.clamp = o.clamp;
	rc = render_run(&ctx, &ro, &su.film, su.image, &st, e);
	if (ui.progress)
		plat_progress_done();
	if (rc)
		goto out;
	rc = -1;
	/* a display that failed is an error, as a file that cannot be written is */
	if (fb_open && plat_fb_sync(&fb, e))
		goto out;
	if (st.stopped == 1 && st.spp_done == 0) {
		/* not one whole pass: a partial image would replace a good one */
		if (o.discard || !strcmp(o.out, PLAT_STDOUT))
			plat_eprintf("glint: interrupted before the first whole pass; nothing written\n");
		else if (!o.fb || o.out_given)
			plat_eprintf("glint: interrupted before the first whole pass; nothing written, %s left as it was\n",
				     o.out);
		else
			plat_eprintf("glint: interrupted before the first whole pass\n");
		rc = 130;
		goto out;
	}
	/* with a framebuffer and no -o, the screen is the output */
	if (o.tile || o.region) {
		struct merge_meta pm;
		part_meta(&pm, &o, sp, &ro, sampler, st.spp_done);
		if (merge_write_part_image(o.out, su.image, ro.x0, ro.y0, ro.x1, ro.y1, sp->width, sp->height, &pm, e))
			goto out;
	} else if (!o.discard && (!o.fb || o.out_given) &&
		   plat_image_write_opts(o.out, su.image, sp->width, sp->height, &o.image, e)) {
		goto out;
	}
	if (st.stopped == 2 || o.time_budget > 0.0 || o.discard)
		plat_eprintf("glint: %d spp reached in %.2f s, %.2f Mrays/s\n", st.spp_done, st.seconds,
			     st.seconds > 0 ? (double)st.rays / st.seconds * 1e-6 : 0.0);
	if (o.stats) {
		plat_eprintf("memory used: peak %.2f MiB of %.2f MiB budget, %.2f MiB held while rendering; "
			     "bvh %s %.2f MiB (%.1f bytes/triangle)\n",
			     mib(su.arena.peak), mib(su.budget), mib(su.arena.used), accel_layout_name(su.acc.layout),
			     mib(su.acc.bytes), sp->ntris ? (double)su.acc.bytes / sp->ntris : 0.0);
		plat_eprintf("per thread: %.2f MiB of ray batches, static (outside the budget)\n",
			     mib(render_thread_bytes()));
		plat_eprintf("render: %s, %dx%d, %d spp in %d passes, %.3f s (bvh build %.3f s), "
			     "%.2f Mrays/s, %d threads\n",
			     itg_method_name(o.method), sp->width, sp->height, st.spp_done, st.passes, st.seconds,
			     su.t_build, st.seconds > 0 ? (double)st.rays / st.seconds * 1e-6 : 0.0, o.threads);
		plat_eprintf("dropped: %llu samples counted as black: NaN or infinite radiance, or (light "
			     "tracing) beyond the fixed-point film\n", (unsigned long long)st.dropped);
	}
	rc = 0;
	if (st.stopped == 1) {
		if (!o.discard && (!o.fb || o.out_given))
			plat_eprintf("glint: interrupted after %d spp; wrote %s\n", st.spp_done, out_name(&o));
		else
			plat_eprintf("glint: interrupted after %d spp\n", st.spp_done);
		rc = 130;
	}
out:
	if (fb_open)
		plat_fb_close(&fb);
	setup_free(&su);
	return rc;
}

int main(int argc, char **argv)
{
	struct rt_err e = { "", 2 };
	int rc;
	plat_io_init();
	if (argc > 1 && !strcmp(argv[1], "bench"))
		rc = bench_main(argc - 1, argv + 1, &e);
	else if (argc > 1 && !strcmp(argv[1], "merge"))
		rc = merge_main(argc - 1, argv + 1, &e);
	else if (argc > 1 && !strcmp(argv[1], "diff"))
		rc = metric_main(argc - 1, argv + 1, &e);
	else if (argc > 1 && !strcmp(argv[1], "chart"))
		rc = chart_main(argc - 1, argv + 1, GLINT_VERSION, &e);
	else
		rc = render_main(argc, argv, &e);
	if (rc == 130)
		return 130;
	if (rc) {
		plat_eprintf("%s\n", e.msg);
		return e.code ? e.code : 1;
	}
	return 0;
}
