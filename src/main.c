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
#include <stdio.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include "../platform/plat.h"
#include "arena.h"
#include "scene.h"
#include "load.h"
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
#include "cli.h"
#include "metric.h"
#include "setup.h"
#include "chart.h"
#include "explain.h"
#include "../platform/fb.h"
#include "../simd/dispatch.h"

#define GLINT_VERSION "0.1.0"

/* The most samples a pixel takes: the --spp limit, and the count a render
 * with --time and no --spp aims at, so that the budget, not the scene's spp
 * line, decides when it stops. */
#define SPP_UNTIL_TIME (1 << 24)

static const char *const usage_text[] = {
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
	"  --spp N             samples per pixel (overrides the scene; a bare .obj takes 16\n"
	"                      with path, path-bsdf, path-nee and light, else 1)\n"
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
	"  --light point X,Y,Z,WATTS, --light sky R,G,B\n"
	"                      add a point light of that power (W) or a uniform sky of that\n"
	"                      radiance (added to the env), as if the scene had it;\n"
	"                      repeatable; a bare OBJ then gets no automatic light\n"
	,
	"  --time SECONDS      render until a wall-clock budget is spent (whole passes);\n"
	"                      with --spp, until either is reached\n"
	"  --mem SIZE          memory budget, e.g. 64M (default: what the scene needs)\n"
	"  --bvh L             BVH leaf layout: fast (precomputed triangles), compact\n"
	"                      (indices into the mesh), ref (binary tree, the reference)\n"
	"  --bvh-quality Q     high (binned SAH with spatial splits, default) or medium\n"
	"                      (binned SAH only: about half the build time)\n"
	"  --stats             print the memory plan and use, and render statistics\n"
	"  --simd I            run the SIMD code of ISA I: sse, avx2, avx512 or scalar (the\n"
	"                      default x86-64 build has them all and takes the best this CPU\n"
	"                      runs; --version names it)\n"
	"  --explain, -n, --dry-run  what glint chose and why; -n: stop before rendering\n"
	"  -q, --quiet         no progress output\n"
	"  --tile K/N          render band K of N (1-based) to a part file for glint merge\n"
	"  --region X0,Y0,X1,Y1  render only [X0,X1) x [Y0,Y1) to a part file\n"
	"  --fb DEVICE         show tiles on a Linux framebuffer as they finish (/dev/fb0)\n"
	"  --fb-console        switch the console to graphics mode (KD_GRAPHICS) meanwhile\n"
	"  --fb-geometry G     DEVICE is a plain file laid out as WxHxBPP[:STRIDE]\n"
	"                      (16 = RGB565, 24 = BGR bytes, 32 = XRGB8888, little-endian)\n"
	"  -h, --help, --version\n"
	"Options take their value as --opt VALUE or --opt=VALUE (short ones as -j 2 or\n"
	"-j2; flags bundle: -qj2); -- ends the options.\n",
	NULL
};
_Static_assert(SCENE_DEPTH_MAX == 1048576, "usage_text gives --depth's range");

struct options {
	const char *scene, *out;
	int width, height, spp, depth, method, sampler, light_select;
	uint32_t seed;
	double time_budget;
	float adaptive, clamp;
	size_t mem;
	int stats, quiet, fb_console, filter;
	int explain, dry_run;           /* --explain, -n: explain.h */
	const char *fb, *fb_geometry;
	const char *tile, *region;   /* farm rendering: checked once the image size is known */
	int out_given;
	struct plat_image_opts image;   /* EXR pixel type and compression */
	int discard;                    /* -o none: render, time, write nothing */
	struct cli_shared sh;           /* -j, --bvh, --bvh-quality, --eye, --look, --up, --fov (cli.h) */
	/* the lens and sky from the command line, over the scene's */
	v3 sky;
	float aperture, focus;
	unsigned cam_set;               /* CAM_* bits of what was given */
	char light[LOAD_LIGHTS_MAX][LOAD_LIGHT_LINE];   /* --light: "KIND VALUES", read by the loader */
	const char *light_line[LOAD_LIGHTS_MAX];
	int nlight;
};

enum { CAM_APERTURE = 1, CAM_FOCUS = 2, CAM_SKY = 4 };

/* What -o names, for messages. */
static const char *out_name(const struct options *o)
{
	return strcmp(o->out, PLAT_STDOUT) == 0 ? "standard output" : o->out;
}

