/* mat.h - BSDFs: Lambert, perfect mirror, smooth dielectric, glossy.
 *
 * Conventions: directions point away from the surface; cosines are taken
 * against the shading normal; eval returns f(wo, wi) (without the cosine). */
#ifndef GLINT_MAT_H
#define GLINT_MAT_H

#include <stdint.h>
#include "vec.h"

/* ---- the material kinds ----
 *
 * Every kind lives here and in mat.c alone: the integrators ask the
 * functions below (mat_lobes, mat_sn_eval, mat_sn_sample, mat_sn_pdf,
 * mat_whitted_lobes...), never the kind, so a new kind is this enum, its
 * parameters, its cases here and in mat.c, and the scene (and MTL) parser
 * lines that make it. */

/* The sharpest glossy lobes float can evaluate (scene_parse.c): beyond them
 * the lobe's peak overflows (NaN or infinite samples from exponent 1e9 and
 * roughness 1e-5 on, in path, light and distribution ray tracing). */
#define MAT_EXPONENT_MAX 1e6f
#define MAT_ROUGHNESS_MIN 1e-3f

#define MAT_NAME_MAX 32

enum mat_kind {
	MAT_DIFFUSE,  /* Lambert, rho/pi */
	MAT_MIRROR,   /* perfect specular reflection tinted by ks */
	MAT_GLASS,    /* smooth dielectric, exact Fresnel, ior; ks tints transmission */
	MAT_GLOSSY    /* diffuse kd under a glossy lobe ks (exponent or roughness) */
};

struct material {
	char name[MAT_NAME_MAX];
	uint8_t kind;          /* enum mat_kind */
	uint8_t twosided;      /* emits from both faces (default: front face only) */
	v3 kd;                 /* diffuse albedo */
	v3 ks;                 /* specular reflectance / tint */
	v3 ke;                 /* emitted radiance, W/(sr m^2) */
	float exponent;        /* normalized Phong exponent (GLOSSY), 0 if unused */
	float roughness;       /* microfacet alpha (GLOSSY), 0 if unused */
	float ior;             /* index of refraction (GLASS) */
};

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

/* ---- BSDFs (mat.c) ----
 *
 *   struct bsdf_sample bs;
 *   if (mat_sample(m, wo, n, front, MAT_RADIANCE, u1, u2, u3, &bs))
 *           beta = v3_mul(beta, bs.weight);          // f |cos| / pdf
 *   v3 f = mat_eval(m, wo, wi, n);                   // non-delta lobes only
 *   float p = mat_pdf(m, wo, wi, n);                 // solid angle, same lobes
 *
 * n is the shading normal on wo's side (struct surf's ns); front says that
 * wo is on the primitive's outward side (it picks the dielectric's indices).
 * Lobes, by material kind:
 *   MAT_DIFFUSE  Lambert kd/pi, cosine-weighted sampling.
 *   MAT_MIRROR   perfect mirror tinted by ks (delta).
 *   MAT_GLASS    smooth dielectric (delta): reflect with the exact Fresnel
 *                probability F, refract with 1-F (TIR reflects everything);
 *                the refracted weight is ks, and in MAT_RADIANCE mode it is
 *                also scaled by (eta_o/eta_i)^2, eta_o the index on wo's side
 *                and eta_i on wi's: radiance is compressed entering a denser
 *                medium (Veach 1997, sec. 5.2). MAT_IMPORTANCE (particles from
 *                the lights) carries flux and is not scaled.
 *   MAT_GLOSSY   kd/pi plus a glossy lobe weighted by ks: normalized Phong
 *                ks (e+2)/(2 pi) cos^e(alpha) around the mirror direction
 *                when exponent > 0 (Lafortune & Willems 1994, sampled by
 *                cos^e about the mirror direction), else a Beckmann
 *                microfacet lobe of alpha = roughness, F = 1, Smith masking
 *                with Walter's rational G1 (Walter et al. 2007, sampled by
 *                D(m) cos(theta_m)); exponent = roughness = 0 is a mirror.
 *                The sampled lobe is picked in proportion to lum(kd) and
 *                lum(ks). Energy is conserved when kd + ks <= 1.
 * Delta lobes are never returned by eval/pdf; their samples carry
 * pdf = the discrete probability of picking them and `delta` = 1. The *_lobes
 * forms restrict everything to a mask of lobes (distribution ray tracing
 * samples lights for the diffuse part and the glossy lobe by reflection). */
