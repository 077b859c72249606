/* spectrum.c - wavelengths (the manual is in spectrum.h). */
#include "spectrum.h"
#include <math.h>

#define SPEC_RANGE (SPEC_NM_MAX - SPEC_NM_MIN)

/* CODATA 2018 exact SI values */
#define SPEC_H 6.62607015e-34  /* Planck, J s */
#define SPEC_C 299792458.0     /* light, m / s */
#define SPEC_K 1.380649e-23    /* Boltzmann, J / K */

/* ---- wavelength sampling ---- */

/* sech^2 density: its cdf is tanh, so it inverts in closed form */
#define SPEC_VIS_A 0.0072f
#define SPEC_VIS_MU 538.0f

static float spec_vis_t(float nm) { return tanhf(SPEC_VIS_A * (nm - SPEC_VIS_MU)); }

float spec_pdf(float nm, enum spec_sampling how)
{
	if (!(nm >= SPEC_NM_MIN && nm <= SPEC_NM_MAX))
		return 0.0f;
	if (how == SPEC_UNIFORM)
		return 1.0f / SPEC_RANGE;
	float t = spec_vis_t(nm), t0 = spec_vis_t(SPEC_NM_MIN), t1 = spec_vis_t(SPEC_NM_MAX);
	return SPEC_VIS_A * (1.0f - t * t) / (t1 - t0); /* sech^2 = 1 - tanh^2 */
}

void spec_sample(float u, enum spec_sampling how, struct spec_wl *out)
{
	/* the compiler folds the tanh of the two ends */
	float t0 = spec_vis_t(SPEC_NM_MIN), t1 = spec_vis_t(SPEC_NM_MAX);
	for (int k = 0; k < SPEC_LANES; k++) {
		float uk = u + 0.25f * (float)k;
		if (uk >= 1.0f)
			uk -= 1.0f;
		if (how == SPEC_UNIFORM) {
			out->nm[k] = fminf(SPEC_NM_MIN + uk * SPEC_RANGE, SPEC_NM_MAX);
			out->pdf[k] = 1.0f / SPEC_RANGE;
		} else {
			/* the cdf is tanh: invert it, and the pdf follows from the
			 * same t without another transcendental */
			float t = t0 + uk * (t1 - t0);
			float nm = SPEC_VIS_MU + atanhf(t) / SPEC_VIS_A;
			out->nm[k] = fminf(fmaxf(nm, SPEC_NM_MIN), SPEC_NM_MAX);
			out->pdf[k] = SPEC_VIS_A * (1.0f - t * t) / (t1 - t0);
		}
	}
}

void spec_keep_hero(struct spec_wl *wl)
{
	wl->pdf[0] *= 1.0f / SPEC_LANES;
	for (int k = 1; k < SPEC_LANES; k++)
		wl->pdf[k] = 0.0f;
}

/* ---- the observer (Wyman, Sloan, Shirley 2013, multi-lobe) ---- */

/* Gaussian lobe with a different width each side of its peak */
static float spec_lobe(float nm, float mu, float s_lo, float s_hi)
{
	float t = (nm - mu) / (nm < mu ? s_lo : s_hi);
	return expf(-0.5f * t * t);
}

v3 spec_cie_xyz(float nm)
{
	float x = 1.056f * spec_lobe(nm, 599.8f, 37.9f, 31.0f) + 0.362f * spec_lobe(nm, 442.0f, 16.0f, 26.7f) -
	          0.065f * spec_lobe(nm, 501.1f, 20.4f, 26.2f);
	float y = 0.821f * spec_lobe(nm, 568.8f, 46.9f, 40.5f) + 0.286f * spec_lobe(nm, 530.9f, 16.3f, 31.1f);
	float z = 1.217f * spec_lobe(nm, 437.0f, 11.8f, 36.0f) + 0.681f * spec_lobe(nm, 459.0f, 26.0f, 13.8f);
	return v3_make(x, y, z);
}

static const float spec_srgb_m[3][3] = {
	{ 3.2404542f, -1.5371385f, -0.4985314f },
	{ -0.9692660f, 1.8760108f, 0.0415560f },
	{ 0.0556434f, -0.2040259f, 1.0572252f },
};

