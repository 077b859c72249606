/* spectrum.h - wavelengths: sampling, the CIE observer, emitters, RGB
 * upsampling, dispersion and photon counts (the ground spectral rendering will stand on).
 *
 *   struct spec_wl wl;
 *   spec_sample(u, SPEC_VISIBLE, &wl);             // hero + 3 rotated (Wilkie et al. 2014)
 *   struct spec_rgb sr; spec_rgb_init(&sr);         // once per scene, kept in the arena
 *   v3 c = spec_rgb_coef(&sr, albedo);              // once per material, at load
 *   float rho = spec_coef_eval(c, wl.nm[i]);        // reflectance at lambda
 *   v3 w = spec_film_weight(&sr, wl.nm[i]);         // film: rgb += L w / (4 pdf)
 *
 * Ranges and units. Wavelengths are in nm over [SPEC_NM_MIN, SPEC_NM_MAX]
 * (360-830 nm, the range of the CIE 1931 tables); light outside it is not
 * carried, so an emitter's WATTS is its radiant power inside the range.
 * Spectral quantities are per nm. Nothing here allocates or keeps state:
 * spec_rgb_init fills a struct the caller owns.
 *
 * Units in the renderer. A path carries spectral radiance as the mean over
 * the range: L~(nm) = SPEC_NM_SPAN * L(nm), so that RGB (1,1,1) is the flat
 * L~ = 1 and means 1 W/(sr m^2) over 360-830 nm, as in the RGB renderer. A
 * blackbody or line emitter of power P has L~ = SPEC_NM_SPAN * P * its unit-
 * area shape (spec_planck * spec_planck_norm, or spec_line), so WATTS stays
 * the radiant power whatever the spectrum. The film weights below are per
 * nm of L: the film's estimate of L~ is spec_to_rgb(L~) / SPEC_NM_SPAN.
 *
 * The white of the RGB <-> spectrum conversions is illuminant E (a flat
 * spectrum): RGB emission (1,1,1) is the constant spectrum 1 and the film is
 * white-balanced so that it gives (1,1,1) back; the sRGB matrix itself is
 * the D65 one (IEC 61966-2-1), scaled per channel by that balance. */
#ifndef GLINT_SPECTRUM_H
#define GLINT_SPECTRUM_H

#include "vec.h"

#define SPEC_NM_MIN 360.0f
#define SPEC_NM_MAX 830.0f
#define SPEC_NM_SPAN 470.0f /* SPEC_NM_MAX - SPEC_NM_MIN */
#define SPEC_LANES 4

/* Fraunhofer lines of the Abbe number V_d = (n_d - 1) / (n_F - n_C) */
#define SPEC_NM_D 587.56f /* helium d */
#define SPEC_NM_F 486.13f /* hydrogen F */
#define SPEC_NM_C 656.27f /* hydrogen C */

/* ---- wavelength sampling ----
 * One uniform number gives four wavelengths: the hero from u, the others
 * from u + k/4 (mod 1), each then warped by the chosen density, so each
 * lane's marginal pdf is that density (Wilkie, Nawaz, Droske, Weidlich,
 * Hanika 2014, "Hero Wavelength Spectral Sampling"). The estimator of
 * the integral of f is (1/4) sum_k f(nm[k]) / pdf[k]; with a single
 * density for all lanes this is also the balance-heuristic combination
 * of the four. */
enum spec_sampling {
	SPEC_UNIFORM, /* pdf 1/470 per nm */
	SPEC_VISIBLE, /* pdf ~ sech^2(0.0072 (nm - 538)): follows the eye's
	               * sensitivity (the density pbrt-v4 uses for its visible
	               * wavelengths), so fewer samples go to 360-400 and 700-830 nm */
};

struct spec_wl {
	float nm[SPEC_LANES];
	float pdf[SPEC_LANES]; /* per nm */
};

void spec_sample(float u, enum spec_sampling how, struct spec_wl *out);
float spec_pdf(float nm, enum spec_sampling how);
/* A dispersive interface (the index depends on lambda) sends each lane its
 * own way: the path keeps the hero alone. Its pdf becomes pdf/4 and the
 * others' 0, so spec_to_rgb's average over lanes stays unbiased
 * (L_0 / pdf_0, the single-wavelength estimator). */
void spec_keep_hero(struct spec_wl *wl);

