/* mat.c - BSDF evaluation, sampling and pdfs (the manual is in mat.h).
 *
 * All lobes but the dielectric live in the hemisphere of n; eval and pdf are
 * zero when wo or wi leaves it. Nothing here allocates or branches on
 * anything but the material and the directions.
 *
 * The kinds (mat.h) meet this file in two places: mat_lobes, which says
 * which lobes a kind has (everything after it works on lobe masks), and the
 * dielectric's own sampler (sample_glass), which mat_sample_lobes and
 * mat_sn_sample take for MAT_GLASS. A new kind is a case in mat_lobes, a
 * sampler of its own if its lobes are not the ones here, and its case in
 * mat_whitted_lobes (mat.h). */
#include <stddef.h>
#include "mat.h"

static const float lum_eps = 1e-8f;

/* Larger of a and b for b not NaN (a NaN gives b, as fmaxf(a, b) does):
 * fmaxf is a call into libm on x86, 3 of them per path vertex. */
static inline float mat_max(float a, float b) { return a > b ? a : b; }

/* ---- the glossy lobes ---- */

/* Beckmann distribution of microfacet normals, alpha = roughness. */
static float beckmann_d(float alpha, float cos_m)
{
	if (cos_m <= 0.0f)
		return 0.0f;
	float c2 = cos_m * cos_m, tan2 = (1.0f - c2) / c2, a2 = alpha * alpha;
	return expf(-tan2 / a2) / (GL_PI * a2 * c2 * c2);
}

/* Smith masking for Beckmann, Walter et al. 2007 eq. 27 (rational fit). */
static float beckmann_g1(float alpha, v3 v, v3 m, v3 n)
{
	float vn = v3_dot(v, n);
	if (v3_dot(v, m) * vn <= 0.0f)
		return 0.0f;
	float c2 = vn * vn;
	if (c2 >= 1.0f)
		return 1.0f;
	float a = vn / (alpha * sqrtf(1.0f - c2));
	if (a >= 1.6f)
		return 1.0f;
	return (3.535f * a + 2.181f * a * a) / (1.0f + 2.276f * a + 2.577f * a * a);
}

static float micro_f(float alpha, v3 wo, v3 wi, v3 n)
{
	float co = v3_dot(wo, n), ci = v3_dot(wi, n);
	v3 h = v3_add(wo, wi);
	float hl = v3_len(h);
	if (hl == 0.0f)
		return 0.0f;
	h = v3_scale(h, 1.0f / hl);
	float d = beckmann_d(alpha, v3_dot(h, n));
	return d * beckmann_g1(alpha, wo, h, n) * beckmann_g1(alpha, wi, h, n) / (4.0f * co * ci);
}

static float micro_pdf(float alpha, v3 wo, v3 wi, v3 n)
{
	v3 h = v3_add(wo, wi);
	float hl = v3_len(h);
	if (hl == 0.0f)
		return 0.0f;
	h = v3_scale(h, 1.0f / hl);
	float cm = v3_dot(h, n), oh = v3_dot(wo, h);
	if (oh <= 0.0f)
		return 0.0f;
	return beckmann_d(alpha, cm) * cm / (4.0f * oh);
}

static float phong_cos(v3 wo, v3 wi, v3 n)
{
	/* wi . reflect(wo, n): symmetric in wo and wi */
	return 2.0f * v3_dot(wo, n) * v3_dot(wi, n) - v3_dot(wo, wi);
}

static float phong_f(float e, v3 wo, v3 wi, v3 n)
{
	float c = phong_cos(wo, wi, n);
	return c > 0.0f ? (e + 2.0f) * (0.5f * GL_INV_PI) * powf(c, e) : 0.0f;
}

static float phong_pdf(float e, v3 wo, v3 wi, v3 n)
{
	float c = phong_cos(wo, wi, n);
	return c > 0.0f ? (e + 1.0f) * (0.5f * GL_INV_PI) * powf(c, e) : 0.0f;
}

