/* test_precision.c - geometry at any scale: the float ray/sphere test
 * against a long-double reference, and spawned rays (ray.h) that never find
 * the surface they leave, over primitives of size 1e-3..1e6 placed up to 1e6
 * from the origin.
 *
 * Tolerances are in ulps of the scale of a query (the largest magnitude it
 * computes with: |o| + |c| + r + the distance), the only unit in which a
 * float test can be held to anything: a ray 1e6 away aimed within 1e-3 of a
 * sphere's rim is a grazing ray in float whatever the algorithm. */
#include "t.h"
#include "../src/geom.h"
#include "../src/ray.h"
#include "../src/accel.h"

typedef long double ld;
#define EPS 0x1p-24L

#ifndef TP_SEED
#define TP_SEED 12345u
#endif
#define TRND_SEED TP_SEED
#include "trnd.h"

/* Reference sphere test from the same float inputs in long double: nearest
 * root >= 0, and the miss distance (|l| - r: > 0 a miss by that much). */
static int ref_sphere(v3 o, v3 d, v3 c, float r, ld *t, ld *miss)
{
	ld f[3] = { (ld)o.x - c.x, (ld)o.y - c.y, (ld)o.z - c.z }, D[3] = { d.x, d.y, d.z };
	ld a = D[0] * D[0] + D[1] * D[1] + D[2] * D[2], fd = f[0] * D[0] + f[1] * D[1] + f[2] * D[2];
	ld l2 = 0, f2 = 0;
	for (int i = 0; i < 3; i++) {
		ld l = f[i] - D[i] * fd / a;
		l2 += l * l;
		f2 += f[i] * f[i];
	}
	*miss = sqrtl(l2) - r;
	ld disc = (ld)r * r - l2;
	if (disc < 0)
		return 0;
	ld sq = sqrtl(a * disc), q = -fd + (fd > 0 ? -sq : sq);
	ld t0 = q / a, t1 = q != 0 ? (f2 - (ld)r * r) / q : t0;
	if (t0 > t1) { ld x = t0; t0 = t1; t1 = x; }
	if (t0 >= 0) { *t = t0; return 1; }
	if (t1 >= 0) { *t = t1; return 1; }
	return 0;
}

/* The textbook quadratic, to show that the reference check can fail. */
static int naive_sphere(const struct ray *r, v3 c, float rad, float *t)
{
	v3 f = v3_sub(r->o, c);
	float b = v3_dot(f, r->d), cc = v3_dot(f, f) - rad * rad, disc = b * b - cc;
	if (disc < 0.0f)
		return 0;
	float s = sqrtf(disc), t0 = -b - s, t1 = -b + s;
	*t = t0 >= 0.0f ? t0 : t1;
	return *t >= 0.0f;
}

/* Random rays from up to 1e6 away at spheres of radius 1e-3..1e6 centred up
 * to 1e6 from the origin, aimed within 1.5 r of the centre. */
