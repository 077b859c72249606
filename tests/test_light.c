/* test_light.c - light sampling and selection.
 *
 * E[1/pdf] over light_sample's points is the solid angle the light subtends,
 * known in closed form for spheres, disks on axis and triangles (Van
 * Oosterom & Strackee 1983); light_pdf must return the pdf light_sample
 * reports; E[Le cos / (pdf_pos pdf_dir)] of light_emit is the emitted power;
 * the alias table must reproduce the power pmf (chi-square); uniform picks
 * are uniform; emitter lookup finds every light's primitive. Triangles
 * sampled in solid angle (Arvo 1995): the pdf integrates to 1 over the
 * sphere of directions and the points are uniform in solid angle
 * (chi-square over sub-triangles), close, slanted and far (area fallback). */
#include "tscene.h"

static struct smp rng;
static uint32_t rng_i;
static float rnd(void) { return smp_get(&rng, 1, rng_i++, 0); }

static v3 V(float x, float y, float z) { return v3_make(x, y, z); }
static const v3 Z = { 0, 0, 0 };

/* Mean and standard error of 1/pdf over n samples from x, and the count of
 * samples whose light_pdf disagrees with the sampled pdf. */
static void solid_angle(const struct light *l, v3 x, int n, double *mean, double *se, int *bad)
{
	double s = 0.0, s2 = 0.0;
	*bad = 0;
	for (int i = 0; i < n; i++) {
		struct light_sample ls;
		double w = 0.0;
		if (light_sample(&tsc.s, l, x, 0.0f, rnd(), rnd(), &ls)) {
			w = 1.0 / ls.pdf;
			float p = light_pdf(&tsc.s, l, x, ls.p, ls.n, 0.0f);
			if (fabsf(p - ls.pdf) > 1e-3f * ls.pdf)
				(*bad)++;
			/* the point is on the light, along wi at dist */
			v3 q = v3_madd(x, ls.wi, ls.dist);
			if (v3_len(v3_sub(q, ls.p)) > 1e-4f * (1.0f + ls.dist))
				(*bad)++;
		}
		s += w;
		s2 += w * w;
	}
	*mean = s / n;
	*se = sqrt(fmax(0.0, s2 / n - *mean * *mean) / n);
}

static double tri_solid_angle(v3 x, v3 a, v3 b, v3 c)
{
	v3 r1 = v3_sub(a, x), r2 = v3_sub(b, x), r3 = v3_sub(c, x);
	double l1 = v3_len(r1), l2 = v3_len(r2), l3 = v3_len(r3);
	double num = fabs((double)v3_dot(r1, v3_cross(r2, r3)));
	double den = l1 * l2 * l3 + v3_dot(r1, r2) * l3 + v3_dot(r1, r3) * l2 + v3_dot(r2, r3) * l1;
	double om = 2.0 * atan2(num, den);
	return om < 0 ? om + 4.0 * GL_PI : om;
}

