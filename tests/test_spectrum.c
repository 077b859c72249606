/* test_spectrum - spectrum.c against closed forms and the CIE 1931 table:
 * the observer fit's error at 17 tabulated wavelengths, blackbody
 * chromaticities (CIE illuminant A and 6504 K), Wien's and Stefan-
 * Boltzmann's laws, BK7's Sellmeier index, Cauchy through n_d and V_d,
 * prism deviation by Snell's law against a ray traced through mat_refract,
 * photon rates, the exact RGB -> spectrum -> RGB round trip, and the
 * wavelength sampler's pdf and unbiasedness. All integrals here are the
 * test's own (double, finer steps than spectrum.c uses). */
#include "t.h"
#include "../src/spectrum.h"
#include "../src/mat.h"
#include <stdint.h>

/* CIE 1931 2-degree colour matching functions, every 20 nm from 380 nm
 * (CIE 015:2004 table T.4; 17 rows, the test's reference, not in src/) */
static const double cie_1931[17][4] = {
	{ 380, 0.001368, 0.000039, 0.006450 }, { 400, 0.014310, 0.000396, 0.067850 },
	{ 420, 0.134380, 0.004000, 0.645600 }, { 440, 0.348280, 0.023000, 1.747060 },
	{ 460, 0.290800, 0.060000, 1.669200 }, { 480, 0.095640, 0.139020, 0.812950 },
	{ 500, 0.004900, 0.323000, 0.272000 }, { 520, 0.063270, 0.710000, 0.078250 },
	{ 540, 0.290400, 0.954000, 0.020300 }, { 560, 0.594500, 0.995000, 0.003900 },
	{ 580, 0.916300, 0.870000, 0.001650 }, { 600, 1.062200, 0.631000, 0.000800 },
	{ 620, 0.854450, 0.381000, 0.000190 }, { 640, 0.447900, 0.175000, 0.000020 },
	{ 660, 0.164900, 0.061000, 0.000000 }, { 680, 0.046770, 0.017000, 0.000000 },
	{ 700, 0.011359, 0.004102, 0.000000 },
};

#define DEG (180.0 / 3.14159265358979323846)

/* midpoint rule over [360, 830] in 0.05 nm steps */
#define QN 9400
static double q_nm(int i) { return 360.0 + (i + 0.5) * 0.05; }

static void test_observer(void)
{
	double ex = 0, ey = 0, ez = 0;
	for (int i = 0; i < 17; i++) {
		v3 c = spec_cie_xyz((float)cie_1931[i][0]);
		ex = fmax(ex, fabs(c.x - cie_1931[i][1]));
		ey = fmax(ey, fabs(c.y - cie_1931[i][2]));
		ez = fmax(ez, fabs(c.z - cie_1931[i][3]));
	}
	printf("observer fit: max |error| against the CIE 1931 table at 17 wavelengths: x %.4f y %.4f z %.4f\n", ex,
	       ey, ez);
	/* measured 0.0103, 0.0070, 0.0129 (of peaks 1.06, 1.0, 1.77): a
	 * change of the fit that loses accuracy fails here */
	T_CHECK(ex < 0.012 && ey < 0.008 && ez < 0.015, "observer fit error x %g y %g z %g", ex, ey, ez);
	double iy = 0;
	for (int i = 0; i < QN; i++)
		iy += spec_cie_xyz((float)q_nm(i)).y * 0.05;
	printf("observer fit: integral of y-bar %.3f (the CIE 1931 table's, 1 nm: 106.857)\n", iy);
	T_NEAR(iy, 106.857, 0.15, "integral of the fit's y-bar against the table's");
	/* D65's XYZ maps to sRGB white (1,1,1): the matrix is D65's */
	v3 w = spec_xyz_to_srgb(v3_make(0.95047f, 1.0f, 1.08883f));
	T_CHECK(fabsf(w.x - 1) < 1e-4f && fabsf(w.y - 1) < 1e-4f && fabsf(w.z - 1) < 1e-4f, "D65 -> %g %g %g", w.x,
	        w.y, w.z);
}

static void planck_xy(double kelvin, double *x, double *y)
{
	double X = 0, Y = 0, Z = 0;
	for (int i = 0; i < QN; i++) {
		double p = spec_planck(q_nm(i), kelvin);
		v3 c = spec_cie_xyz((float)q_nm(i));
		X += p * c.x; Y += p * c.y; Z += p * c.z;
	}
	*x = X / (X + Y + Z);
	*y = Y / (X + Y + Z);
}