/* Direction about axis a with cos(theta) = c and azimuth phi. */
static v3 around(v3 a, float c, float phi)
{
	v3 t, b;
	v3_basis(a, &t, &b);
	float s = sqrtf(mat_max(1.0f - c * c, 0.0f));
	return v3_norm(v3_add(v3_scale(a, c), v3_add(v3_scale(t, s * cosf(phi)), v3_scale(b, s * sinf(phi)))));
}

/* ---- lobe bookkeeping ---- */

static int glossy_is_mirror(const struct material *m)
{
	return m->exponent <= 0.0f && m->roughness <= 0.0f;
}

int mat_lobes(const struct material *m)
{
	switch (m->kind) {
	case MAT_DIFFUSE:
		return v3_is_zero(m->kd) ? 0 : MAT_LOBE_DIFFUSE;
	case MAT_MIRROR:
		return v3_is_zero(m->ks) ? 0 : MAT_LOBE_MIRROR;
	case MAT_GLASS:
		return MAT_LOBE_MIRROR | MAT_LOBE_REFRACT;
	case MAT_GLOSSY:
		return (v3_is_zero(m->kd) ? 0 : MAT_LOBE_DIFFUSE) |
		       (v3_is_zero(m->ks) ? 0 : glossy_is_mirror(m) ? MAT_LOBE_MIRROR : MAT_LOBE_GLOSSY);
	}
	return 0;
}

/* Probabilities of picking the diffuse and the (glossy or mirror) specular
 * lobe among the lobes in `have`, for the non-glass kinds. */
static void pick_probs(const struct material *m, int have, float *pd, float *ps)
{
	float wd = (have & MAT_LOBE_DIFFUSE) ? mat_max(v3_lum(m->kd), lum_eps) : 0.0f;
	float ws = (have & (MAT_LOBE_GLOSSY | MAT_LOBE_MIRROR)) ? mat_max(v3_lum(m->ks), lum_eps) : 0.0f;
	float sum = wd + ws;
	*pd = sum > 0.0f ? wd / sum : 0.0f;
	*ps = sum > 0.0f ? ws / sum : 0.0f;
}

static int sn_flat(const struct mat_frame *fr);

void mat_bsdf_init(struct mat_bsdf *b, const struct material *m, int lobes, const struct mat_frame *fr)
{
	b->m = m;
	b->fr = fr;
	b->have = mat_lobes(m) & lobes;
	b->flat = fr ? sn_flat(fr) : 1;
	pick_probs(m, b->have, &b->pd, &b->ps);
}

/* The glossy lobe's value and density, out of line: eval_have and pdf_bsdf
 * stay small enough to inline into the samplers, where a Lambertian vertex
 * then passes no v3 through a call. */
static float glossy_f(const struct material *m, v3 wo, v3 wi, v3 n)
{
	return m->exponent > 0.0f ? phong_f(m->exponent, wo, wi, n) : micro_f(m->roughness, wo, wi, n);
}

static float glossy_pdf(const struct material *m, v3 wo, v3 wi, v3 n)
{
	return m->exponent > 0.0f ? phong_pdf(m->exponent, wo, wi, n) : micro_pdf(m->roughness, wo, wi, n);
}

static inline v3 eval_have(const struct material *m, int have, v3 wo, v3 wi, v3 n)
{
	v3 f = v3_splat(0.0f);
	if (!(have & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY)))
		return f;
	if (v3_dot(wo, n) <= 0.0f || v3_dot(wi, n) <= 0.0f)
		return f;
	if (have & MAT_LOBE_DIFFUSE)
		f = v3_scale(m->kd, GL_INV_PI);
	if (have & MAT_LOBE_GLOSSY)
		f = v3_madd(f, m->ks, glossy_f(m, wo, wi, n));
	return f;
}

v3 mat_eval_lobes(const struct material *m, int lobes, v3 wo, v3 wi, v3 n)
{
	return eval_have(m, mat_lobes(m) & lobes, wo, wi, n);
}