static void sampling(void)
{
	struct itg_ctx c;
	tsc_begin();
	int e = tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 2, 3));
	int e2 = tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1));
	tsc.mats[e2].twosided = 1;
	tsc_shape(SHAPE_SPHERE, V(0, 0, 3), 0.7f, Z, e);                  /* light 0 */
	tsc_shape(SHAPE_DISK, V(0, 0, -2), 1.3f, V(0, 0, 1), e);           /* light 1 */
	tsc_tri(V(1, 1, 1), V(2, 1, 1.5f), V(1.2f, 2, 1.2f), e);          /* light 2 */
	tsc_shape(SHAPE_SPHERE, V(0, 5, 0), 0.01f, Z, e);                 /* light 3: small, far */
	tsc_tri(V(-1, -1, -1), V(-2, -1, -1.5f), V(-1.2f, -2, -1.2f), e2); /* light 4: two-sided */
	tsc_point(V(3, 3, 3), 10.0f);                                     /* light 5 */
	tsc_end(&c, SMP_RANDOM, 1);
	int em = t_emulated(), n = em ? 20000 : 200000;
	v3 x = V(0.1f, -0.2f, 0.3f);
	double mean, se, want;
	int bad;

	/* sphere: 2 pi (1 - cos theta_max), by cone sampling: 1/pdf is constant */
	double d = v3_len(v3_sub(V(0, 0, 3), x));
	want = 2.0 * GL_PI * (1.0 - sqrt(1.0 - 0.49 / (d * d)));
	solid_angle(&tsc.lights[0], x, n, &mean, &se, &bad);
	T_NEAR(mean, want, 1e-4 * want, "sphere light solid angle");
	T_CHECK(bad == 0, "sphere: %d samples with light_pdf != pdf or off the light", bad);
	d = v3_len(v3_sub(V(0, 5, 0), x));
	want = 2.0 * GL_PI * (1.0 - sqrt(1.0 - 1e-4 / (d * d)));
	solid_angle(&tsc.lights[3], x, 1000, &mean, &se, &bad);
	T_NEAR(mean, want, 1e-3 * want, "small distant sphere: 1 - cos theta_max keeps its digits");
	T_CHECK(bad == 0, "small sphere: %d bad samples", bad);
	/* inside a sphere, area sampling finds nothing for a one-sided light */
	struct light_sample ls;
	T_CHECK(!light_sample(&tsc.s, &tsc.lights[0], V(0, 0, 3.1f), 0.0f, 0.3f, 0.3f, &ls),
		"inside a one-sided sphere light: no light");

	/* disk on its axis: 2 pi (1 - h / sqrt(h^2 + a^2)); area sampling, 4 sigma */
	v3 xa = V(0, 0, 0.5f);
	double h = 2.5;
	want = 2.0 * GL_PI * (1.0 - h / sqrt(h * h + 1.69));
	solid_angle(&tsc.lights[1], xa, n, &mean, &se, &bad);
	T_NEAR(mean, want, 4.0 * se, "disk light solid angle");
	T_CHECK(bad == 0, "disk: %d bad samples", bad);
	T_CHECK(!light_sample(&tsc.s, &tsc.lights[1], V(0, 0, -3), 0.0f, 0.3f, 0.3f, &ls), "behind a one-sided disk: no light");

	/* triangle: Van Oosterom & Strackee. These subtend more than
	 * TRI_SPH_MIN_SR (0.05 sr), so they are sampled in solid angle and 1/pdf is the
	 * solid angle itself (se 0: float rounding of it is the tolerance); by
	 * area it would be 4 sigma. The first triangle faces away from x
	 * (one-sided: nothing), the two-sided one not */
	want = tri_solid_angle(x, V(-1, -1, -1), V(-2, -1, -1.5f), V(-1.2f, -2, -1.2f));
	solid_angle(&tsc.lights[4], x, n, &mean, &se, &bad);
	T_NEAR(mean, want, fmax(4.0 * se, 1e-5 * want), "two-sided triangle light solid angle");
	T_CHECK(bad == 0, "triangle: %d bad samples", bad);
	v3 n2 = v3_cross(v3_sub(V(2, 1, 1.5f), V(1, 1, 1)), v3_sub(V(1.2f, 2, 1.2f), V(1, 1, 1)));
	v3 front = v3_add(V(1.4f, 1.3f, 1.2f), v3_scale(v3_norm(n2), 2.0f));
	want = tri_solid_angle(front, V(1, 1, 1), V(2, 1, 1.5f), V(1.2f, 2, 1.2f));
	solid_angle(&tsc.lights[2], front, n, &mean, &se, &bad);
	T_NEAR(mean, want, fmax(4.0 * se, 1e-5 * want), "triangle light solid angle from its front");
	T_CHECK(!light_sample(&tsc.s, &tsc.lights[2], v3_sub(V(1.4f, 1.3f, 1.2f), v3_norm(n2)), 0.0f, 0.3f, 0.3f, &ls),
		"behind a one-sided triangle: no light");

	/* point light: delta, I / d^2 */
	T_CHECK(light_sample(&tsc.s, &tsc.lights[5], Z, 0.0f, 0.5f, 0.5f, &ls) && ls.delta &&
			fabsf(ls.L.x - 10.0f / (4.0f * GL_PI) / 27.0f) < 1e-6f,
		"point light: L = I / d^2");

	/* emission: E[Le cos / (pdf_pos pdf_dir)] = power; cosine-weighted
	 * directions make every sample exactly pi Le A (per face) */
	int badp = 0;
	for (uint32_t i = 0; i < 6; i++) {
		v3 P = light_power(&tsc.s, &tsc.lights[i]);
		double s = 0.0;
		int m = 2000;
		for (int k = 0; k < m; k++) {
			struct light_emit le;
			if (!light_emit(&tsc.s, &tsc.lights[i], 0.0f, rnd(), rnd(), rnd(), rnd(), &le))
				continue;
			double cd = le.delta ? 1.0 : fabs(v3_dot(le.n, le.d));
			s += le.Le.x * cd / (le.pdf_pos * le.pdf_dir);
		}
		if (fabs(s / m - P.x) > 2e-3 * P.x)
			badp++, printf("light %u: emitted %g, power %g\n", i, s / m, P.x);
	}
	T_CHECK(badp == 0, "light_emit: %d lights whose particles do not carry their power", badp);
	T_CHECK(fabsf(light_power(&tsc.s, &tsc.lights[4]).x - 2.0f * GL_PI * tsc.lights[4].area) < 1e-4f,
		"two-sided light: power of both faces");

	/* a moving sphere light is sampled where it is at the ray's time */
	tsc.shapes[0].vel = V(0.5f, 0, 0);
	int off = 0;
	for (int i = 0; i < 100; i++) {
		float t = (float)i / 100.0f;
		if (!light_sample(&tsc.s, &tsc.lights[0], x, t, rnd(), rnd(), &ls)) {
			off++;
			continue;
		}
		v3 cc = v3_add(V(0, 0, 3), V(0.5f * t, 0, 0));
		if (fabsf(v3_len(v3_sub(ls.p, cc)) - 0.7f) > 1e-4f)
			off++;
		struct light_emit le;
		if (!light_emit(&tsc.s, &tsc.lights[0], t, rnd(), rnd(), rnd(), rnd(), &le) ||
		    fabsf(v3_len(v3_sub(le.p, cc)) - 0.7f) > 1e-4f)
			off++;
	}
	tsc.shapes[0].vel = Z;
	T_CHECK(off == 0, "moving sphere light: %d samples not on the sphere at their time", off);

	/* lookup */
	int miss = 0;
	for (uint32_t i = 0; i < tsc.s.nlights; i++) {
		const struct light *l = &tsc.lights[i];
		if (l->kind == LIGHT_POINT)
			continue;
		uint32_t prim = l->kind == LIGHT_TRI ? l->index : (PRIM_SHAPE | l->index);
		miss += light_table_find(&tsc.lt, prim) != i;
	}
	T_CHECK(miss == 0 && light_table_find(&tsc.lt, 12345) == UINT32_MAX, "emitter lookup (%d misses)", miss);
}

