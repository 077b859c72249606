/* test_mat.c - BSDFs: Fresnel values, non-negativity, reciprocity, energy
 * conservation (white furnace per BSDF), sampling against the pdf
 * (chi-square over a binned sphere, the test of pbrt and Mitsuba), and the
 * dielectric's choice between reflection and refraction. */
#include "t.h"
#include "../src/mat.h"
#include "../src/smp.h"

static struct smp rng;
static uint32_t rng_i;
static float rnd(void) { return smp_get(&rng, 0, rng_i++, 0); }

static const v3 N = { 0.0f, 0.0f, 1.0f };

static v3 dir_at(float theta_deg, float phi_deg)
{
	float t = theta_deg * GL_PI / 180.0f, p = phi_deg * GL_PI / 180.0f;
	return v3_make(sinf(t) * cosf(p), sinf(t) * sinf(p), cosf(t));
}

static v3 uniform_hemi(float u, float v)
{
	float z = u, s = sqrtf(fmaxf(0.0f, 1.0f - z * z)), p = 2.0f * GL_PI * v;
	return v3_make(s * cosf(p), s * sinf(p), z);
}

static struct material make(int kind, v3 kd, v3 ks, float e, float a)
{
	struct material m;
	memset(&m, 0, sizeof m);
	m.kind = (uint8_t)kind;
	m.kd = kd;
	m.ks = ks;
	m.exponent = e;
	m.roughness = a;
	m.ior = 1.5f;
	return m;
}

static void fresnel(void)
{
	/* ACCURACY.md: n = 1.5, exact unpolarised; float gives ~1e-7 */
	T_NEAR(mat_fresnel_dielectric(1.0f, 1.0f, 1.5f), 0.040000, 2e-6, "Fresnel 0 deg");
	T_NEAR(mat_fresnel_dielectric(cosf(45.0f * GL_PI / 180.0f), 1.0f, 1.5f), 0.050240, 2e-6, "Fresnel 45 deg");
	T_NEAR(mat_fresnel_dielectric(cosf(60.0f * GL_PI / 180.0f), 1.0f, 1.5f), 0.089187, 2e-6, "Fresnel 60 deg");
	T_CHECK(mat_fresnel_dielectric(cosf(41.9f * GL_PI / 180.0f), 1.5f, 1.0f) == 1.0f, "TIR at 41.9 deg inside");
	T_CHECK(mat_fresnel_dielectric(cosf(41.7f * GL_PI / 180.0f), 1.5f, 1.0f) < 1.0f, "no TIR at 41.7 deg inside");
}

/* f >= 0, finite, and f(wo, wi) = f(wi, wo) over random direction pairs. */
static void nonneg_reciprocal(const char *name, const struct material *m)
{
	int neg = 0, asym = 0;
	for (int i = 0; i < 20000; i++) {
		v3 wo = uniform_hemi(rnd(), rnd()), wi = uniform_hemi(rnd(), rnd());
		v3 a = mat_eval(m, wo, wi, N), b = mat_eval(m, wi, wo, N);
		if (!(a.x >= 0.0f && a.y >= 0.0f && a.z >= 0.0f && isfinite(a.x) && isfinite(a.y) && isfinite(a.z)))
			neg++;
		float d = fabsf(a.x - b.x) + fabsf(a.y - b.y) + fabsf(a.z - b.z);
		if (d > 1e-4f * (v3_maxc(a) + v3_maxc(b)) + 1e-7f)
			asym++;
	}
	T_CHECK(neg == 0, "%s: %d negative or non-finite values", name, neg);
	T_CHECK(asym == 0, "%s: %d pairs with f(wo,wi) != f(wi,wo)", name, asym);
}

/* White furnace: the directional albedo int f cos dw = E[weight] of the
 * BSDF's own samples (exact once the chi-square test shows the samples follow
 * the pdf). Bound: albedo <= 1 + 4 standard errors. */
