/* bench.c - `glint bench` (the manual is bench.h). */
#include "bench.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "../platform/plat.h"
#include "arena.h"
#include "load.h"
#include "accel.h"
#include "bench_rays.h"
#include "cli.h"
#include "plan.h"

#define BENCH_CHUNK 1024       /* rays per work item (single rays, secondary packets) */
#define BENCH_STREAM_CHUNK 16384  /* rays per stream call (stream, block): the stream sorts them
				   * by octant before its blocks of ACCEL_STREAM_BLOCK (accel.h) */
#define BENCH_MODES_MAX 4
#define BENCH_REPS_MAX 15

enum { MODE_SINGLE, MODE_PACKET, MODE_STREAM, MODE_BLOCK };
static const char *const mode_names[] = { "single", "packet", "stream", "block" };
enum { SET_PRIMARY, SET_BOUNCE, SET_SHADOW };
static const char *const set_names[] = { "primary", "bounce", "shadow" };

struct bench_opts {
	const char *mesh, *view, *rays_path, *hits_path, *save_path;
	int size, reps, occluded;
	int modes[BENCH_MODES_MAX], nmodes;
	struct cli_shared sh;   /* -j, --bvh, --bvh-quality, the camera (--eye ... or --camera) */
	double light[3];
	int has_light;
};

static const char *const usage_text[] = {
	"usage: glint bench MESH.obj [options]        BENCH.md ray sets: primary, bounce, shadow\n"
	"       glint bench MESH.obj --rays FILE.rays --hits OUT.hits [--occluded]\n"
	"options:\n"
	"  --camera EX EY EZ LX LY LZ VFOV   eye, look-at point, vertical FOV (degrees)\n"
	"  --eye X,Y,Z, --look X,Y,Z, --up X,Y,Z, --fov DEG\n"
	"                      the camera as glint renders it (each over the default view)\n"
	"  --light X Y Z       shadow-ray target (default C + R(-0.6, 1.5, 0.9))\n"
	"  --view NAME         view name in the output (default: default, or custom with a camera)\n"
	"  --size N            N x N primary rays (default 1024)\n"
	"  -j, --threads N     threads for the multi-threaded runs (default: online CPUs)\n"
	"  --bvh L             fast | compact | ref (default fast)\n"
	"  --simd I            the SIMD code of ISA I: sse | avx2 | avx512 | scalar (glint --help)\n"
	"  --bvh-quality Q     high (spatial splits) | medium (binned SAH only) for the\n"
	"                      traced BVH (default high; the BVH lines show both)\n"
	"  --modes LIST        comma-separated single,packet,stream,block (default all; the first\n"
	"                      gives the CHECK lines and the secondary rays)\n"
	"  --reps N            timed runs per figure, the median is printed (default 3)\n"
	"  --rays F --hits O   trace the ray file F and write the hits to O\n"
	"  --occluded          with --rays: any-hit queries (1.0 / 0.0 records)\n"
	"  --save-rays F       also write the primary ray set to F (BENCH.md .rays format)\n"
	"  -h, --help\n"
	"Values as --opt VALUE or --opt=VALUE; --camera, --light, --eye, --look and --up\n"
	"also as one word of commas (--camera=EX,EY,EZ,LX,LY,LZ,VFOV).\n",
	NULL
};

static int parse_modes(const char *v, struct bench_opts *o)
{
	o->nmodes = 0;
	while (*v) {
		const char *c = strchr(v, ',');
		size_t n = c ? (size_t)(c - v) : strlen(v);
		int m = -1;
		for (int k = 0; k < BENCH_MODES_MAX; k++)
			if (strlen(mode_names[k]) == n && !strncmp(v, mode_names[k], n))
				m = k;
		if (m < 0 || o->nmodes == BENCH_MODES_MAX)
			return -1;
		for (int k = 0; k < o->nmodes; k++)
			if (o->modes[k] == m)
				return -1;
		o->modes[o->nmodes++] = m;
		v += n;
		if (*v == ',' && *++v == '\0')
			return -1;
	}
	return o->nmodes ? 0 : -1;
}

/* ---- bench's own options, one handler each (the shared ones are cli.c's) ---- */

static struct bench_opts *opts(struct cli *c) { return c->own; }

static int take_mesh(struct cli *c, const char *word)
{
	if (opts(c)->mesh)
		return cli_bad(c, "more than one mesh given", word);
	opts(c)->mesh = word;
	return 0;
}

static int take_occluded(struct cli *c, const char *const *val) { (void)val; opts(c)->occluded = 1; return 0; }
static int take_view(struct cli *c, const char *const *val) { opts(c)->view = val[0]; return 0; }
static int take_rays(struct cli *c, const char *const *val) { opts(c)->rays_path = val[0]; return 0; }
static int take_hits(struct cli *c, const char *const *val) { opts(c)->hits_path = val[0]; return 0; }
static int take_save_rays(struct cli *c, const char *const *val) { opts(c)->save_path = val[0]; return 0; }

