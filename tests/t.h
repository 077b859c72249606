/* t.h - the test harness: checks, skips and the summary line tests/run.sh reads.
 *
 *   T_CHECK(cond, "what %d", x);   one property; failures print file:line
 *   T_NEAR(got, want, tol, "what") |got - want| <= tol
 *   T_SKIP("why");                 a property not checked here (counted)
 *   return t_done();               prints "T passed=N failed=N skipped=N"
 *
 * A check is a real property. Loops over many rays count mismatches and make
 * one check of the count. t_shared(path) finds ../shared data or returns NULL;
 * t_emulated() is true under qemu, where tests size themselves down. */
#ifndef GLINT_T_H
#define GLINT_T_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int t_pass, t_fail, t_skip;

#define T_CHECK(cond, ...)                                                        \
	do {                                                                      \
		if (cond) {                                                       \
			t_pass++;                                                 \
		} else {                                                          \
			t_fail++;                                                 \
			printf("FAIL %s:%d: ", __FILE__, __LINE__);               \
			printf(__VA_ARGS__);                                      \
			printf("\n");                                             \
		}                                                                 \
	} while (0)

#define T_NEAR(got, want, tol, ...)                                               \
	do {                                                                      \
		double t_g_ = (got), t_w_ = (want), t_t_ = (tol);                 \
		if (fabs(t_g_ - t_w_) <= t_t_) {                                  \
			t_pass++;                                                 \
		} else {                                                          \
			t_fail++;                                                 \
			printf("FAIL %s:%d: got %.9g want %.9g (tol %.3g): ",    \
			       __FILE__, __LINE__, t_g_, t_w_, t_t_);             \
			printf(__VA_ARGS__);                                      \
			printf("\n");                                             \
		}                                                                 \
	} while (0)

#define T_SKIP(...)                                                               \
	do {                                                                      \
		t_skip++;                                                         \
		printf("SKIP %s:%d: ", __FILE__, __LINE__);                       \
		printf(__VA_ARGS__);                                              \
		printf("\n");                                                     \
	} while (0)

static inline int t_done(void)
{
	printf("T passed=%d failed=%d skipped=%d\n", t_pass, t_fail, t_skip);
	return t_fail ? 1 : 0;
}

/* Least-squares slope of y against x (e.g. log error against log N). */
static inline double t_slope(const double *x, const double *y, int n)
{
	double mx = 0, my = 0, sxy = 0, sxx = 0;
	for (int i = 0; i < n; i++) { mx += x[i] / n; my += y[i] / n; }
	for (int i = 0; i < n; i++) { sxy += (x[i] - mx) * (y[i] - my); sxx += (x[i] - mx) * (x[i] - mx); }
	return sxy / sxx;
}

static inline int t_emulated(void)
{
	const char *e = getenv("GLINT_EMULATED");
	return e && *e && strcmp(e, "0") != 0;
}

/* Path of a file under the shared folder (GLINT_SHARED, default ../shared),
 * or NULL when it is not there. The buffer is static. */
static inline const char *t_shared(const char *rel)
{
	static char buf[4096];
	const char *root = getenv("GLINT_SHARED");
	if (!root || !*root)
		root = "../shared";
	snprintf(buf, sizeof buf, "%s/%s", root, rel);
	FILE *f = fopen(buf, "rb");
	if (!f)
		return NULL;
	fclose(f);
	return buf;
}

#endif