static double albedo(const struct material *m, v3 wo, int n, double *se)
{
	double s = 0.0, s2 = 0.0;
	for (int i = 0; i < n; i++) {
		struct bsdf_sample bs;
		double w = 0.0;
		if (mat_sample(m, wo, N, 1, MAT_RADIANCE, rnd(), rnd(), rnd(), &bs))
			w = v3_maxc(bs.weight);
		s += w;
		s2 += w * w;
	}
	double mean = s / n, var = s2 / n - mean * mean;
	*se = sqrt(fmax(var, 0.0) / n);
	return mean;
}

static void furnace(const char *name, const struct material *m, int n)
{
	int over = 0;
	double worst = 0.0;
	for (int a = 0; a < 9; a++) {
		double se, al = albedo(m, dir_at(10.0f * (float)a, 30.0f), n, &se);
		if (al > 1.0 + 4.0 * se + 1e-6)
			over++;
		if (al > worst)
			worst = al;
	}
	T_CHECK(over == 0, "%s: albedo above 1 (max %.5f)", name, worst);
}

/* Wilson-Hilferty approximation of the chi-square quantile for k dof. */
static double chi2_quantile(int k, double z)
{
	double a = 2.0 / (9.0 * k);
	double c = 1.0 - a + z * sqrt(a);
	return k * c * c * c;
}

enum { NT = 20, NP = 40 };
/* sub-bins per bin side: 24 keeps the midpoint rule's error on the sharpest
 * lobe (Beckmann 0.08 at 75 deg) well under the counting noise of 4e5 samples */
static int SUB = 24;

/* Samples of mat_sample binned on the sphere (cos theta x phi) against the
 * expected counts from integrating mat_pdf over each bin (midpoint rule on a
 * SUB x SUB grid per bin); a last bin counts failed samples against
 * N (1 - int pdf). Bins expecting < 5 are pooled. Critical value at p = 1e-3. */
static void chi2(const char *name, const struct material *m, v3 wo, int n)
{
	static double expect[NT * NP + 1], got[NT * NP + 1];
	memset(got, 0, sizeof got);
	double total = 0.0;
	for (int t = 0; t < NT; t++)
		for (int p = 0; p < NP; p++) {
			double e = 0.0;
			for (int i = 0; i < SUB; i++)
				for (int j = 0; j < SUB; j++) {
					double z = -1.0 + 2.0 * (t + (i + 0.5) / SUB) / NT;
					double ph = 2.0 * GL_PI * (p + (j + 0.5) / SUB) / NP;
					double s = sqrt(fmax(0.0, 1.0 - z * z));
					v3 wi = v3_make((float)(s * cos(ph)), (float)(s * sin(ph)), (float)z);
					e += mat_pdf(m, wo, wi, N);
				}
			e *= (2.0 / NT) * (2.0 * GL_PI / NP) / (SUB * SUB);
			expect[t * NP + p] = e * n;
			total += e;
		}
	expect[NT * NP] = fmax(0.0, 1.0 - total) * n;
	for (int i = 0; i < n; i++) {
		struct bsdf_sample bs;
		if (!mat_sample(m, wo, N, 1, MAT_RADIANCE, rnd(), rnd(), rnd(), &bs)) {
			got[NT * NP]++;
			continue;
		}
		double z = fmin(fmax(bs.wi.z, -1.0f), 1.0f);
		int t = (int)((z + 1.0) * 0.5 * NT);
		double ph = atan2(bs.wi.y, bs.wi.x);
		if (ph < 0.0)
			ph += 2.0 * GL_PI;
		int p = (int)(ph / (2.0 * GL_PI) * NP);
		t = t < NT ? t : NT - 1;
		p = p < NP ? p : NP - 1;
		got[t * NP + p]++;
	}
	double chi = 0.0, pe = 0.0, pg = 0.0;
	int k = 0;
	for (int b = 0; b <= NT * NP; b++) {
		if (expect[b] < 5.0) {
			pe += expect[b];
			pg += got[b];
			continue;
		}
		chi += (got[b] - expect[b]) * (got[b] - expect[b]) / expect[b];
		k++;
	}
	if (pe >= 5.0) {
		chi += (pg - pe) * (pg - pe) / pe;
		k++;
	} else if (pg > 10.0 + 5.0 * pe) {
		chi += 1e9; /* samples where the pdf says there are none */
	}
	double crit = chi2_quantile(k - 1, 3.09);
	T_CHECK(chi < crit, "%s: chi-square %.1f >= %.1f (%d bins, wo.z %.2f, pdf mass %.4f)", name, chi, crit, k,
		wo.z, total);
}

