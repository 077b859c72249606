/* bench_rays.c - BENCH.md's ray sets (see bench_rays.h). */
#include "bench_rays.h"
#include <math.h>

#define BR_PI 3.14159265358979323846

static void d3_set(double o[3], double x, double y, double z) { o[0] = x; o[1] = y; o[2] = z; }
static double d3_dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void d3_cross(const double a[3], const double b[3], double o[3])
{
	double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
	d3_set(o, x, y, z);
}
static double d3_norm(double a[3])
{
	double l = sqrt(d3_dot(a, a));
	if (l > 0.0) {
		a[0] /= l; a[1] /= l; a[2] /= l;
	}
	return l;
}

uint64_t bench_rays_splitmix64(uint64_t x)
{
	uint64_t z = x + 0x9E3779B97F4A7C15ull;
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}

int bench_rays_init(struct bench_rays *b, const float *xyz, size_t npos, size_t stride, int w, int h,
		    const double *camera, const double *light)
{
	if (!npos || w <= 0 || h <= 0)
		return -1;
	b->w = w;
	b->h = h;
	for (int k = 0; k < 3; k++) {
		b->lo[k] = INFINITY;
		b->hi[k] = -INFINITY;
	}
	for (size_t i = 0; i < npos; i++)
		for (int k = 0; k < 3; k++) {
			double v = xyz[i * stride + (size_t)k];
			if (v < b->lo[k]) b->lo[k] = v;
			if (v > b->hi[k]) b->hi[k] = v;
		}
	double d[3];
	for (int k = 0; k < 3; k++) {
		b->c[k] = 0.5 * (b->lo[k] + b->hi[k]);
		d[k] = b->hi[k] - b->lo[k];
	}
	b->r = 0.5 * sqrt(d3_dot(d, d));
	b->eps = 1e-4 * b->r;
	double vfov;
	if (camera) {
		d3_set(b->eye, camera[0], camera[1], camera[2]);
		d3_set(b->fwd, camera[3] - camera[0], camera[4] - camera[1], camera[5] - camera[2]);
		if (d3_norm(b->fwd) == 0.0)
			return -1;
		vfov = camera[6];
	} else {
		double s45 = sin(BR_PI / 4), c45 = cos(BR_PI / 4), s30 = sin(BR_PI / 6), c30 = cos(BR_PI / 6);
		double e[3] = { s45 * c30, s30, c45 * c30 };
		double dist = b->r / sin(20.0 * BR_PI / 180.0);
		for (int k = 0; k < 3; k++) {
			b->eye[k] = b->c[k] + e[k] * dist;
			b->fwd[k] = -e[k];
		}
		vfov = BENCH_RAYS_VFOV;
	}
	if (light)
		d3_set(b->light, light[0], light[1], light[2]);
	else
		d3_set(b->light, b->c[0] - 0.6 * b->r, b->c[1] + 1.5 * b->r, b->c[2] + 0.9 * b->r);
	b->tan_half = tan(0.5 * vfov * BR_PI / 180.0);
	static const double yup[3] = { 0.0, 1.0, 0.0 };
	return bench_rays_orient(b, yup);
}

int bench_rays_orient(struct bench_rays *b, const double up[3])
{
	d3_cross(b->fwd, up, b->right);
	if (d3_norm(b->right) == 0.0)
		return -1;
	d3_cross(b->right, b->fwd, b->up);
	return 0;
}

static void put(float rec[8], const double o[3], const double d[3], double tnear, double tfar)
{
	for (int k = 0; k < 3; k++) {
		rec[k] = (float)o[k];
		rec[3 + k] = (float)d[k];
	}
	rec[6] = (float)tnear;
	rec[7] = (float)tfar;
}

void bench_rays_primary(const struct bench_rays *b, uint32_t pixel, float rec[8])
{
	int x = (int)(pixel % (uint32_t)b->w), y = (int)(pixel / (uint32_t)b->w);
	double sx = (2.0 * (x + 0.5) / b->w - 1.0) * b->tan_half * (double)b->w / (double)b->h;
	double sy = (1.0 - 2.0 * (y + 0.5) / b->h) * b->tan_half;
	double d[3];
	for (int k = 0; k < 3; k++)
		d[k] = b->fwd[k] + sx * b->right[k] + sy * b->up[k];
	d3_norm(d);
	put(rec, b->eye, d, 0.0, BENCH_RAYS_TFAR);
}

/* O = P + eps n with n facing the primary ray; returns n in nout. */
static void origin(const struct bench_rays *b, const float prim[8], float t, const float v0[3],
		   const float v1[3], const float v2[3], double o[3], double n[3])
{
	double e1[3], e2[3], dir[3];
	for (int k = 0; k < 3; k++) {
		e1[k] = (double)v1[k] - v0[k];
		e2[k] = (double)v2[k] - v0[k];
		dir[k] = prim[3 + k];
	}
	d3_cross(e1, e2, n);
	if (d3_norm(n) == 0.0) {   /* degenerate triangle: back along the ray */
		d3_set(n, -dir[0], -dir[1], -dir[2]);
		d3_norm(n);
	}
	if (d3_dot(n, dir) >= 0.0)
		d3_set(n, -n[0], -n[1], -n[2]);
	for (int k = 0; k < 3; k++)
		o[k] = (double)prim[k] + (double)t * dir[k] + b->eps * n[k];
}

void bench_rays_bounce(const struct bench_rays *b, uint32_t pixel, const float prim[8], float t,
		       const float v0[3], const float v1[3], const float v2[3], float rec[8])
{
	double o[3], n[3];
	origin(b, prim, t, v0, v1, v2, o, n);
	uint64_t h = bench_rays_splitmix64((uint64_t)BENCH_RAYS_SEED ^ bench_rays_splitmix64(pixel));
	double r1 = bench_rays_u01(h), r2 = bench_rays_u01(bench_rays_splitmix64(h));
	double phi = 2.0 * BR_PI * r1, sr = sqrt(r2);
	double lx = cos(phi) * sr, ly = sin(phi) * sr, lz = sqrt(1.0 - r2);
	/* Duff et al. 2017, listing 3, with sign = -1 only for n.z < 0: a normal
	 * with n.z = -0 (common on axis-aligned walls after the flip) takes the
	 * +1 branch. copysign would give another (equally valid) basis, and
	 * other rays than the published checksums were made with. */
	double sign = n[2] < 0.0 ? -1.0 : 1.0;
	double a = -1.0 / (sign + n[2]);
	double bb = n[0] * n[1] * a;
	double tv[3] = { 1.0 + sign * n[0] * n[0] * a, sign * bb, -sign * n[0] };
	double bv[3] = { bb, sign + n[1] * n[1] * a, -n[1] };
	double d[3];
	for (int k = 0; k < 3; k++)
		d[k] = lx * tv[k] + ly * bv[k] + lz * n[k];
	put(rec, o, d, 0.0, BENCH_RAYS_TFAR);
}

void bench_rays_shadow(const struct bench_rays *b, const float prim[8], float t,
		       const float v0[3], const float v1[3], const float v2[3], float rec[8])
{
	double o[3], n[3], d[3];
	origin(b, prim, t, v0, v1, v2, o, n);
	for (int k = 0; k < 3; k++)
		d[k] = b->light[k] - o[k];
	double len = d3_norm(d);
	put(rec, o, d, 0.0, len - b->eps);
}
