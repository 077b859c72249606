/* mat.h - BSDFs: Lambert, perfect mirror, smooth dielectric, glossy.
 *
 * Conventions: directions point away from the surface; cosines are taken
 * against the shading normal; eval returns f(wo, wi) (without the cosine). */
#ifndef GLINT_MAT_H
#define GLINT_MAT_H

#include "vec.h"
#include "scene.h"

/* Exact unpolarised Fresnel reflectance of a smooth dielectric interface
 * (the average of the s and p reflectances; Born & Wolf), not Schlick's
 * approximation. cos_i is the cosine of the incident angle (>= 0) on the side
 * of index n_i; n_t is the other side. Returns 1 under total internal
 * reflection. */
static inline float mat_fresnel_dielectric(float cos_i, float n_i, float n_t)
{
	float eta = n_i / n_t;
	float sin2_t = eta * eta * (1.0f - cos_i * cos_i);
	if (sin2_t >= 1.0f)
		return 1.0f;
	float cos_t = sqrtf(1.0f - sin2_t);
	float rs = (n_i * cos_i - n_t * cos_t) / (n_i * cos_i + n_t * cos_t);
	float rp = (n_t * cos_i - n_i * cos_t) / (n_t * cos_i + n_i * cos_t);
	return 0.5f * (rs * rs + rp * rp);
}

/* Mirror direction of w (pointing away) about n. */
static inline v3 mat_reflect(v3 w, v3 n)
{
	return v3_sub(v3_scale(n, 2.0f * v3_dot(w, n)), w);
}

/* Refraction of w (pointing away, on n's side) into the other medium with
 * relative index eta = n_i/n_t. Returns 0 on total internal reflection. */
static inline int mat_refract(v3 w, v3 n, float eta, v3 *out)
{
	float cos_i = v3_dot(w, n);
	float sin2_t = eta * eta * (1.0f - cos_i * cos_i);
	if (sin2_t >= 1.0f)
		return 0;
	float cos_t = sqrtf(1.0f - sin2_t);
	*out = v3_add(v3_scale(w, -eta), v3_scale(n, eta * cos_i - cos_t));
	return 1;
}

#endif