/* ---- the render's own options, one handler each (the shared ones are cli.c's) ---- */

static struct options *opts(struct cli *c) { return c->own; }

static int take_scene(struct cli *c, const char *word)
{
	if (opts(c)->scene)
		return cli_bad(c, "more than one scene given", word);
	opts(c)->scene = word;
	return 0;
}

/* "SIMD avx2 (of scalar, sse, avx2, avx512 in this binary), x86_64-linux-gnu, gcc 12.2.0":
 * the ISA whose code runs, for --version and --stats. */
static const char *build_line(char *buf, size_t n)
{
	char isas[64] = "";
	for (int i = 0; i < SIMD_ISA_COUNT; i++)
		if (simd_isa_runs(i) || (simd_isa_multi() && i != SIMD_ISA_NEON))
			snprintf(isas + strlen(isas), sizeof isas - strlen(isas), "%s%s", *isas ? ", " : "",
				 simd_isa_word(i));
	snprintf(buf, n, "SIMD %s (%s %s), %s, %s", simd_isa_name(),
		 simd_isa_multi() ? "dispatched from CPUID or --simd among" : "single-ISA build:", isas,
		 simd_build_target(), simd_build_compiler());
	return buf;
}

static int take_version(struct cli *c, const char *const *val)
{
	(void)c, (void)val;
	char line[256];
	plat_printf("glint %s\n%s\n", GLINT_VERSION, build_line(line, sizeof line));
	return 1;
}

static int take_stats(struct cli *c, const char *const *val) { (void)val; opts(c)->stats = 1; return 0; }
static int take_explain(struct cli *c, const char *const *val) { (void)val; opts(c)->explain = 1; return 0; }
static int take_dry_run(struct cli *c, const char *const *val) { (void)val; opts(c)->dry_run = 1; return 0; }
static int take_quiet(struct cli *c, const char *const *val) { (void)val; opts(c)->quiet = 1; return 0; }
static int take_fb_console(struct cli *c, const char *const *val) { (void)val; opts(c)->fb_console = 1; return 0; }
static int take_tile(struct cli *c, const char *const *val) { opts(c)->tile = val[0]; return 0; }
static int take_region(struct cli *c, const char *const *val) { opts(c)->region = val[0]; return 0; }
static int take_fb(struct cli *c, const char *const *val) { opts(c)->fb = val[0]; return 0; }
static int take_fb_geometry(struct cli *c, const char *const *val) { opts(c)->fb_geometry = val[0]; return 0; }

static int take_output(struct cli *c, const char *const *val)
{
	opts(c)->out = val[0];
	opts(c)->out_given = 1;
	return 0;
}

static int take_filter(struct cli *c, const char *const *val)
{
	if ((opts(c)->filter = filter_from_name(val[0])) < 0)
		return cli_bad(c, "--filter wants box, tent or gauss, got", val[0]);
	return 0;
}

static int take_exposure(struct cli *c, const char *const *val)
{
	double ev;
	if (cli_real(val[0], &ev) || !(ev >= -64.0 && ev <= 64.0))
		return cli_bad(c, "--exposure wants stops in -64..64, got", val[0]);
	opts(c)->image.tone.scale = (float)exp2(ev);
	return 0;
}

static int take_tonemap(struct cli *c, const char *const *val)
{
	if ((opts(c)->image.tone.curve = plat_tone_from_name(val[0])) < 0)
		return cli_bad(c, "--tonemap wants clip, reinhard or aces, got", val[0]);
	return 0;
}

static int take_sky(struct cli *c, const char *const *val)
{
	double d[3];
	if (cli_v3(val, 1, d))
		return rt_fail(c->e, "glint: --sky wants R,G,B radiance >= 0, got: %s,%s,%s (see glint --help)", val[0],
			       val[1], val[2]);
	opts(c)->sky = v3_make((float)d[0], (float)d[1], (float)d[2]);
	opts(c)->cam_set |= CAM_SKY;
	return 0;
}

/* --aperture and --focus: a length >= 0 */
static int take_lens(struct cli *c, const char *const *val, float *dst, unsigned bit)
{
	double d;
	if (cli_real(val[0], &d) || !(d >= 0.0 && d <= SCENE_COORD_MAX))
		return cli_bad(c, "--aperture and --focus want a length >= 0, got", val[0]);
	*dst = (float)d;
	opts(c)->cam_set |= bit;
	return 0;
}

