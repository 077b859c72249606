/* vec.h - small 3-vector and box maths shared by every module.
 *
 * Everything is float and inline; the renderer is built with -ffp-contract=off
 * so that the same expression gives the same bits on x86, aarch64 and armv7. */
#ifndef GLINT_VEC_H
#define GLINT_VEC_H

#include <math.h>
#include <stdint.h>

#define GL_PI      3.14159265358979323846f
#define GL_INV_PI  0.31830988618379067154f
#define GL_INF     INFINITY

typedef struct { float x, y, z; } v3;

static inline v3 v3_make(float x, float y, float z) { v3 r = { x, y, z }; return r; }
static inline v3 v3_splat(float s) { return v3_make(s, s, s); }
static inline v3 v3_add(v3 a, v3 b) { return v3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline v3 v3_sub(v3 a, v3 b) { return v3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline v3 v3_mul(v3 a, v3 b) { return v3_make(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline v3 v3_scale(v3 a, float s) { return v3_make(a.x * s, a.y * s, a.z * s); }
static inline v3 v3_neg(v3 a) { return v3_make(-a.x, -a.y, -a.z); }
static inline float v3_dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline v3 v3_cross(v3 a, v3 b)
{
	return v3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float v3_len(v3 a) { return sqrtf(v3_dot(a, a)); }
static inline v3 v3_norm(v3 a) { return v3_scale(a, 1.0f / v3_len(a)); }
static inline v3 v3_min(v3 a, v3 b) { return v3_make(fminf(a.x, b.x), fminf(a.y, b.y), fminf(a.z, b.z)); }
static inline v3 v3_max(v3 a, v3 b) { return v3_make(fmaxf(a.x, b.x), fmaxf(a.y, b.y), fmaxf(a.z, b.z)); }
/* a + b*s */
static inline v3 v3_madd(v3 a, v3 b, float s) { return v3_make(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s); }
static inline float v3_get(v3 a, int axis) { return axis == 0 ? a.x : axis == 1 ? a.y : a.z; }
static inline float v3_maxc(v3 a) { return fmaxf(a.x, fmaxf(a.y, a.z)); }
static inline float v3_lum(v3 a) { return 0.2126f * a.x + 0.7152f * a.y + 0.0722f * a.z; }
static inline int v3_is_zero(v3 a) { return a.x == 0.0f && a.y == 0.0f && a.z == 0.0f; }

/* Orthonormal basis around unit n (Duff et al. 2017, "Building an
 * Orthonormal Basis, Revisited", JCGT 6(1)). */
static inline void v3_basis(v3 n, v3 *t, v3 *b)
{
	float sign = copysignf(1.0f, n.z);
	float a = -1.0f / (sign + n.z);
	float bb = n.x * n.y * a;
	*t = v3_make(1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x);
	*b = v3_make(bb, sign + n.y * n.y * a, -n.y);
}

/* Axis-aligned box. An empty box has lo = +inf, hi = -inf. */
typedef struct { v3 lo, hi; } box3;

static inline box3 box3_empty(void)
{
	box3 b = { { GL_INF, GL_INF, GL_INF }, { -GL_INF, -GL_INF, -GL_INF } };
	return b;
}
static inline box3 box3_grow(box3 b, v3 p) { b.lo = v3_min(b.lo, p); b.hi = v3_max(b.hi, p); return b; }
static inline box3 box3_union(box3 a, box3 b) { a.lo = v3_min(a.lo, b.lo); a.hi = v3_max(a.hi, b.hi); return a; }
static inline v3 box3_centre(box3 b) { return v3_scale(v3_add(b.lo, b.hi), 0.5f); }
static inline float box3_area(box3 b)
{
	v3 d = v3_sub(b.hi, b.lo);
	if (d.x < 0.0f) return 0.0f;
	return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x);
}

/* A ray; t in [tmin, tmax]. time is the shutter time in [0,1) for motion blur. */
struct ray {
	v3 o; float tmin;
	v3 d; float tmax;
	float time;
};

#endif
