/* test_corner.c - spawned rays at concave corners, where a path's vertex on
 * one wall lies within rounding of the next wall (interreflection in sponza
 * was measured 4-6 % brighter than an independent renderer where walls meet,
 * and ray offsets were the first suspect).
 *
 * A closed cubic room of 12 triangles, turned to a random orientation (its
 * planes are not axis-aligned, so every coordinate rounds), of side 1e-3..1e4
 * and up to 100 sides from the origin, traced through the accelerator the
 * renderer uses. Hits are aimed within 1e-7..1e-2 of a side from an edge or a
 * corner of the room. The room is convex, so visibility is known exactly:
 *   - a ray spawned off a wall into the room never escapes it (escape);
 *   - a shadow ray from a wall to a point inside the room is never occluded
 *     (over-occlusion: black pixels in corners);
 *   - a shadow ray from a wall to a point outside is always occluded (leak:
 *     light from outside a closed room, the sponza suspect).
 * With Moller-Trumbore (the default triangle test) a ray that leaves through
 * an edge of the room can pass the crack between two triangles: those are
 * counted apart (cracks), the watertight build must have none.
 * The same vertices are tried with the offsets glint used before (1e-6 +
 * 8e-6 max|p| along the normal, shadow rays to 1 - 1e-4 of the length, hit
 * point o + t d), for the record. */
#include "tscene.h"
#include "../src/ray.h"
#ifndef GLINT_WATERTIGHT
#define GLINT_WATERTIGHT 0
#endif

#define TRND_SEED 777u
#include "trnd.h"

/* The room: centre c, half side h, axes ax[3]. */
struct room { v3 c, ax[3]; float h; };

static v3 room_point(const struct room *r, float a, float b, float d)   /* local coordinates in [-1, 1] */
{
	return v3_add(r->c, v3_add(v3_scale(r->ax[0], a * r->h),
				   v3_add(v3_scale(r->ax[1], b * r->h), v3_scale(r->ax[2], d * r->h))));
}