static v3 spec_mat3_mul(const float m[3][3], v3 v)
{
	return v3_make(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
	               m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z);
}

v3 spec_xyz_to_srgb(v3 xyz) { return spec_mat3_mul(spec_srgb_m, xyz); }

/* ---- emitters and photons ---- */

double spec_planck(double nm, double kelvin)
{
	double l = nm * 1e-9;
	double l5 = l * l * l * l * l;
	/* per metre of wavelength, then per nm */
	return 2.0 * SPEC_H * SPEC_C * SPEC_C / (l5 * expm1(SPEC_H * SPEC_C / (l * SPEC_K * kelvin))) * 1e-9;
}

/* Simpson's rule over the range in 1 nm steps (470 intervals): Planck's
 * curve is smooth there, the rule's error is below 1e-9 relative */
static double spec_planck_integral(double kelvin, int photons)
{
	double s = 0.0;
	for (int i = 0; i <= 470; i++) {
		double nm = SPEC_NM_MIN + i, w = (i == 0 || i == 470) ? 1.0 : (i & 1) ? 4.0 : 2.0;
		double f = spec_planck(nm, kelvin);
		s += w * (photons ? f / spec_photon_energy(nm) : f);
	}
	return s / 3.0;
}

double spec_planck_norm(double kelvin) { return 1.0 / spec_planck_integral(kelvin, 0); }

float spec_line(float nm, float center_nm, float fwhm_nm)
{
	/* sigma = fwhm / (2 sqrt(2 ln 2)) */
	float sigma = fwhm_nm * 0.42466090f;
	float t = (nm - center_nm) / sigma;
	return expf(-0.5f * t * t) * (0.39894228f / sigma);
}

double spec_photon_energy(double nm) { return SPEC_H * SPEC_C / (nm * 1e-9); }

double spec_photon_rate(double watts, double nm) { return watts / spec_photon_energy(nm); }

double spec_photon_rate_planck(double watts, double kelvin)
{
	return watts * spec_planck_integral(kelvin, 1) * spec_planck_norm(kelvin);
}

double spec_photon_rate_coef(double watts, v3 coef)
{
	/* Simpson, 1 nm: the power-weighted mean of lambda / (h c) */
	double e = 0.0, q = 0.0;
	for (int i = 0; i <= 470; i++) {
		double nm = SPEC_NM_MIN + i, w = (i == 0 || i == 470) ? 1.0 : (i & 1) ? 4.0 : 2.0;
		double f = w * spec_coef_eval(coef, (float)nm);
		e += f;
		q += f / spec_photon_energy(nm);
	}
	return e > 0.0 ? watts * q / e : 0.0;
}

/* ---- RGB <-> spectrum ---- */

/* The sigmoid spectra: blue falls at SPEC_SIG_B, red rises at SPEC_SIG_R,
 * green is what is left, so the three sum to 1. The edges and widths come
 * from a grid search (edges 480-505 / 575-605 nm in 1 nm steps, widths 2-20
 * nm) for the widest (smoothest) edges whose solved bases stay inside
 * [0,1]: with these the bases span [0.0015, 0.988] over 360-830 nm
 * (test_spectrum checks [0,1]), so every albedo in [0,1]^3 is a
 * reflectance in [0,1]. A red edge wider than 5 nm makes the red basis
 * dip below 0 (-0.0005 at 5 nm, -0.017 at 10 nm). */
#ifndef SPEC_SIG_B
#define SPEC_SIG_B 491.0f
#define SPEC_SIG_WB 15.0f
#define SPEC_SIG_R 588.0f
#define SPEC_SIG_WR 4.0f
#endif

static float spec_sigmoid(float x) { return 0.5f + 0.5f * x / sqrtf(1.0f + x * x); }

v3 spec_sigmoids(float nm)
{
	float b = 1.0f - spec_sigmoid((nm - SPEC_SIG_B) / SPEC_SIG_WB);
	float r = spec_sigmoid((nm - SPEC_SIG_R) / SPEC_SIG_WR);
	return v3_make(r, 1.0f - b - r, b);
}

v3 spec_film_weight(const struct spec_rgb *sr, float nm) { return spec_mat3_mul(sr->film, spec_cie_xyz(nm)); }