enum mat_lobe {
	MAT_LOBE_DIFFUSE = 1,
	MAT_LOBE_GLOSSY = 2,
	MAT_LOBE_MIRROR = 4,      /* delta reflection */
	MAT_LOBE_REFRACT = 8,     /* delta transmission */
	MAT_LOBE_ALL = 15
};
#define MAT_LOBE_DELTA (MAT_LOBE_MIRROR | MAT_LOBE_REFRACT)

enum mat_mode { MAT_RADIANCE, MAT_IMPORTANCE };

struct bsdf_sample {
	v3 wi;          /* sampled direction (unit, away from the surface) */
	v3 f;           /* BSDF value summed over the allowed non-delta lobes (0 for delta) */
	v3 weight;      /* f |cos(wi, n)| / pdf: the throughput factor */
	float pdf;      /* solid angle pdf of all allowed non-delta lobes; delta: lobe probability */
	int lobe;       /* enum mat_lobe that was sampled */
	int delta;      /* 1 when the lobe is a delta lobe */
};

v3 mat_eval(const struct material *m, v3 wo, v3 wi, v3 n);
float mat_pdf(const struct material *m, v3 wo, v3 wi, v3 n);
int mat_sample(const struct material *m, v3 wo, v3 n, int front, int mode, float u1, float u2, float u3,
	       struct bsdf_sample *out);
v3 mat_eval_lobes(const struct material *m, int lobes, v3 wo, v3 wi, v3 n);
float mat_pdf_lobes(const struct material *m, int lobes, v3 wo, v3 wi, v3 n);
int mat_sample_lobes(const struct material *m, int lobes, v3 wo, v3 n, int front, int mode, float u1,
		     float u2, float u3, struct bsdf_sample *out);
/* Lobes material m has (enum mat_lobe mask). */
int mat_lobes(const struct material *m);

/* A material's lobes at one vertex, worked out once: the mask of lobes it
 * has among those asked for, the probabilities of sampling the diffuse and
 * the specular one, and whether the shading frame is flat. The mat_bsdf_*
 * forms are the mat_sn_* ones given this, bit for bit; a path vertex builds
 * it once for its NEE eval and pdf and its BSDF sample (each call built it
 * again: 8 mat_lobes and 3 lobe probabilities per vertex, 8 % of a Cornell
 * render's instructions). fr (NULL: flat, the frame unused) must outlive b. */
struct mat_bsdf {
	const struct material *m;
	const struct mat_frame *fr;
	int have;              /* mat_lobes(m) & lobes */
	int flat;              /* fr->ns == fr->ng */
	float pd, ps;          /* pick probabilities of the diffuse and the glossy/mirror lobe */
};
void mat_bsdf_init(struct mat_bsdf *b, const struct material *m, int lobes, const struct mat_frame *fr);

/* ---- Whitted's model of a material (itg_whitted.c) ----
 *
 * Whitted ray tracing knows a diffuse part lit by the point lights, a
 * perfect mirror and a smooth dielectric; every material is taken as these.
 * mat_whitted_lobes says which, as a mask of enum mat_lobe:
 *   MAT_LOBE_DIFFUSE                   kd/pi under the point lights;
 *   MAT_LOBE_MIRROR                    a mirror tinted by ks (traced when ks
 *                                      is not black);
 *   MAT_LOBE_MIRROR | MAT_LOBE_REFRACT a smooth dielectric of index ior,
 *                                      reflecting by the exact Fresnel F and
 *                                      refracting 1 - F tinted by ks.
 * A glossy material is its diffuse part plus a mirror weighted by ks, which
 * is what Whitted's specular term does: mat_whitted_whole is 0 for it (the
 * model approximates it), 1 for the materials it renders as they are. */
static inline int mat_whitted_lobes(const struct material *m)
{
	switch (m->kind) {
	case MAT_DIFFUSE:
		return MAT_LOBE_DIFFUSE;
	case MAT_MIRROR:
		return MAT_LOBE_MIRROR;
	case MAT_GLASS:
		return MAT_LOBE_MIRROR | MAT_LOBE_REFRACT;
	case MAT_GLOSSY:
		return MAT_LOBE_DIFFUSE | MAT_LOBE_MIRROR;
	}
	return 0;
}