static inline float pdf_bsdf(const struct mat_bsdf *b, v3 wo, v3 wi, v3 n)
{
	const struct material *m = b->m;
	int have = b->have;
	if (!(have & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY)))
		return 0.0f;
	float ci = v3_dot(wi, n);
	if (v3_dot(wo, n) <= 0.0f || ci <= 0.0f)
		return 0.0f;
	float pd = b->pd, ps = b->ps, p = 0.0f;
	if (have & MAT_LOBE_DIFFUSE)
		p += pd * ci * GL_INV_PI;
	if (have & MAT_LOBE_GLOSSY)
		p += ps * glossy_pdf(m, wo, wi, n);
	return p;
}

float mat_pdf_lobes(const struct material *m, int lobes, v3 wo, v3 wi, v3 n)
{
	struct mat_bsdf b;
	mat_bsdf_init(&b, m, lobes, NULL);
	return pdf_bsdf(&b, wo, wi, n);
}

v3 mat_eval(const struct material *m, v3 wo, v3 wi, v3 n)
{
	return mat_eval_lobes(m, MAT_LOBE_ALL, wo, wi, n);
}

float mat_pdf(const struct material *m, v3 wo, v3 wi, v3 n)
{
	return mat_pdf_lobes(m, MAT_LOBE_ALL, wo, wi, n);
}

static int sample_glass(const struct material *m, int lobes, v3 wo, v3 n, int front, int mode, float u,
			struct bsdf_sample *out)
{
	float eta_o = front ? 1.0f : m->ior, eta_i = front ? m->ior : 1.0f;
	float cos_o = fminf(1.0f, mat_max(v3_dot(wo, n), 0.0f));
	float F = mat_fresnel_dielectric(cos_o, eta_o, eta_i);
	v3 wt = v3_splat(0.0f);
	int can_t = F < 1.0f && mat_refract(wo, n, eta_o / eta_i, &wt);
	if (!can_t)
		F = 1.0f;
	int allow_r = (lobes & MAT_LOBE_MIRROR) != 0, allow_t = (lobes & MAT_LOBE_REFRACT) != 0 && can_t;
	float pr = allow_r && allow_t ? F : allow_r ? 1.0f : 0.0f;
	if (!allow_r && !allow_t)
		return 0;
	out->f = v3_splat(0.0f);
	out->delta = 1;
	if (u < pr) {
		out->wi = mat_reflect(wo, n);
		out->pdf = pr;
		out->weight = v3_splat(F / pr);
		out->lobe = MAT_LOBE_MIRROR;
	} else {
		float pt = 1.0f - pr;
		float scale = (1.0f - F) / pt;
		if (mode == MAT_RADIANCE)
			scale *= (eta_o / eta_i) * (eta_o / eta_i);
		out->wi = v3_norm(wt);
		out->pdf = pt;
		out->weight = v3_scale(m->ks, scale);
		out->lobe = MAT_LOBE_REFRACT;
	}
	return 1;
}

/* mat_sample_lobes with the lobes worked out (b). */
static int sample_flat(const struct mat_bsdf *b, v3 wo, v3 n, int front, int mode, float u1, float u2, float u3,
		       struct bsdf_sample *out)
{
	const struct material *m = b->m;
	int have = b->have;
	if (m->kind == MAT_GLASS)
		return sample_glass(m, have, wo, n, front, mode, u1, out);
	float co = v3_dot(wo, n);
	if (!have || co <= 0.0f)
		return 0;
	float pd = b->pd, ps = b->ps;
	if (u1 >= pd && (have & MAT_LOBE_MIRROR)) {
		out->wi = mat_reflect(wo, n);
		out->f = v3_splat(0.0f);
		out->pdf = ps;
		out->weight = v3_scale(m->ks, 1.0f / ps);
		out->lobe = MAT_LOBE_MIRROR;
		out->delta = 1;
		return 1;
	}
	v3 wi;
	if (u1 < pd) {
		/* cosine-weighted hemisphere (Malley): a uniform disk point lifted up */
		wi = around(n, sqrtf(mat_max(1.0f - u2, 0.0f)), 2.0f * GL_PI * u3);
		out->lobe = MAT_LOBE_DIFFUSE;
	} else if (m->exponent > 0.0f) {
		float c = powf(u2, 1.0f / (m->exponent + 1.0f));
		wi = around(mat_reflect(wo, n), c, 2.0f * GL_PI * u3);
		out->lobe = MAT_LOBE_GLOSSY;
	} else {
		/* Beckmann: tan^2(theta_m) = -alpha^2 ln(1-u), uniform azimuth */
		float a = m->roughness;
		float tan2 = -a * a * logf(1.0f - u2);
		float cm = 1.0f / sqrtf(1.0f + tan2);
		v3 h = around(n, cm, 2.0f * GL_PI * u3);
		if (v3_dot(wo, h) <= 0.0f)
			return 0;
		wi = mat_reflect(wo, h);
		out->lobe = MAT_LOBE_GLOSSY;
	}
	float ci = v3_dot(wi, n);
	if (ci <= 0.0f)
		return 0;
	out->wi = wi;
	out->delta = 0;
	out->f = eval_have(m, have, wo, wi, n);
	out->pdf = pdf_bsdf(b, wo, wi, n);
	if (!(out->pdf > 0.0f))
		return 0;
	out->weight = v3_scale(out->f, ci / out->pdf);
	return 1;
}

