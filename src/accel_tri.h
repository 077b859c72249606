/* accel_tri.h - the triangle tests of the kernels, internal to accel*.c:
 * Möller-Trumbore (the default: geom_tri's arithmetic, operation for
 * operation, so every kernel's hits are brute force's bits) and the
 * watertight test of Woop, Benthin, Wald 2013 (-DGLINT_WATERTIGHT=1), each
 * as one scalar form and one template for the SIMD widths (the width idiom
 * is accel_node.h's: ACCEL_DEFINE_<STEP>(W, V, M) defines stem_w##W). */
#ifndef GLINT_ACCEL_TRI_H
#define GLINT_ACCEL_TRI_H

#include "accel.h"
#include "../simd/simd.h"

#if GLINT_WATERTIGHT
#define WATERTIGHT 1
#else
#define WATERTIGHT 0
#endif

/* Triangle k of the scene with the reference test (bit-identical to brute force). */
static inline int accel_tri_ref(const struct scene *s, const struct ray *r, uint32_t k,
				float *t, float *u, float *v)
{
	const uint32_t *i = s->tri + 3 * k;
	return geom_tri(r, s->pos[i[0]], s->pos[i[1]], s->pos[i[2]], t, u, v);
}

/* Woop, Benthin, Wald 2013: shear and scale space so that the ray is the +z
 * axis, then the 2D edge functions U, V, W of the sheared vertices decide
 * inside / outside with a consistent sign on shared edges, so no ray passes
 * between two triangles that share an edge. Edge functions that come out
 * exactly 0 are recomputed in double (the paper's fallback), so that a hit
 * exactly on an edge is decided the same way from both sides. The public
 * accel_tri_watertight is this function. */
static inline int tri_wt_1(const struct ray *r, v3 p0, v3 p1, v3 p2, float *t, float *u, float *v)
{
	v3 ad = v3_make(fabsf(r->d.x), fabsf(r->d.y), fabsf(r->d.z));
	int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
	int kx = kz == 2 ? 0 : kz + 1, ky = kx == 2 ? 0 : kx + 1;
	float dz = v3_get(r->d, kz);
	if (dz < 0.0f) { int tmp = kx; kx = ky; ky = tmp; }
	float sx = v3_get(r->d, kx) / dz, sy = v3_get(r->d, ky) / dz, sz = 1.0f / dz;
	v3 a = v3_sub(p0, r->o), b = v3_sub(p1, r->o), c = v3_sub(p2, r->o);
	float az = v3_get(a, kz), bz = v3_get(b, kz), cz = v3_get(c, kz);
	float ax = v3_get(a, kx) - sx * az, ay = v3_get(a, ky) - sy * az;
	float bx = v3_get(b, kx) - sx * bz, by = v3_get(b, ky) - sy * bz;
	float cx = v3_get(c, kx) - sx * cz, cy = v3_get(c, ky) - sy * cz;
	float U = cx * by - cy * bx, V = ax * cy - ay * cx, W = bx * ay - by * ax;
	if (U == 0.0f || V == 0.0f || W == 0.0f) {
		U = (float)((double)cx * (double)by - (double)cy * (double)bx);
		V = (float)((double)ax * (double)cy - (double)ay * (double)cx);
		W = (float)((double)bx * (double)ay - (double)by * (double)ax);
	}
	if ((U < 0.0f || V < 0.0f || W < 0.0f) && (U > 0.0f || V > 0.0f || W > 0.0f))
		return 0;
	float det = U + V + W;
	if (det == 0.0f)
		return 0;
	float tt = (U * (sz * az) + V * (sz * bz) + W * (sz * cz)) / det;
	if (!(tt >= r->tmin && tt <= r->tmax))
		return 0;
	*t = tt;
	*u = V / det;
	*v = W / det;
	return 1;
}

/* The watertight test's per-ray set-up (Woop, Benthin, Wald 2013, and
 * tri_wt_1's, operation for operation): kz the axis of the
 * largest |d|, kx and ky the next two (swapped when d[kz] < 0, so that the
 * winding is kept), and the shear s = (d[kx] / d[kz], d[ky] / d[kz],
 * 1 / d[kz]) that makes the ray the +z axis. */
struct wt_ray { int k[3]; float s[3]; };

static inline void wt_ray_init(struct wt_ray *w, v3 d)
{
	v3 ad = v3_make(fabsf(d.x), fabsf(d.y), fabsf(d.z));
	int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
	int kx = kz == 2 ? 0 : kz + 1, ky = kx == 2 ? 0 : kx + 1;
	float dz = v3_get(d, kz);
	if (dz < 0.0f) { int tmp = kx; kx = ky; ky = tmp; }
	w->k[0] = kx; w->k[1] = ky; w->k[2] = kz;
	w->s[0] = v3_get(d, kx) / dz; w->s[1] = v3_get(d, ky) / dz; w->s[2] = 1.0f / dz;
}

