/* render.c - tiles, passes, threads, time budget and interrupt. */
#include "render.h"
#include "filter.h"
#include "../platform/plat.h"
#include <stdatomic.h>

#define TILE RENDER_TILE

void render_opts_default(struct render_opts *o, int width, int height)
{
	*o = (struct render_opts){ 0 };
	o->method = ITG_WHITTED;
	o->spp = 1;
	o->threads = 1;
	o->x1 = width;
	o->y1 = height;
	o->adaptive_min = 16;
}

uint32_t render_camera_dims(const struct scene *s)
{
	uint32_t d = 2;
	if (s->cam.aperture > 0.0f)
		d += 2;
	if (s->cam.shutter > 0.0f)
		d += 1;
	return d;
}

struct job {
	const struct itg_ctx *ctx;
	unsigned char *ws;       /* the threads' workspaces, ws_stride bytes apart */
	size_t ws_stride;
	const struct render_opts *o;
	struct film *f;
	int tiles_x, ntiles;
	int s0, s1;              /* this pass's sample range [s0, s1) */
	itg_batch_fn li;         /* the camera-ray integrator's batch entry (NULL: light tracing) */
	atomic_int next;         /* next tile to take */
	atomic_int stop;
	atomic_int tiles_done;
	atomic_flag cb_lock;
	atomic_ullong samples;
	atomic_ullong rays;
	atomic_ullong shadow, occluded;   /* the path tracers' NEE shadow rays, and those blocked */
	atomic_ullong dropped;   /* samples (splats) that were NaN or infinite */
	atomic_uint dims;        /* the most sample dimensions one sample drew (--stats) */
	double start, budget;    /* plat_now() at the start; the time budget (0: none) */
};

static int pixel_done(const struct render_opts *o, const struct film *f, size_t i)
{
	if (o->adaptive <= 0.0f || f->count[i] < (uint32_t)o->adaptive_min)
		return 0;
	float mean = v3_lum(v3_make(f->sum[3 * i], f->sum[3 * i + 1], f->sum[3 * i + 2])) / (float)f->count[i];
	return film_stderr(f, i) <= o->adaptive * fmaxf(mean, 1e-3f);
}

/* The camera ray of sample (pixel, index); leaves c->dim at the
 * integrator's first dimension. */
static struct ray camera_ray(struct itg_ctx *c, int filter, int x, int y, int lens, int motion)
{
	float dx, dy, u[5] = { 0.0f, 0.0f, 0.5f, 0.5f, 0.0f };   /* pixel area, lens, time */
	c->dim = 0;
	itg_next_n(c, lens ? 4 : 2, u);
	if (motion)
		u[4] = itg_next(c);
	filter_offset(filter, u[0], u[1], &dx, &dy);
	float px = (float)x + 0.5f + dx, py = (float)y + 0.5f + dy;
	return cam_ray(c->cam, px, py, u[2], u[3], u[4]);
}

/* A tile's samples in batches: the camera rays of up to ITG_BATCH (pixel,
 * sample) pairs, taken in (row, pixel, sample) order, go to the
 * accelerator as one stream (coherent, so it traces them as packets); the
 * rays and their hits then go to the method's batch entry, which shades
 * them (the path tracers trace their bounce and shadow rays as streams
 * too), and the radiance is added to the film in the same order. Light
 * tracing numbers its particles in the same batch of contexts. The batch
 * is part of the thread's workspace (struct render_ws), off the stack. */
struct tile_batch {
	struct ray ray[ITG_BATCH];
	struct hit hit[ITG_BATCH];
	struct itg_ctx ctx[ITG_BATCH];
	v3 L[ITG_BATCH];
	int x[ITG_BATCH], y[ITG_BATCH];
};

/* j->dims = max(j->dims, d): what the render itself drew, for --stats and
 * glint --explain's test (tests/cli_explain.sh) */
static void dims_max(struct job *j, uint32_t d)
{
	unsigned seen = atomic_load(&j->dims);
	while (d > seen && !atomic_compare_exchange_weak(&j->dims, &seen, d))
		;
}