/* n numbers, the first `coords` of them coordinates within +-SCENE_COORD_MAX */
static int take_numbers(struct cli *c, const char *const *val, int n, int coords, double *dst)
{
	for (int j = 0; j < n; j++) {
		if (cli_real(val[j], &dst[j]))
			return cli_bad(c, "not a number", val[j]);
		if (j < coords && !(fabs(dst[j]) <= SCENE_COORD_MAX))
			return cli_bad(c, "a coordinate beyond +-" SCENE_COORD_MAX_TEXT, val[j]);
	}
	return 0;
}

/* --camera EX EY EZ LX LY LZ VFOV: --eye, --look and --fov in one */
static int take_camera(struct cli *c, const char *const *val)
{
	double d[7];
	if (take_numbers(c, val, 7, 6, d))
		return -1;
	if (!(d[6] > 0.0 && d[6] < 180.0))
		return cli_bad(c, "--camera VFOV must be in (0, 180) degrees", val[6]);
	struct cli_view *v = &c->sh->view;
	memcpy(v->eye, d, sizeof v->eye);
	memcpy(v->look, d + 3, sizeof v->look);
	v->fov = d[6];
	v->set |= CLI_EYE | CLI_LOOK | CLI_FOV;
	return 0;
}

static int take_light(struct cli *c, const char *const *val)
{
	if (take_numbers(c, val, 3, 3, opts(c)->light))
		return -1;
	opts(c)->has_light = 1;
	return 0;
}

static int take_size(struct cli *c, const char *const *val)
{
	return cli_int(val[0], 1, 8192, &opts(c)->size) ? cli_bad(c, "--size wants 1..8192, got", val[0]) : 0;
}

static int take_reps(struct cli *c, const char *const *val)
{
	_Static_assert(BENCH_REPS_MAX == 15, "the --reps message gives its range");
	return cli_int(val[0], 1, BENCH_REPS_MAX, &opts(c)->reps) ? cli_bad(c, "--reps wants 1..15, got", val[0]) : 0;
}

static int take_modes(struct cli *c, const char *const *val)
{
	if (parse_modes(val[0], opts(c)))
		return cli_bad(c, "--modes wants distinct single, packet, stream, block separated by commas, got", val[0]);
	return 0;
}

/* Every option of glint bench but the shared ones (cli_shared_opts: --help,
 * -j/--threads, --bvh, --bvh-quality, --eye, --look, --up, --fov); --camera's
 * 7 and --light's 3 as separate words, or one word with commas. */
static const struct cli_opt bench_opts[] = {
	{ "--occluded", NULL, 0, take_occluded },
	{ "--camera", NULL, 7, take_camera },
	{ "--light", NULL, 3, take_light },
	{ "--size", NULL, 1, take_size },
	{ "--reps", NULL, 1, take_reps },
	{ "--modes", NULL, 1, take_modes },
	{ "--view", NULL, 1, take_view },
	{ "--rays", NULL, 1, take_rays },
	{ "--hits", NULL, 1, take_hits },
	{ "--save-rays", NULL, 1, take_save_rays },
	{ NULL, NULL, 0, NULL }
};

/* 0 go on, 1 help printed, -1 usage error. */
static int parse_args(int argc, char **argv, struct bench_opts *o, struct rt_err *e)
{
	memset(o, 0, sizeof *o);
	cli_shared_default(&o->sh);
	o->size = 1024;
	o->reps = 3;
	o->nmodes = 4;
	o->modes[0] = MODE_SINGLE, o->modes[1] = MODE_PACKET, o->modes[2] = MODE_STREAM, o->modes[3] = MODE_BLOCK;
	struct cli c = { "glint bench", usage_text, bench_opts, o, &o->sh, take_mesh, e, NULL };
	int rc = cli_parse(&c, argc, argv, 1);
	if (rc)
		return rc;
	if (!o->mesh)
		return cli_bad(&c, "no mesh given", NULL);
	if (!o->rays_path != !o->hits_path)
		return cli_bad(&c, "--rays and --hits go together", NULL);
	if (o->save_path && o->rays_path)
		return cli_bad(&c, "--save-rays makes the primary set, not with --rays", NULL);
	if (o->occluded && !o->rays_path)
		return cli_bad(&c, "--occluded needs --rays", NULL);
	if (o->has_light && !o->sh.view.set)
		return cli_bad(&c, "--light needs --camera (or --eye, --look, --up, --fov)", NULL);
	if (!o->view)
		o->view = o->sh.view.set ? "custom" : "default";
	return 0;
}