static void sphere_reference(int n)
{
	int disagree = 0, naive_disagree = 0, t_bad = 0, hits = 0;
	double worst = 0;
	for (int k = 0; k < n; k++) {
		float r = rnd_log(-3, 6);
		v3 c = rnd() < 0.3f ? v3_splat(0.0f) : v3_scale(rnd_dir(), rnd_log(-3, 6));
		float dist = rnd_log(-3, 6);
		v3 o = v3_add(c, v3_scale(rnd_dir(), dist));
		v3 d = v3_norm(v3_sub(v3_add(c, v3_scale(rnd_dir(), 1.5f * r * rnd())), o));
		struct shape sp = { SHAPE_SPHERE, 0, c, r, { 0, 0, 0 }, { 0, 0, 0 } };
		struct ray ry = { o, 0.0f, d, GL_INF, 0.0f };
		float t = 0.0f, tn = 0.0f;
		int hf = geom_shape(&ry, &sp, &t), hn = naive_sphere(&ry, c, r, &tn);
		ld tr = 0, miss = 0;
		int hr = ref_sphere(o, d, c, r, &tr, &miss);
		ld scale = (ld)geom_absmax(o) + geom_absmax(c) + r + dist;
		int clear = fabsl(miss) > 8 * EPS * scale;   /* not grazing to within 8 ulps */
		if (clear && hn != hr)
			naive_disagree++;
		if (clear && hf != hr)
			disagree++;
		/* t where the ray is clear of grazing by a margin that keeps dt/dl small */
		if (hf && hr && miss < -0.01L * r) {
			hits++;
			double e = (double)(fabsl((ld)t - tr) / (EPS * scale));
			worst = e > worst ? e : worst;
			if (e > 16)
				t_bad++;
		}
	}
	printf("# sphere vs long double: %d rays, %d hits; hit/miss disagree beyond 8 ulps: %d (textbook "
	       "quadratic: %d); t error up to %.1f ulps of the scale\n", n, hits, disagree, naive_disagree, worst);
	T_CHECK(disagree == 0, "sphere test disagrees with the reference on %d of %d rays", disagree, n);
	T_CHECK(t_bad == 0, "t off by more than 16 ulps of the scale on %d of %d hits", t_bad, hits);
	T_CHECK(naive_disagree > 0, "the textbook quadratic should fail this check (it disagreed on %d)", naive_disagree);
}

/* One primitive in a scene of its own, for geom_surface. */
static struct {
	struct scene s;
	v3 pos[3];
	uint32_t tri[3];
	uint16_t tri_mat[1];
	struct shape sh[1];
} one;

enum { K_TRI, K_SPHERE, K_DISK, K_N };
static const char *kind_name[K_N] = { "triangle", "sphere", "disk" };

/* A primitive of size `size` about `centre`. */
static void one_make(int kind, v3 centre, float size)
{
	memset(&one, 0, sizeof one);
	one.s.pos = one.pos;
	one.s.tri = one.tri;
	one.s.tri_mat = one.tri_mat;
	one.s.shapes = one.sh;
	if (kind == K_TRI) {
		for (int i = 0; i < 3; i++) {
			one.pos[i] = v3_add(centre, v3_scale(rnd_dir(), size));
			one.tri[i] = (uint32_t)i;
		}
		one.s.npos = 3;
		one.s.ntris = 1;
	} else {
		one.sh[0].kind = kind == K_SPHERE ? SHAPE_SPHERE : SHAPE_DISK;
		one.sh[0].c = centre;
		one.sh[0].r = size;
		one.sh[0].n = rnd_dir();
		one.s.nshapes = 1;
	}
}

/* Signed distance of q from the primitive's surface in long double (> 0 on
 * the side of the unit normal n the point was offset to; spheres: outside). */