static void shade_batch(struct job *j, struct tile_batch *tb, int k, uint64_t *rays, uint64_t *dropped,
			uint64_t shadow[2])
{
	uint32_t dims = 0;
	accel_intersect_stream(j->ctx->accel, tb->ctx[0].aws, tb->ray, tb->hit, k);
	j->li(tb->ctx, tb->ray, tb->hit, k, tb->L);
	for (int b = 0; b < k; b++) {
		v3 L = tb->L[b];
		/* a NaN or infinite sample would poison the pixel for good */
		if (!(isfinite(L.x) && isfinite(L.y) && isfinite(L.z))) {
			L = v3_splat(0.0f);
			(*dropped)++;
		}
		film_add(j->f, tb->x[b], tb->y[b], L);
		*rays += tb->ctx[b].rays;
		dims = tb->ctx[b].dim > dims ? tb->ctx[b].dim : dims;
		shadow[0] += tb->ctx[b].shadow;
		shadow[1] += tb->ctx[b].occluded;
	}
	dims_max(j, dims);
}

#define WS_ALIGN 64
static size_t ws_round(size_t n) { return (n + WS_ALIGN - 1) & ~(size_t)(WS_ALIGN - 1); }

size_t render_ws_bytes(int method)
{
	return ws_round(sizeof(struct render_ws)) + ws_round(sizeof(struct tile_batch)) +
	       ws_round(itg_ws_bytes(method)) + ws_round(accel_ws_bytes());
}

struct render_ws *render_ws_init(void *mem, int method)
{
	unsigned char *p = mem;
	struct render_ws *ws = mem;
	p += ws_round(sizeof *ws);
	ws->tb = (struct tile_batch *)(void *)p;
	p += ws_round(sizeof(struct tile_batch));
	ws->iws = itg_ws_bytes(method) ? p : NULL;
	p += ws_round(itg_ws_bytes(method));
	ws->aws = accel_ws_init(p);
	return ws;
}

size_t render_ws_plan(int threads, int method)
{
	return (size_t)(threads > 1 ? threads : 1) * render_ws_bytes(method);
}

static uint64_t render_tile(struct job *j, struct render_ws *ws, int x0, int y0, int x1, int y1, uint64_t *rays,
			    uint64_t *dropped, uint64_t shadow[2])
{
	struct itg_ctx t = *j->ctx;   /* the template, with this thread's workspace */
	const struct itg_ctx *tc = &t;
	struct tile_batch *tb = ws->tb;
	struct film *f = j->f;
	t.iws = ws->iws;
	t.aws = ws->aws;
	int lens = tc->scene->cam.aperture > 0.0f, motion = tc->scene->cam.shutter > 0.0f;
	uint32_t cam_dims = render_camera_dims(tc->scene);
	uint64_t n = 0;
	int k = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++) {
			uint32_t pixel = (uint32_t)((size_t)y * (size_t)f->width + (size_t)x);
			if (pixel_done(j->o, f, pixel))
				continue;
			for (int s = j->s0; s < j->s1; s++) {
				struct itg_ctx *c = &tb->ctx[k];
				*c = *tc;
				c->pixel = pixel;
				c->index = (uint32_t)s;
				tb->ray[k] = camera_ray(c, j->o->filter, x, y, lens, motion);
				c->dim = cam_dims;   /* the ray is tb->ray[k]; the integrator's dimensions follow */
				tb->x[k] = x;
				tb->y[k] = y;
				if (++k == ITG_BATCH) {
					shade_batch(j, tb, k, rays, dropped, shadow);
					n += (uint64_t)k;
					k = 0;
				}
			}
		}
	if (k) {
		shade_batch(j, tb, k, rays, dropped, shadow);
		n += (uint64_t)k;
	}
	return n;
}

/* Light tracing: the tile's pixels number the particles, so the particle set
 * (and the splat sum, which is integer) is the same for any schedule. */
static void light_batch(struct job *j, struct tile_batch *tb, int k, uint64_t *rays, uint64_t *dropped)
{
	uint32_t dims = 0;
	itg_particle_batch(tb->ctx, k, j->f);
	for (int b = 0; b < k; b++) {
		*rays += tb->ctx[b].rays;
		*dropped += tb->ctx[b].dropped;
		dims = tb->ctx[b].dim > dims ? tb->ctx[b].dim : dims;
	}
	dims_max(j, dims);
}