v3 spec_to_rgb(const struct spec_rgb *sr, const struct spec_wl *wl, const float L[SPEC_LANES])
{
	v3 rgb = v3_splat(0.0f);
	for (int k = 0; k < SPEC_LANES; k++)
		if (wl->pdf[k] > 0.0f && L[k] != 0.0f)
			rgb = v3_madd(rgb, spec_film_weight(sr, wl->nm[k]), L[k] / wl->pdf[k]);
	return v3_scale(rgb, 1.0f / SPEC_LANES);
}

v3 spec_rgb_coef(const struct spec_rgb *sr, v3 rgb) { return spec_mat3_mul(sr->to_coef, rgb); }

float spec_coef_eval(v3 coef, float nm)
{
	v3 s = spec_sigmoids(nm);
	return coef.x * s.x + coef.y * s.y + coef.z * s.z;
}

static int spec_inv3(double m[3][3], double inv[3][3])
{
	double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
	double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
	double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
	double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
	if (det == 0.0)
		return -1;
	double d = 1.0 / det;
	inv[0][0] = c00 * d;
	inv[1][0] = c01 * d;
	inv[2][0] = c02 * d;
	inv[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * d;
	inv[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * d;
	inv[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * d;
	inv[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * d;
	inv[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * d;
	inv[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * d;
	return 0;
}

/* Integrals over the range by Simpson's rule in 0.5 nm steps, in double,
 * of the float functions the renderer evaluates. */
void spec_rgb_init(struct spec_rgb *sr)
{
	double white[3] = { 0, 0, 0 }, p[3][3] = { { 0 } };
	const int n = 940;
	for (int i = 0; i <= n; i++) {
		float nm = SPEC_NM_MIN + 0.5f * (float)i;
		double w = (i == 0 || i == n) ? 1.0 : (i & 1) ? 4.0 : 2.0;
		v3 rgb = spec_xyz_to_srgb(spec_cie_xyz(nm)), s = spec_sigmoids(nm);
		double c[3] = { rgb.x, rgb.y, rgb.z }, sj[3] = { s.x, s.y, s.z };
		for (int a = 0; a < 3; a++) {
			white[a] += w * c[a];
			for (int j = 0; j < 3; j++)
				p[a][j] += w * c[a] * sj[j];
		}
	}
	/* balance: flat 1 -> (1,1,1); the same scale applies to p's rows */
	for (int a = 0; a < 3; a++) {
		for (int k = 0; k < 3; k++)
			sr->film[a][k] = (float)(spec_srgb_m[a][k] / (white[a] * (0.5 / 3.0)));
		for (int j = 0; j < 3; j++)
			p[a][j] /= white[a];
	}
	double inv[3][3];
	if (spec_inv3(p, inv) != 0) /* the sigmoids are independent: never */
		inv[0][0] = inv[1][1] = inv[2][2] = 1.0, inv[0][1] = inv[0][2] = inv[1][0] = inv[1][2] = inv[2][0] =
		                                      inv[2][1] = 0.0;
	for (int j = 0; j < 3; j++)
		for (int a = 0; a < 3; a++)
			sr->to_coef[j][a] = (float)inv[j][a];
}

/* ---- dispersion ---- */

void spec_cauchy_from_abbe(float n_d, float abbe, float *a, float *b)
{
	double ld = SPEC_NM_D * 1e-3, lf = SPEC_NM_F * 1e-3, lc = SPEC_NM_C * 1e-3;
	double bb = (n_d - 1.0) / (abbe * (1.0 / (lf * lf) - 1.0 / (lc * lc)));
	*b = (float)bb;
	*a = (float)(n_d - bb / (ld * ld));
}

float spec_cauchy(float a, float b, float nm)
{
	float l = nm * 1e-3f;
	return a + b / (l * l);
}

float spec_sellmeier(const float B[3], const float C[3], float nm)
{
	float l2 = nm * 1e-3f;
	l2 *= l2;
	float n2 = 1.0f;
	for (int i = 0; i < 3; i++)
		n2 += B[i] * l2 / (l2 - C[i]);
	return sqrtf(n2);
}