static int take_aperture(struct cli *c, const char *const *val)
{
	return take_lens(c, val, &opts(c)->aperture, CAM_APERTURE);
}

static int take_focus(struct cli *c, const char *const *val) { return take_lens(c, val, &opts(c)->focus, CAM_FOCUS); }

static int take_format(struct cli *c, const char *const *val)
{
	if (!plat_image_format_name_ok(val[0]))
		return cli_bad(c, "--format wants ppm, pfm, png or exr, got", val[0]);
	opts(c)->image.format = val[0];
	return 0;
}

static int take_exr(struct cli *c, const char *const *val)
{
	if (strcmp(val[0], "half") && strcmp(val[0], "float"))
		return cli_bad(c, "--exr wants half or float, got", val[0]);
	opts(c)->image.exr_half = !strcmp(val[0], "half");
	return 0;
}

static int take_exr_compression(struct cli *c, const char *const *val)
{
	if (strcmp(val[0], "zip") && strcmp(val[0], "none"))
		return cli_bad(c, "--exr-compression wants zip or none, got", val[0]);
	opts(c)->image.exr_zip = !strcmp(val[0], "zip");
	return 0;
}

static int take_size(struct cli *c, const char *const *val)
{
	char *x;
	long w = strtol(val[0], &x, 10), h = 0;
	if (*x == 'x' || *x == 'X')
		h = strtol(x + 1, &x, 10);
	if (*x || w < 1 || h < 1 || w > 16384 || h > 16384)
		return cli_bad(c, "--size wants WxH with 1..16384 each, got", val[0]);
	opts(c)->width = (int)w, opts(c)->height = (int)h;
	return 0;
}

static int take_spp(struct cli *c, const char *const *val)
{
	if (cli_int(val[0], 1, SPP_UNTIL_TIME, &opts(c)->spp))
		return cli_bad(c, "--spp wants a count >= 1, got", val[0]);
	return 0;
}

static int take_depth(struct cli *c, const char *const *val)
{
	if (cli_int(val[0], 0, SCENE_DEPTH_MAX, &opts(c)->depth))
		return rt_fail(c->e, "glint: --depth wants 0..%d bounces, got: %s (see glint --help)", SCENE_DEPTH_MAX,
			       val[0]);
	return 0;
}

static int take_seed(struct cli *c, const char *const *val)
{
	int s;
	if (cli_int(val[0], 0, 0x7fffffff, &s))
		return cli_bad(c, "--seed wants a non-negative integer, got", val[0]);
	opts(c)->seed = (uint32_t)s;
	return 0;
}

static int take_method(struct cli *c, const char *const *val)
{
	if ((opts(c)->method = itg_method_from_name(val[0])) == -1)
		return cli_bad(c, "unknown --method", val[0]);
	return 0;
}

static int take_sampler(struct cli *c, const char *const *val)
{
	if ((opts(c)->sampler = smp_kind_from_name(val[0])) < 0)
		return cli_bad(c, "unknown --sampler", val[0]);
	return 0;
}

static int take_light_select(struct cli *c, const char *const *val)
{
	if ((opts(c)->light_select = light_select_from_name(val[0])) < 0)
		return cli_bad(c, "--light-select wants all, uniform or power, got", val[0]);
	return 0;
}

static int take_time(struct cli *c, const char *const *val)
{
	double *t = &opts(c)->time_budget;
	if (cli_real(val[0], t) || !(*t > 0.0 && *t <= 1e9))
		return cli_bad(c, "--time wants seconds in (0, 1e9], got", val[0]);
	return 0;
}

static int take_adaptive(struct cli *c, const char *const *val)
{
	double t;
	if (cli_real(val[0], &t) || !(t > 0.0 && t <= 1e6))
		return cli_bad(c, "--adaptive wants a threshold in (0, 1e6], got", val[0]);
	opts(c)->adaptive = (float)t;
	return 0;
}

static int take_clamp(struct cli *c, const char *const *val)
{
	double v;
	if (cli_real(val[0], &v) || !(v > 0.0 && v <= 1e30))
		return cli_bad(c, "--clamp wants a radiance in (0, 1e30], got", val[0]);
	opts(c)->clamp = (float)v;
	return 0;
}

