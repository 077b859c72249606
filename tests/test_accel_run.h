/* test_accel_run.h - the 4-wide kernels (single, packet, stream; fast and
 * compact) against the reference binary traversal ray by ray, and against
 * brute force on a subset; quantized boxes against exact boxes. Included by
 * test_accel.c (synthetic scenes, the Cornell box), test_accel_stream.c and
 * a program per shared mesh (test_accel_teapot.c, _bunny.c, _sponza.c). */
#ifndef TEST_ACCEL_RUN_H
#define TEST_ACCEL_RUN_H

#include "test_accel_util.h"
#include "../simd/simd.h"   /* GLINT_SIMD_FTZ */
#include <float.h>

#ifndef GLINT_WATERTIGHT
#define GLINT_WATERTIGHT 0
#endif

/* armv7 NEON flushes denormals: results may differ in the last bits there.
 * With GLINT_WATERTIGHT the kernels use another triangle test than the
 * reference: hits then agree to 1e-5 and may differ on edges. */
#if GLINT_SIMD_FTZ || GLINT_WATERTIGHT
#define T_EXACT 0
#else
#define T_EXACT 1
#endif

/* Random-family rays per shared mesh (teapot, bunny, sponza) natively:
 * 1500 of each of ray_family's 8 families (i % 8), every one through every
 * kernel, mode and layout against the reference. The families differ in
 * cost: the axis-parallel one (two zero direction components, which do not
 * cull: accel_node.h's slab test) visits most of a mesh's tree and took 95%
 * of the single-ray time on the bunny, so this count sets these tests'
 * time (10^5 rays: 38 s on the bunny). Each of these mutations of the
 * kernels fails every mesh program at this count (AVX-512 build): near and
 * far planes swapped in the single-ray box test (8-bit nodes; decoded top
 * nodes), the last lane of a closest-hit or an any-hit packet dropped, the
 * last triangle of a leaf skipped (packet leaves, one-point packet leaves,
 * 8-wide single-ray leaves, 3-triangle groups in every kernel), the tie
 * rule reversed in packets, t < tmax for t <= tmax in the triangle test,
 * the last ray of a block traversal leaf's list skipped or kept out of a
 * child, a frustum built from the wrong 1/d, an upper quantized plane one
 * step low; t > tmin for t >= tmin and t0 < t1 for t0 <= t1 in the box
 * test, which random rays meet by chance only, fail through the "ends"
 * rays below. */
#define MESH_RANDOM 12000

/* A triangle hit within 1e-4 (barycentric) of an edge. */
static inline int hit_on_edge(const struct hit *h)
{
	return h->prim != PRIM_NONE && !(h->prim & PRIM_SHAPE) &&
	       fminf(fminf(h->u, h->v), 1.0f - h->u - h->v) < 1e-4f;
}

/* Watertight vs Möller-Trumbore: same t to 1e-5 whatever the prim (shared
 * edges), or a hit/miss difference on an edge or at t = tmin / tmax (the two
 * tests' t differ in the last bits). */
static inline int wt_ok(const struct ray *r, const struct hit *got, const struct hit *want)
{
	if (!GLINT_WATERTIGHT)
		return 0;
	/* t's error grows with the origin's distance, not with t itself */
	float scale = fabsf(want->t) + v3_len(r->o) / v3_len(r->d);
	if (got->prim != PRIM_NONE && want->prim != PRIM_NONE && fabsf(got->t - want->t) <= 1e-5f * scale)
		return 1;
	const struct hit *h = got->prim != PRIM_NONE ? got : want;
	if (fabsf(h->t - r->tmax) <= 1e-4f * fabsf(r->tmax) || fabsf(h->t - r->tmin) <= 1e-4f * (fabsf(r->tmin) + 1e-3f))
		return 1;
	return hit_on_edge(got) || hit_on_edge(want);
}

/* Whether point p is in a leaf referencing triangle tri that is reached
 * through decoded boxes that all contain p: what a ray hitting tri at p
 * needs of the tree. */
