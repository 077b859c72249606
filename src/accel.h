/* accel.h - ray queries against the scene: closest hit and any hit.
 *
 *   size_t need = accel_bytes(&counts) + accel_scratch_bytes(&counts);  // memory plan
 *   accel_build(&acc, &scene, &arena, &err);   // BVH; scratch is released before it returns
 *   if (accel_intersect(&acc, &ray, &hit)) ... // nearest hit with tmin <= t <= tmax
 *   if (accel_occluded(&acc, &ray)) ...        // any hit with tmin <= t <= tmax
 *
 * The stream entry points take a batch of rays, may trace them in any order
 * (packets for coherent rays, single rays otherwise) and return results in
 * input order. Integrators call these; geom_brute_* is the reference. */
#ifndef GLINT_ACCEL_H
#define GLINT_ACCEL_H

#include "scene.h"
#include "geom.h"

struct bvh_node2;

struct accel {
	const struct scene *scene;
	struct bvh_node2 *nodes;   /* binary BVH (the build layout) */
	uint32_t nnodes;
	uint32_t *prim_index;      /* leaf order -> triangle id */
};

size_t accel_bytes(const struct scene_counts *c);
size_t accel_scratch_bytes(const struct scene_counts *c);
int accel_build(struct accel *acc, const struct scene *s, struct arena *a, struct rt_err *e);

int accel_intersect(const struct accel *acc, const struct ray *r, struct hit *h);
int accel_occluded(const struct accel *acc, const struct ray *r);

void accel_intersect_stream(const struct accel *acc, const struct ray *rays, struct hit *hits, int n);
void accel_occluded_stream(const struct accel *acc, const struct ray *rays, uint8_t *occluded, int n);

#endif