static void test_blackbody(void)
{
	double x, y;
	/* CIE illuminant A is Planck's law at 2856 K (c2 = 1.4388e-2 m K):
	 * x 0.44757, y 0.40745 with the table. The fit is 0.0012 off in x and
	 * 0.0011 in y there (its red tail), so this check allows 0.0015. */
	planck_xy(2856, &x, &y);
	printf("blackbody 2856 K with the fit: x %.5f y %.5f (illuminant A: 0.44757 0.40745)\n", x, y);
	T_NEAR(x, 0.4476, 0.0015, "x of 2856 K");
	T_NEAR(y, 0.4074, 0.0015, "y of 2856 K");
	planck_xy(6504, &x, &y);
	printf("blackbody 6504 K with the fit: x %.5f y %.5f (table: 0.3135 0.3236)\n", x, y);
	T_NEAR(x, 0.3135, 0.001, "x of 6504 K");
	T_NEAR(y, 0.3236, 0.001, "y of 6504 K");

	/* Wien: the peak of B(lambda) at b / T, b = 2.897771955e-3 m K */
	double best = 0, at = 0;
	for (double nm = 400; nm < 800; nm += 0.01) {
		double p = spec_planck(nm, 5000);
		if (p > best) best = p, at = nm;
	}
	T_NEAR(at, 2.897771955e-3 / 5000 * 1e9, 0.02, "Wien peak at 5000 K, nm");
	/* Stefan-Boltzmann: the integral over all wavelengths of B is
	 * sigma T^4 / pi (log-spaced midpoint rule, 50 nm to 1 mm) */
	double tot = 0, lo = log(50.0), hi = log(1e6);
	int n = 200000;
	for (int i = 0; i < n; i++) {
		double l = exp(lo + (i + 0.5) * (hi - lo) / n);
		tot += spec_planck(l, 3000) * l * (hi - lo) / n;
	}
	double sb = 5.670374419e-8 * pow(3000, 4) / 3.14159265358979323846;
	T_NEAR(tot / sb, 1.0, 1e-6, "Stefan-Boltzmann at 3000 K");
	/* normalisation: P B norm integrates to P over the range */
	for (int k = 0; k < 3; k++) {
		double T = (double[]){ 1500, 2856, 10000 }[k], s = 0;
		for (int i = 0; i < QN; i++)
			s += spec_planck(q_nm(i), T) * 0.05;
		T_NEAR(s * spec_planck_norm(T), 1.0, 1e-6, "blackbody %g K normalised to unit power", T);
	}
	/* line: unit area, half maximum at center +- fwhm/2 */
	double s = 0;
	for (int i = 0; i < QN; i++)
		s += spec_line((float)q_nm(i), 550, 10) * 0.05;
	T_NEAR(s, 1.0, 1e-5, "line of 10 nm FWHM has unit area");
	T_NEAR(spec_line(555, 550, 10) / spec_line(550, 550, 10), 0.5, 1e-5, "line is half max at fwhm/2");
}

static void test_photons(void)
{
	double r = spec_photon_rate(100, 550);
	T_NEAR(r / 2.769e20, 1.0, 1e-3, "100 W at 550 nm: %.4e photons/s", r);
	/* a blackbody's rate is the integral of P p(lambda) lambda / (h c) */
	double s = 0, T = 3000;
	for (int i = 0; i < QN; i++)
		s += spec_planck(q_nm(i), T) * spec_planck_norm(T) * 0.05 / spec_photon_energy(q_nm(i));
	T_NEAR(spec_photon_rate_planck(100, T) / (100 * s), 1.0, 1e-6, "blackbody photon rate");
	/* white RGB is flat: its photons are those of the range's mean, 595 nm */
	struct spec_rgb sr;
	spec_rgb_init(&sr);
	double w = spec_photon_rate_coef(100, spec_rgb_coef(&sr, v3_splat(1)));
	T_NEAR(w / spec_photon_rate(100, 595), 1.0, 1e-5, "white RGB photon rate");
	/* and a red one has fewer, redder photons' worth: more per watt than white */
	T_CHECK(spec_photon_rate_coef(100, spec_rgb_coef(&sr, v3_make(1, 0, 0))) > w, "red has more photons per watt");
}