/* ---- the CIE 1931 2-degree observer ----
 * Wyman, Sloan and Shirley 2013, "Simple Analytic Approximations to the
 * CIE XYZ Color Matching Functions" (JCGT 2(2)), the multi-lobe fit:
 * piecewise Gaussians, three lobes for x-bar, two each for y-bar, z-bar.
 * Its error against the 1931 table is in tests/test_spectrum.c. */
v3 spec_cie_xyz(float nm);
/* CIE XYZ to linear sRGB (D65 white, IEC 61966-2-1 matrix). */
v3 spec_xyz_to_srgb(v3 xyz);

/* ---- emitters ---- */
/* Planck's law: spectral radiance of a blackbody, W / (sr m^2 nm). */
double spec_planck(double nm, double kelvin);
/* 1 / (integral of spec_planck over 360-830 nm): a blackbody emitter of
 * power P emits P * spec_planck(nm, T) * norm watts per nm. */
double spec_planck_norm(double kelvin);
/* A narrow band: a Gaussian of full width at half maximum fwhm_nm about
 * center_nm, of unit area (per nm). */
float spec_line(float nm, float center_nm, float fwhm_nm);

/* ---- photons ---- */
/* E = h c / lambda, joules. */
double spec_photon_energy(double nm);
/* Photons per second of watts at one wavelength. */
double spec_photon_rate(double watts, double nm);
/* Photons per second of a blackbody emitter of power watts (360-830 nm). */
double spec_photon_rate_planck(double watts, double kelvin);
/* ... and of an RGB emitter of power watts, spectrum spec_coef_eval(coef)
 * (coef from spec_rgb_coef of a non-negative colour, not black). */
double spec_photon_rate_coef(double watts, v3 coef);

/* ---- RGB <-> spectrum ----
 * Three smooth basis reflectances that sum to 1 at every wavelength and
 * whose film RGB is exactly (1,0,0), (0,1,0), (0,0,1): an RGB albedo a is
 * the spectrum sum_j a_j B_j, so the round trip is exact by linearity and
 * white is flat (Mallett and Yuksel 2019, "Spectral Primary Decomposition
 * for Rendering with sRGB Reflectance", take the same idea with optimised
 * tabulated bases; here the bases are two sigmoids' (Jakob and Hanika 2019's
 * algebraic s(x) = 1/2 + x / (2 sqrt(1 + x^2))) complements made exact by
 * the 3x3 solve in spec_rgb_init, so nothing is tabulated). Emission uses
 * the same map (it is linear: any RGB scale is exact too). */
struct spec_rgb {
	float film[3][3];   /* rows: film r, g, b weights per unit x-bar, y-bar, z-bar */
	float to_coef[3][3]; /* RGB -> coefficients of the sigmoid spectra */
};
void spec_rgb_init(struct spec_rgb *sr);
/* Film weights at nm: rgb = integral of L(nm) w(nm) dnm; a flat L = 1
 * gives (1,1,1). */
v3 spec_film_weight(const struct spec_rgb *sr, float nm);
/* The film's estimate from one path's four lanes of radiance L (per nm):
 * (1/4) sum_k L[k] w(nm[k]) / pdf[k], lanes of pdf 0 left out. */
v3 spec_to_rgb(const struct spec_rgb *sr, const struct spec_wl *wl, const float L[SPEC_LANES]);
/* Coefficients of RGB's spectrum (for spec_coef_eval). */
v3 spec_rgb_coef(const struct spec_rgb *sr, v3 rgb);
float spec_coef_eval(v3 coef, float nm);
/* The three sigmoid spectra before the solve (blue-ish, green-ish, red-ish
 * in x, y, z), exposed for the tests. */
v3 spec_sigmoids(float nm);

/* ---- dispersion ---- */
/* Cauchy n = a + b / lambda^2 (lambda in um) through n_d with the Abbe
 * number V_d: b = (n_d - 1) / (V_d (1/l_F^2 - 1/l_C^2)), a = n_d - b / l_d^2. */
void spec_cauchy_from_abbe(float n_d, float abbe, float *a, float *b);
float spec_cauchy(float a, float b, float nm);
/* Sellmeier n^2 = 1 + sum B_i l^2 / (l^2 - C_i), lambda in um, C in um^2. */
float spec_sellmeier(const float B[3], const float C[3], float nm);

#endif