static void glass(void)
{
	struct material g = make(MAT_GLASS, v3_splat(0), v3_splat(1.0f), 0, 0);
	int bad = 0;
	for (int a = 0; a < 9; a++) {
		float th = 10.0f * (float)a;
		v3 wo = dir_at(th, 0.0f);
		float F = mat_fresnel_dielectric(wo.z, 1.0f, 1.5f);
		/* u below F reflects, above refracts */
		struct bsdf_sample r, t, ti;
		mat_sample(&g, wo, N, 1, MAT_RADIANCE, 0.999f * F, 0.5f, 0.5f, &r);
		mat_sample(&g, wo, N, 1, MAT_RADIANCE, F + 0.001f, 0.5f, 0.5f, &t);
		mat_sample(&g, wo, N, 1, MAT_IMPORTANCE, F + 0.001f, 0.5f, 0.5f, &ti);
		if (r.lobe != MAT_LOBE_MIRROR || fabsf(r.weight.x - 1.0f) > 1e-5f || fabsf(r.wi.z - wo.z) > 1e-5f)
			bad++;
		if (t.lobe != MAT_LOBE_REFRACT || !t.delta || fabsf(r.pdf - F) > 1e-6f)
			bad++;
		/* Snell: sin(theta_t) = sin(theta_i)/1.5, on the other side */
		float st = sqrtf(1.0f - t.wi.z * t.wi.z);
		if (t.wi.z >= 0.0f || fabsf(st - sinf(th * GL_PI / 180.0f) / 1.5f) > 1e-5f)
			bad++;
		/* radiance is compressed by (1/1.5)^2 entering; importance is not */
		if (fabsf(t.weight.x - 1.0f / 2.25f) > 1e-5f || fabsf(ti.weight.x - 1.0f) > 1e-5f)
			bad++;
	}
	T_CHECK(bad == 0, "glass: %d wrong reflect/refract samples", bad);
	/* from inside beyond the critical angle everything reflects */
	struct bsdf_sample s;
	int tir = mat_sample(&g, dir_at(42.0f, 0.0f), N, 0, MAT_RADIANCE, 0.99f, 0.5f, 0.5f, &s);
	T_CHECK(tir && s.lobe == MAT_LOBE_MIRROR && fabsf(s.weight.x - 1.0f) < 1e-6f, "glass: TIR at 42 deg inside");
	int out = mat_sample(&g, dir_at(40.0f, 0.0f), N, 0, MAT_RADIANCE, 0.99f, 0.5f, 0.5f, &s);
	T_CHECK(out && s.lobe == MAT_LOBE_REFRACT && fabsf(s.weight.x - 2.25f) < 1e-4f,
		"glass: leaving at 40 deg refracts with weight 2.25 (got %g)", s.weight.x);
	/* a mirror reflects with weight ks */
	struct material mi = make(MAT_MIRROR, v3_splat(0), v3_make(0.9f, 0.5f, 0.1f), 0, 0);
	int ok = mat_sample(&mi, dir_at(30, 10), N, 1, MAT_RADIANCE, 0.3f, 0.3f, 0.3f, &s);
	T_CHECK(ok && s.delta && s.weight.y == 0.5f && fabsf(s.wi.z - cosf(30 * GL_PI / 180)) < 1e-6f, "mirror");
	T_CHECK(v3_is_zero(mat_eval(&mi, dir_at(30, 10), dir_at(30, 190), N)), "mirror: eval of a delta lobe is 0");
}

