/* metric.h - error of an image against a reference, for the speed/accuracy
 * charts and the convergence tests.
 *
 *   struct metric m; metric_compare(img, ref, w, h, &m);
 *
 * RMSE over all channels; relMSE (mean of (x-r)^2 / (r^2 + eps), eps = 1e-2,
 * so dark pixels do not dominate; Rousselle et al. 2011); the mean radiance
 * of each image (a bias shows as a mean offset); NaN/Inf count (a broken
 * sample must not hide in an average). */
#ifndef GLINT_METRIC_H
#define GLINT_METRIC_H

#include <stddef.h>
#include "err.h"

struct metric {
	double rmse, relmse;
	double mean, mean_ref;     /* mean over pixels and channels */
	size_t nonfinite;          /* NaN or infinite channels in the image */
};

void metric_compare(const float *img, const float *ref, int w, int h, struct metric *m);
/* Mean of channel c (0..2) over the patch [x0,x1) x [y0,y1). */
double metric_patch_mean(const float *img, int w, int x0, int y0, int x1, int y1, int c);

/* glint diff IMAGE.pfm REFERENCE.pfm: prints one `DIFF rmse=.. relmse=..` line. */
int metric_main(int argc, char **argv, struct rt_err *e);

#endif
