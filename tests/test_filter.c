/* test_filter.c - pixel filters sampled by their own distribution: support,
 * mean and variance against the closed forms, over a stratified set. */
#include "t.h"
#include "../src/filter.h"
#include "../src/smp.h"

static void moments(int kind, double *mx, double *vx, double *vr, double *rmax, int n)
{
	double sx = 0, sxx = 0, srr = 0;
	*rmax = 0;
	for (int i = 0; i < n; i++) {
		/* a 2D stratified grid: the moments converge fast */
		int side = (int)sqrt((double)n);
		float u1 = ((float)(i % side) + 0.5f) / (float)side, u2 = ((float)(i / side) + 0.5f) / (float)side;
		float dx, dy;
		filter_offset(kind, u1, u2, &dx, &dy);
		double r2 = (double)dx * dx + (double)dy * dy;
		sx += dx, sxx += (double)dx * dx, srr += r2;
		if (kind == FILTER_GAUSS ? sqrt(r2) > *rmax : fmax(fabs(dx), fabs(dy)) > *rmax)
			*rmax = kind == FILTER_GAUSS ? sqrt(r2) : fmax(fabs(dx), fabs(dy));
	}
	*mx = sx / n;
	*vx = sxx / n - *mx * *mx;
	*vr = srr / n;
}

int main(void)
{
	int n = 1000 * 1000;
	double m, v, r2, rmax;
	moments(FILTER_BOX, &m, &v, &r2, &rmax, n);
	T_NEAR(m, 0.0, 1e-4, "box: centred");
	T_NEAR(v, 1.0 / 12.0, 1e-4, "box: variance 1/12 px^2 per axis");
	T_CHECK(rmax <= 0.5, "box: inside the pixel (%g)", rmax);
	moments(FILTER_TENT, &m, &v, &r2, &rmax, n);
	T_NEAR(m, 0.0, 1e-4, "tent: centred");
	T_NEAR(v, 1.0 / 6.0, 1e-4, "tent: variance 1/6 px^2 per axis");
	T_CHECK(rmax <= 1.0, "tent: radius 1 (%g)", rmax);
	moments(FILTER_GAUSS, &m, &v, &r2, &rmax, n);
	double s2 = 2.0 * FILTER_GAUSS_SIGMA * FILTER_GAUSS_SIGMA;
	double a = FILTER_GAUSS_RADIUS * FILTER_GAUSS_RADIUS / s2;
	double want = s2 * (1.0 - (1.0 + a) * exp(-a)) / (1.0 - exp(-a));
	T_NEAR(m, 0.0, 1e-4, "gauss: centred");
	T_NEAR(r2, want, 1e-3, "gauss: E[r^2] of the truncated 2D Gaussian");
	T_CHECK(rmax <= FILTER_GAUSS_RADIUS + 1e-5, "gauss: cut at %g (%g)", FILTER_GAUSS_RADIUS, rmax);
	/* the inverse CDF is monotone, so stratified inputs stay stratified */
	int mono = 1;
	for (int i = 1; i < 1000; i++)
		if (filter_tent((float)i / 1000.0f) < filter_tent((float)(i - 1) / 1000.0f))
			mono = 0;
	T_CHECK(mono, "tent inverse CDF is monotone");
	T_CHECK(filter_from_name("tent") == FILTER_TENT && filter_from_name("gaussian") < 0, "names");
	return t_done();
}