/* Möller-Trumbore on W = 4, 8 or 16 lanes (tri_mt_w4, _w8, _w16): up to 4 triangles against
 * one ray, or one triangle against a packet. geom_tri's operations in
 * geom_tri's order, so each lane gives its bits; the rejections are written
 * as geom_tri's (NaN passes them, as there). Returns the lane mask.
 * tri_mt_origin_w<W> makes the terms that hang on the origin and the triangle
 * only (tvec = o - v0, qvec = tvec x e1, e2 . qvec), tri_mt_dir_w<W> the rest, so
 * that rays from one point can make the first once per triangle
 * (accel_packet.c's one-point leaves). */
#define ACCEL_DEFINE_TRI_MT(W, V, M)                                                                \
static inline void tri_mt_origin_w##W(V v0x, V v0y, V v0z, V e1x, V e1y, V e1z, V e2x, V e2y, V e2z, \
				 V ox, V oy, V oz, V tv[3], V q[3], V *tq)                          \
{                                                                                                   \
	tv[0] = V##_sub(ox, v0x); tv[1] = V##_sub(oy, v0y); tv[2] = V##_sub(oz, v0z);               \
	q[0] = V##_sub(V##_mul(tv[1], e1z), V##_mul(tv[2], e1y));                                   \
	q[1] = V##_sub(V##_mul(tv[2], e1x), V##_mul(tv[0], e1z));                                   \
	q[2] = V##_sub(V##_mul(tv[0], e1y), V##_mul(tv[1], e1x));                                   \
	*tq = V##_add(V##_add(V##_mul(e2x, q[0]), V##_mul(e2y, q[1])), V##_mul(e2z, q[2]));         \
}                                                                                                   \
static inline int tri_mt_dir_w##W(V e1x, V e1y, V e1z, V e2x, V e2y, V e2z, const V tv[3], const V q[3], \
			     V tq, V dx, V dy, V dz, V tmin, V tmax, V *t, V *u, V *v)              \
{                                                                                                   \
	V pvx = V##_sub(V##_mul(dy, e2z), V##_mul(dz, e2y));                                        \
	V pvy = V##_sub(V##_mul(dz, e2x), V##_mul(dx, e2z));                                        \
	V pvz = V##_sub(V##_mul(dx, e2y), V##_mul(dy, e2x));                                        \
	V det = V##_add(V##_add(V##_mul(e1x, pvx), V##_mul(e1y, pvy)), V##_mul(e1z, pvz));          \
	V inv = V##_div(V##_set1(1.0f), det);                                                       \
	V uu = V##_mul(V##_add(V##_add(V##_mul(tv[0], pvx), V##_mul(tv[1], pvy)), V##_mul(tv[2], pvz)), inv); \
	V vv = V##_mul(V##_add(V##_add(V##_mul(dx, q[0]), V##_mul(dy, q[1])), V##_mul(dz, q[2])), inv); \
	V tt = V##_mul(tq, inv);                                                                    \
	V zero = V##_set1(0.0f), one = V##_set1(1.0f);                                              \
	M rej = M##_or(M##_or(V##_lt(uu, zero), V##_gt(uu, one)),                                   \
		       M##_or(V##_lt(vv, zero), V##_gt(V##_add(uu, vv), one)));                     \
	M ok = M##_and(M##_and(V##_ne(det, zero), V##_ge(tt, tmin)), V##_le(tt, tmax));             \
	*t = tt; *u = uu; *v = vv;                                                                  \
	return M##_movemask(M##_andnot(ok, rej));                                                   \
}                                                                                                   \
static inline int tri_mt_w##W(V v0x, V v0y, V v0z, V e1x, V e1y, V e1z, V e2x, V e2y, V e2z,        \
		       V ox, V oy, V oz, V dx, V dy, V dz, V tmin, V tmax, V *t, V *u, V *v)        \
{                                                                                                   \
	V tv[3], q[3], tq;                                                                          \
	tri_mt_origin_w##W(v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, ox, oy, oz, tv, q, &tq);    \
	return tri_mt_dir_w##W(e1x, e1y, e1z, e2x, e2y, e2z, tv, q, tq, dx, dy, dz, tmin, tmax, t, u, v); \
}
ACCEL_DEFINE_TRI_MT(4, vf4, vm4)
ACCEL_DEFINE_TRI_MT(8, vf8, vm8)
ACCEL_DEFINE_TRI_MT(16, vf16, vm16)