/* one ray through a prism of apex angle A (radians) in the xy plane, at
 * incidence theta1 on the first face, by two mat_refract calls; returns the
 * deviation in radians or -1 on total internal reflection */
static double prism_trace(float n, double A, double theta1)
{
	v3 n1 = v3_make((float)-cos(A / 2), (float)sin(A / 2), 0); /* outward normals */
	v3 n2 = v3_make((float)cos(A / 2), (float)sin(A / 2), 0);
	/* the inward normal of face 1 turned by theta1 counter-clockwise: the
	 * ray then bends toward the base */
	v3 in = v3_neg(n1);
	float c = (float)cos(theta1), s = (float)sin(theta1);
	v3 d1 = v3_make(c * in.x - s * in.y, s * in.x + c * in.y, 0);
	v3 d2, d3;
	if (!mat_refract(v3_neg(d1), n1, 1.0f / n, &d2))
		return -1;
	if (!mat_refract(v3_neg(d2), v3_neg(n2), n, &d3))
		return -1;
	return acos(fmin(1.0, v3_dot(d1, v3_norm(d3))));
}

static void test_dispersion(void)
{
	const float B[3] = { 1.03961212f, 0.231792344f, 1.01046945f };
	const float C[3] = { 0.00600069867f, 0.0200179144f, 103.560653f };
	T_NEAR(spec_sellmeier(B, C, 587.6f), 1.5168, 1e-4, "BK7 n_d by Sellmeier");
	/* Cauchy through BK7's n_d and V_d (64.17) passes n_d and V_d exactly */
	float a, b;
	spec_cauchy_from_abbe(1.5168f, 64.17f, &a, &b);
	T_NEAR(spec_cauchy(a, b, SPEC_NM_D), 1.5168, 1e-6, "Cauchy n_d");
	double v = (spec_cauchy(a, b, SPEC_NM_D) - 1) / (spec_cauchy(a, b, SPEC_NM_F) - spec_cauchy(a, b, SPEC_NM_C));
	T_NEAR(v, 64.17, 0.01, "Cauchy V_d");
	/* ... and follows Sellmeier within 0.001 over 450-650 nm */
	double worst = 0;
	for (float nm = 450; nm <= 650; nm += 10)
		worst = fmax(worst, fabs(spec_cauchy(a, b, nm) - spec_sellmeier(B, C, nm)));
	T_CHECK(worst < 1e-3, "Cauchy vs Sellmeier for BK7: %g", worst);

	/* 60-degree prism, 50 degrees incidence: the closed form against the trace */
	double A = 60 / DEG, th1 = 50 / DEG, dev[3];
	for (int k = 0; k < 3; k++) {
		float nm = (float[]){ 450, 550, 650 }[k];
		float n = spec_sellmeier(B, C, nm);
		double th2 = asin(sin(th1) / n), th4 = asin(n * sin(A - th2));
		double closed = th1 + th4 - A;
		dev[k] = prism_trace(n, A, th1);
		printf("BK7 prism at %g nm: n %.5f deviation %.4f deg (closed form %.4f)\n", nm, n, dev[k] * DEG,
		       closed * DEG);
		T_NEAR(dev[k] * DEG, closed * DEG, 0.05, "prism deviation at %g nm", nm);
	}
	T_CHECK(dev[0] > dev[1] && dev[1] > dev[2], "blue deviates more than red");
}

/* film RGB of a reflectance under the flat white, by the test's quadrature */
static v3 film_of(const struct spec_rgb *sr, v3 coef)
{
	double r = 0, g = 0, bb = 0;
	for (int i = 0; i < QN; i++) {
		float nm = (float)q_nm(i);
		double rho = spec_coef_eval(coef, nm);
		v3 w = spec_film_weight(sr, nm);
		r += rho * w.x * 0.05; g += rho * w.y * 0.05; bb += rho * w.z * 0.05;
	}
	return v3_make((float)r, (float)g, (float)bb);
}