static ld side(int kind, v3 q, v3 n)
{
	if (kind == K_SPHERE) {
		v3 c = one.sh[0].c;
		ld dx = (ld)q.x - c.x, dy = (ld)q.y - c.y, dz = (ld)q.z - c.z;
		ld out = sqrtl(dx * dx + dy * dy + dz * dz) - one.sh[0].r;
		ld nc = (ld)n.x * dx + (ld)n.y * dy + (ld)n.z * dz;   /* n points outwards? */
		return nc > 0 ? out : -out;
	}
	v3 p0 = kind == K_TRI ? one.pos[0] : one.sh[0].c;
	ld m[3];
	if (kind == K_TRI) {
		ld e1[3] = { (ld)one.pos[1].x - p0.x, (ld)one.pos[1].y - p0.y, (ld)one.pos[1].z - p0.z };
		ld e2[3] = { (ld)one.pos[2].x - p0.x, (ld)one.pos[2].y - p0.y, (ld)one.pos[2].z - p0.z };
		m[0] = e1[1] * e2[2] - e1[2] * e2[1];
		m[1] = e1[2] * e2[0] - e1[0] * e2[2];
		m[2] = e1[0] * e2[1] - e1[1] * e2[0];
	} else {
		m[0] = one.sh[0].n.x; m[1] = one.sh[0].n.y; m[2] = one.sh[0].n.z;
	}
	ld len = sqrtl(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
	ld dist = (((ld)q.x - p0.x) * m[0] + ((ld)q.y - p0.y) * m[1] + ((ld)q.z - p0.z) * m[2]) / len;
	return (m[0] * n.x + m[1] * n.y + m[2] * n.z) > 0 ? dist : -dist;
}

/* The float tests on the one primitive: Moller-Trumbore and the watertight
 * test for a triangle (either may be the accelerator's), geom_shape else. */
static int one_hit(int kind, const struct ray *r, float *t)
{
	float u, v;
	if (kind != K_TRI)
		return geom_shape(r, &one.sh[0], t);
	float t2;
	int a = geom_tri(r, one.pos[0], one.pos[1], one.pos[2], t, &u, &v);
	int b = accel_tri_watertight(r, one.pos[0], one.pos[1], one.pos[2], &t2, &u, &v);
	if (b && (!a || t2 < *t))
		*t = t2;
	return a || b;
}

/* |e1| |e2| / |e1 x e2|: 1 / sin of the angle at p0; how much a test's t
 * error grows on a sliver. */
static float tri_cond(void)
{
	v3 e1 = v3_sub(one.pos[1], one.pos[0]), e2 = v3_sub(one.pos[2], one.pos[0]);
	return v3_len(e1) * v3_len(e2) / v3_len(v3_cross(e1, e2));
}

/* A spawned ray self-intersects when its origin is on the wrong side of the
 * surface it leaves, or when the float test finds that surface nearer than
 * half the true distance (planes: at all; the far side of a sphere from
 * inside is a true hit at t = 2 r |cos|). */
static int self_hit(int kind, const struct surf *sf, v3 d)
{
	struct ray r = ray_spawn(sf, d, 0.0f);
	v3 n = v3_dot(d, sf->ng) >= 0.0f ? sf->ng : v3_neg(sf->ng);
	if (!(side(kind, r.o, n) > 0))
		return 1;
	float t = 0.0f;
	if (!one_hit(kind, &r, &t))
		return 0;
	if (kind != K_SPHERE)
		return 1;
	ld tr = 0, miss = 0;
	if (!ref_sphere(r.o, r.d, one.sh[0].c, one.sh[0].r, &tr, &miss))
		return 1;
	return (ld)t < 0.5L * tr;
}

/* Hits on primitives of size 1e-3..1e6 up to 1e6 from the origin, seen from
 * up to 1e3 sizes away; from each, rays leaving on both sides, grazing ones
 * included. no_err: the same with the surface's err set to 0, the bare
 * integer-space step of Waechter and Binder. */
static void self_intersection(int trials, int no_err, int *bad, int *rays)
{
	for (int kind = 0; kind < K_N; kind++) {
		bad[kind] = rays[kind] = 0;
		for (int k = 0; k < trials; k++) {
			float size = rnd_log(-3, 6);
			v3 centre = rnd() < 0.3f ? v3_splat(0.0f) : v3_scale(rnd_dir(), rnd_log(-3, 6));
			if (size < 1e-4f * geom_absmax(centre))
				continue;   /* fewer than ~2000 ulps across: below float's resolution */
			one_make(kind, centre, size);
			/* the wall case, a third of the time: the hit near the origin,
			 * far closer to it than the primitive's own magnitudes (the
			 * near side of a sphere centred at r n, a triangle or disk
			 * around the origin at 1e3 of its size) */
			int wall = kind != K_DISK ? rnd() < 0.33f : 0;
			float near = size * rnd_log(-6, -1);
			v3 aim;
			if (wall && kind == K_SPHERE) {
				v3 n = rnd_dir(), w = rnd_dir();
				one.sh[0].c = v3_scale(n, size);
				aim = v3_madd(one.sh[0].c, v3_norm(v3_madd(v3_neg(n), v3_norm(v3_madd(w, n, -v3_dot(w, n))),
									   near / size)), size);
			} else if (wall) {
				one_make(K_TRI, v3_scale(rnd_dir(), 0.1f * size), size);
				float b1 = rnd(), b2 = rnd();
				if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
				v3 e1 = v3_sub(one.pos[1], one.pos[0]), e2 = v3_sub(one.pos[2], one.pos[0]);
				/* the point of the plane nearest the origin, moved a little */
				v3 nn = v3_norm(v3_cross(e1, e2));
				v3 o0 = v3_scale(nn, v3_dot(one.pos[0], nn));
				aim = v3_add(o0, v3_scale(v3_sub(v3_add(v3_scale(e1, b1), v3_scale(e2, b2)),
								 v3_scale(v3_add(e1, e2), 1.0f / 3)), near / size));
			} else if (kind == K_TRI) {
				float b1 = rnd(), b2 = rnd();
				if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
				aim = v3_add(one.pos[0], v3_add(v3_scale(v3_sub(one.pos[1], one.pos[0]), b1),
								  v3_scale(v3_sub(one.pos[2], one.pos[0]), b2)));
			} else if (kind == K_DISK) {
				v3 w = rnd_dir(), n = one.sh[0].n;
				aim = v3_madd(one.sh[0].c, v3_norm(v3_madd(w, n, -v3_dot(w, n))), 0.9f * size * rnd());
			} else {
				aim = v3_madd(one.sh[0].c, rnd_dir(), 0.9f * size);
			}
			if (wall)
				size = near;   /* the camera as close as the hit is to the origin */
			v3 from = v3_madd(aim, rnd_dir(), size * rnd_log(-2, 3));
			struct ray r = { from, 0.0f, v3_norm(v3_sub(aim, from)), GL_INF, 0.0f };
			struct hit h;
			if (!geom_brute_intersect(&one.s, &r, &h))
				continue;
			struct surf sf;
			geom_surface(&one.s, &r, &h, &sf);
			if (no_err)
				sf.err = 0.0f;
			for (int j = 0; j < 8; j++) {
				v3 d = rnd_dir();
				if (j == 0)   /* grazing */
					d = v3_norm(v3_madd(d, sf.ng, -v3_dot(d, sf.ng) * (1.0f - 1e-3f)));
				rays[kind]++;
				if (self_hit(kind, &sf, d)) {
					bad[kind]++;
					if (getenv("DBG") && !no_err) {
						struct ray rr = ray_spawn(&sf, d, 0.0f);
						float tt = -1;
						int hh = one_hit(kind, &rr, &tt);
						v3 nn = v3_dot(d, sf.ng) >= 0.0f ? sf.ng : v3_neg(sf.ng);
						printf("DBG %s wall %d size %g p %g %g %g |v| %g err %g d.n %g side %Lg hit %d t %g cond %g\n",
						       kind_name[kind], wall, size, sf.p.x, sf.p.y, sf.p.z, geom_tri_scale(one.pos[0], one.pos[1], one.pos[2]),
						       sf.err, v3_dot(d, sf.ng), side(kind, rr.o, nn), hh, tt, tri_cond());
					}
				}
			}
		}
	}
}

static void spawned_rays(int trials)
{
	int bad[K_N], bare[K_N], n[K_N], nb[K_N];
	uint32_t seed = rng;
	self_intersection(trials, 0, bad, n);
	rng = seed;   /* the same rays again */
	self_intersection(trials, 1, bare, nb);
	for (int kind = 0; kind < K_N; kind++) {
		printf("# %s: %d spawned rays, %d self-intersect (without err, bare integer steps: %d)\n",
		       kind_name[kind], n[kind], bad[kind], bare[kind]);
		T_CHECK(bad[kind] == 0, "%s: %d of %d spawned rays find the surface they leave", kind_name[kind],
			bad[kind], n[kind]);
	}
	T_CHECK(bare[K_SPHERE] > 0, "a big sphere needs the err term: the bare step should fail there");
}

/* Shadow rays to a point on an area light (the far end of ray_spawn_to_surface)
 * never stop on the light itself, and still stop on an occluder just in
 * front of it (at 64 err, and 64 ulps of the length: closer than that the
 * occluder cannot be told from the light in float). Triangle lights here are
 * not slivers (1 / sin of the angle at p0 at most 32): a test's t error on a
 * triangle grows with it, and seen from hundreds of its sizes away a sliver
 * of 1 / sin = 300 misplaces itself by more than RAY_TMAX_ULPS (ray.h). */
static void shadow_ends(int trials)
{
	int self = 0, missed = 0, n = 0;
	for (int kind = 0; kind < K_N; kind++) {
		for (int k = 0; k < trials; k++) {
			float size = rnd_log(-3, 6);
			v3 centre = rnd() < 0.3f ? v3_splat(0.0f) : v3_scale(rnd_dir(), rnd_log(-3, 6));
			if (size < 1e-4f * geom_absmax(centre))
				continue;   /* fewer than ~2000 ulps across: below float's resolution */
			one_make(kind, centre, size);
			if (kind == K_TRI && tri_cond() > 32.0f)
				continue;   /* slivers: below */
			v3 aim = kind == K_TRI ? v3_scale(v3_add(one.pos[0], v3_add(one.pos[1], one.pos[2])), 1.0f / 3)
					       : v3_madd(one.sh[0].c, rnd_dir(), 0.5f * size);
			v3 from = v3_madd(aim, rnd_dir(), size * rnd_log(-2, 3));
			struct ray r = { from, 0.0f, v3_norm(v3_sub(aim, from)), GL_INF, 0.0f };
			struct hit h;
			if (!geom_brute_intersect(&one.s, &r, &h))
				continue;
			struct surf lt, x;
			geom_surface(&one.s, &r, &h, &lt);
			/* the shading point: a surface through `from` facing the light point */
			x.p = from;
			x.ng = v3_neg(r.d);
			x.err = geom_err(geom_absmax(from));
			if (v3_len(v3_sub(lt.p, from)) < 128 * (x.err + lt.err))
				continue;   /* closer to the light than float can place either */
			struct ray sh = ray_spawn_to_surface(&x, lt.p, lt.ng, lt.err, 0.0f);
			float t = 0.0f;
			n++;
			if (one_hit(kind, &sh, &t))
				self++;
			/* a disk in front of the light point, across the ray, at 64 err */
			float gap = 64 * lt.err + 64 * geom_err(sh.tmax);
			if (gap < 0.5f * sh.tmax) {
				struct shape occ = { SHAPE_DISK, 0, v3_madd(sh.o, sh.d, sh.tmax - gap), 0.01f * sh.tmax,
						     sh.d, { 0, 0, 0 } };
				occ.r = fmaxf(occ.r, gap);
				if (!geom_shape(&sh, &occ, &t))
					missed++;
			}
		}
	}
	printf("# shadow rays to area-light points: %d, %d stop on the light, %d miss an occluder in front\n", n,
	       self, missed);
	T_CHECK(self == 0, "%d of %d shadow rays hit the light they aim at", self, n);
	T_CHECK(missed == 0, "%d of %d shadow rays miss an occluder just in front of the light", missed, n);
}

int main(void)
{
	int emu = t_emulated();
	sphere_reference(emu ? 20000 : 400000);
	spawned_rays(emu ? 2000 : 40000);
	shadow_ends(emu ? 1000 : 20000);
	return t_done();
}
