/* light.h - sampling the lights, and choosing one among many.
 *
 *   size_t need = light_table_bytes(nlights);          // memory plan
 *   light_table_build(&lt, &scene, &arena, &err);       // alias table, emitter lookup
 *   float pmf; uint32_t i = light_table_pick(&lt, LSEL_POWER, u, &pmf);
 *   struct light_sample ls;
 *   if (light_sample(&scene, &scene.lights[i], x, time, u1, u2, &ls)) ...
 *           // contribution f * ls.L * cos / (ls.pdf * pmf), shadow ray to ls.p
 *
 * Units: a point light has intensity I = Phi/(4 pi) (W/sr); area lights
 * (emissive triangles, spheres, disks) have radiance Le (W/(sr m^2)) on their
 * front face (outward for spheres, along n for disks, along
 * (p1-p0)x(p2-p0) for triangles), on both faces when the material is
 * twosided. Emitted power, which power selection is proportional to, is
 * computed here from the geometry: 4 pi I for a point, pi Le A per emitting
 * face for area lights (the luminance of it, per light).
 *
 * Selection (enum light_select): LSEL_ALL samples every light once
 * (pmf 1, the caller loops), LSEL_UNIFORM one light with pmf 1/n, LSEL_POWER
 * one light in proportion to power through Walker's alias table (Walker 1977,
 * built by Vose's 1991 method: O(n), one uniform number per pick).
 *
 * light_sample picks a point on the light as seen from x with a pdf in solid
 * angle at x: a triangle that subtends at least 0.05 sr uniformly in solid
 * angle (Arvo 1995 spherical triangles: pdf = 1 / Omega), smaller ones and
 * disks uniformly by area (pdf = d^2 / (A cos)),
 * spheres seen from outside uniformly in the cone they subtend (Shirley &
 * Wang 1996: pdf = 1 / (2 pi (1 - cos theta_max))), from inside by area.
 * Point lights are delta (pdf 1, L = I/d^2). light_pdf gives the same pdf for
 * a point found by a BSDF-sampled ray (for MIS).
 *
 * light_emit starts a particle (light tracing): a point by area (1/A) and a
 * cosine-weighted direction on an emitting face (a point light: uniform over
 * the sphere). */
#ifndef GLINT_LIGHT_H
#define GLINT_LIGHT_H

#include <stdint.h>
#include "vec.h"
#include "arena.h"
#include "err.h"

struct scene;

/* ---- the light kinds ----
 *
 * Every kind lives here and in light.c alone: the integrators ask the
 * functions below (light_sample, light_pdf, light_emit, light_le,
 * light_power, light_is_delta, light_delta), never the kind, so a new kind
 * is this enum, its fields, its cases in light.c and the scene directive
 * that makes it (scene.c). */
enum light_kind {
	LIGHT_POINT,           /* a point of intensity I (delta) */
	LIGHT_TRI,             /* an emissive triangle of the mesh */
	LIGHT_SHAPE            /* an emissive sphere or disk */
};

struct light {
	uint8_t kind;          /* enum light_kind */
	uint32_t index;        /* LIGHT_TRI: triangle; LIGHT_SHAPE: shape */
	v3 p;                  /* LIGHT_POINT: position */
	v3 intensity;          /* LIGHT_POINT: I = Phi/(4 pi), W/sr per channel */
	v3 radiance;           /* area lights: Le */
	float area;            /* area lights: m^2 (scene units^2) */
	float err;             /* LIGHT_TRI: geom_err of its triangle, made once (a sample's end offset) */
	v3 power;              /* emitted flux, W per channel (for power-proportional selection) */
};

/* 1 when all of l's light leaves one point (a point light): no ray can hit
 * it, so only light sampling finds it, and Whitted's model lights from
 * these alone. */
static inline int light_is_delta(const struct light *l)
{
	return l->kind == LIGHT_POINT;
}

/* A delta light as Whitted's model takes it: 1 with its point *p and the
 * intensity *I (W/sr) it sends towards x; 0 when l is not a delta light. */
static inline int light_delta(const struct light *l, v3 x, v3 *p, v3 *I)
{
	(void)x;   /* a point light sends the same intensity every way */
	if (l->kind != LIGHT_POINT)
		return 0;
	*p = l->p;
	*I = l->intensity;
	return 1;
}

/* ---- choosing a light (the selection strategies) ---- */

enum light_select {
	LSEL_ALL,              /* every light once, pmf 1 (the caller loops) */
	LSEL_UNIFORM,          /* one light, pmf 1/n */
	LSEL_POWER,            /* one light in proportion to its power (alias table) */
	LSEL_COUNT
};

