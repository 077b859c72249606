/* bench_rays.h - the benchmark ray sets of BENCH.md, exactly.
 *
 * Shared by `glint bench` (bench.c) and the Embree peer (tests/embree_peer.c)
 * so that both trace the very same rays. Everything is computed in double and
 * stored as float32 records of 8 floats (the .rays file record):
 *
 *   org x y z, dir x y z, tnear, tfar
 *
 *   struct bench_rays b;
 *   bench_rays_init(&b, &pos[0].x, npos, 3, 1024, 1024, NULL, NULL);  // default view
 *   bench_rays_primary(&b, pixel, rec);                  // pixel = y * W + x
 *   // for each primary ray that hit (t, triangle v0 v1 v2), in primary order:
 *   bench_rays_bounce(&b, pixel, rec, t, v0, v1, v2, out);
 *   bench_rays_shadow(&b, rec, t, v0, v1, v2, out);
 *
 * The view (BENCH.md "Ray sets"): C and R from the bounding box of all
 * vertices, eps = 1e-4 R; the default camera looks at C from the 3/4 view
 * e = (sin45 cos30, sin30, cos45 cos30) at distance R / sin 20deg, vertical FOV
 * 40deg, light Lp = C + R (-0.6, 1.5, 0.9). camera[7] = eye xyz, look-at xyz,
 * vfov degrees, and light[3] replace them (interior views).
 *
 * Secondary rays start at O = P + eps n, P = org + t dir from the float
 * record (what a tracer has), n the unit geometric normal of the hit triangle
 * facing the incoming ray. Bounce: cosine-weighted about n with
 * h = splitmix64(0x5EED1234 ^ splitmix64(pixel)), r1 = u01(h),
 * r2 = u01(splitmix64(h)), in the orthonormal basis of Duff et al. 2017
 * (JCGT 6(1), "Building an Orthonormal Basis, Revisited"): local x, y, z =
 * b1, b2, n, with sign = (n.z < 0 ? -1 : 1), so n.z = -0 counts as positive
 * (copysign would differ there; the published bounce checksums need this
 * one). Shadow: towards Lp, tfar = |Lp - O| - eps.
 *
 * This file depends on the C library only (no glint types) so that any
 * tracer can compile it. */
#ifndef GLINT_BENCH_RAYS_H
#define GLINT_BENCH_RAYS_H

#include <stddef.h>
#include <stdint.h>

#define BENCH_RAYS_SEED 0x5EED1234u
#define BENCH_RAYS_TFAR 1e30f
#define BENCH_RAYS_VFOV 40.0   /* the default view's, degrees */

struct bench_rays {
	int w, h;
	double lo[3], hi[3];      /* bounding box of the vertices */
	double c[3], r, eps;      /* centre, half diagonal, offset */
	double eye[3], fwd[3], right[3], up[3];
	double tan_half;          /* tan(vfov / 2) */
	double light[3];          /* Lp */
};

/* xyz: npos points, `stride` floats apart (3 for packed xyz). camera and
 * light may be NULL (default view). Returns 0, or -1 when there are no
 * vertices or the view is degenerate (eye == look, looking straight up). */
int bench_rays_init(struct bench_rays *b, const float *xyz, size_t npos, size_t stride, int w, int h,
		    const double *camera, const double *light);

/* Turns the camera about its forward axis so that `up` (any length) is up
 * on the image, as a renderer's camera up vector; bench_rays_init uses
 * +Y. -1 when the camera looks along up. */
int bench_rays_orient(struct bench_rays *b, const double up[3]);

void bench_rays_primary(const struct bench_rays *b, uint32_t pixel, float rec[8]);
void bench_rays_bounce(const struct bench_rays *b, uint32_t pixel, const float prim[8], float t,
		       const float v0[3], const float v1[3], const float v2[3], float rec[8]);
void bench_rays_shadow(const struct bench_rays *b, const float prim[8], float t,
		       const float v0[3], const float v1[3], const float v2[3], float rec[8]);

/* Vigna's splitmix64 finaliser applied to x + golden gamma (one step of the
 * generator seeded with x). */
uint64_t bench_rays_splitmix64(uint64_t x);
/* Top 53 bits as a double in [0, 1). */
static inline double bench_rays_u01(uint64_t h) { return (double)(h >> 11) * (1.0 / 9007199254740992.0); }

#endif