int mat_sample_lobes(const struct material *m, int lobes, v3 wo, v3 n, int front, int mode, float u1,
		     float u2, float u3, struct bsdf_sample *out)
{
	struct mat_bsdf b;
	mat_bsdf_init(&b, m, lobes, NULL);
	return sample_flat(&b, wo, n, front, mode, u1, u2, u3, out);
}

int mat_sample(const struct material *m, v3 wo, v3 n, int front, int mode, float u1, float u2, float u3,
	       struct bsdf_sample *out)
{
	return mat_sample_lobes(m, MAT_LOBE_ALL, wo, n, front, mode, u1, u2, u3, out);
}

/* ---- shading normals (the manual is in mat.h) ---- */

static int sn_flat(const struct mat_frame *fr)
{
	return fr->ns.x == fr->ng.x && fr->ns.y == fr->ng.y && fr->ns.z == fr->ng.z;
}

/* w mirrored about the geometric plane: the fold of a lobe's wrong side. */
static v3 sn_fold(v3 w, v3 ng)
{
	return v3_sub(w, v3_scale(ng, 2.0f * v3_dot(w, ng)));
}

/* The normal of the lobes that depend on wo: ns, unless wo is below it. */
static v3 sn_lobe_normal(v3 wo, const struct mat_frame *fr)
{
	return v3_dot(wo, fr->ns) > 0.0f ? fr->ns : fr->ng;
}

/* f(wo, w) |w.n| of the non-delta lobes in `have` at one direction w, each
 * lobe 0 where w is below its normal (ns diffuse, nl glossy). */
static v3 sn_term(const struct material *m, int have, v3 wo, v3 w, v3 ns, v3 nl)
{
	v3 f = v3_splat(0.0f);
	float cd = v3_dot(w, ns), cg = v3_dot(w, nl);
	if ((have & MAT_LOBE_DIFFUSE) && cd > 0.0f)
		f = v3_scale(m->kd, GL_INV_PI * cd);
	if ((have & MAT_LOBE_GLOSSY) && cg > 0.0f && v3_dot(wo, nl) > 0.0f) {
		float g = m->exponent > 0.0f ? phong_f(m->exponent, wo, w, nl) : micro_f(m->roughness, wo, w, nl);
		f = v3_madd(f, m->ks, g * cg);
	}
	return f;
}

/* f_s(wo, wi) |wi.ng| of the folded lobes, for wi above ng. */
static v3 sn_fcos(const struct material *m, int have, v3 wo, v3 wi, const struct mat_frame *fr)
{
	v3 nl = sn_lobe_normal(wo, fr);
	return v3_add(sn_term(m, have, wo, wi, fr->ns, nl), sn_term(m, have, wo, sn_fold(wi, fr->ng), fr->ns, nl));
}

/* The density the lobe samplers give direction w before folding: the
 * diffuse one about n_d (ns, or ng for particles), the glossy one about nl. */