/* Shading normals (mat.h's mat_sn_*): ng = +z, ns leaning 35, 60 and 85
 * degrees, wo above ns and below it (a normal pointing away). Every sample
 * leaves on the side of ng its lobe means; non-delta samples carry f c / pdf
 * with f, c from mat_sn_eval and pdf = mat_sn_pdf (radiance), or the
 * adjoint's f_s(wi, wo) |wi.ng| / pdf (importance); the folded albedo stays
 * <= 1 (4 sigma), and a white Lambertian reflects exactly 1 whatever ns and
 * wo (the fold keeps what a cut at the surface would lose). */
static void shading_normals(const char *name, const struct material *m, int n)
{
	const float lean[3] = { 35.0f, 60.0f, 85.0f };
	int wrong_side = 0, bad_w = 0, bad_pdf = 0, bad_imp = 0, black = 0, bad_albedo = 0, lam_bad = 0, got = 0;
	for (int li = 0; li < 3; li++)
		for (int wk = 0; wk < 2; wk++) {
			struct mat_frame fr = { dir_at(lean[li], 30.0f), N };
			/* wk 0: wo above ns; 1: below it (leaning away from ns) */
			v3 wo = wk ? dir_at(lean[li] < 60.0f ? 80.0f : 50.0f, 210.0f) : dir_at(20.0f, 100.0f);
			if ((v3_dot(wo, fr.ns) > 0.0f) != !wk) {
				T_CHECK(0, "%s: test frame %d/%d is not what it says", name, li, wk);
				continue;
			}
			double sum = 0.0, sum2 = 0.0;
			for (int i = 0; i < n; i++) {
				for (int mode = 0; mode < 2; mode++) {
					struct bsdf_sample bs;
					if (!mat_sn_sample(m, MAT_LOBE_ALL, wo, &fr, 1, mode ? MAT_IMPORTANCE : MAT_RADIANCE, rnd(),
							   rnd(), rnd(), &bs))
						continue;   /* counts as 0 in the albedo */
					float gn = v3_dot(bs.wi, fr.ng);
					wrong_side += bs.lobe == MAT_LOBE_REFRACT ? !(gn < 0.0f) : !(gn > 0.0f);
					if (!isfinite(bs.weight.x) || bs.weight.x < 0.0f)
						bad_w++;
					if (!mode) {
						got++;
						sum += bs.weight.x;
						sum2 += (double)bs.weight.x * bs.weight.x;
					}
					if (bs.delta)
						continue;
					float c;
					if (!mode) {
						v3 f = mat_sn_eval(m, MAT_LOBE_ALL, wo, bs.wi, &fr, &c);
						float p = mat_sn_pdf(m, MAT_LOBE_ALL, wo, bs.wi, &fr);
						bad_pdf += fabsf(p - bs.pdf) > 1e-4f * bs.pdf;
						bad_w += fabsf(f.x * c / bs.pdf - bs.weight.x) > 1e-4f * fmaxf(1.0f, bs.weight.x);
					} else {
						v3 f = mat_sn_eval(m, MAT_LOBE_ALL, bs.wi, wo, &fr, &c);
						float want = f.x * gn / bs.pdf;
						bad_imp += fabsf(want - bs.weight.x) > 1e-4f * fmaxf(1.0f, bs.weight.x);
					}
				}
			}
			double mean = sum / n, se = sqrt(fmax(0.0, sum2 / n - mean * mean) / n);
			if (m->kind != MAT_GLASS && mean > 1.0 + 4.0 * se + 1e-4)
				bad_albedo++;
			if (m->kind == MAT_DIFFUSE && m->kd.x == 1.0f && fabs(mean - 1.0) > 1e-4)
				lam_bad++;
			if (m->kind != MAT_GLASS && (mat_lobes(m) & MAT_LOBE_DIFFUSE)) {
				float c;
				v3 f = mat_sn_eval(m, MAT_LOBE_ALL, wo, dir_at(10.0f, 30.0f), &fr, &c);
				black += !(f.x * c > 0.0f);
			}
		}
	T_CHECK(got > 0 && wrong_side == 0, "%s, shading normals: %d samples on the wrong side of ng", name, wrong_side);
	T_CHECK(bad_w == 0 && bad_pdf == 0, "%s, shading normals: %d weights, %d pdfs disagree with mat_sn_eval/pdf", name,
		bad_w, bad_pdf);
	T_CHECK(bad_imp == 0, "%s, shading normals: %d importance weights are not the adjoint's", name, bad_imp);
	T_CHECK(bad_albedo == 0 && lam_bad == 0, "%s, shading normals: albedo above 1 in %d frames, white Lambert not 1 in %d",
		name, bad_albedo, lam_bad);
	T_CHECK(black == 0, "%s, shading normals: light from above gives nothing in %d frames", name, black);
}