static void room_build(struct room *r, struct itg_ctx *c)
{
	tsc_begin();
	int m = tsc_mat(MAT_DIFFUSE, v3_splat(0.5f), v3_splat(0), v3_splat(0));
	v3 P[8];
	for (int i = 0; i < 8; i++)
		P[i] = room_point(r, i & 1 ? 1.0f : -1.0f, i & 2 ? 1.0f : -1.0f, i & 4 ? 1.0f : -1.0f);
	static const int face[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
					 { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
	for (int f = 0; f < 6; f++)
		tsc_quad(P[face[f][0]], P[face[f][1]], P[face[f][2]], P[face[f][3]], m);
	tsc_end(c, SMP_RANDOM, 1);
}

/* Local coordinates of q in the room (units of h), in long double. */
static void room_local(const struct room *r, v3 q, long double *l)
{
	for (int k = 0; k < 3; k++)
		l[k] = (((long double)q.x - r->c.x) * r->ax[k].x + ((long double)q.y - r->c.y) * r->ax[k].y +
			((long double)q.z - r->c.z) * r->ax[k].z) / r->h;
}

/* Whether ray a leaves the room (from inside) within 1e-4 h of one of its
 * edges or of a face's diagonals (the quads' triangles meet on one): Moller-Trumbore, the default triangle test, can let such a ray
 * through the crack between two triangles (the watertight test cannot). */
static int exits_at_edge(const struct room *r, const struct ray *a)
{
	long double o[3], q[3], d[3], t = 1e30L;
	room_local(r, a->o, o);
	room_local(r, v3_add(a->o, a->d), q);
	for (int k = 0; k < 3; k++) {
		d[k] = q[k] - o[k];
		if (d[k] != 0)
			t = fminl(t, ((d[k] > 0 ? 1 : -1) - o[k]) / d[k]);
	}
	long double e[3];
	int face = 0;
	for (int k = 0; k < 3; k++) {
		e[k] = o[k] + t * d[k];
		if (fabsl(e[k]) > fabsl(e[face]))
			face = k;
	}
	long double u = e[(face + 1) % 3], v = e[(face + 2) % 3];
	return fabsl(1 - fabsl(u)) < 1e-4L || fabsl(1 - fabsl(v)) < 1e-4L || fabsl(u - v) < 1e-4L ||
	       fabsl(u + v) < 1e-4L;
}

/* The offsets before this change, for the record. */
static struct ray old_spawn(v3 p, v3 ng, v3 d)
{
	float m = fmaxf(fabsf(p.x), fmaxf(fabsf(p.y), fabsf(p.z))), e = 1e-6f + 8e-6f * m;
	struct ray r = { v3_madd(p, ng, v3_dot(d, ng) >= 0.0f ? e : -e), 0.0f, d, GL_INF, 0.0f };
	return r;
}
static struct ray old_spawn_to(v3 p, v3 ng, v3 q)
{
	struct ray r = old_spawn(p, ng, v3_sub(q, p));
	v3 d = v3_sub(q, r.o);
	float len = v3_len(d);
	r.d = v3_scale(d, 1.0f / len);
	r.tmax = len * (1.0f - 1e-4f);
	return r;
}

struct counts { int rays, escape, over, leak, crack; };

/* Counts a failure, or a crack when the ray leaves through an edge and the
 * triangle test is not watertight. */
static void count(struct counts *c, int *what, int failed, const struct room *r, const struct ray *a)
{
	if (!failed)
		return;
	if (!GLINT_WATERTIGHT && exits_at_edge(r, a))
		c->crack++;
	else
		(*what)++;
}

static void corners(int trials, struct counts *now, struct counts *old)
{
	struct itg_ctx c;
	memset(now, 0, sizeof *now);
	memset(old, 0, sizeof *old);
	for (int k = 0; k < trials; k++) {
		struct room r;
		r.h = 0.5f * rnd_log(-3, 4);
		r.c = rnd() < 0.3f ? v3_splat(0.0f) : v3_scale(rnd_dir(), 2 * r.h * rnd_log(-2, 2));
		r.ax[0] = rnd_dir();
		v3_basis(r.ax[0], &r.ax[1], &r.ax[2]);
		room_build(&r, &c);
		/* a point on a wall near an edge (two coordinates near +-1) or a
		 * corner (three) */
		float l[3];
		int wall = (int)(3 * rnd()) % 3, corner = rnd() < 0.5f;
		for (int i = 0; i < 3; i++)
			l[i] = 2 * rnd() - 1;
		float sgn = rnd() < 0.5f ? -1.0f : 1.0f;
		l[wall] = sgn;
		for (int i = 0; i < 3; i++) {
			if (i == wall || (!corner && i == (wall + 1) % 3))
				continue;
			l[i] = (l[i] < 0 ? -1.0f : 1.0f) * (1.0f - rnd_log(-7, -2));
		}
		v3 aim = room_point(&r, l[0], l[1], l[2]);
		v3 from = room_point(&r, 0.8f * (2 * rnd() - 1), 0.8f * (2 * rnd() - 1), 0.8f * (2 * rnd() - 1));
		struct ray cr = tsc_ray(from, aim);
		struct hit h;
		if (!accel_intersect(&tsc.acc, &cr, &h))
			continue;
		struct surf sf;
		geom_surface(&tsc.s, &cr, &h, &sf);
		v3 p_old = v3_madd(cr.o, cr.d, h.t);
		for (int j = 0; j < 4; j++) {
			/* into the room: a direction on the wall's inner side */
			v3 d = rnd_dir();
			if (v3_dot(d, sf.ng) < 0.0f)
				d = v3_neg(d);
			if (j == 0)   /* grazing, along the wall towards the corner */
				d = v3_norm(v3_madd(d, sf.ng, -v3_dot(d, sf.ng) * (1.0f - 1e-3f)));
			v3 inside = room_point(&r, 0.95f * (2 * rnd() - 1), 0.95f * (2 * rnd() - 1), 0.95f * (2 * rnd() - 1));
			/* outside, on the wall's inner side, beyond the room's diameter:
			 * the path to it crosses another wall */
			v3 dout = rnd_dir();
			if (v3_dot(dout, sf.ng) < 0.0f)
				dout = v3_neg(dout);
			v3 out = v3_madd(sf.p, dout, 3.5f * r.h * (1.0f + rnd()));
			struct hit h2;
			struct ray a = ray_spawn(&sf, d, 0.0f), b = ray_spawn_to(&sf, inside, 0.0f),
				   o = ray_spawn_to(&sf, out, 0.0f);
			struct ray a0 = old_spawn(p_old, sf.ng, d), b0 = old_spawn_to(p_old, sf.ng, inside),
				   o0 = old_spawn_to(p_old, sf.ng, out);
			now->rays++;
			old->rays++;
			count(now, &now->escape, !accel_intersect(&tsc.acc, &a, &h2), &r, &a);
			count(now, &now->over, accel_occluded(&tsc.acc, &b), &r, &b);
			count(now, &now->leak, !accel_occluded(&tsc.acc, &o), &r, &o);
			count(old, &old->escape, !accel_intersect(&tsc.acc, &a0, &h2), &r, &a0);
			count(old, &old->over, accel_occluded(&tsc.acc, &b0), &r, &b0);
			count(old, &old->leak, !accel_occluded(&tsc.acc, &o0), &r, &o0);
		}
	}
}

int main(void)
{
	struct counts now, old;
	corners(t_emulated() ? 300 : 6000, &now, &old);
	printf("# concave corners: %d rays of each kind; escapes %d, shadow rays within the room occluded %d, shadow "
	       "rays out of it not occluded %d, through an edge crack of the triangle test %d (old offsets: %d, %d, %d, "
	       "%d)\n", now.rays, now.escape, now.over, now.leak, now.crack, old.escape, old.over, old.leak, old.crack);
	T_CHECK(now.escape == 0, "%d of %d rays spawned into a closed room escaped it", now.escape, now.rays);
	T_CHECK(now.over == 0, "%d of %d shadow rays between points of a convex room were occluded", now.over, now.rays);
	T_CHECK(now.leak == 0, "%d of %d shadow rays out of a closed room were not occluded", now.leak, now.rays);
	return t_done();
}