/* Alias table: counts of n picks against n pmf_i, chi-square at p = 1e-3. */
static void selection(void)
{
	struct itg_ctx c;
	tsc_begin();
	int nl = 40;
	for (int i = 0; i < nl; i++) {
		/* powers spanning 4 orders of magnitude, some equal */
		tsc_point(V((float)i, 0, 0), (float)(1 + (i * 37) % 11) * powf(10.0f, (float)(i % 4)));
	}
	tsc_end(&c, SMP_RANDOM, 9);
	double total = 0.0;
	for (int i = 0; i < nl; i++)
		total += tsc.lights[i].power.x;
	int bad = 0;
	for (int i = 0; i < nl; i++)
		bad += fabs(tsc.lt.pmf[i] - tsc.lights[i].power.x / total) > 1e-6;
	T_CHECK(bad == 0, "power pmf: %d lights off", bad);
	int n = t_emulated() ? 100000 : 1000000;
	static double cnt[64], cu[64];
	int wrong_pmf = 0;
	for (int k = 0; k < n; k++) {
		float pmf, pu;
		uint32_t i = light_table_pick(&tsc.lt, LSEL_POWER, rnd(), &pmf);
		uint32_t j = light_table_pick(&tsc.lt, LSEL_UNIFORM, rnd(), &pu);
		cnt[i]++;
		cu[j]++;
		wrong_pmf += pmf != tsc.lt.pmf[i] || pu != 1.0f / (float)nl || pmf != light_table_pmf(&tsc.lt, LSEL_POWER, i);
	}
	T_CHECK(wrong_pmf == 0, "pick: %d returned pmfs differ from the table", wrong_pmf);
	double chi = 0.0, chu = 0.0;
	int k = 0;
	for (int i = 0; i < nl; i++) {
		double e = n * tsc.lt.pmf[i];
		if (e < 5.0)
			continue;
		chi += (cnt[i] - e) * (cnt[i] - e) / e;
		k++;
	}
	for (int i = 0; i < nl; i++) {
		double e = (double)n / nl;
		chu += (cu[i] - e) * (cu[i] - e) / e;
	}
	/* chi-square quantiles at 1 - 1e-3 (Wilson-Hilferty) */
	double a = 2.0 / (9.0 * (k - 1)), crit = (k - 1) * pow(1.0 - a + 3.09 * sqrt(a), 3.0);
	double au = 2.0 / (9.0 * (nl - 1)), critu = (nl - 1) * pow(1.0 - au + 3.09 * sqrt(au), 3.0);
	T_CHECK(chi < crit, "alias table: chi-square %.1f >= %.1f (%d lights)", chi, crit, k);
	T_CHECK(chu < critu, "uniform pick: chi-square %.1f >= %.1f", chu, critu);

	/* the lights one estimate visits: every one at pmf 1, or the pick's */
	int range_bad = 0;
	for (int mode = 0; mode < LSEL_COUNT; mode++) {
		float u = rnd(), pmf, pick_pmf;
		uint32_t k0, k1;
		light_table_range(&tsc.lt, mode, u, &k0, &k1, &pmf);
		if (light_select_visits_all(mode)) {
			range_bad += k0 != 0 || k1 != (uint32_t)nl || pmf != 1.0f;
		} else {
			uint32_t i = light_table_pick(&tsc.lt, mode, u, &pick_pmf);
			range_bad += k0 != i || k1 != i + 1 || pmf != pick_pmf || pmf != light_table_pmf(&tsc.lt, mode, i);
		}
	}
	T_CHECK(range_bad == 0, "light_table_range: %d strategies disagree with their picks", range_bad);
	/* one more emitter offered beside the lights (light tracing's
	 * environment): 1/(n+1) uniformly, else its share of the power; with
	 * the table's pmfs scaled by 1 - p the whole still sums to 1 */
	double extra = 0.25 * total;
	float pu = light_table_extra_pmf(&tsc.lt, LSEL_UNIFORM, extra);
	float pp = light_table_extra_pmf(&tsc.lt, LSEL_POWER, extra);
	T_NEAR(pu, 1.0 / (nl + 1), 1e-7, "extra emitter, uniform: 1/(n+1)");
	T_NEAR(pp, 0.2, 1e-6, "extra emitter of a quarter of the power: 1/5 of the picks");
	T_CHECK(light_table_extra_pmf(&tsc.lt, LSEL_ALL, extra) == pp, "extra emitter: LSEL_ALL picks one as LSEL_POWER");
	double sum = pp;
	for (int i = 0; i < nl; i++)
		sum += (1.0 - pp) * light_table_pmf(&tsc.lt, LSEL_POWER, (uint32_t)i);
	T_NEAR(sum, 1.0, 1e-5, "extra emitter and lights: probabilities sum to 1");
}