static uint64_t light_tile(struct job *j, struct render_ws *ws, int x0, int y0, int x1, int y1, uint64_t *rays,
			   uint64_t *dropped)
{
	struct tile_batch *tb = ws->tb;
	uint64_t n = 0;
	int k = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++) {
			uint32_t pixel = (uint32_t)((size_t)y * (size_t)j->f->width + (size_t)x);
			for (int s = j->s0; s < j->s1; s++) {
				struct itg_ctx *c = &tb->ctx[k];
				*c = *j->ctx;
				c->iws = ws->iws;
				c->aws = ws->aws;
				c->rays = c->dropped = 0;
				c->pixel = pixel;
				c->index = (uint32_t)s;
				c->dim = 0;
				if (++k == ITG_BATCH) {
					light_batch(j, tb, k, rays, dropped);
					n += (uint64_t)k;
					k = 0;
				}
			}
		}
	if (k) {
		light_batch(j, tb, k, rays, dropped);
		n += (uint64_t)k;
	}
	return n;
}

static void worker(void *p, int index)
{
	struct job *j = p;
	const struct render_opts *o = j->o;
	struct render_ws *ws = (struct render_ws *)(void *)(j->ws + (size_t)index * j->ws_stride);
	for (;;) {
		if (atomic_load(&j->stop))
			return;
		int t = atomic_fetch_add(&j->next, 1);
		if (t >= j->ntiles)
			return;
		int x0 = o->x0 + (t % j->tiles_x) * TILE, y0 = o->y0 + (t / j->tiles_x) * TILE;
		int x1 = x0 + TILE < o->x1 ? x0 + TILE : o->x1;
		int y1 = y0 + TILE < o->y1 ? y0 + TILE : o->y1;
		uint64_t rays = 0, dropped = 0, shadow[2] = { 0, 0 };
		uint64_t n = o->method == ITG_LIGHT ? light_tile(j, ws, x0, y0, x1, y1, &rays, &dropped)
						    : render_tile(j, ws, x0, y0, x1, y1, &rays, &dropped, shadow);
		atomic_fetch_add(&j->samples, n);
		atomic_fetch_add(&j->shadow, shadow[0]);
		atomic_fetch_add(&j->occluded, shadow[1]);
		atomic_fetch_add(&j->dropped, dropped);
		uint64_t all_rays = atomic_fetch_add(&j->rays, rays) + rays;
		int tiles = atomic_fetch_add(&j->tiles_done, 1) + 1;
		if (o->tile_done) {
			double frac = ((double)j->s0 + (double)(j->s1 - j->s0) * tiles / j->ntiles) / o->spp;
			if (j->budget > 0.0)   /* the clock may end it first */
				frac = fmin(1.0, fmax(frac, (plat_now() - j->start) / j->budget));
			while (atomic_flag_test_and_set(&j->cb_lock))
				;
			o->tile_done(o->cb_ctx, j->f, x0, y0, x1, y1, frac, all_rays);
			atomic_flag_clear(&j->cb_lock);
		}
		/* the time budget never cuts the first pass: that would leave no
		 * image at all (an interrupt may, and then nothing is written) */
		if ((o->should_stop && o->should_stop(o->cb_ctx)) ||
		    (o->time_budget > 0.0 && j->s0 > 0 && plat_now() > o->time_budget))
			atomic_store(&j->stop, 1);
	}
}

