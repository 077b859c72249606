/* itg.h - integrators: how radiance arriving along a camera ray is estimated.
 *
 * The route of a ray runs one way: the render loop (render.c) makes a batch
 * of camera rays, traces them as one stream and hands rays and hits to the
 * method's batch entry, which shades them and traces what follows (bounce
 * and shadow rays) itself:
 *
 *   itg_radiance_batch[method](ctx, rays, hits, n, L);   // L[i] for sample i
 *
 * ctx[i] carries the scene, the accelerator, the sampler, the coordinates of
 * sample i (pixel, index), the next free sample dimension, which the
 * integrator advances as it draws numbers (ctx->dim++), and the thread's
 * workspace (iws). Light tracing runs the other way (particles from the lights
 * splat onto the film) and has its own batch entry, itg_particle_batch. The
 * one-sample forms (itg_whitted(&ctx, &ray), ...) trace their camera ray
 * themselves: the tests' and references' way in. */
#ifndef GLINT_ITG_H
#define GLINT_ITG_H

#include "vec.h"
#include "scene.h"
#include "accel.h"
#include "smp.h"
#include "cam.h"
#include "film.h"

enum itg_method {
	ITG_WHITTED,       /* point lights, hard shadows, mirrors, refraction (Whitted 1980) */
	ITG_DISTRIB,       /* distribution ray tracing (Cook, Porter, Carpenter 1984) */
	ITG_PATH,          /* path tracing, NEE + BSDF sampling with MIS (Kajiya 1986; Veach 1997) */
	ITG_PATH_BSDF,     /* plain BSDF-sampling path tracer: the reference */
	ITG_LIGHT,         /* light (particle) tracing to the sensor */
	ITG_PATH_NEE,      /* path tracing with light sampling alone (no MIS): the other single strategy */
	ITG_COUNT
};

struct light_table;        /* light selection (light.h) */

struct itg_ctx {
	const struct scene *scene;
	const struct accel *accel;
	struct accel_ws *aws;      /* this thread's workspace for the batch queries (accel.h) */
	const struct smp *smp;
	const struct cam *cam;
	const struct light_table *lights;
	int light_select;          /* enum light_select (light.h) */
	int max_depth;
	uint32_t pixel, index;     /* this sample's coordinates */
	uint32_t dim;              /* next free sample dimension */
	uint64_t rays;             /* rays traced so far (itg_intersect/itg_occluded count them) */
	uint64_t shadow, occluded; /* the path tracers' NEE shadow rays, and how many were blocked */
	uint64_t dropped;          /* light tracing: splats dropped as NaN, infinite or too large */
	void *iws;                 /* the thread's integrator workspace: the method's explicit stack
				    * or wavefront, itg_ws_bytes(method) bytes, 64-byte aligned (the
				    * render loop's from the arena: render_ws); shared by the
				    * contexts of one thread, used by one sample or batch at a time */
};

/* The integrators' ray queries: the accelerator's, counted for Mrays/s. */
static inline int itg_intersect(struct itg_ctx *c, const struct ray *r, struct hit *h)
{
	c->rays++;
	return accel_intersect(c->accel, r, h);
}

/* The hit of r: `given` when the caller traced r already (a camera ray, in
 * the render batch's stream), else the accelerator's; counted either way. */
static inline int itg_hit(struct itg_ctx *c, const struct ray *r, const struct hit *given, struct hit *h)
{
	if (!given)
		return itg_intersect(c, r, h);
	c->rays++;
	*h = *given;
	return h->prim != PRIM_NONE;
}

static inline int itg_occluded(struct itg_ctx *c, const struct ray *r)
{
	c->rays++;
	return accel_occluded(c->accel, r);
}

static inline float itg_next(struct itg_ctx *c)
{
	return smp_get(c->smp, c->pixel, c->index, c->dim++);
}

/* The next n sample dimensions at once (smp_fill: pairs share work). */
static inline void itg_next_n(struct itg_ctx *c, uint32_t n, float *u)
{
	smp_fill(c->smp, c->pixel, c->index, c->dim, n, u);
	c->dim += n;
}

/* One sample's radiance along camera ray r, traced here: the tests' way in. */
v3 itg_whitted(struct itg_ctx *c, const struct ray *r);
v3 itg_distrib(struct itg_ctx *c, const struct ray *r);
v3 itg_path(struct itg_ctx *c, const struct ray *r);
v3 itg_path_bsdf(struct itg_ctx *c, const struct ray *r);
v3 itg_path_nee(struct itg_ctx *c, const struct ray *r);
/* One light particle (index c->index of c->pixel = path number): splats its
 * contributions onto f (atomically; see film.h). */
void itg_light_particle(struct itg_ctx *c, struct film *f);

/* The batch entries, the render loop's way in: n <= ITG_BATCH samples at
 * once; sample i has context c[i] (pixel, index, dim at the integrator's
 * first dimension), camera ray r[i] and its hit h[i] (already traced; or h
 * NULL to trace them here); its radiance goes to L[i], the same bits as
 * the one-sample form's. The path tracers trace their bounce and shadow
 * rays as streams (accel.h); Whitted and distribution ray tracing go on
 * sample by sample. */
#ifndef ITG_BATCH
#define ITG_BATCH 1024   /* samples shaded together (a stream of rays to the accelerator) */
#endif
/* Hits whose pending work Whitted and distribution ray tracing keep on
 * their explicit stacks (in the thread's workspace: itg_ws_bytes).
 * Up to this many bounces they give the bits of the recursive form; deeper,
 * they follow one chain and no longer split (itg_whitted.c). 1024 is the
 * most --depth took before the two limits became one. */
#ifndef ITG_STACK
#define ITG_STACK 1024
#endif
_Static_assert(ITG_STACK >= 1, "the camera ray's hit is on the stack");
typedef void (*itg_batch_fn)(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_whitted_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_distrib_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_path_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_path_bsdf_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_path_nee_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
/* Indexed by enum itg_method; NULL for ITG_LIGHT, which traces particles. */
extern const itg_batch_fn itg_radiance_batch[ITG_COUNT];
/* Bytes of the workspace (ctx->iws) the integrator of `method` needs per
 * thread: Whitted's and distribution ray tracing's explicit stacks, the
 * path tracers' wavefront, nothing for light tracing. A method outside
 * [0, ITG_COUNT) (ITG_AUTO: not decided yet) gets the largest of all. */
size_t itg_ws_bytes(int method);
/* Each integrator's part of it. */
size_t itg_whitted_ws_bytes(void);
size_t itg_distrib_ws_bytes(void);
size_t itg_path_ws_bytes(void);
/* Light tracing's batch entry: n particles, particle i numbered by c[i]
 * (pixel, index; dim 0), splatted onto f. */
typedef void (*itg_particle_batch_fn)(struct itg_ctx *c, int n, struct film *f);
void itg_light_batch(struct itg_ctx *c, int n, struct film *f);
extern const itg_particle_batch_fn itg_particle_batch;   /* ITG_LIGHT's entry point */

/* --method auto: the least transport the scene calls for. Whitted's model
 * is whole for point lights, mirrors, glass and diffuse surfaces lit
 * directly (the environment is then a backdrop); area emitters or glossy
 * lobes call for path tracing. */
int itg_method_auto(const struct scene *s);
#define ITG_AUTO (-2)

int itg_method_from_name(const char *name);
const char *itg_method_name(int method);

#endif