/* Every strategy's --light-select name reads back as it, and nothing else
 * is a strategy. */
static void select_names(void)
{
	int bad = 0;
	for (int mode = 0; mode < LSEL_COUNT; mode++)
		bad += light_select_from_name(light_select_name(mode)) != mode;
	T_CHECK(bad == 0, "light_select names: %d do not read back", bad);
	T_CHECK(light_select_from_name("") == -1 && light_select_from_name("Power") == -1 &&
			light_select_from_name("?") == -1 && strcmp(light_select_name(LSEL_COUNT), "?") == 0 &&
			strcmp(light_select_name(-1), "?") == 0,
		"light_select names: unknown names and strategies refused");
}

/* Solid angle of the triangle with barycentric vertices (b1, b2) = q[k] of
 * triangle p0 p1 p2, seen from x (double). */
static double sub_solid_angle(v3 x, v3 p0, v3 p1, v3 p2, double q[3][2])
{
	v3 v[3];
	for (int k = 0; k < 3; k++) {
		double b1 = q[k][0], b2 = q[k][1];
		v[k] = v3_make((float)(p0.x + b1 * (p1.x - p0.x) + b2 * (p2.x - p0.x)),
			       (float)(p0.y + b1 * (p1.y - p0.y) + b2 * (p2.y - p0.y)),
			       (float)(p0.z + b1 * (p1.z - p0.z) + b2 * (p2.z - p0.z)));
	}
	return tri_solid_angle(x, v[0], v[1], v[2]);
}

