/* test_metric.c - the error metrics behind the charts. */
#include "t.h"
#include "../src/metric.h"

int main(void)
{
	float ref[3 * 4] = { 1, 1, 1, 0, 0, 0, 2, 2, 2, 0.5f, 0.5f, 0.5f };
	float img[3 * 4];
	struct metric m;
	memcpy(img, ref, sizeof img);
	metric_compare(img, ref, 2, 2, &m);
	T_CHECK(m.rmse == 0.0 && m.relmse == 0.0 && m.nonfinite == 0, "an image against itself");
	for (int i = 0; i < 12; i++)
		img[i] = ref[i] + 0.5f;
	metric_compare(img, ref, 2, 2, &m);
	T_NEAR(m.rmse, 0.5, 1e-9, "constant offset: rmse is the offset");
	T_NEAR(m.mean - m.mean_ref, 0.5, 1e-6, "a bias shows as a mean offset");
	double want = 0.25 * ((1 / 1.01) + (1 / 0.01) + (1 / 4.01) + (1 / 0.26)) / 4 * 4 / 4;
	T_NEAR(m.relmse, want, 1e-6, "relMSE = mean d^2/(r^2+0.01)");
	img[4] = NAN;
	img[7] = INFINITY;
	metric_compare(img, ref, 2, 2, &m);
	T_CHECK(m.nonfinite == 2, "NaN and Inf are counted, not averaged: %zu", m.nonfinite);
	T_NEAR(m.rmse, 0.5, 1e-9, "finite channels still measured");
	T_NEAR(metric_patch_mean(ref, 2, 0, 0, 2, 1, 0), 0.5, 0, "patch mean of the top row");
	T_NEAR(metric_patch_mean(ref, 2, 0, 0, 2, 2, 1), 0.875, 0, "patch mean of all");
	return t_done();
}