static inline int mat_whitted_whole(const struct material *m)
{
	return m->kind != MAT_GLOSSY;
}

/* ---- shading normals (mat.c) ----
 *
 * A hit with an interpolated normal has two: ng, the triangle's, and ns, the
 * shading normal, both on wo's side of the surface (geom_surface flips ns to
 * ng's hemisphere). Following Veach 1997 (sec. 5.3) the BSDF with shading
 * normals is f_s(wo, wi) |wi.ng| = f(wo, wi) |wi.ns|: the lobes are shaped by
 * ns, the surface they bound is ng's. Light must not pass through that
 * surface: a reflection lobe lives on wo's side of ng, a transmission lobe on
 * the other. A lobe shaped by ns would put part of itself on the wrong side
 * of ng (for a normal leaning theta, (1 - cos theta) / 2 of a Lambertian
 * one); instead of dropping that part (which darkens smooth meshes: sponza's
 * mean fell 14 %) it is folded back: mirrored about the geometric plane,
 * w' = w - 2 (w.ng) ng. So the folded lobe of wi gathers f(wo, wi) |wi.ns| +
 * f(wo, wi') |wi'.ns| (each term where its direction is above ns), and a
 * Lambertian surface of albedo kd reflects exactly kd of uniform light
 * whatever its shading normal. The lobes that depend on wo (glossy, mirror,
 * glass) use ng instead of ns where wo is below ns (a normal that points
 * away from the viewer would otherwise give no light at all: black pixels);
 * the Lambertian lobe does not depend on wo and keeps ns.
 *
 * With ns == ng (flat shading) every function here is the plain one above,
 * bit for bit. */
struct mat_frame { v3 ns, ng; };

/* The Lambertian lobe's cosine with shading normals: |wi.ns| flat, else
 * the folded max(0, wi.ns) + max(0, wi'.ns) (0 for wi below ng). */
static inline float mat_sn_cos(v3 wi, const struct mat_frame *fr)
{
	v3 ns = fr->ns, ng = fr->ng;
	if (ns.x == ng.x && ns.y == ng.y && ns.z == ng.z)
		return v3_dot(wi, ns);
	float g = v3_dot(wi, ng);
	if (!(g > 0.0f))
		return 0.0f;
	v3 wf = v3_sub(wi, v3_scale(ng, 2.0f * g));
	return fmaxf(0.0f, v3_dot(wi, ns)) + fmaxf(0.0f, v3_dot(wf, ns));
}

/* f_s with shading normals, as the value f and the cosine c the caller
 * multiplies it by (f c = f_s(wo, wi) |wi.ng|): flat, mat_eval_lobes and
 * wi.ns; else f_s and wi.ng. 0 when wi is below ng. */
v3 mat_sn_eval(const struct material *m, int lobes, v3 wo, v3 wi, const struct mat_frame *fr, float *c);
/* The solid-angle pdf of mat_sn_sample in MAT_RADIANCE mode (MIS). */
float mat_sn_pdf(const struct material *m, int lobes, v3 wo, v3 wi, const struct mat_frame *fr);
/* A sample of the folded lobes: wi on the side of ng the lobe means. In
 * MAT_RADIANCE mode weight = f_s |wi.ng| / pdf. In MAT_IMPORTANCE mode (a
 * particle that arrived from wo) weight is the adjoint's, f_s(wi, wo)
 * |wi.ng| / pdf: f |wo.ns| |wi.ng| / (|wo.ng| pdf), Veach's correction for
 * shading normals, and its diffuse lobe is sampled about ng (f_s(wi, wo) is
 * not 0 where the folded lobe about ns has no density). */
int mat_sn_sample(const struct material *m, int lobes, v3 wo, const struct mat_frame *fr, int front, int mode,
		  float u1, float u2, float u3, struct bsdf_sample *out);
/* The same, for lobes and frame worked out by mat_bsdf_init (struct mat_bsdf). */
v3 mat_bsdf_sn_eval(const struct mat_bsdf *b, v3 wo, v3 wi, float *c);
float mat_bsdf_sn_pdf(const struct mat_bsdf *b, v3 wo, v3 wi);
int mat_bsdf_sn_sample(const struct mat_bsdf *b, v3 wo, int front, int mode, float u1, float u2, float u3,
		       struct bsdf_sample *out);

#endif