/* ---- tracing ---- */

struct bench_job {
	const struct accel *acc;
	const struct ray *rays;
	struct hit *hits;
	uint8_t *occ;
	uint32_t n;
	int occluded, mode, tiles, w, h, nthreads;
	struct accel_ws *const *ws;   /* one accel workspace per thread index */
};

static void fix_miss(struct hit *h)
{
	if (h->prim == PRIM_NONE)
		h->t = INFINITY;
}

static void trace_single(const struct bench_job *j, uint32_t i)
{
	if (j->occluded) {
		j->occ[i] = (uint8_t)(accel_occluded(j->acc, &j->rays[i]) != 0);
	} else if (!accel_intersect(j->acc, &j->rays[i], &j->hits[i])) {
		j->hits[i].t = INFINITY;
		j->hits[i].prim = PRIM_NONE;
	}
}

/* Rays by index (n <= ACCEL_GROUP) in one packet call. Consecutive rays
 * (packet mode) are traced where they lie, as an application holding its
 * rays in an array would call the kernels; others are gathered. */
static void trace_packet(const struct bench_job *j, struct accel_ws *ws, const uint32_t *idx, int n)
{
	int run = 1;
	for (int k = 1; run && k < n; k++)
		run = idx[k] == idx[0] + (uint32_t)k;
	struct ray r[ACCEL_GROUP];
	const struct ray *p = j->rays + idx[0];
	if (!run) {
		for (int k = 0; k < n; k++)
			r[k] = j->rays[idx[k]];
		p = r;
	}
	if (j->occluded) {
		uint8_t o[ACCEL_GROUP];
		accel_occluded_packet(j->acc, ws, p, n, o);
		for (int k = 0; k < n; k++)
			j->occ[idx[k]] = (uint8_t)(o[k] != 0);
	} else {
		struct hit h[ACCEL_GROUP];
		accel_intersect_packet(j->acc, ws, p, n, h);
		for (int k = 0; k < n; k++) {
			fix_miss(&h[k]);
			j->hits[idx[k]] = h[k];
		}
	}
}

static uint32_t job_chunk_rays(const struct bench_job *j)
{
	return j->mode == MODE_STREAM || j->mode == MODE_BLOCK ? BENCH_STREAM_CHUNK : BENCH_CHUNK;
}

static uint32_t job_chunks(const struct bench_job *j)
{
	if (j->tiles)
		return (uint32_t)(j->h + 7) / 8;
	return (j->n + job_chunk_rays(j) - 1) / job_chunk_rays(j);
}

static enum accel_mode stream_mode(int mode) { return mode == MODE_BLOCK ? ACCEL_MODE_BLOCK : ACCEL_MODE_AUTO; }

/* The 8x8 pixels at (x0, y0) as eight 4x2 tiles: one call of ACCEL_GROUP
 * rays when the block is whole (a renderer's tile, its packets handed over
 * together: accel.h), else tile by tile, clipped to the image. */
_Static_assert(ACCEL_GROUP == 8 * 8, "trace_block: an 8x8 block is one group");
static void trace_block(const struct bench_job *j, struct accel_ws *ws, uint32_t x0, uint32_t y0, int whole)
{
	uint32_t w = (uint32_t)j->w, h = (uint32_t)j->h;
	if (!whole) {
		for (uint32_t ty = y0; ty < y0 + 8 && ty < h; ty += 2)
			for (uint32_t tx = x0; tx < x0 + 8 && tx < w; tx += 4) {
				uint32_t idx[ACCEL_PACKET], k = 0;
				for (uint32_t y = ty; y < ty + 2 && y < h; y++)
					for (uint32_t x = tx; x < tx + 4 && x < w; x++)
						idx[k++] = y * w + x;
				trace_packet(j, ws, idx, (int)k);
			}
		return;
	}
	/* tile t = 2 * (ty - y0) / 2 + (tx - x0) / 4 holds its two rows of 4 at
	 * 8t and 8t + 4: each row one copy in, one copy out */
	struct ray r[ACCEL_GROUP];
	struct hit hh[ACCEL_GROUP];
	size_t at[8];   /* tile t's first pixel */
	for (uint32_t t = 0; t < 8; t++) {
		at[t] = (size_t)(y0 + 2 * (t / 2)) * w + x0 + 4 * (t % 2);
		memcpy(&r[8 * t], &j->rays[at[t]], 4 * sizeof *r);
		memcpy(&r[8 * t + 4], &j->rays[at[t] + w], 4 * sizeof *r);
	}
	accel_intersect_packet(j->acc, ws, r, ACCEL_GROUP, hh);
	for (uint32_t q = 0; q < ACCEL_GROUP; q++)
		fix_miss(&hh[q]);
	for (uint32_t t = 0; t < 8; t++) {
		memcpy(&j->hits[at[t]], &hh[8 * t], 4 * sizeof *hh);
		memcpy(&j->hits[at[t] + w], &hh[8 * t + 4], 4 * sizeof *hh);
	}
}