static void test_rgb(void)
{
	struct spec_rgb sr;
	spec_rgb_init(&sr);
	/* the flat spectrum is white, and white is flat */
	v3 one = film_of(&sr, spec_rgb_coef(&sr, v3_splat(1)));
	T_CHECK(fabsf(one.x - 1) < 1e-4f && fabsf(one.y - 1) < 1e-4f && fabsf(one.z - 1) < 1e-4f, "white %g %g %g",
	        one.x, one.y, one.z);
	double flat = 0;
	for (float nm = 360; nm <= 830; nm += 1)
		flat = fmax(flat, fabs(spec_coef_eval(spec_rgb_coef(&sr, v3_splat(1)), nm) - 1));
	T_CHECK(flat < 1e-5, "white's spectrum is flat within %g", flat);
	/* the bases stay in [0,1], so every albedo in [0,1]^3 is a reflectance */
	double bmin = 1, bmax = 0;
	for (int j = 0; j < 3; j++) {
		v3 e = v3_make(j == 0, j == 1, j == 2), c = spec_rgb_coef(&sr, e);
		for (float nm = 360; nm <= 830; nm += 0.5f) {
			double v = spec_coef_eval(c, nm);
			bmin = fmin(bmin, v); bmax = fmax(bmax, v);
		}
	}
	printf("rgb bases span [%.4f, %.4f]\n", bmin, bmax);
	T_CHECK(bmin >= 0 && bmax <= 1, "bases span [%g, %g]", bmin, bmax);
	/* the round trip over a 9^3 grid of albedos */
	double worst = 0;
	int outside = 0;
	for (int i = 0; i < 9 * 9 * 9; i++) {
		v3 a = v3_make((i % 9) / 8.0f, (i / 9 % 9) / 8.0f, (i / 81) / 8.0f), c = spec_rgb_coef(&sr, a);
		v3 back = film_of(&sr, c);
		worst = fmax(worst, fmax(fabs(back.x - a.x), fmax(fabs(back.y - a.y), fabs(back.z - a.z))));
		for (float nm = 360; nm <= 830; nm += 5) {
			float rho = spec_coef_eval(c, nm);
			outside += rho < 0 || rho > 1;
		}
	}
	printf("rgb -> spectrum -> rgb: worst |error| %.2e over 729 albedos\n", worst);
	/* measured 1.2e-7: float rounding; the tolerance stated is 1e-5 */
	T_CHECK(worst < 1e-5, "round trip error %g (stated tolerance 1e-5)", worst);
	T_CHECK(outside == 0, "%d reflectance values outside [0,1]", outside);
	/* emission: linear, so any scale is exact in proportion */
	v3 e = v3_make(12, 0.5f, 3), back = film_of(&sr, spec_rgb_coef(&sr, e));
	T_CHECK(fabsf(back.x - e.x) < 12e-5f && fabsf(back.y - e.y) < 12e-5f && fabsf(back.z - e.z) < 12e-5f,
	        "emission %g %g %g", back.x, back.y, back.z);
}

static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static float rng_u(void) /* splitmix64, 24 bits */
{
	uint64_t z = (rng_state += 0x9e3779b97f4a7c15u);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
	return (float)((z ^ (z >> 31)) >> 40) * (1.0f / 16777216.0f);
}