static float sn_pdf_term(const struct material *m, int have, float pd, float ps, v3 wo, v3 w, v3 nd, v3 nl)
{
	float p = 0.0f, cd = v3_dot(w, nd);
	if ((have & MAT_LOBE_DIFFUSE) && cd > 0.0f)
		p += pd * cd * GL_INV_PI;
	if ((have & MAT_LOBE_GLOSSY) && v3_dot(w, nl) > 0.0f)
		p += ps * (m->exponent > 0.0f ? phong_pdf(m->exponent, wo, w, nl) : micro_pdf(m->roughness, wo, w, nl));
	return p;
}

/* The density of a folded sample wi: its own and its mirror image's. */
static float sn_pdf_folded(const struct mat_bsdf *b, v3 wo, v3 wi, const struct mat_frame *fr, v3 nd)
{
	const struct material *m = b->m;
	int have = b->have & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY);
	if (!have)
		return 0.0f;
	float pd = b->pd, ps = b->ps;
	v3 nl = sn_lobe_normal(wo, fr);
	return sn_pdf_term(m, have, pd, ps, wo, wi, nd, nl) + sn_pdf_term(m, have, pd, ps, wo, sn_fold(wi, fr->ng), nd, nl);
}

v3 mat_bsdf_sn_eval(const struct mat_bsdf *b, v3 wo, v3 wi, float *c)
{
	const struct material *m = b->m;
	const struct mat_frame *fr = b->fr;
	if (b->flat) {
		*c = v3_dot(wi, fr->ns);
		return eval_have(m, b->have, wo, wi, fr->ns);
	}
	float cg = v3_dot(wi, fr->ng);
	*c = cg;
	int have = b->have & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY);
	if (!(cg > 0.0f) || !(v3_dot(wo, fr->ng) > 0.0f) || !have)
		return v3_splat(0.0f);
	return v3_scale(sn_fcos(m, have, wo, wi, fr), 1.0f / cg);
}

v3 mat_sn_eval(const struct material *m, int lobes, v3 wo, v3 wi, const struct mat_frame *fr, float *c)
{
	/* no lobe probabilities: eval needs the mask alone */
	struct mat_bsdf b = { m, fr, mat_lobes(m) & lobes, sn_flat(fr), 0.0f, 0.0f };
	return mat_bsdf_sn_eval(&b, wo, wi, c);
}

float mat_bsdf_sn_pdf(const struct mat_bsdf *b, v3 wo, v3 wi)
{
	const struct mat_frame *fr = b->fr;
	if (b->flat)
		return pdf_bsdf(b, wo, wi, fr->ns);
	if (!(v3_dot(wi, fr->ng) > 0.0f) || !(v3_dot(wo, fr->ng) > 0.0f))
		return 0.0f;
	return sn_pdf_folded(b, wo, wi, fr, fr->ns);
}

float mat_sn_pdf(const struct material *m, int lobes, v3 wo, v3 wi, const struct mat_frame *fr)
{
	struct mat_bsdf b;
	mat_bsdf_init(&b, m, lobes, fr);
	return mat_bsdf_sn_pdf(&b, wo, wi);
}

/* A delta sample w0 (about normal nl) put on the side of ng its lobe means
 * (up: wo's side), and for particles scaled by Veach's factor
 * |wo.nl| |w0.ng| / (|wo.ng| |w0.nl|). */
static int sn_delta_side(v3 wo, v3 nl, const struct mat_frame *fr, int up, int mode, struct bsdf_sample *out)
{
	v3 w0 = out->wi, ng = fr->ng;
	float g0 = v3_dot(w0, ng);
	if ((g0 > 0.0f) != up)
		out->wi = sn_fold(w0, ng);
	float gn = v3_dot(out->wi, ng);
	if (up ? !(gn > 0.0f) : !(gn < 0.0f))
		return 0;
	if (mode == MAT_IMPORTANCE) {
		float den = fabsf(v3_dot(wo, ng)) * fabsf(v3_dot(w0, nl));
		if (!(den > 0.0f))
			return 0;
		out->weight = v3_scale(out->weight, fabsf(v3_dot(wo, nl)) * fabsf(g0) / den);
	}
	return 1;
}