static int point_found(const struct accel *acc, v3 p, uint32_t tri)
{
	uint32_t stack[4 * BVH_DEPTH_MAX + 4];
	int sp = 0;
	stack[sp++] = 0;
	while (sp > 0) {
		const struct bvh_qnode *n = &acc->qnodes[stack[--sp]];
		for (int c = 0; c < 4; c++) {
			uint32_t ref = n->child[c];
			if (ref == BVH_EMPTY)
				continue;
			box3 d = bvh_qdecode(n, c);
			if (p.x < d.lo.x || p.y < d.lo.y || p.z < d.lo.z || p.x > d.hi.x || p.y > d.hi.y || p.z > d.hi.z)
				continue;
			if (!(ref & BVH_LEAF)) {
				stack[sp++] = ref;
				continue;
			}
			uint32_t f = ref & ~BVH_LEAF, cnt = bvh_qcount(n, c);
			if (acc->leaf) {
				const struct bvh_fleaf *fl = (const struct bvh_fleaf *)(const void *)(acc->leaf + f);
				f = fl->first;
				cnt = fl->count;
			}
			for (uint32_t j = f; j < f + cnt; j++)
				if (acc->prim_index[j] == tri)
					return 1;
		}
	}
	return 0;
}

/* The tree over the leaves: every triangle in at least one leaf (exactly
 * one without spatial splits), never twice in one, acc.nrefs references in
 * all, leaves of 1..4 (compact) or 1..8 (fast) whose fast vertex table
 * holds their exact vertices; decoded child boxes contain the exact boxes
 * (union of the padded triangle boxes below) when no triangle is split,
 * and with splits too every point sampled on a triangle is found in one of
 * its leaves through boxes that contain it (point_found). */