static int take_mem(struct cli *c, const char *const *val)
{
	if (cli_size(val[0], &opts(c)->mem) || opts(c)->mem == 0)
		return cli_bad(c, "--mem wants a size such as 64M, got", val[0]);
	return 0;
}

static int take_light(struct cli *c, const char *const *val)
{
	/* kept as a line of text: the loader reads it (load.h), and the values
	 * may be opt's split buffer, which the next option reuses */
	struct options *o = opts(c);
	if (o->nlight == LOAD_LIGHTS_MAX)
		return rt_fail(c->e, "glint: --light given more than %d times (see glint --help)", LOAD_LIGHTS_MAX);
	char *d = o->light[o->nlight];
	size_t nk = strlen(val[0]), nv = strlen(val[1]);
	if (nk + 1 + nv >= LOAD_LIGHT_LINE)
		return cli_bad(c, "--light: value too long", val[1]);
	memcpy(d, val[0], nk);
	d[nk] = ' ';
	memcpy(d + nk + 1, val[1], nv + 1);
	o->light_line[o->nlight++] = d;
	return 0;
}

/* Every option of a render but the shared ones (cli_shared_opts: --help,
 * -j/--threads, --bvh, --bvh-quality, --eye, --look, --up, --fov). */
static const struct cli_opt render_opts[] = {
	{ "--version", NULL, 0, take_version },
	{ "--stats", NULL, 0, take_stats },
	{ "--explain", NULL, 0, take_explain },
	{ "--dry-run", "-n", 0, take_dry_run },
	{ "--quiet", "-q", 0, take_quiet },
	{ "--fb-console", NULL, 0, take_fb_console },
	{ "--output", "-o", 1, take_output },
	{ "--filter", NULL, 1, take_filter },
	{ "--exposure", NULL, 1, take_exposure },
	{ "--tonemap", NULL, 1, take_tonemap },
	{ "--format", NULL, 1, take_format },
	{ "--exr", NULL, 1, take_exr },
	{ "--exr-compression", NULL, 1, take_exr_compression },
	{ "--tile", NULL, 1, take_tile },
	{ "--region", NULL, 1, take_region },
	{ "--fb", NULL, 1, take_fb },
	{ "--fb-geometry", NULL, 1, take_fb_geometry },
	{ "--size", NULL, 1, take_size },
	{ "--spp", NULL, 1, take_spp },
	{ "--depth", NULL, 1, take_depth },
	{ "--seed", NULL, 1, take_seed },
	{ "--method", NULL, 1, take_method },
	{ "--sampler", NULL, 1, take_sampler },
	{ "--light-select", NULL, 1, take_light_select },
	{ "--time", NULL, 1, take_time },
	{ "--adaptive", NULL, 1, take_adaptive },
	{ "--clamp", NULL, 1, take_clamp },
	{ "--mem", NULL, 1, take_mem },
	{ "--aperture", NULL, 1, take_aperture },
	{ "--focus", NULL, 1, take_focus },
	{ "--sky", NULL, 3, take_sky },
	{ "--light", NULL, 2, take_light },
	{ NULL, NULL, 0, NULL }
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
	o->seed = 1;
	o->depth = -1;   /* not given: the scene's */
	cli_shared_default(&o->sh);
	struct cli c = { "glint", usage_text, render_opts, o, &o->sh, take_scene, e, NULL };
	int rc = cli_parse(&c, argc, argv, 1);
	if (rc)
		return rc;
	if (!o->scene)
		return cli_bad(&c, "no scene given", NULL);
	if (o->fb_geometry && !o->fb)
		return cli_bad(&c, "--fb-geometry needs --fb", NULL);
	if (o->tile && o->region)
		return cli_bad(&c, "--tile and --region exclude each other", NULL);
	if ((o->tile || o->region) && o->clamp > 0.0f)   /* a part's header does not record it */
		return cli_bad(&c, "--clamp does not go with --tile or --region", NULL);
	if ((o->tile || o->region) && !plat_image_is_pfm(o->out))
		return cli_bad(&c, "a part (--tile/--region) is written as .pfm, not", o->out);
	o->discard = !strcmp(o->out, "none");
	if (!strcmp(o->out, PLAT_STDOUT)) {
		if (!o->image.format)
			o->image.format = "ppm";
		if (!o->tile && !o->region && plat_stdout_is_tty())
			return cli_bad(&c, "-o - writes an image to standard output, which is a terminal: redirect it",
					 NULL);
		return 0;
	}
	if (o->image.format)
		return cli_bad(&c, "--format goes with -o - (a file's format is its extension), not", o->out);
	if (!o->discard && !plat_image_format_ok(o->out))
		return cli_bad(&c, "unsupported output format (use .ppm, .pfm, .png or .exr)", o->out);
	return 0;
}