int render_run(const struct itg_ctx *ctx, const struct render_opts *o, struct film *f,
	       float *image, struct render_stats *st, struct rt_err *e)
{
	struct render_opts oo = *o;
	double start = plat_now();
	if (o->x0 < 0 || o->y0 < 0 || o->x1 > f->width || o->y1 > f->height || o->x0 >= o->x1 || o->y0 >= o->y1)
		return rt_fail(e, "render region %d,%d,%d,%d is outside the %dx%d image", o->x0, o->y0, o->x1,
			       o->y1, f->width, f->height);
	if (o->time_budget > 0.0)
		oo.time_budget = start + o->time_budget;   /* absolute deadline for the workers */
	*st = (struct render_stats){ 0 };
	struct job j;
	j.li = o->method >= 0 && o->method < ITG_COUNT ? itg_radiance_batch[o->method] : NULL;
	if (o->method == ITG_LIGHT ? !itg_particle_batch : !j.li)
		return rt_fail(e, "method '%s' is not built into this glint", itg_method_name(o->method));
	size_t need = render_ws_plan(o->threads, o->method);
	if (!o->ws || o->ws_bytes < need || ((uintptr_t)o->ws & (WS_ALIGN - 1)))
		return rt_fail_rt(e, "glint: internal: the render's workspaces take %zu bytes (64-byte aligned), "
				  "given %zu", need, o->ws ? o->ws_bytes : 0);
	j.ws = o->ws;
	j.ws_stride = render_ws_bytes(o->method);
	for (int t = 0; t < (o->threads > 1 ? o->threads : 1); t++)
		render_ws_init(j.ws + (size_t)t * j.ws_stride, o->method);
	j.ctx = ctx;
	j.o = &oo;
	j.start = start;
	j.budget = o->time_budget;
	j.f = f;
	j.tiles_x = (o->x1 - o->x0 + TILE - 1) / TILE;
	j.ntiles = j.tiles_x * ((o->y1 - o->y0 + TILE - 1) / TILE);
	atomic_init(&j.stop, 0);
	atomic_init(&j.next, 0);
	atomic_init(&j.tiles_done, 0);
	atomic_init(&j.samples, 0);
	atomic_init(&j.rays, 0);
	atomic_init(&j.shadow, 0);
	atomic_init(&j.occluded, 0);
	atomic_init(&j.dropped, 0);
	atomic_init(&j.dims, 0);
	atomic_flag_clear(&j.cb_lock);
	int done = 0, step = 1;
	while (done < o->spp) {
		j.s0 = done;
		j.s1 = done + step < o->spp ? done + step : o->spp;
		atomic_store(&j.next, 0);
		atomic_store(&j.tiles_done, 0);
		uint64_t before = atomic_load(&j.samples), before_dropped = atomic_load(&j.dropped);
		double t0 = plat_now();
		plat_threads_run(o->threads, worker, &j);
		double dt = plat_now() - t0;
		int stopped = atomic_load(&j.stop);
		int whole = atomic_load(&j.tiles_done) == j.ntiles;
		if (whole) {
			if (o->method == ITG_LIGHT)
				f->splat_paths += atomic_load(&j.samples) - before;
			done = j.s1;
			st->passes++;
			film_resolve(f, image);
			if (o->pass_done)
				o->pass_done(o->cb_ctx, image, done, plat_now() - start, atomic_load(&j.rays));
		}
		if (stopped) {
			st->stopped = (o->should_stop && o->should_stop(o->cb_ctx)) ? 1 : 2;
			if (!whole) {
				atomic_store(&j.samples, before);
				atomic_store(&j.dropped, before_dropped);
			}
			break;
		}
		/* passes double, but stay near a second so a stop loses little */
		double per_second = dt > 0.0 ? fmin(1e6, (double)(j.s1 - j.s0) / dt) : 1e6;
		double cap = per_second;
		if (o->time_budget > 0.0) {
			/* a pass that cannot finish inside the budget would be thrown away */
			cap = fmin(cap, (oo.time_budget - plat_now()) * per_second);
			if (cap < 1.0) {
				st->stopped = 2;
				break;
			}
		}
		step = 2.0 * step < cap ? 2 * step : (cap > 1.0 ? (int)cap : 1);
	}
	st->spp_done = done;
	st->seconds = plat_now() - start;
	st->samples = atomic_load(&j.samples);
	st->dropped = atomic_load(&j.dropped);
	st->rays = atomic_load(&j.rays);
	st->dims = atomic_load(&j.dims);
	st->shadow = atomic_load(&j.shadow);
	st->occluded = atomic_load(&j.occluded);
	return 0;
}