static void check_qtree(const char *name, const struct accel *acc, const struct scene *s)
{
	uint32_t nq = acc->nqnodes;
	int split = acc->nrefs != s->ntris;
	box3 *exact = malloc((nq ? nq : 1) * sizeof *exact);
	uint32_t *seen = calloc(s->ntris ? s->ntris : 1, sizeof *seen);
	long refs = 0, lost = 0, points = 0;
	v3 pad = v3_splat(bvh_pad(s));
	long bad_box = 0, bad_leaf = 0, bad_ref = 0, planes = 0;
	/* children have larger indices (breadth-first): go backwards */
	for (uint32_t i = nq; i-- > 0;) {
		const struct bvh_qnode *n = &acc->qnodes[i];
		box3 nb = box3_empty();
		for (int c = 0; c < 4; c++) {
			uint32_t ref = n->child[c];
			if (ref == BVH_EMPTY)
				continue;
			box3 cb = box3_empty();
			if (ref & BVH_LEAF) {
				uint32_t f = ref & ~BVH_LEAF, cnt = bvh_qcount(n, c);
				const struct bvh_fleaf *fl = NULL;
				if (acc->leaf) {   /* fast: the record's range and vertex table */
					fl = (const struct bvh_fleaf *)(const void *)(acc->leaf + f);
					f = fl->first;
					cnt = fl->count;
					if (cnt < 1 || cnt > BVH_LEAF_MAX || fl->nverts > 3 * cnt) { bad_leaf++; continue; }
					const float *V = bvh_fleaf_verts(fl);
					if (V[3 * fl->nverts] != 0.0f)
						bad_leaf++;
				}
				for (uint32_t j = f; j < f + cnt; j++) {
					if (j >= acc->nrefs) { bad_leaf++; continue; }
					uint32_t k = acc->prim_index[j];
					if (k >= s->ntris) { bad_leaf++; continue; }
					seen[k]++, refs++;
					for (uint32_t jj = f; jj < j; jj++)
						bad_leaf += acc->prim_index[jj] == k;
					for (int v = 0; v < 3; v++) {
						v3 p = s->pos[s->tri[3 * k + v]];
						cb = box3_grow(cb, p);
						if (fl) {   /* the table holds this very vertex, bit for bit */
							uint32_t jj = j - f;
							uint8_t ix = bvh_fleaf_idx(fl)[12 * (jj / 4) + 4 * (uint32_t)v + jj % 4];
							const float *q = bvh_fleaf_verts(fl) + 3 * ix;
							if (ix >= fl->nverts || memcmp(q, &p, sizeof p))
								bad_leaf++;
						}
					}
				}
				cb.lo = v3_sub(cb.lo, pad);
				cb.hi = v3_add(cb.hi, pad);
			} else if (ref <= i || ref >= nq) {
				bad_ref++;
				continue;
			} else {
				cb = exact[ref];
			}
			box3 d = bvh_qdecode(n, c);
			planes += 6;
			if (split)   /* the exact boxes are the clipped ones: points below */
				continue;
			bad_box += (d.lo.x > cb.lo.x) + (d.lo.y > cb.lo.y) + (d.lo.z > cb.lo.z) +
				   (d.hi.x < cb.hi.x) + (d.hi.y < cb.hi.y) + (d.hi.z < cb.hi.z);
			nb = box3_union(nb, cb);
		}
		exact[i] = nb;
	}
	for (uint32_t k = 0; k < s->ntris; k++)
		bad_leaf += split ? seen[k] < 1 : seen[k] != 1;
	bad_leaf += refs != (long)acc->nrefs;
	/* vertices, edge midpoints, centroid and three inner points */
	static const float bary[10][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { .5f, .5f, 0 }, { 0, .5f, .5f },
					   { .5f, 0, .5f }, { 1 / 3.f, 1 / 3.f, 1 / 3.f }, { .8f, .1f, .1f },
					   { .1f, .8f, .1f }, { .1f, .1f, .8f } };
	for (uint32_t k = 0; k < s->ntris && nq; k++) {
		v3 a = s->pos[s->tri[3 * k]], b = s->pos[s->tri[3 * k + 1]], c = s->pos[s->tri[3 * k + 2]];
		for (int j = 0; j < 10; j++, points++)
			lost += !point_found(acc, v3_add(v3_add(v3_scale(a, bary[j][0]), v3_scale(b, bary[j][1])),
							 v3_scale(c, bary[j][2])), k);
	}
	T_CHECK(lost == 0, "%s/%s/%s: %ld of %ld points on triangles not found in their leaves", name,
		accel_layout_name(acc->layout), accel_quality_name(acc->quality), lost, points);
	T_CHECK(bad_box == 0, "%s/%s/%s: %ld of %ld decoded planes cut into the exact box", name,
		accel_layout_name(acc->layout), accel_quality_name(acc->quality), bad_box, planes);
	T_CHECK(bad_leaf == 0 && bad_ref == 0, "%s/%s/%s: leaves hold each triangle %s (%ld bad), refs (%ld bad)",
		name, accel_layout_name(acc->layout), accel_quality_name(acc->quality), split ? "once or more" : "once",
		bad_leaf, bad_ref);
	/* the fast layout's decoded top: a quarter of the nodes (the plan has the
	 * room), each the 8-bit planes' decode, bit for bit (armv7 NEON: but for
	 * values it flushes to 0), an empty slot's box inverted and infinite;
	 * none for the compact layout */
	long bad_top = 0;
	for (uint32_t i = 0; i < acc->nqplanes; i++)
		for (int c = 0; c < 4; c++) {
			box3 d = bvh_qdecode(&acc->qnodes[i], c);
			if (acc->qnodes[i].child[c] == BVH_EMPTY)
				d = box3_empty();
			const float want[6] = { d.lo.x, d.hi.x, d.lo.y, d.hi.y, d.lo.z, d.hi.z };
			for (int k = 0; k < 6; k++) {
				float got = acc->qplanes[24 * (size_t)i + 4 * (size_t)k + (size_t)c];
				bad_top += !(got == want[k] || (fabsf(got) < FLT_MIN && fabsf(want[k]) < FLT_MIN));
			}
		}
	uint32_t want_top = acc->layout == ACCEL_FAST ? nq / 4 : 0;
	T_CHECK(acc->nqplanes == want_top && bad_top == 0, "%s/%s/%s: %u decoded nodes of %u (want %u), %ld planes differ",
		name, accel_layout_name(acc->layout), accel_quality_name(acc->quality), acc->nqplanes, nq, want_top,
		bad_top);
	free(exact);
	free(seen);
}

/* Coherent rays: a pinhole camera over the scene box (BENCH.md's default
 * view), rows of 4 pixel quads; and shadow rays from their hits to a point. */