int mat_bsdf_sn_sample(const struct mat_bsdf *b, v3 wo, int front, int mode, float u1, float u2, float u3,
		       struct bsdf_sample *out)
{
	const struct material *m = b->m;
	const struct mat_frame *fr = b->fr;
	if (b->flat)
		return sample_flat(b, wo, fr->ns, front, mode, u1, u2, u3, out);
	v3 ng = fr->ng, ns = fr->ns, nl = sn_lobe_normal(wo, fr);
	float cwo = v3_dot(wo, ng);
	if (!(cwo > 0.0f))
		return 0;
	if (m->kind == MAT_GLASS) {
		if (!sample_glass(m, b->have, wo, nl, front, mode, u1, out))
			return 0;
		return sn_delta_side(wo, nl, fr, out->lobe == MAT_LOBE_MIRROR, mode, out);
	}
	int have = b->have;
	if (!have)
		return 0;
	float pd = b->pd, ps = b->ps;
	if (u1 >= pd && (have & MAT_LOBE_MIRROR)) {
		out->wi = mat_reflect(wo, nl);
		out->f = v3_splat(0.0f);
		out->pdf = ps;
		out->weight = v3_scale(m->ks, 1.0f / ps);
		out->lobe = MAT_LOBE_MIRROR;
		out->delta = 1;
		return sn_delta_side(wo, nl, fr, 1, mode, out);
	}
	int imp = mode == MAT_IMPORTANCE;
	/* particles: the diffuse lobe about ng, so that every direction the
	 * adjoint reaches has density */
	v3 nd = imp ? ng : ns;
	v3 wi;
	if (u1 < pd) {
		wi = around(nd, sqrtf(mat_max(1.0f - u2, 0.0f)), 2.0f * GL_PI * u3);
		out->lobe = MAT_LOBE_DIFFUSE;
	} else if (m->exponent > 0.0f) {
		float c = powf(u2, 1.0f / (m->exponent + 1.0f));
		wi = around(mat_reflect(wo, nl), c, 2.0f * GL_PI * u3);
		out->lobe = MAT_LOBE_GLOSSY;
	} else {
		float a = m->roughness;
		float tan2 = -a * a * logf(1.0f - u2);
		v3 h = around(nl, 1.0f / sqrtf(1.0f + tan2), 2.0f * GL_PI * u3);
		if (v3_dot(wo, h) <= 0.0f)
			return 0;
		wi = mat_reflect(wo, h);
		out->lobe = MAT_LOBE_GLOSSY;
	}
	if (out->lobe == MAT_LOBE_GLOSSY && v3_dot(wi, nl) <= 0.0f)
		return 0;
	if (v3_dot(wi, ng) <= 0.0f)
		wi = sn_fold(wi, ng);
	float gn = v3_dot(wi, ng);
	if (!(gn > 0.0f))
		return 0;
	float pdf = sn_pdf_folded(b, wo, wi, fr, nd);
	if (!(pdf > 0.0f))
		return 0;
	int cont = have & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY);
	out->wi = wi;
	out->delta = 0;
	out->pdf = pdf;
	if (imp) {
		/* f_s(wi, wo) |wi.ng| / pdf, f_s(wi, wo) = F(wi, wo) / |wo.ng| */
		v3 F = sn_fcos(m, cont, wi, wo, fr);
		out->f = v3_scale(F, 1.0f / cwo);
		out->weight = v3_scale(out->f, gn / pdf);
	} else {
		v3 F = sn_fcos(m, cont, wo, wi, fr);
		out->f = v3_scale(F, 1.0f / gn);
		out->weight = v3_scale(F, 1.0f / pdf);
	}
	return 1;
}

int mat_sn_sample(const struct material *m, int lobes, v3 wo, const struct mat_frame *fr, int front, int mode,
		  float u1, float u2, float u3, struct bsdf_sample *out)
{
	struct mat_bsdf b;
	mat_bsdf_init(&b, m, lobes, fr);
	return mat_bsdf_sn_sample(&b, wo, front, mode, u1, u2, u3, out);
}