static void test_sampler(void)
{
	double iy = 0;
	for (int i = 0; i < QN; i++)
		iy += spec_cie_xyz((float)q_nm(i)).y * 0.05;
	double var_of[2];
	for (int how = 0; how < 2; how++) {
		double s = 0;
		for (int i = 0; i < QN; i++)
			s += spec_pdf((float)q_nm(i), (enum spec_sampling)how) * 0.05;
		T_NEAR(s, 1.0, 1e-5, "pdf %d integrates to 1", how);
		int bad = 0;
		int n = t_emulated() ? 4000 : 40000;
		double m = 0, m2 = 0;
		for (int i = 0; i < n; i++) {
			struct spec_wl wl;
			spec_sample(rng_u(), (enum spec_sampling)how, &wl);
			double est = 0;
			for (int k = 0; k < SPEC_LANES; k++) {
				bad += !(wl.nm[k] >= SPEC_NM_MIN && wl.nm[k] <= SPEC_NM_MAX) ||
				       fabsf(wl.pdf[k] - spec_pdf(wl.nm[k], (enum spec_sampling)how)) > 1e-4f * wl.pdf[k] ||
				       !(wl.pdf[k] > 0);
				est += spec_cie_xyz(wl.nm[k]).y / wl.pdf[k] / SPEC_LANES;
			}
			if (how == SPEC_UNIFORM) /* rotations a quarter of the range apart */
				for (int k = 1; k < SPEC_LANES; k++) {
					float d = fmodf(wl.nm[k] - wl.nm[0] + 470.0f, 470.0f);
					bad += fabsf(d - 117.5f * k) > 0.01f;
				}
			m += est; m2 += est * est;
		}
		m /= n;
		double var = m2 / n - m * m, se = sqrt(var / n);
		var_of[how] = var;
		printf("sampler %s: integral of y-bar %.3f +- %.3f (quadrature %.3f)\n", how ? "visible" : "uniform", m,
		       se, iy);
		T_CHECK(bad == 0, "%d bad samples", bad);
		T_NEAR(m, iy, 4 * se, "sampler %d is unbiased", how);
	}
	T_CHECK(var_of[1] < var_of[0], "visible sampling has lower variance for y-bar: %g vs %g", var_of[1],
	        var_of[0]);
	/* the end points */
	struct spec_wl wl;
	spec_sample(0.0f, SPEC_VISIBLE, &wl);
	T_NEAR(wl.nm[0], SPEC_NM_MIN, 0.01, "u = 0 is 360 nm");
	spec_sample(0.99999994f, SPEC_UNIFORM, &wl);
	T_CHECK(wl.nm[0] <= SPEC_NM_MAX && wl.nm[3] <= SPEC_NM_MAX, "u near 1 stays in range");
}

/* The film estimate of a few spectra against the test's quadrature: flat
 * white, a red albedo under it, a 3000 K blackbody, all four lanes and the
 * hero alone; each channel within 4 standard errors. */
static void test_film(void)
{
	struct spec_rgb sr;
	spec_rgb_init(&sr);
	v3 red = spec_rgb_coef(&sr, v3_make(0.8f, 0.1f, 0.05f));
	double pnorm = spec_planck_norm(3000) * 470.0; /* mean 1 per nm */
	int n = t_emulated() ? 4000 : 40000, bad = 0;
	for (int what = 0; what < 3; what++) {
		v3 want;
		if (what == 0) {
			want = v3_splat(1);
		} else if (what == 1) {
			want = film_of(&sr, red);
		} else {
			double r = 0, g = 0, b = 0;
			for (int i = 0; i < QN; i++) {
				double L = spec_planck(q_nm(i), 3000) * pnorm * 0.05;
				v3 w = spec_film_weight(&sr, (float)q_nm(i));
				r += L * w.x; g += L * w.y; b += L * w.z;
			}
			want = v3_make((float)r, (float)g, (float)b);
		}
		for (int hero = 0; hero < 2; hero++) {
			double m[3] = { 0 }, m2[3] = { 0 };
			for (int i = 0; i < n; i++) {
				struct spec_wl wl;
				spec_sample(rng_u(), SPEC_VISIBLE, &wl);
				if (hero)
					spec_keep_hero(&wl);
				float L[SPEC_LANES];
				for (int k = 0; k < SPEC_LANES; k++)
					L[k] = what == 0 ? 1.0f
					     : what == 1 ? spec_coef_eval(red, wl.nm[k])
					                 : (float)(spec_planck(wl.nm[k], 3000) * pnorm);
				v3 e = spec_to_rgb(&sr, &wl, L);
				double c[3] = { e.x, e.y, e.z };
				for (int a = 0; a < 3; a++)
					m[a] += c[a], m2[a] += c[a] * c[a];
			}
			double w3[3] = { want.x, want.y, want.z };
			for (int a = 0; a < 3; a++) {
				double mean = m[a] / n, se = sqrt((m2[a] / n - mean * mean) / n);
				if (fabs(mean - w3[a]) > 4 * se + 1e-6) {
					bad++;
					printf("film case %d hero %d channel %d: %g +- %g, want %g\n", what, hero, a, mean, se,
					       w3[a]);
				}
			}
		}
	}
	T_CHECK(bad == 0, "%d film estimates off by more than 4 standard errors", bad);
}

int main(void)
{
	test_observer();
	test_blackbody();
	test_photons();
	test_dispersion();
	test_rgb();
	test_sampler();
	test_film();
	return t_done();
}