/* Triangle light l seen from x: (1) its pdf integrates to 1 over the sphere
 * of directions: 4 pi E[light_pdf] over uniform directions, counting those
 * that meet the triangle, within 4 standard errors; (2) light_sample's
 * points are uniform in solid angle: the triangle cut into S*S
 * sub-triangles (barycentric grid), each holding its share of the solid
 * angle (double), chi-square at p = 1e-3 (37.7 for 15 degrees of freedom). */
static void tri_uniform(const struct light *l, v3 x, int n, const char *what)
{
	const uint32_t *t = tsc.s.tri + 3 * l->index;
	v3 p0 = tsc.s.pos[t[0]], p1 = tsc.s.pos[t[1]], p2 = tsc.s.pos[t[2]];
	v3 ng = v3_norm(v3_cross(v3_sub(p1, p0), v3_sub(p2, p0)));
	double s = 0.0, s2 = 0.0;
	for (int i = 0; i < n; i++) {
		float z = 1.0f - 2.0f * rnd(), r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * GL_PI * rnd();
		struct ray ry = { .o = x, .d = v3_make(r * cosf(phi), r * sinf(phi), z), .tmin = 0.0f, .tmax = GL_INF };
		float th, bu, bv;
		double f = 0.0;
		if (geom_tri(&ry, p0, p1, p2, &th, &bu, &bv) && v3_dot(ng, ry.d) < 0.0f)
			f = 4.0 * GL_PI * light_pdf(&tsc.s, l, x, v3_madd(x, ry.d, th), ng, 0.0f);
		s += f;
		s2 += f * f;
	}
	double mean = s / n, se = sqrt(fmax(0.0, s2 / n - mean * mean) / n);
	T_NEAR(mean, 1.0, 4.0 * se + 1e-6, "%s: the pdf integrates to 1 over the sphere of directions", what);

	enum { S = 4 };
	double cnt[S * S] = { 0 }, want[S * S];
	int k = 0, m = n / 4, miss = 0;
	double om = tri_solid_angle(x, p0, p1, p2);
	for (int i = 0; i < S; i++)
		for (int j = 0; i + j < S; j++) {
			double lo[3][2] = { { (double)i / S, (double)j / S }, { (double)(i + 1) / S, (double)j / S },
					    { (double)i / S, (double)(j + 1) / S } };
			want[k++] = sub_solid_angle(x, p0, p1, p2, lo) / om;
			if (i + j < S - 1) {
				double up[3][2] = { { (double)(i + 1) / S, (double)j / S },
						    { (double)(i + 1) / S, (double)(j + 1) / S },
						    { (double)i / S, (double)(j + 1) / S } };
				want[k++] = sub_solid_angle(x, p0, p1, p2, up) / om;
			}
		}
	for (int q = 0; q < m; q++) {
		struct light_sample ls;
		if (!light_sample(&tsc.s, l, x, 0.0f, rnd(), rnd(), &ls)) {
			miss++;
			continue;
		}
		/* barycentrics of the point (least squares in double) */
		double e1[3] = { p1.x - p0.x, p1.y - p0.y, p1.z - p0.z }, e2[3] = { p2.x - p0.x, p2.y - p0.y, p2.z - p0.z };
		double d[3] = { ls.p.x - p0.x, ls.p.y - p0.y, ls.p.z - p0.z };
		double a11 = 0, a12 = 0, a22 = 0, r1 = 0, r2 = 0;
		for (int c = 0; c < 3; c++) {
			a11 += e1[c] * e1[c], a12 += e1[c] * e2[c], a22 += e2[c] * e2[c];
			r1 += e1[c] * d[c], r2 += e2[c] * d[c];
		}
		double det = a11 * a22 - a12 * a12, b1 = (r1 * a22 - r2 * a12) / det, b2 = (r2 * a11 - r1 * a12) / det;
		int i = (int)(b1 * S), j = (int)(b2 * S);
		i = i < 0 ? 0 : i > S - 1 ? S - 1 : i;
		j = j < 0 ? 0 : j > S - 1 - i ? S - 1 - i : j;
		int upper = (b1 * S - i) + (b2 * S - j) > 1.0 && i + j < S - 1;
		/* the cell's index in the order want[] was filled */
		int idx = 0;
		for (int ii = 0; ii < i; ii++)
			idx += 2 * (S - ii) - 1;
		idx += 2 * j + upper;
		cnt[idx] += 1.0;
	}
	double chi = 0.0;
	for (int c = 0; c < S * S; c++) {
		double e = want[c] * (m - miss);
		chi += (cnt[c] - e) * (cnt[c] - e) / e;
	}
	T_CHECK(miss == 0 && chi < 37.7, "%s: uniform in solid angle (chi-square %.1f over 15 dof, %d misses)", what, chi,
		miss);
}