static v3 v3_of(const double d[3]) { return v3_make((float)d[0], (float)d[1], (float)d[2]); }

/* --eye, --look, --up, --fov, --aperture, --focus and --sky over the
 * scene's; the camera is checked as the scene's camera line is. */
static int apply_camera(const struct options *o, struct scene *s, struct rt_err *e)
{
	struct camera c = s->cam;
	const struct cli_view *v = &o->sh.view;
	int moved = v->set & (CLI_EYE | CLI_LOOK);
	if (v->set & CLI_EYE) c.eye = v3_of(v->eye);
	if (v->set & CLI_LOOK) c.look = v3_of(v->look);
	if (v->set & CLI_UP) c.up = v3_of(v->up);
	if (v->set & CLI_FOV) c.vfov = (float)v->fov;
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

/* A bare OBJ's samples per pixel when --spp is not given: 16 for the
 * methods that sample their light (path, path-bsdf, path-nee, light
 * tracing: one sample is mostly noise), else the automatic view's (one
 * for whitted and distrib). */
#define BARE_OBJ_SPP 16
static int bare_obj_spp(int method, int view_spp)
{
	int sampled = method == ITG_PATH || method == ITG_PATH_BSDF || method == ITG_PATH_NEE || method == ITG_LIGHT;
	return sampled ? BARE_OBJ_SPP : view_spp;
}

/* A bare OBJ's automatic camera stands outside its bounds, 30 degrees above
 * the horizon (scene.c), which shows a model but, when the model is a room,
 * only the outside of its walls. A room: nearly all of ROOM_RAYS rays from
 * the centre of the bounds within 30 degrees of the horizontal hit a face
 * turned towards it (a closed solid turns its faces away; a room with a
 * wall open lets them out; a roof open to the sky, as Sponza's atrium, still
 * leaves the camera outside the walls). Measured over 1024 such rays: 1.000
 * for sponza.obj, 0.758 for CornellBox-Original.obj (its front is open),
 * 0.000 for the bunny, 0.008 for the teapot. One line on stderr, with a
 * view from inside. */
#define ROOM_RAYS 64
#define ROOM_FACING 61   /* of ROOM_RAYS: 95 % */
static void warn_closed_room(const struct setup *su, const char *path)
{
	box3 b = su->s.bounds;
	v3 c = v3_scale(v3_add(b.lo, b.hi), 0.5f), ext = v3_sub(b.hi, b.lo);
	if (setup_rays_facing(su, c, ROOM_RAYS, 0.5) < ROOM_FACING)
		return;
	/* look along the longer horizontal side */
	v3 look = ext.x >= ext.z ? v3_make(c.x + 0.25f * ext.x, c.y, c.z) : v3_make(c.x, c.y, c.z + 0.25f * ext.z);
	plat_eprintf("glint: %s: walls close in its centre, so the automatic camera, outside them, sees only their "
		     "outer side: view it from inside with --eye X,Y,Z --look X,Y,Z, e.g. --eye %.4g,%.4g,%.4g "
		     "--look %.4g,%.4g,%.4g\n",
		     path, c.x, c.y, c.z, look.x, look.y, look.z);
}

static double mib(size_t b) { return plan_mib(b); }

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
	*m = (struct merge_meta){ 0 };
	m->scene = s->hash;
	m->method = itg_method_name(ro->method);
	m->sampler = smp_kind_name(sampler);
	m->light_select = light_select_name(o->light_select);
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
	if (!o.discard && !o.dry_run && plat_check_writable(o.out, e))
		return -1;

	/* plan, block and load, then the flags' overrides, then the build (setup.c) */
	struct setup su;
	struct setup_opts so = SETUP_OPTS_DEFAULT;
	so.scene = o.scene;
	so.width = o.width, so.height = o.height;
	so.method = o.method;
	so.layout = o.sh.layout, so.quality = o.sh.quality;
	so.mem = o.mem;
	so.threads = o.sh.threads;
	so.lights = (struct load_extra){ o.light_line, o.nlight };
	if (setup_plan(&su, &so, e))
		return -1;
	const struct plan *pl = &su.plan;
	if (o.stats)
		plat_eprintf("memory plan: scene %.2f MiB, bvh %.2f MiB, then %.2f MiB of build scratch reused "
			     "by lights %.2f MiB, film %.2f MiB, image %.2f MiB, thread workspaces %.2f MiB: "
			     "%.2f MiB; budget %.2f MiB\n",
			     mib(pl->scene), mib(pl->accel), mib(pl->scratch), mib(pl->lights),
			     mib(pl->film), mib(pl->image), mib(pl->threads * pl->per_thread), mib(pl->total), mib(su.budget));
	struct scene *sp = &su.s;
	struct plat_fb fb;
	static struct ui ui;
	int fb_open = 0;
	rc = -1;
	if (setup_open(&su, e))
		goto out;
	if ((o.cam_set || o.sh.view.set) && apply_camera(&o, sp, e))
		goto out;
	int verdict = load_check(sp, o.scene, e);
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
	if (load_is_obj(o.scene)) {
		if (!o.spp && o.time_budget == 0.0)
			sp->spp = bare_obj_spp(o.method, sp->spp);
		if (!(o.sh.view.set & (CLI_EYE | CLI_LOOK)))
			warn_closed_room(&su, o.scene);
	}
	/* a regular grid needs its final count up front, which --time does not know */
	int sampler = o.sampler >= 0 ? o.sampler
				     : (o.method == ITG_WHITTED && o.time_budget == 0.0 ? SMP_REGULAR : SMP_SOBOL);
	if (o.explain) {
		/* stdout, for `glint --explain -n SCENE | less`, unless the image goes there */
		struct explain_run er = { so.method, sampler, o.sampler >= 0, o.light_select, o.filter, o.seed,
					  sp->spp, o.sh.threads };
		explain_print(&su, &er, !o.dry_run && !strcmp(o.out, PLAT_STDOUT));
	}
	if (o.dry_run) {
		rc = 0;
		goto out;
	}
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
	setup_ctx(&su, sampler, o.seed, sp->spp, o.light_select, &cam, &smp, &ctx);

	struct render_opts ro;
	render_opts_default(&ro, sp->width, sp->height);
	ro.method = o.method;
	ro.spp = sp->spp;
	ro.threads = o.sh.threads;
	ro.time_budget = o.time_budget;
	ro.adaptive = o.adaptive;
	ro.filter = o.filter;
	ro.ws = su.ws, ro.ws_bytes = su.ws_bytes;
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
		char line[256];
		plat_eprintf("build: %s\n", build_line(line, sizeof line));
		plat_eprintf("memory used: peak %.2f MiB of %.2f MiB budget, %.2f MiB held while rendering; "
			     "bvh %s %.2f MiB (%.1f bytes/triangle)\n",
			     mib(su.arena.peak), mib(su.budget), mib(su.arena.used), accel_layout_name(su.acc.layout),
			     mib(su.acc.bytes), sp->ntris ? (double)su.acc.bytes / sp->ntris : 0.0);
		plat_eprintf("per thread: %.2f MiB of workspace in the budget (%s's; the integrator's part "
			     "%.2f MiB)\n", mib(render_ws_bytes(o.method)), itg_method_name(o.method),
			     mib(itg_ws_bytes(o.method)));
		plat_eprintf("render: %s, %dx%d, %d spp in %d passes, %.3f s (bvh build %.3f s), "
			     "%.2f Mrays/s, %d threads\n",
			     itg_method_name(o.method), sp->width, sp->height, st.spp_done, st.passes, st.seconds,
			     su.t_build, st.seconds > 0 ? (double)st.rays / st.seconds * 1e-6 : 0.0, o.sh.threads);
		plat_eprintf("dimensions: %u drawn at most by one sample\n", st.dims);
		plat_eprintf("shadow rays: %llu, occluded: %llu (%.1f %%)\n", (unsigned long long)st.shadow,
			     (unsigned long long)st.occluded, st.shadow ? 100.0 * (double)st.occluded / (double)st.shadow : 0.0);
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