static void run_chunk(const struct bench_job *j, struct accel_ws *ws, uint32_t c)
{
	if (j->tiles) {   /* primary packets: the 4x2 pixel tiles (as Embree's) of rows 8c to 8c + 7 */
		uint32_t w = (uint32_t)j->w, h = (uint32_t)j->h;
		for (uint32_t x = 0; x < w; x += 8)
			trace_block(j, ws, x, 8 * c, x + 8 <= w && 8 * c + 8 <= h);
		return;
	}
	uint32_t k = job_chunk_rays(j), lo = c * k, hi = lo + k < j->n ? lo + k : j->n;
	if (j->mode == MODE_SINGLE) {
		for (uint32_t i = lo; i < hi; i++)
			trace_single(j, i);
	} else if (j->mode == MODE_PACKET) {
		/* consecutive rays: closest hit a packet (ACCEL_PACKET) at a time,
		 * any hit ACCEL_GROUP at a time, which the kernel cuts into packets
		 * of its own width (16 rays with AVX-512, else 8: accel.h) */
		uint32_t step = j->occluded ? ACCEL_GROUP : ACCEL_PACKET;
		for (uint32_t i = lo; i < hi; i += step) {
			uint32_t idx[ACCEL_GROUP], k = 0;
			for (; k < step && i + k < hi; k++)
				idx[k] = i + k;
			trace_packet(j, ws, idx, (int)k);
		}
	} else if (j->occluded) {
		accel_occluded_stream_mode(j->acc, ws, j->rays + lo, j->occ + lo, (int)(hi - lo), stream_mode(j->mode));
	} else {
		accel_intersect_stream_mode(j->acc, ws, j->rays + lo, j->hits + lo, (int)(hi - lo), stream_mode(j->mode));
		for (uint32_t i = lo; i < hi; i++)
			fix_miss(&j->hits[i]);
	}
}

static void run_worker(const struct bench_job *j, int index)
{
	uint32_t nc = job_chunks(j);
	for (uint32_t c = (uint32_t)index; c < nc; c += (uint32_t)j->nthreads)
		run_chunk(j, j->ws[index], c);
}

/* One thread entry per ray set, so that profilers (callgrind) can tell the
 * sets apart: tests/bench.sh reads their inclusive instruction counts. */
static void bench_worker_primary(void *ctx, int index) { run_worker(ctx, index); }
static void bench_worker_bounce(void *ctx, int index) { run_worker(ctx, index); }
static void bench_worker_shadow(void *ctx, int index) { run_worker(ctx, index); }
static void bench_worker_file(void *ctx, int index) { run_worker(ctx, index); }

static double run_timed(struct bench_job *j, plat_thread_fn fn)
{
	double t0 = plat_now();
	if (j->nthreads == 1) {
		fn(j, 0);
	} else {
		int got = plat_threads_run(j->nthreads, fn, j);
		for (int i = got; i < j->nthreads; i++)   /* threads that did not start */
			fn(j, i);
	}
	return plat_now() - t0;
}