int main(void)
{
	smp_init(&rng, SMP_RANDOM, 2024, 1);
	int em = t_emulated();
	if (em)
		SUB = 12;
	fresnel();
	glass();

	struct material lam = make(MAT_DIFFUSE, v3_splat(1.0f), v3_splat(0), 0, 0);
	struct material ph = make(MAT_GLOSSY, v3_splat(0.3f), v3_splat(0.6f), 20.0f, 0);
	struct material ph2 = make(MAT_GLOSSY, v3_splat(0.0f), v3_splat(1.0f), 200.0f, 0);
	struct material be = make(MAT_GLOSSY, v3_splat(0.2f), v3_splat(0.7f), 0, 0.3f);
	struct material be2 = make(MAT_GLOSSY, v3_splat(0.0f), v3_splat(1.0f), 0, 0.08f);
	struct material be3 = make(MAT_GLOSSY, v3_splat(0.0f), v3_splat(1.0f), 0, 0.6f);
	const struct { const char *name; struct material *m; } all[] = {
		{ "lambert", &lam }, { "phong e=20 +diffuse", &ph }, { "phong e=200", &ph2 },
		{ "beckmann 0.3 +diffuse", &be }, { "beckmann 0.08", &be2 }, { "beckmann 0.6", &be3 },
	};
	for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
		nonneg_reciprocal(all[i].name, all[i].m);
	{
		struct material mir = make(MAT_MIRROR, v3_splat(0), v3_splat(0.9f), 0, 0);
		struct material gl = make(MAT_GLASS, v3_splat(0), v3_splat(1.0f), 0, 0);
		int ns_n = em ? 2000 : 20000;
		for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
			shading_normals(all[i].name, all[i].m, ns_n);
		shading_normals("mirror", &mir, ns_n);
		shading_normals("glass", &gl, ns_n);
	}

	/* white Lambert: exactly 1 by cosine sampling (weight = kd), and by
	 * uniform hemisphere sampling 1 within 4 sigma (per-sample std 1/sqrt(3)) */
	double se, al = albedo(&lam, dir_at(50, 0), 1000, &se);
	T_NEAR(al, 1.0, 1e-5, "white Lambert albedo (cosine sampling)");
	int nu = em ? 20000 : 200000;
	double s = 0.0;
	for (int i = 0; i < nu; i++) {
		v3 wi = uniform_hemi(rnd(), rnd());
		s += mat_eval(&lam, dir_at(50, 0), wi, N).x * wi.z * 2.0 * GL_PI;
	}
	T_NEAR(s / nu, 1.0, 4.0 * 0.57735 / sqrt((double)nu), "white Lambert albedo (uniform sampling)");
	/* normalized Phong at normal incidence: int (e+2)/(2pi) cos^(e+1) = 1 */
	al = albedo(&ph2, N, em ? 20000 : 100000, &se);
	T_NEAR(al, 1.0, 4.0 * se + 1e-4, "normalized Phong albedo at normal incidence");
	int nf = em ? 4000 : 40000;
	for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
		furnace(all[i].name, all[i].m, nf);

	int nc = em ? 40000 : 400000;
	for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
		chi2(all[i].name, all[i].m, dir_at(30.0f, 20.0f), nc);
		chi2(all[i].name, all[i].m, dir_at(75.0f, 200.0f), nc);
	}
	return t_done();
}
