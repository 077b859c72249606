/* explain.c - glint --explain (explain.h): what the scene needs, what glint
 * chose and why, in the words of the code that will do it. */
#include "explain.h"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "render.h"
#include "filter.h"
#include "../simd/simd.h"
#include "../platform/plat.h"

/* itg_path.c's vertex block: light pick, light point (two per light, at
 * most 64 pairs, for LSEL_ALL), BSDF lobe and direction, roulette. */
#define EXPLAIN_NEE_PAIRS 64

struct out {
	int to_stderr;
};

static void say(const struct out *o, const char *fmt, ...)
{
	char line[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(line, sizeof line, fmt, ap);
	va_end(ap);
	if (o->to_stderr)
		plat_eprintf("%s\n", line);
	else
		plat_printf("%s\n", line);
}

/* Bytes as a person reads them. */
static const char *bytes(char *buf, size_t n, size_t b)
{
	if (b < 10 * 1024)
		snprintf(buf, n, "%zu B", b);
	else if (b < 10 * 1024 * 1024)
		snprintf(buf, n, "%.1f KiB", (double)b / 1024.0);
	else
		snprintf(buf, n, "%.2f MiB", plan_mib(b));
	return buf;
}

static int is_path(int m) { return m == ITG_PATH || m == ITG_PATH_BSDF || m == ITG_PATH_NEE; }

/* The NEE part of a path vertex's block (0 for path-bsdf). */
static uint32_t nee_dims(const struct scene *s, int method, int light_select)
{
	if (method == ITG_PATH_BSDF)
		return 0;
	uint32_t nl = s->nlights < EXPLAIN_NEE_PAIRS ? s->nlights : EXPLAIN_NEE_PAIRS;
	return light_select_visits_all(light_select) ? 1 + 2 * nl : 3;
}

/* Distribution ray tracing's direct light at a hit: a pick (unless every
 * light is visited) and a point per light visited. */
static uint32_t distrib_direct_dims(const struct scene *s, int light_select)
{
	if (s->nlights == 0)
		return 0;
	return light_select_visits_all(light_select) ? 2 * s->nlights : 3;
}

uint32_t explain_dims(const struct scene *s, int method, int light_select, int *exact)
{
	uint32_t cam = render_camera_dims(s);
	int d = s->max_depth;
	*exact = 1;
	if (method == ITG_WHITTED)
		return cam;
	if (d < 0) {
		*exact = 0;
		return 0;
	}
	uint32_t depth = (uint32_t)d;
	if (is_path(method))
		return cam + depth * (nee_dims(s, method, light_select) + 4);
	*exact = 0;
	if (method == ITG_DISTRIB)
		return cam + (depth + 1) * distrib_direct_dims(s, light_select) + depth * 3;
	/* light tracing: from dimension 0, not after the camera's */
	return 15 + (s->cam.shutter > 0.0f) + 6 * depth;
}

/* ---- the method ---------------------------------------------------------- */

static const char *light_kind_words(const struct light *l)
{
	return l->kind == LIGHT_TRI ? "an emissive triangle" : "an emissive sphere or disk";
}

/* Why --method auto chose what it did: the first light or material that
 * decides itg_method_auto's answer, tested as it tests them. */
static void explain_auto(const struct out *o, const struct scene *s, int chosen)
{
	int verdict = ITG_WHITTED;
	char why[256] = "point lights only; diffuse, mirror and glass materials, which Whitted's model renders "
			"as they are";
	for (uint32_t i = 0; i < s->nlights && verdict == ITG_WHITTED; i++)
		if (!light_is_delta(&s->lights[i])) {
			verdict = ITG_PATH;
			snprintf(why, sizeof why, "light %u is %s, which Whitted's point lights cannot sample", i,
				 light_kind_words(&s->lights[i]));
		}
	for (uint32_t i = 0; i < s->nmats && verdict == ITG_WHITTED; i++)
		if (!mat_whitted_whole(&s->mats[i])) {
			verdict = ITG_PATH;
			snprintf(why, sizeof why, "material '%s' is glossy, which Whitted's model only approximates",
				 s->mats[i].name);
		}
	if (verdict == chosen)
		say(o, "method: %s (auto: %s)", itg_method_name(chosen), why);
	else   /* itg_method_auto learnt a reason this file does not know */
		say(o, "method: %s (auto: see itg_method_auto)", itg_method_name(chosen));
}

static void explain_method(const struct out *o, const struct setup *su, const struct explain_run *r)
{
	const char *line = su->counts.method_name;
	if (r->method_flag != ITG_AUTO)
		say(o, "method: %s (--method)", itg_method_name(su->method));
	else if (line[0] && strcmp(line, "auto") != 0)
		say(o, "method: %s (the scene's method line)", itg_method_name(su->method));
	else
		explain_auto(o, &su->s, su->method);
	say(o, "sampler: %s%s, seed %u; %d spp; light selection %s; filter %s", smp_kind_name(r->sampler),
	    r->sampler_flag ? " (--sampler)" : su->method == ITG_WHITTED ? " (default: a grid for whitted)"
								   : " (default)",
	    r->seed, r->spp, light_select_name(r->light_select), filter_name(r->filter));
}

/* ---- sample dimensions --------------------------------------------------- */

static void explain_camera_dims(const struct out *o, const struct scene *s, int method, const struct explain_run *r)
{
	if (method == ITG_LIGHT) {
		say(o, "  camera: none (particles start at the lights and splat onto the film)");
		return;
	}
	say(o, "  0-1     pixel position (%s filter)", filter_name(r->filter));
	uint32_t d = 2;
	if (s->cam.aperture > 0.0f) {
		say(o, "  2-3     lens point (aperture %g, focus %g)", (double)s->cam.aperture, (double)s->cam.focus);
		d = 4;
	} else {
		say(o, "  lens: not drawn, the camera is a pinhole (no aperture)");
	}
	if (s->cam.shutter > 0.0f)
		say(o, "  %-7u shutter time (the camera has a shutter: motion blur)", d);
	else
		say(o, "  time: not drawn, the camera has no shutter (no motion blur)");
}

/* One line of a vertex's block: "+a" or "+a-b", then what it is for. */
static void vertex_line(const struct out *o, uint32_t a, uint32_t n, const char *what)
{
	char at[24];
	if (n == 1)
		snprintf(at, sizeof at, "+%u", a);
	else
		snprintf(at, sizeof at, "+%u-%u", a, a + n - 1);
	say(o, "    %-8s%s", at, what);
}

static void explain_path_vertex(const struct out *o, const struct scene *s, int method, int lsel, uint32_t first)
{
	uint32_t nee = nee_dims(s, method, lsel), v = nee + 4;
	char what[128];
	say(o, "  per vertex, %u from %u + %uk (k = the vertex, 0 at the camera ray's hit):", v, first, v);
	if (method == ITG_PATH_BSDF) {
		say(o, "    light pick and point: not drawn, path-bsdf finds emitters by BSDF sampling alone");
	} else if (light_select_visits_all(lsel)) {
		vertex_line(o, 0, 1, "light pick (drawn, unused: --light-select all visits every light)");
		snprintf(what, sizeof what, "light points, 2 for each of %u lights%s", s->nlights,
			 s->nlights > EXPLAIN_NEE_PAIRS ? " (lights past 64 reuse them)" : "");
		if (nee > 1)
			vertex_line(o, 1, nee - 1, what);
	} else {
		snprintf(what, sizeof what, "light pick (%s)", light_select_name(lsel));
		vertex_line(o, 0, 1, what);
		vertex_line(o, 1, 2, "light point");
	}
	vertex_line(o, nee, 1, "BSDF lobe");
	vertex_line(o, nee + 1, 2, "BSDF direction");
	vertex_line(o, nee + 3, 1, "Russian roulette (decides from the fourth vertex on)");
}

static void explain_dims_block(const struct out *o, const struct setup *su, const struct explain_run *r)
{
	const struct scene *s = &su->s;
	int m = su->method, exact;
	uint32_t n = explain_dims(s, m, r->light_select, &exact);
	uint32_t cam = m == ITG_LIGHT ? 0 : render_camera_dims(s);
	if (!exact && n == 0)
		say(o, "sample dimensions: unbounded (no depth cap: Russian roulette alone ends paths)");
	else
		say(o, "sample dimensions: %u per sample%s (depth %d)", n, exact ? "" : " at most", s->max_depth);
	explain_camera_dims(o, s, m, r);
	if (m == ITG_WHITTED) {
		say(o, "  integrator: none drawn (point lights, delta lobes: nothing left to sample)");
	} else if (is_path(m)) {
		explain_path_vertex(o, s, m, r->light_select, cam);
	} else if (m == ITG_DISTRIB) {
		say(o, "  per hit: light pick (unless --light-select all), 2 per light visited (of %u), for", s->nlights);
		say(o, "    its diffuse part; 3 for the glossy or delta ray it sends on");
	} else {
		say(o, "  0       light pick%s", s->cam.shutter > 0.0f ? "; 1 shutter time" : "");
		say(o, "  then 4 for the emitted point and direction, 2 for its connection to the lens, 8 for");
		say(o, "    the camera chain; per bounce 6: BSDF lobe and direction, roulette, lens point");
	}
	say(o, "  wavelength: not drawn, glint renders RGB (glint has no spectral mode yet)");
}

/* ---- memory --------------------------------------------------------------- */

static void explain_plan(const struct out *o, const struct setup *su)
{
	const struct plan *p = &su->plan;
	char a[32], b[32];
	say(o, "memory plan (plan.h; one block, bottom up):");
	say(o, "  scene           %s", bytes(a, sizeof a, p->scene));
	say(o, "  bvh             %s (the worst %s tree of these counts; this build took %s)",
	    bytes(a, sizeof a, p->accel), accel_layout_name(su->o.layout), bytes(b, sizeof b, su->acc.bytes));
	say(o, "  build scratch   %s, %s", bytes(a, sizeof a, p->scratch),
	    p->keep_scratch ? "kept" : "released after the build: what follows reuses it");
	say(o, "  lights          %s", bytes(a, sizeof a, p->lights));
	say(o, "  film            %s%s", bytes(a, sizeof a, p->film), su->film.splat ? " (with a splat buffer)" : "");
	say(o, "  image           %s (%dx%d RGB float)", bytes(a, sizeof a, p->image), su->width, su->height);
	say(o, "  threads         %zu x %s of workspace (render_ws: the sample batch, %s's part, the accelerator's)",
	    p->threads, bytes(a, sizeof a, p->per_thread), itg_method_name(su->method));
	if (p->extra)
		say(o, "  caller's        %s", bytes(a, sizeof a, p->extra));
	say(o, "  slack           %s", bytes(a, sizeof a, p->slack));
	say(o, "  total           %.2f MiB (%zu bytes); budget %.2f MiB%s", plan_mib(p->total), p->total,
	    plan_mib(su->budget), su->o.mem ? " (--mem)" : "");
	say(o, "  least           %.2f MiB: a budget from here up to the total is tried", plan_mib(p->least));
}

/* ---- the BVH and its kernels ---------------------------------------------- */

#if defined(GLINT_WATERTIGHT) && GLINT_WATERTIGHT
#define EXPLAIN_WATERTIGHT 1
#else
#define EXPLAIN_WATERTIGHT 0
#endif

static void explain_accel(const struct out *o, const struct setup *su)
{
	const struct accel *acc = &su->acc;
	const struct scene *s = &su->s;
	char a[32];
	if (acc->qnodes)
		say(o, "bvh: %s layout, %s quality, %s: 4-wide nodes %u, leaves %u, depth %u",
		    accel_layout_name(acc->layout), accel_quality_name(acc->quality), bytes(a, sizeof a, acc->bytes),
		    acc->nqnodes, acc->nleaves, acc->depth);
	else
		say(o, "bvh: %s layout (the binary tree, unsplit), %s: nodes %u, leaves %u, depth %u",
		    accel_layout_name(acc->layout), bytes(a, sizeof a, acc->bytes), acc->nnodes, acc->nleaves, acc->depth);
	say(o, "  %u triangles (%u references%s); %u analytic shapes, tested linearly", s->ntris, acc->nrefs,
	    acc->nrefs > s->ntris ? ", with spatial splits" : "", s->nshapes);
	const char *stream = !acc->qnodes ? "single rays on the binary tree (the reference layout)"
			     : !GLINT_SIMD_PACKETS_PAY || EXPLAIN_WATERTIGHT
				     ? "by octant, block traversal: this build forms no packets"
				     : "by octant; coherent groups as packets, the rest by block traversal";
	int m = su->method;
	if (m != ITG_LIGHT)
		say(o, "  streams (ACCEL_MODE_AUTO): %s", stream);
	const char *single = !acc->qnodes ? "accel_intersect on the binary tree (reference)"
					  : "accel_intersect, one ray against 4 boxes";
	if (m != ITG_LIGHT)
		say(o, "  camera rays: accel_intersect_stream, %d at a time", ITG_BATCH);
	if (is_path(m)) {
		say(o, "  bounce rays: accel_intersect_stream, a wavefront of up to %d paths", ITG_BATCH);
		if (m != ITG_PATH_BSDF)
			say(o, "  shadow rays: accel_occluded_stream, each bounce's together");
	} else {
		say(o, "  %s rays: %s", m == ITG_LIGHT ? "particle" : "bounce", single);
		say(o, "  shadow rays: accel_occluded, one ray at a time%s", m == ITG_LIGHT ? " (to the lens)" : "");
	}
}

/* ---- the build ---------------------------------------------------------- */

/* What this binary was built with, and (a line each) what it was built
 * without and how to get it. */
static void explain_build(const struct out *o)
{
	char in[256] = "";
	size_t ni = 0;
	const char *out[8];
	int no = 0;
#define EXPLAIN_HAS(flag, with, without)                                               \
	do {                                                                           \
		if (flag)                                                              \
			ni += (size_t)snprintf(in + ni, sizeof in - ni, ", %s", with); \
		else                                                                   \
			out[no++] = without;                                           \
	} while (0)
#if defined(GLINT_LIBPNG) && GLINT_LIBPNG
	EXPLAIN_HAS(1, "libpng", "");
#else
	EXPLAIN_HAS(0, "", "no libpng: PNG by the built-in encoder (make PNG=1)");
#endif
	EXPLAIN_HAS(EXPLAIN_WATERTIGHT, "watertight triangle test",
		    "no watertight triangle test: Moller-Trumbore (-DGLINT_WATERTIGHT=1)");
#if defined(GLINT_TRAV_STATS) && GLINT_TRAV_STATS
	EXPLAIN_HAS(1, "traversal counters", "");
#else
	EXPLAIN_HAS(0, "", "no traversal counters (-DGLINT_TRAV_STATS=1)");
#endif
	EXPLAIN_HAS(GLINT_SIMD_PACKETS_PAY, "ray packets", "no ray packets: they cost more than single rays on this ISA");
	EXPLAIN_HAS(GLINT_SIMD_FUSED, "fused multiply-add", "no fused multiply-add on this ISA");
#undef EXPLAIN_HAS
	say(o, "build: SIMD %s%s", GLINT_SIMD_NAME, in);
	for (int k = 0; k < no; k++)
		say(o, "  %s", out[k]);
	say(o, "  no spectral rendering (not in glint yet)");
}

void explain_print(const struct setup *su, const struct explain_run *r, int to_stderr)
{
	struct out o = { to_stderr };
	const struct scene *s = &su->s;
	say(&o, "glint --explain %s: %dx%d, %u triangles, %u shapes, %u light%s, %u material%s; %d threads",
	    su->o.scene, s->width, s->height, s->ntris, s->nshapes, s->nlights, s->nlights == 1 ? "" : "s", s->nmats,
	    s->nmats == 1 ? "" : "s", r->threads);
	explain_method(&o, su, r);
	explain_dims_block(&o, su, r);
	explain_plan(&o, su);
	explain_accel(&o, su);
	explain_build(&o);
}