static void coherent_rays(const struct accel *ref, box3 bb, struct ray *rays, int w, int h, struct ray *shadow)
{
	v3 C = box3_centre(bb);
	float R = v3_len(v3_sub(bb.hi, bb.lo)) * 0.5f;
	v3 e = v3_make(0.6123724f, 0.5f, 0.6123724f);
	v3 eye = v3_add(C, v3_scale(e, R / 0.34202014f)), fwd = v3_neg(e);
	v3 right = v3_norm(v3_cross(fwd, v3_make(0, 1, 0))), up = v3_cross(right, fwd);
	float tf = tanf(20.0f * GL_PI / 180.0f);
	v3 lp = v3_add(C, v3_scale(v3_make(-0.6f, 1.5f, 0.9f), R));
	int i = 0;
	for (int y = 0; y < h; y += 2)
		for (int x = 0; x < w; x += 2)
			for (int q = 0; q < 4; q++, i++) {
				float px = (float)(x + (q & 1)), py = (float)(y + (q >> 1));
				float sx = (2.0f * (px + 0.5f) / (float)w - 1.0f) * tf;
				float sy = (1.0f - 2.0f * (py + 0.5f) / (float)h) * tf;
				struct ray *r = &rays[i];
				memset(r, 0, sizeof *r);
				r->o = eye;
				r->d = v3_norm(v3_add(fwd, v3_add(v3_scale(right, sx), v3_scale(up, sy))));
				r->tmin = 0.0f; r->tmax = 1e30f;
				struct hit hh;
				struct ray *sr = &shadow[i];
				*sr = *r;
				if (accel_ref_intersect(ref, r, &hh)) {
					v3 p = v3_madd(r->o, r->d, hh.t);
					p = v3_madd(p, r->d, -1e-4f * R);
					sr->o = p;
					v3 d = v3_sub(lp, p);
					float l = v3_len(d);
					sr->d = v3_scale(d, 1.0f / l);
					sr->tmax = l - 1e-4f * R;
				}
			}
}

/* Groups of ACCEL_PACKET rays from one point, for intersect_w8's frustum
 * test (accel_packet.c): each group shares an origin (inside the scene's
 * bounds, around it, or up to 20 radii away) and one octant, with
 * directions within a degree of an axis (inside FRUSTUM_CONE: the frustum
 * test) or spread over most of the octant (the lane-by-lane test), tmax
 * cut short on some lanes and tmin above 0 on others; every fourth group
 * mixes two octants (the lane-by-lane test).
 * The kernels take them in packets of every size, so that packets hold
 * one group, part of one or parts of two. */
static void fan_rays(struct rng *g, box3 bb, struct ray *rays, int n)
{
	v3 c = box3_centre(bb);
	float R = v3_len(v3_sub(bb.hi, bb.lo)) * 0.5f + 1e-6f;
	for (int i0 = 0, grp = 0; i0 < n; i0 += ACCEL_PACKET, grp++) {
		v3 o = grp % 3 == 0 ? v3_make(rng_range(g, bb.lo.x, bb.hi.x), rng_range(g, bb.lo.y, bb.hi.y),
					      rng_range(g, bb.lo.z, bb.hi.z))
				    : v3_add(c, v3_scale(rng_dir(g), (grp % 3 == 1 ? 1.5f : 20.0f) * R));
		v3 axis = v3_norm(v3_sub(v3_add(c, v3_scale(rng_dir(g), 0.5f * R)), o));
		float spread = grp & 1 ? 2.0f : 0.015f;
		for (int k = 0; k < ACCEL_PACKET && i0 + k < n; k++) {
			struct ray *r = &rays[i0 + k];
			memset(r, 0, sizeof *r);
			r->o = o;
			v3 d = v3_add(axis, v3_scale(rng_dir(g), spread * rng_f(g)));
			/* the axis' octant, 1/d finite; a mixed group flips x */
			float sx = copysignf(1.0f, axis.x) * (grp % 4 == 3 && (k & 1) ? -1.0f : 1.0f);
			d = v3_make(copysignf(fabsf(d.x) + 1e-3f, sx), copysignf(fabsf(d.y) + 1e-3f, axis.y),
				    copysignf(fabsf(d.z) + 1e-3f, axis.z));
			r->d = v3_norm(d);
			r->tmin = k % 3 == 1 ? rng_range(g, 0.0f, 0.5f) * R : 0.0f;
			r->tmax = k % 4 == 2 ? rng_range(g, 0.2f, 2.0f) * R : GL_INF;
		}
	}
}

struct kcount { long exact, close, occ; };