static double median(double *v, int n)
{
	for (int i = 1; i < n; i++)
		for (int k = i; k > 0 && v[k] < v[k - 1]; k--) {
			double t = v[k]; v[k] = v[k - 1]; v[k - 1] = t;
		}
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static const char *base_name(const char *p)
{
	const char *b = p;
	for (; *p; p++)
		if (*p == '/' || *p == '\\')
			b = p + 1;
	return b;
}

static void rec_to_ray(const float rec[8], struct ray *r)
{
	r->o = v3_make(rec[0], rec[1], rec[2]);
	r->d = v3_make(rec[3], rec[4], rec[5]);
	r->tmin = rec[6];
	r->tmax = rec[7];
	r->time = 0.0f;
}

struct bench_ctx {
	const struct bench_opts *o;
	const struct scene *s;
	const struct accel *acc;
	const char *mesh;
	struct ray *rays;
	struct hit *ref, *hits;
	uint8_t *occ_ref, *occ;
	uint32_t n;
	struct accel_ws *const *ws;
};

/* Traces the set in ctx->rays in every mode and thread count; the first
 * mode's one-thread result stays in ref / occ_ref. */
static void bench_set(struct bench_ctx *b, int set, int w, int h)
{
	const struct bench_opts *o = b->o;
	static const plat_thread_fn fns[] = { bench_worker_primary, bench_worker_bounce, bench_worker_shadow };
	int occluded = set == SET_SHADOW;
	uint32_t differ[BENCH_MODES_MAX] = { 0 };
	int threads[2] = { 1, o->sh.threads };
	int nthr = o->sh.threads > 1 ? 2 : 1;
	for (int mi = 0; mi < o->nmodes; mi++) {
		int mode = o->modes[mi];
		for (int ti = 0; ti < nthr; ti++) {
			double times[BENCH_REPS_MAX];
			for (int rep = 0; rep < o->reps; rep++) {
				int is_ref = mi == 0 && ti == 0 && rep == 0;
				struct bench_job j = { b->acc, b->rays, is_ref ? b->ref : b->hits,
						       is_ref ? b->occ_ref : b->occ, b->n, occluded, mode,
						       set == SET_PRIMARY && mode == MODE_PACKET, w, h, threads[ti], b->ws };
				times[rep] = run_timed(&j, fns[set]);
				if (is_ref)
					continue;
				uint32_t d = 0;
				for (uint32_t i = 0; i < b->n; i++)
					d += occluded ? b->occ[i] != b->occ_ref[i] : b->hits[i].prim != b->ref[i].prim;
				if (d > differ[mi])
					differ[mi] = d;
			}
			double t = median(times, o->reps);
			plat_printf("RESULT mesh=%s view=%s test=%s_%s threads=%d rays=%u mrays=%.2f\n", b->mesh,
				    o->view, set_names[set], mode_names[mode], threads[ti], b->n,
				    t > 0.0 ? (double)b->n / t * 1e-6 : 0.0);
		}
		struct accel_stats st;
		if (accel_stats_take(&st)) {   /* a GLINT_TRAV_STATS build: one more pass, on this thread */
			struct bench_job j = { b->acc, b->rays, b->hits, b->occ, b->n, occluded, mode,
					       set == SET_PRIMARY && mode == MODE_PACKET, w, h, 1, b->ws };
			run_worker(&j, 0);
			accel_stats_take(&st);
			double r = st.rays ? (double)st.rays : 1.0;
			plat_printf("STATS mesh=%s view=%s set=%s mode=%s rays=%llu nodes_per_ray=%.2f "
				    "leaves_per_ray=%.2f tris_per_ray=%.2f\n", b->mesh, o->view, set_names[set],
				    mode_names[mode], (unsigned long long)st.rays, (double)st.nodes / r,
				    (double)st.leaves / r, (double)st.tris / r);
		}
		/* the CHECK line of this mode, from its last run */
		const struct hit *hs = mi == 0 ? b->ref : b->hits;
		const uint8_t *os = mi == 0 ? b->occ_ref : b->occ;
		uint32_t hits = 0;
		double sum_t = 0.0;
		for (uint32_t i = 0; i < b->n; i++) {
			if (occluded) {
				hits += os[i];
			} else if (hs[i].prim != PRIM_NONE) {
				hits++;
				sum_t += hs[i].t;
			}
		}
		char head[256];
		snprintf(head, sizeof head, "CHECK mesh=%s view=%s set=%s", b->mesh, o->view, set_names[set]);
		char tail[64] = "";
		if (mi > 0 || nthr > 1 || o->reps > 1)
			snprintf(tail, sizeof tail, " differ=%u", differ[mi]);
		if (mi == 0) {
			if (occluded)
				plat_printf("%s rays=%u occluded=%u\n", head, b->n, hits);
			else
				plat_printf("%s rays=%u hits=%u sum_t=%.4f\n", head, b->n, hits, sum_t);
			if (*tail)
				plat_printf("%s mode=%s threads=all rays=%u%s\n", head, mode_names[mode], b->n, tail);
		} else if (occluded) {
			plat_printf("%s mode=%s rays=%u occluded=%u%s\n", head, mode_names[mode], b->n, hits, tail);
		} else {
			plat_printf("%s mode=%s rays=%u hits=%u sum_t=%.4f%s\n", head, mode_names[mode], b->n, hits,
				    sum_t, tail);
		}
	}
}

static void tri_verts(const struct scene *s, uint32_t prim, float v[3][3])
{
	for (int k = 0; k < 3; k++) {
		v3 p = s->pos[s->tri[3 * (size_t)prim + (size_t)k]];
		v[k][0] = p.x, v[k][1] = p.y, v[k][2] = p.z;
	}
}

/* ---- the ray-file form ---- */

struct hits_out {
	const uint8_t *buf;
	size_t n;
};

static int write_hits(struct plat_out *out, void *ctx)
{
	const struct hits_out *h = ctx;
	return plat_out_write(out, h->buf, h->n);
}

static uint32_t get_u32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static void put_u32(uint8_t *p, uint32_t u)
{
	p[0] = (uint8_t)u, p[1] = (uint8_t)(u >> 8), p[2] = (uint8_t)(u >> 16), p[3] = (uint8_t)(u >> 24);
}
static float u32_float(uint32_t u) { float f; memcpy(&f, &u, 4); return f; }
static uint32_t float_u32(float f) { uint32_t u; memcpy(&u, &f, 4); return u; }

static int bench_file(const struct bench_opts *o, const struct scene *s, const struct accel *acc,
		      uint8_t *file, size_t bytes, struct ray *rays, struct hit *hits, uint8_t *occ,
		      struct accel_ws *const *ws, struct rt_err *e)
{
	size_t len = 0;
	if (plat_file_read(o->rays_path, file, bytes, &len, e))
		return -1;
	if (len != bytes)
		return rt_fail(e, "%s: changed while reading (%zu bytes, expected %zu)", o->rays_path, len, bytes);
	uint32_t n = (uint32_t)(bytes / 32);
	for (uint32_t i = 0; i < n; i++) {
		float rec[8];
		for (int k = 0; k < 8; k++)
			rec[k] = u32_float(get_u32(file + 32 * (size_t)i + 4 * (size_t)k));
		rec_to_ray(rec, &rays[i]);
	}
	struct bench_job j = { acc, rays, hits, occ, n, o->occluded, o->modes[0], 0, 0, 0, o->sh.threads, ws };
	double t = run_timed(&j, bench_worker_file);
	/* the output reuses the front of the file buffer: 8 bytes per 32-byte record */
	uint32_t nhit = 0;
	for (uint32_t i = 0; i < n; i++) {
		uint8_t *p = file + 8 * (size_t)i;
		if (o->occluded) {
			nhit += occ[i];
			put_u32(p, float_u32(occ[i] ? 1.0f : 0.0f));
			put_u32(p + 4, 0xFFFFFFFFu);
		} else {
			int hit = hits[i].prim != PRIM_NONE;
			nhit += (uint32_t)hit;
			put_u32(p, float_u32(hit ? hits[i].t : INFINITY));
			put_u32(p + 4, hit ? hits[i].prim : 0xFFFFFFFFu);
		}
	}
	struct hits_out h = { file, 8 * (size_t)n };
	if (plat_write_atomic(o->hits_path, write_hits, &h, e))
		return -1;
	plat_printf("HITS mesh=%s rays=%u %s=%u mode=%s threads=%d mrays=%.2f file=%s\n", base_name(o->mesh), n,
		    o->occluded ? "occluded" : "hits", nhit, mode_names[o->modes[0]], o->sh.threads,
		    t > 0.0 ? (double)n / t * 1e-6 : 0.0, o->hits_path);
	(void)s;
	return 0;
}

/* The primary set as a .rays file, generated record by record. */
static int write_primary(struct plat_out *out, void *ctx)
{
	const struct bench_rays *br = ctx;
	uint32_t n = (uint32_t)br->w * (uint32_t)br->h;
	for (uint32_t i = 0; i < n; i++) {
		float rec[8];
		uint8_t bytes[32];
		bench_rays_primary(br, i, rec);
		for (int k = 0; k < 8; k++)
			put_u32(bytes + 4 * k, float_u32(rec[k]));
		if (plat_out_write(out, bytes, 32))
			return -1;
	}
	return 0;
}

/* ---- main ---- */

/* The rays' view: BENCH.md's default view, with each of --eye, --look,
 * --fov (or --camera, which is the three) and --up given over it. */
static int bench_view(struct bench_rays *br, const struct scene *s, const struct bench_opts *o)
{
	const struct cli_view *v = &o->sh.view;
	const float *xyz = &s->pos[0].x;
	size_t stride = sizeof(v3) / sizeof(float);
	const double *light = o->has_light ? o->light : NULL;
	if (bench_rays_init(br, xyz, s->npos, stride, o->size, o->size, NULL, light))
		return -1;
	if (v->set & (CLI_EYE | CLI_LOOK | CLI_FOV)) {
		double cam[7];
		for (int k = 0; k < 3; k++) {
			cam[k] = v->set & CLI_EYE ? v->eye[k] : br->eye[k];
			cam[3 + k] = v->set & CLI_LOOK ? v->look[k] : br->c[k];
		}
		cam[6] = v->set & CLI_FOV ? v->fov : BENCH_RAYS_VFOV;
		if (bench_rays_init(br, xyz, s->npos, stride, o->size, o->size, cam, light))
			return -1;
	}
	return v->set & CLI_UP ? bench_rays_orient(br, v->up) : 0;
}

static int build_timed(struct accel *acc, const struct scene *s, int layout, int quality, struct arena *a,
		       double *ms, struct rt_err *e)
{
	double t0 = plat_now();
	int rc = layout == ACCEL_REF ? accel_build_ref(acc, s, a, e)
				     : accel_build_layout(acc, s, (enum accel_layout)layout, (enum accel_quality)quality, a, e);
	*ms = (plat_now() - t0) * 1e3;
	return rc;
}

int bench_main(int argc, char **argv, struct rt_err *e)
{
	struct bench_opts o;
	int rc = parse_args(argc, argv, &o, e);
	if (rc)
		return rc > 0 ? 0 : -1;
	if (o.rays_path && plat_check_writable(o.hits_path, e))
		return -1;
	if (o.save_path && plat_check_writable(o.save_path, e))
		return -1;

	struct scene_counts counts;
	if (load_count(o.mesh, NULL, &counts, e))
		return -1;
	if (counts.ntris == 0)
		return rt_fail(e, "%s: no triangles to benchmark", o.mesh);

	size_t file_bytes = 0;
	uint64_t nrays;
	if (o.rays_path) {
		if (plat_file_size(o.rays_path, &file_bytes, e))
			return -1;
		if (file_bytes % 32 || file_bytes == 0)
			return rt_fail(e, "%s: %zu bytes is not a whole number of 32-byte ray records", o.rays_path,
				       file_bytes);
		nrays = file_bytes / 32;
		if (nrays > 0x7fffffffu)
			return rt_fail(e, "%s: too many rays", o.rays_path);
	} else {
		nrays = (uint64_t)o.size * (uint64_t)o.size;
	}
	size_t n = (size_t)nrays;
	/* memory plan: the scene, the largest BVH with its build scratch (kept
	 * apart: the BVH lines time builds in turn), the rays and their results */
	struct plan plan;
	plan_scene(&plan, &counts, ACCEL_ANY_LAYOUT, ACCEL_QUALITY_HIGH);
	plan.keep_scratch = 1;
	plan.slack = 4096;
	plan_add(&plan, n * sizeof(struct ray), 64);                  /* rays */
	for (int k = 0; k < 2; k++) {                                 /* ref and hits, occ_ref and occ */
		plan_add(&plan, n * sizeof(struct hit), 64);
		plan_add(&plan, n, 64);
	}
	plan_add(&plan, file_bytes, 64);                              /* the ray file */
	plan_add(&plan, n * sizeof(float), 64);                       /* prim_t */
	plan_add(&plan, n * sizeof(uint32_t), 64);                    /* prim_id */
	plan_add(&plan, (size_t)o.sh.threads * sizeof(struct accel_ws *), 64);
	for (int t = 0; t < o.sh.threads; t++)                        /* one accel workspace a thread */
		plan_add(&plan, accel_ws_bytes(), 64);
	void *block = plat_mem_alloc(plan_total(&plan));
	if (!block)
		return rt_fail_rt(e, "glint bench: cannot allocate %.1f MiB", plan_mib(plan.total));
	struct arena arena;
	arena_init(&arena, block, plan.total);
	struct scene s;
	struct accel acc;
	rc = -1;
	if (load_store(o.mesh, NULL, &counts, &arena, &s, e))
		goto out;
	const char *mesh = base_name(o.mesh);
	/* the view first: a degenerate one fails before any line is printed */
	struct bench_rays br;
	if (!o.rays_path && bench_view(&br, &s, &o)) {
		rt_fail(e, "%s: degenerate view (eye at the look-at point, or looking straight %s)", o.mesh,
			o.sh.view.set & CLI_UP ? "along --up" : "up or down");
		goto out;
	}

	if (!o.rays_path) {   /* BVH lines: the two 4-wide layouts in both qualities, median build time */
		static const int layouts[4] = { ACCEL_FAST, ACCEL_COMPACT, ACCEL_FAST, ACCEL_COMPACT };
		static const int quality[4] = { ACCEL_QUALITY_HIGH, ACCEL_QUALITY_HIGH, ACCEL_QUALITY_MEDIUM,
						ACCEL_QUALITY_MEDIUM };
		/* one untimed build first: the arena's pages are then mapped, so a
		 * single timed build (--reps 1) measures the build, not the kernel
		 * mapping a fresh block page by page */
		size_t warm = arena_mark(&arena);
		if (accel_build_layout(&acc, &s, ACCEL_FAST, ACCEL_QUALITY_HIGH, &arena, e))
			goto out;
		arena_reset(&arena, warm);
		for (int li = 0; li < 4; li++) {
			double ms[BENCH_REPS_MAX];
			size_t mark = arena_mark(&arena);
			for (int rep = 0; rep < o.reps; rep++) {
				arena_reset(&arena, mark);
				if (build_timed(&acc, &s, layouts[li], quality[li], &arena, &ms[rep], e))
					goto out;
			}
			plat_printf("BVH mesh=%s layout=%s quality=%s build_threads=1 build_ms=%.1f nodes=%u bytes=%zu "
				    "bytes_per_tri=%.1f refs_per_tri=%.3f\n", mesh, accel_layout_name(layouts[li]),
				    accel_quality_name(quality[li]), median(ms, o.reps), acc.nqnodes, acc.bytes,
				    (double)acc.bytes / (double)s.ntris, (double)acc.nrefs / (double)s.ntris);
			arena_reset(&arena, mark);
		}
	}
	double build_ms;
	if (build_timed(&acc, &s, o.sh.layout, o.sh.quality, &arena, &build_ms, e))
		goto out;
	if (o.sh.layout == ACCEL_REF && !o.rays_path)
		plat_printf("BVH mesh=%s layout=ref build_threads=1 build_ms=%.1f nodes=%u bytes=%zu "
			    "bytes_per_tri=%.1f\n", mesh, build_ms, acc.nnodes, acc.bytes,
			    (double)acc.bytes / (double)s.ntris);

	struct ray *rays = arena_alloc(&arena, n * sizeof *rays, 64);
	struct hit *ref = arena_alloc(&arena, n * sizeof *ref, 64);
	struct hit *hits = arena_alloc(&arena, n * sizeof *hits, 64);
	uint8_t *occ_ref = arena_alloc(&arena, n ? n : 1, 64);
	uint8_t *occ = arena_alloc(&arena, n ? n : 1, 64);
	uint8_t *file = o.rays_path ? arena_alloc(&arena, file_bytes, 64) : NULL;
	float *prim_t = o.rays_path ? NULL : arena_alloc(&arena, n * sizeof *prim_t, 64);
	uint32_t *prim_id = o.rays_path ? NULL : arena_alloc(&arena, n * sizeof *prim_id, 64);
	struct accel_ws **ws = arena_alloc(&arena, (size_t)o.sh.threads * sizeof *ws, 64);   /* one per thread */
	for (int t = 0; ws && t < o.sh.threads; t++) {
		void *m = arena_alloc(&arena, accel_ws_bytes(), 64);
		ws[t] = m ? accel_ws_init(m) : NULL;
		if (!m)
			ws = NULL;
	}
	if (!rays || !ref || !hits || !occ_ref || !occ || (o.rays_path ? !file : !prim_t || !prim_id) || !ws) {
		rt_fail_rt(e, "glint bench: internal: memory plan of %.1f MiB too small", plan_mib(plan.total));
		goto out;
	}
	/* the result arrays are written before any timing starts: otherwise the
	 * first mode's first runs (which fill ref, then hits) would time the
	 * page faults of fresh memory (1.5-2x slower primary rays at 1024^2) */
	memset(ref, 0, n * sizeof *ref);
	memset(hits, 0, n * sizeof *hits);
	memset(occ_ref, 0, n ? n : 1);
	memset(occ, 0, n ? n : 1);
	if (o.rays_path) {
		rc = bench_file(&o, &s, &acc, file, file_bytes, rays, ref, occ_ref, ws, e);
		goto out;
	}

	if (o.save_path && plat_write_atomic(o.save_path, write_primary, &br, e))
		goto out;
	struct bench_ctx b = { &o, &s, &acc, mesh, rays, ref, hits, occ_ref, occ, (uint32_t)n, ws };
	float rec[8];
	for (uint32_t i = 0; i < (uint32_t)n; i++) {
		bench_rays_primary(&br, i, rec);
		rec_to_ray(rec, &rays[i]);
	}
	bench_set(&b, SET_PRIMARY, o.size, o.size);
	/* the first mode's primary hits make the secondary sets */
	for (uint32_t i = 0; i < (uint32_t)n; i++) {
		prim_t[i] = ref[i].t;
		prim_id[i] = ref[i].prim;
	}
	for (int set = SET_BOUNCE; set <= SET_SHADOW; set++) {
		uint32_t m = 0;
		for (uint32_t i = 0; i < (uint32_t)n; i++) {
			if (prim_id[i] == PRIM_NONE || (prim_id[i] & PRIM_SHAPE))
				continue;
			float v[3][3], sec[8];
			tri_verts(&s, prim_id[i], v);
			bench_rays_primary(&br, i, rec);
			if (set == SET_BOUNCE)
				bench_rays_bounce(&br, i, rec, prim_t[i], v[0], v[1], v[2], sec);
			else
				bench_rays_shadow(&br, rec, prim_t[i], v[0], v[1], v[2], sec);
			rec_to_ray(sec, &rays[m++]);
		}
		b.n = m;
		bench_set(&b, set, o.size, o.size);
	}
	rc = 0;
out:
	plat_mem_free(block);
	return rc;
}