/* The strategy of a --light-select name, or -1; and the name of one ("?"
 * for none). */
int light_select_from_name(const char *name);
const char *light_select_name(int mode);

/* 1 when mode visits every light at a vertex rather than picking one: the
 * caller takes a sample per light and draws no pick number. */
static inline int light_select_visits_all(int mode)
{
	return mode == LSEL_ALL;
}

struct light_table {
	uint32_t n;
	float *prob;           /* alias table: probability of keeping column i */
	uint32_t *alias;       /* alias table: the other light of column i */
	float *pmf;            /* power-proportional pmf of each light */
	uint32_t *prim;        /* emitting primitive ids (sorted), for light_table_find */
	uint32_t *prim_light;  /* light index of prim[k] */
	uint32_t nprim;
	float total_power;     /* sum of the lights' power luminance */
};

size_t light_table_bytes(uint32_t nlights);
int light_table_build(struct light_table *t, const struct scene *s, struct arena *a, struct rt_err *e);
/* One light for u in [0,1) under mode (LSEL_UNIFORM or LSEL_POWER; LSEL_ALL
 * behaves as LSEL_POWER here); *pmf its probability. n must be > 0. */
uint32_t light_table_pick(const struct light_table *t, int mode, float u, float *pmf);
/* Probability that mode picks light i (1 for LSEL_ALL). */
float light_table_pmf(const struct light_table *t, int mode, uint32_t i);

/* The lights one estimate visits under mode: [*k0, *k1), each with
 * probability *pmf: all of them (pmf 1), or the one mode picks with u. */
static inline void light_table_range(const struct light_table *t, int mode, float u, uint32_t *k0, uint32_t *k1,
				     float *pmf)
{
	*pmf = 1.0f;
	if (light_select_visits_all(mode)) {
		*k0 = 0;
		*k1 = t->n;
		return;
	}
	*k0 = light_table_pick(t, mode, u, pmf);
	*k1 = *k0 + 1;
}

/* The probability that picking one emitter under mode picks one more of
 * power `power` (luminance) offered beside the table's n lights, as light
 * tracing offers the environment: 1/(n + 1) for LSEL_UNIFORM, else its share
 * of the total power (LSEL_ALL picks one as LSEL_POWER does). */
static inline float light_table_extra_pmf(const struct light_table *t, int mode, double power)
{
	if (mode == LSEL_UNIFORM)
		return 1.0f / (float)(t->n + 1);
	return (float)(power / (power + (double)t->total_power));
}
/* Light index of primitive prim (triangle id or PRIM_SHAPE|shape), or
 * UINT32_MAX when it is not a light. */
uint32_t light_table_find(const struct light_table *t, uint32_t prim);

/* Power (W per channel) of light l, as used for selection. */
v3 light_power(const struct scene *s, const struct light *l);

struct light_sample {
	v3 wi;                 /* unit direction from x to the light point */
	float dist;            /* distance to it */
	v3 p, n;               /* the light point and its normal (facing x for two-sided faces) */
	float err;             /* p is on the light to within this (geom_err; 0 for a point light) */
	v3 L;                  /* radiance arriving at x (point light: I / d^2) */
	float pdf;             /* solid angle at x (point light: 1) */
	int delta;             /* point light */
};

/* 1 and out when the sampled point sends light towards x (it may still be
 * occluded; trace a shadow ray); 0 when it does not (back face, x inside a
 * one-sided light...). */
int light_sample(const struct scene *s, const struct light *l, v3 x, float time, float u1, float u2,
		 struct light_sample *out);
/* Solid angle pdf at x of light_sample choosing point y (normal ny) of l. */
float light_pdf(const struct scene *s, const struct light *l, v3 x, v3 y, v3 ny, float time);

struct light_emit {
	v3 p, n;               /* start point and the normal of the emitting face */
	float err;             /* p is on the light to within this (geom_err; 0 for a point light) */
	v3 d;                  /* direction */
	v3 Le;                 /* radiance along d (point light: intensity) */
	float pdf_pos;         /* area density of p (point light: 1) */
	float pdf_dir;         /* solid angle density of d */
	int delta;             /* point light */
};
int light_emit(const struct scene *s, const struct light *l, float time, float u1, float u2, float u3,
	       float u4, struct light_emit *out);
/* Radiance the light leaving point y with normal ny sends in direction w
 * (towards the viewer), 0 behind a one-sided face. Not for point lights. */
v3 light_le(const struct scene *s, const struct light *l, v3 ny, v3 w);

#endif