/* got vs want (the reference) on ray r: counts bit-exact and 1e-6 misses,
 * ghost hits allowed (t noise of rays in a triangle's plane). */
static void tally(struct kcount *k, const struct scene *s, const struct ray *r, const struct hit *got,
		  const struct hit *want, int gocc, int wocc)
{
	if (!hit_same(got, want) && !hit_ghost_ok(s, r, got, want) && !hit_ghost_ok(s, r, want, got)) {
		k->exact++;
		if (!hit_close(s, r, got, want, 1e-6f) && !wt_ok(r, got, want))
			k->close++;
	}
	if (gocc != wocc && !hit_ghost(s, r, want) && !hit_ghost(s, r, got) && !wt_ok(r, got, want))
		k->occ++;
}

static void report(const char *what, const char *name, const struct accel *acc, const struct kcount *k, int n)
{
	/* watertight build: a few grazing rays, ill-conditioned for both tests */
	long allow = GLINT_WATERTIGHT ? n / 5000 + 1 : 0;
	const char *ly = accel_layout_name(acc->layout), *q = accel_quality_name(acc->quality);
	T_CHECK(k->close <= allow, "%s/%s/%s %s: %ld of %d nearest hits differ beyond 1e-6", name, ly, q, what,
		k->close, n);
	if (T_EXACT)
		T_CHECK(k->exact == 0, "%s/%s/%s %s: %ld of %d nearest hits not bit-identical", name, ly, q, what,
			k->exact, n);
	T_CHECK(k->occ <= allow, "%s/%s/%s %s: %ld of %d occlusion answers differ", name, ly, q, what, k->occ, n);
}

/* rays[0..n) through the packet entry points in consecutive calls of
 * sz[0], sz[1], ... rays (cycling; the last call takes what is left). */
static void packet_calls(const struct accel *acc, const struct ray *rays, int n, const int *sz, int nsz,
			 struct hit *got, uint8_t *occ)
{
	memset(got, 0xAB, (size_t)n * sizeof *got);
	for (int i = 0, p = 0; i < n; p++) {
		int c = sz[p % nsz] < n - i ? sz[p % nsz] : n - i;
		accel_intersect_packet(acc, tws(), &rays[i], c, &got[i]);
		accel_occluded_packet(acc, tws(), &rays[i], c, &occ[i]);
		i += c;
	}
}

/* All kernels of one layout on rays[0..n) against the reference answers. */
static void run_kernels(const char *name, const struct accel *acc, const struct scene *s, const struct ray *rays,
			const struct hit *want, const uint8_t *wocc, int n, const char *set)
{
	struct hit *got = malloc((size_t)n * sizeof *got);
	uint8_t *occ = malloc((size_t)n);
	char what[64];
	struct kcount k;

	memset(&k, 0, sizeof k);
	for (int i = 0; i < n; i++) {
		accel_intersect(acc, &rays[i], &got[i]);
		occ[i] = (uint8_t)accel_occluded(acc, &rays[i]);
		tally(&k, s, &rays[i], &got[i], &want[i], occ[i], wocc[i]);
	}
	snprintf(what, sizeof what, "%s single", set);
	report(what, name, acc, &k, n);

	/* packets of every size 1..ACCEL_PACKET in turn (partial packets mask
	 * their unused lanes), over consecutive rays: coherent for the camera
	 * and shadow sets, not for the random families */
	static const int psz[ACCEL_PACKET] = { 8, 1, 2, 3, 4, 5, 6, 7 };
	memset(&k, 0, sizeof k);
	packet_calls(acc, rays, n, psz, ACCEL_PACKET, got, occ);
	for (int i = 0; i < n; i++)
		tally(&k, s, &rays[i], &got[i], &want[i], occ[i], wocc[i]);
	snprintf(what, sizeof what, "%s packet", set);
	report(what, name, acc, &k, n);

	/* more than a packet at once (accel.h: runs of ACCEL_PACKET, grouped
	 * where they leave one point): whole groups, short ones, and calls
	 * past ACCEL_GROUP */
	static const int gsz[4] = { ACCEL_GROUP, 23, 2 * ACCEL_GROUP + 3, 9 };
	memset(&k, 0, sizeof k);
	packet_calls(acc, rays, n, gsz, 4, got, occ);
	for (int i = 0; i < n; i++)
		tally(&k, s, &rays[i], &got[i], &want[i], occ[i], wocc[i]);
	snprintf(what, sizeof what, "%s group", set);
	report(what, name, acc, &k, n);

	static const enum accel_mode modes[4] = { ACCEL_MODE_AUTO, ACCEL_MODE_SINGLE, ACCEL_MODE_PACKET,
						  ACCEL_MODE_BLOCK };
	static const char *mname[4] = { "stream-auto", "stream-single", "stream-packet", "stream-block" };
	for (int m = 0; m < 4; m++) {
		memset(&k, 0, sizeof k);
		memset(got, 0xAB, (size_t)n * sizeof *got);
		accel_intersect_stream_mode(acc, tws(), rays, got, n, modes[m]);
		accel_occluded_stream_mode(acc, tws(), rays, occ, n, modes[m]);
		for (int i = 0; i < n; i++)
			tally(&k, s, &rays[i], &got[i], &want[i], occ[i], wocc[i]);
		snprintf(what, sizeof what, "%s %s", set, mname[m]);
		report(what, name, acc, &k, n);
	}
	free(got);
	free(occ);
}