static void tri_solid(void)
{
	struct itg_ctx c;
	tsc_begin();
	int e = tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1));
	/* one-sided, facing -z, at z = 1 */
	tsc_tri(V(-1, -1, 1), V(-1, 1.5f, 1), V(2, -1, 1), e);
	tsc_end(&c, SMP_RANDOM, 3);
	int n = t_emulated() ? 40000 : 400000;
	/* close (about 1.7 sr: d^2/cos varies most), at a slant, and far enough
	 * that area sampling takes over (under TRI_SPH_MIN_SR = 0.05 sr) */
	tri_uniform(&tsc.lights[0], V(0.1f, 0.2f, 0.6f), n, "close triangle");
	tri_uniform(&tsc.lights[0], V(1.5f, 1.2f, 0.6f), n, "slanted triangle");
	tri_uniform(&tsc.lights[0], V(0.2f, 0.1f, -40.0f), n, "far triangle (area sampling)");
	/* the first two are above the solid angle form's floor, the last under it */
	T_CHECK(tri_solid_angle(V(1.5f, 1.2f, 0.6f), V(-1, -1, 1), V(-1, 1.5f, 1), V(2, -1, 1)) > 0.1 &&
			tri_solid_angle(V(0.2f, 0.1f, -40.0f), V(-1, -1, 1), V(-1, 1.5f, 1), V(2, -1, 1)) < 0.05,
		"the triangle cases sit on either side of TRI_SPH_MIN_SR = 0.05 sr");
}

int main(void)
{
	smp_init(&rng, SMP_RANDOM, 99, 1);
	sampling();
	tri_solid();
	selection();
	select_names();
	return t_done();
}
