/* itg.h - integrators: how radiance arriving along a camera ray is estimated.
 *
 * Every camera-ray integrator has the same shape:
 *
 *   v3 L = itg_whitted(&ctx, &ray);
 *
 * ctx carries the scene, the accelerator, the sampler and the coordinates of
 * this sample (pixel, index) and the next free sample dimension, which the
 * integrator advances as it draws numbers (ctx->dim++). Light tracing runs
 * the other way (particles from the lights splat onto the film) and has its
 * own entry point. The render loop (render.c) picks one by method. */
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

enum itg_light_select { LSEL_ALL, LSEL_UNIFORM, LSEL_POWER, LSEL_COUNT };

struct light_table;        /* light selection (light.h) */

struct itg_ctx {
	const struct scene *scene;
	const struct accel *accel;
	struct accel_ws *aws;      /* this thread's workspace for the batch queries (accel.h) */
	const struct smp *smp;
	const struct cam *cam;
	const struct light_table *lights;
	int light_select;          /* enum itg_light_select */
	int max_depth;
	uint32_t pixel, index;     /* this sample's coordinates */
	uint32_t dim;              /* next free sample dimension */
	uint64_t rays;             /* rays traced so far (itg_intersect/itg_occluded count them) */
	uint64_t dropped;          /* light tracing: splats dropped as NaN, infinite or too large */
	const struct hit *primary; /* the first itg_intersect's answer, already traced by the render
				    * loop as part of a stream, or NULL */
};

/* The integrators' ray queries: the accelerator's, counted for Mrays/s. */
static inline int itg_intersect(struct itg_ctx *c, const struct ray *r, struct hit *h)
{
	c->rays++;
	if (c->primary) {
		*h = *c->primary;
		c->primary = NULL;
		return h->prim != PRIM_NONE;
	}
	return accel_intersect(c->accel, r, h);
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

v3 itg_whitted(struct itg_ctx *c, const struct ray *r);
v3 itg_distrib(struct itg_ctx *c, const struct ray *r);
v3 itg_path(struct itg_ctx *c, const struct ray *r);
v3 itg_path_bsdf(struct itg_ctx *c, const struct ray *r);
v3 itg_path_nee(struct itg_ctx *c, const struct ray *r);
/* One light particle (index c->index of c->pixel = path number): splats its
 * contributions onto f (atomically; see film.h). */
void itg_light_particle(struct itg_ctx *c, struct film *f);

/* The camera-ray integrator of each method (NULL for ITG_LIGHT, which
 * traces particles instead), indexed by enum itg_method. */
typedef v3 (*itg_radiance_fn)(struct itg_ctx *c, const struct ray *r);
extern const itg_radiance_fn itg_radiance[ITG_COUNT];

/* The same for n <= ITG_BATCH samples at once, where a method has it (path
 * tracing): sample i has context c[i] (pixel, index, dim at the integrator's
 * first dimension), camera ray r[i] and its hit h[i] (already traced; or h
 * NULL); its radiance goes to L[i], the per-sample function's to the bit.
 * The batch traces its bounce and shadow rays as streams (accel.h). */
#ifndef ITG_BATCH
#define ITG_BATCH 1024   /* samples shaded together (a stream of rays to the accelerator) */
#endif
/* Hits per thread whose pending work Whitted and distribution ray tracing
 * keep on their explicit stacks (static, per thread: itg_thread_bytes).
 * Up to this many bounces they give the bits of the recursive form; deeper,
 * they follow one chain and no longer split (itg_whitted.c). 1024 is the
 * most --depth took before the two limits became one. */
#ifndef ITG_STACK
#define ITG_STACK 1024
#endif
size_t itg_whitted_thread_bytes(void);
size_t itg_distrib_thread_bytes(void);
size_t itg_path_thread_bytes(void);
typedef void (*itg_batch_fn)(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_path_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_path_bsdf_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
void itg_path_nee_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L);
extern const itg_batch_fn itg_radiance_batch[ITG_COUNT];
/* The batch state and stacks each thread keeps (static, thread-local). */
size_t itg_thread_bytes(void);
typedef void (*itg_particle_fn)(struct itg_ctx *c, struct film *f);
extern const itg_particle_fn itg_particle;   /* ITG_LIGHT's entry point */

/* --method auto: the least transport the scene calls for. Whitted's model
 * is whole for point lights, mirrors, glass and diffuse surfaces lit
 * directly (the environment is then a backdrop); area emitters or glossy
 * lobes call for path tracing. */
int itg_method_auto(const struct scene *s);
#define ITG_AUTO (-2)

int itg_method_from_name(const char *name);
const char *itg_method_name(int method);

#endif