/* The watertight test (accel_tri_watertight's operations in its order, so
 * each lane gives its bits) on W = 4 or 8 lanes (tri_wt_w4, tri_wt_w8): up to W triangles, f[0..9)
 * = v0, v1, v2 (x, y, z each: the mesh's own vertices, not edges, so that a
 * vertex shared by two triangles gives both the same sheared point), against
 * one ray of shear w (origin o[i] = origin[w->k[i]], s[i] = w->s[i], splats).
 * Lanes with an edge function exactly 0 recompute the three in double, as
 * the paper (and accel_tri_watertight) does. */
#define ACCEL_DEFINE_TRI_WT(W, V, M)                                                                \
static inline int tri_wt_w##W(const V f[9], const V o[3], const V sh[3], const int k[3], V tmin, V tmax, \
		       V *t, V *u, V *v)                                                            \
{                                                                                                   \
	int kx = k[0], ky = k[1], kz = k[2];                                                        \
	V az = V##_sub(f[kz], o[2]), bz = V##_sub(f[3 + kz], o[2]), cz = V##_sub(f[6 + kz], o[2]);  \
	V ax = V##_sub(V##_sub(f[kx], o[0]), V##_mul(sh[0], az));                                   \
	V ay = V##_sub(V##_sub(f[ky], o[1]), V##_mul(sh[1], az));                                   \
	V bx = V##_sub(V##_sub(f[3 + kx], o[0]), V##_mul(sh[0], bz));                               \
	V by = V##_sub(V##_sub(f[3 + ky], o[1]), V##_mul(sh[1], bz));                               \
	V cx = V##_sub(V##_sub(f[6 + kx], o[0]), V##_mul(sh[0], cz));                               \
	V cy = V##_sub(V##_sub(f[6 + ky], o[1]), V##_mul(sh[1], cz));                               \
	V U = V##_sub(V##_mul(cx, by), V##_mul(cy, bx));                                            \
	V W0 = V##_sub(V##_mul(ax, cy), V##_mul(ay, cx));                                           \
	V W1 = V##_sub(V##_mul(bx, ay), V##_mul(by, ax));                                           \
	V zero = V##_set1(0.0f);                                                                    \
	int zm = M##_movemask(M##_or(M##_or(V##_eq(U, zero), V##_eq(W0, zero)), V##_eq(W1, zero))); \
	if (zm) {                                                                                   \
		float e[6][W], r[3][W];                                                             \
		V##_storeu(e[0], ax); V##_storeu(e[1], ay); V##_storeu(e[2], bx);                   \
		V##_storeu(e[3], by); V##_storeu(e[4], cx); V##_storeu(e[5], cy);                   \
		V##_storeu(r[0], U); V##_storeu(r[1], W0); V##_storeu(r[2], W1);                    \
		for (int j = 0; j < W; j++) {                                                       \
			if (!(zm >> j & 1))                                                         \
				continue;                                                           \
			double dax = e[0][j], day = e[1][j], dbx = e[2][j], dby = e[3][j];          \
			double dcx = e[4][j], dcy = e[5][j];                                        \
			r[0][j] = (float)(dcx * dby - dcy * dbx);                                   \
			r[1][j] = (float)(dax * dcy - day * dcx);                                   \
			r[2][j] = (float)(dbx * day - dby * dax);                                   \
		}                                                                                   \
		U = V##_loadu(r[0]); W0 = V##_loadu(r[1]); W1 = V##_loadu(r[2]);                    \
	}                                                                                           \
	M rej = M##_and(M##_or(M##_or(V##_lt(U, zero), V##_lt(W0, zero)), V##_lt(W1, zero)),        \
			M##_or(M##_or(V##_gt(U, zero), V##_gt(W0, zero)), V##_gt(W1, zero)));       \
	V det = V##_add(V##_add(U, W0), W1);                                                        \
	V T = V##_add(V##_add(V##_mul(U, V##_mul(sh[2], az)), V##_mul(W0, V##_mul(sh[2], bz))),     \
		      V##_mul(W1, V##_mul(sh[2], cz)));                                             \
	V tt = V##_div(T, det);                                                                     \
	M ok = M##_and(M##_and(V##_ne(det, zero), V##_ge(tt, tmin)), V##_le(tt, tmax));             \
	*t = tt; *u = V##_div(W0, det); *v = V##_div(W1, det);                                      \
	return M##_movemask(M##_andnot(ok, rej));                                                   \
}
ACCEL_DEFINE_TRI_WT(4, vf4, vm4)
ACCEL_DEFINE_TRI_WT(8, vf8, vm8)

#endif
