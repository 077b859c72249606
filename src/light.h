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
 * Selection (enum itg_light_select): LSEL_ALL samples every light once
 * (pmf 1, the caller loops), LSEL_UNIFORM one light with pmf 1/n, LSEL_POWER
 * one light in proportion to power through Walker's alias table (Walker 1977,
 * built by Vose's 1991 method: O(n), one uniform number per pick).
 *
 * light_sample picks a point on the light as seen from x with a pdf in solid
 * angle at x: triangles and disks uniformly by area (pdf = d^2 / (A cos)),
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

#include "vec.h"
#include "scene.h"
#include "arena.h"
#include "err.h"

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