/* One scene: ref, then fast and compact in both qualities; nrand
 * random-family rays + a w x w camera (and its shadow rays); nbrute of them
 * also against brute force. Returns the high-quality fast tree's
 * references per triangle (spatial splits), 0 when a build failed. */
#define RUN_TREES 4
static double run_scene(const char *name, const struct scene *s, int nrand, int w, int nbrute, uint32_t seed)
{
	static const int lay[RUN_TREES] = { ACCEL_FAST, ACCEL_COMPACT, ACCEL_FAST, ACCEL_COMPACT };
	static const int qual[RUN_TREES] = { ACCEL_QUALITY_HIGH, ACCEL_QUALITY_HIGH, ACCEL_QUALITY_MEDIUM,
					     ACCEL_QUALITY_MEDIUM };
	struct tacc tr, tq[RUN_TREES];
	struct rt_err e;
	int ok = ta_build(&tr, s, ACCEL_REF, &e) == 0;
	T_CHECK(ok, "%s: ref build: %s", name, ok ? "" : e.msg);
	int built = 0;
	for (; ok && built < RUN_TREES; built++) {
		ok = ta_build_q(&tq[built], s, lay[built], qual[built], &e) == 0;
		T_CHECK(ok, "%s: %s/%s build: %s", name, accel_layout_name(lay[built]), accel_quality_name(qual[built]),
			ok ? "" : e.msg);
	}
	if (!ok) {
		while (built-- > 0)
			ta_free(&tq[built]);
		return 0.0;
	}
	const struct accel *accs[RUN_TREES];
	for (int l = 0; l < RUN_TREES; l++) {
		accs[l] = &tq[l].acc;
		if (s->ntris)
			check_qtree(name, accs[l], s);
		if (qual[l] == ACCEL_QUALITY_MEDIUM)
			T_CHECK(accs[l]->nrefs == s->ntris, "%s: medium quality splits no triangle", name);
	}

	box3 bb = s->bounds;
	for (uint32_t k = 0; k < s->nshapes; k++) {
		bb = box3_grow(bb, v3_sub(s->shapes[k].c, v3_splat(s->shapes[k].r)));
		bb = box3_grow(bb, v3_add(s->shapes[k].c, v3_splat(s->shapes[k].r)));
	}
	int ncam = w * w, nfan = nrand / 4 / ACCEL_PACKET * ACCEL_PACKET, nends = 2 * (nrand / 16);
	int b0 = nrand + 2 * ncam + nfan, n = b0 + nends;
	struct ray *rays = malloc((size_t)n * sizeof *rays);
	struct hit *want = malloc((size_t)n * sizeof *want);
	uint8_t *wocc = malloc((size_t)n);
	struct rng g = { seed };
	for (int i = 0; i < nrand; i++)
		rays[i] = ray_family(&g, s, bb, (uint32_t)i);
	coherent_rays(&tr.acc, bb, rays + nrand, w, w, rays + nrand + ncam);
	fan_rays(&g, bb, rays + nrand + 2 * ncam, nfan);
	for (int i = 0; i < b0; i++) {
		accel_ref_intersect(&tr.acc, &rays[i], &want[i]);
		wocc[i] = (uint8_t)accel_ref_occluded(&tr.acc, &rays[i]);
	}
	/* the interval's ends, which geom_tri closes (tmin <= t <= tmax): the
	 * first random rays that hit something (not a ghost, which no tree
	 * need find: hit_ghost) again, one with tmin and one with tmax at that
	 * very hit t. A kernel that opens either end loses every one of these
	 * hits, where random rays meet an end by chance only (t >= tmin written
	 * t > tmin failed sponza's checks by 1 to 57 rays of 10^5, and passed
	 * every other scene) */
	int nb = 0;
	for (int i = 0; i < nrand && nb + 2 <= nends; i++)
		if (want[i].prim != PRIM_NONE && !hit_ghost(s, &rays[i], &want[i])) {
			rays[b0 + nb] = rays[i];
			rays[b0 + nb++].tmin = want[i].t;
			rays[b0 + nb] = rays[i];
			rays[b0 + nb++].tmax = want[i].t;
		}
	n = b0 + nb;
	for (int i = b0; i < n; i++) {
		accel_ref_intersect(&tr.acc, &rays[i], &want[i]);
		wocc[i] = (uint8_t)accel_ref_occluded(&tr.acc, &rays[i]);
	}
	/* the reference itself against brute force on a spread subset */
	long bad = 0;
	for (int j = 0; j < nbrute; j++) {
		int i = (int)((long)j * n / nbrute);
		struct hit hb;
		geom_brute_intersect(s, &rays[i], &hb);
		if (!hit_same(&hb, &want[i]) && !hit_ghost_ok(s, &rays[i], &want[i], &hb))
			bad++;
		else if (geom_brute_occluded(s, &rays[i]) != wocc[i] && !hit_ghost(s, &rays[i], &hb))
			bad++;
	}
	T_CHECK(bad == 0, "%s: reference vs brute force: %ld of %d differ", name, bad, nbrute);
	for (int l = 0; l < RUN_TREES; l++) {
		/* the kernels are the same code on both trees: the medium ones take a
		 * quarter of the random rays (the tests' time) */
		run_kernels(name, accs[l], s, rays, want, wocc, qual[l] == ACCEL_QUALITY_MEDIUM ? nrand / 4 : nrand,
			    "random");
		run_kernels(name, accs[l], s, rays + nrand, want + nrand, wocc + nrand, ncam, "primary");
		run_kernels(name, accs[l], s, rays + nrand + ncam, want + nrand + ncam, wocc + nrand + ncam, ncam, "shadow");
		run_kernels(name, accs[l], s, rays + nrand + 2 * ncam, want + nrand + 2 * ncam, wocc + nrand + 2 * ncam,
			    nfan, "fan");
		run_kernels(name, accs[l], s, rays + b0, want + b0, wocc + b0, nb, "ends");
	}
	double refs = s->ntris ? (double)accs[0]->nrefs / s->ntris : 1.0;
	printf("# %s: %u tris, %d rays; high: fast %u nodes %.1f B/tri, compact %.1f B/tri, %.3f refs/tri; "
	       "medium: fast %.1f B/tri, compact %.1f B/tri\n", name, s->ntris, n, accs[0]->nqnodes,
	       s->ntris ? (double)accs[0]->bytes / s->ntris : 0.0, s->ntris ? (double)accs[1]->bytes / s->ntris : 0.0,
	       refs, s->ntris ? (double)accs[2]->bytes / s->ntris : 0.0,
	       s->ntris ? (double)accs[3]->bytes / s->ntris : 0.0);
	free(rays); free(want); free(wocc);
	ta_free(&tr);
	for (int l = 0; l < RUN_TREES; l++)
		ta_free(&tq[l]);
	return refs;
}

static void run_mesh(const char *rel, int nrand, int w, int nbrute, uint32_t seed)
{
	const char *path = t_shared(rel);
	if (!path) {
		T_SKIP("%s not found under GLINT_SHARED", rel);
		return;
	}
	struct tscene ts;
	if (ts_obj(&ts, path)) {
		T_CHECK(0, "cannot read %s", path);
		return;
	}
	(void)run_scene(rel, &ts.s, nrand, w, nbrute, seed);
	ts_free(&ts);
}

#endif
