/* test_bvh.c - the binned SAH build and the reference (binary) traversal
 * against brute force: the identical nearest hit ray by ray (prim, t, u, v
 * bit for bit), the same occlusion answer; tree invariants; the memory plan
 * (never short; an arena too small fails cleanly). */
#include "test_accel_util.h"

/* Every triangle once in prim_index; leaves of 1..4; children inside parents;
 * triangle boxes inside their leaf. Returns the number of violations. */
static int check_tree(const struct accel *acc, const struct scene *s)
{
	int bad = 0;
	if (s->ntris == 0)
		return acc->nnodes != 0;
	uint8_t *seen = calloc(s->ntris, 1);
	for (uint32_t i = 0; i < acc->nnodes; i++) {
		const struct bvh_node2 *n = &acc->nodes[i];
		box3 b = n->box;
		if (n->count) {
			if (n->count > BVH_LEAF_MAX4 || n->first + n->count > s->ntris)
				bad++;
			for (uint32_t j = n->first; j < n->first + n->count && j < s->ntris; j++) {
				uint32_t k = acc->prim_index[j];
				if (k >= s->ntris || seen[k]++)
					{ bad++; continue; }
				for (int c = 0; c < 3; c++) {
					v3 p = s->pos[s->tri[3 * k + c]];
					if (p.x < b.lo.x || p.y < b.lo.y || p.z < b.lo.z ||
					    p.x > b.hi.x || p.y > b.hi.y || p.z > b.hi.z)
						bad++;
				}
			}
		} else {
			if (n->first + 1 >= acc->nnodes)
				{ bad++; continue; }
			for (int c = 0; c < 2; c++) {
				box3 cb = acc->nodes[n->first + c].box;
				if (cb.lo.x < b.lo.x || cb.lo.y < b.lo.y || cb.lo.z < b.lo.z ||
				    cb.hi.x > b.hi.x || cb.hi.y > b.hi.y || cb.hi.z > b.hi.z)
					bad++;
			}
		}
	}
	for (uint32_t k = 0; k < s->ntris; k++)
		bad += seen[k] != 1;
	free(seen);
	return bad;
}

/* nrays rays of every family: reference traversal vs brute force. Also
 * re-traces each hit with tmax = t (must still hit) and tmax just below t. */
static void compare_ref(const char *name, const struct scene *s, int nrays, uint32_t seed)
{
	struct tacc ta;
	struct rt_err e;
	int rc = ta_build(&ta, s, ACCEL_REF, &e);
	T_CHECK(rc == 0, "%s: build: %s", name, rc ? e.msg : "");
	if (rc) { ta_free(&ta); return; }
	T_CHECK(check_tree(&ta.acc, s) == 0, "%s: tree invariants", name);
	struct rng g = { seed };
	int miss_h = 0, miss_o = 0, miss_tmax = 0, hits = 0, first_bad = -1, ghosts = 0;
	box3 bb = s->bounds;
	for (uint32_t k = 0; k < s->nshapes; k++) {
		bb = box3_grow(bb, v3_sub(s->shapes[k].c, v3_splat(s->shapes[k].r)));
		bb = box3_grow(bb, v3_add(s->shapes[k].c, v3_splat(s->shapes[k].r)));
	}
	for (int i = 0; i < nrays; i++) {
		struct ray r = ray_family(&g, s, bb, (uint32_t)i);
		struct hit hb, ha;
		int b = geom_brute_intersect(s, &r, &hb);
		int a = accel_ref_intersect(&ta.acc, &r, &ha);
		if (!hit_same(&ha, &hb) && hit_ghost_ok(s, &r, &ha, &hb)) {
			ghosts++;
		} else if (a != b || !hit_same(&ha, &hb)) {
			if (first_bad < 0) {
				first_bad = i;
				printf("# %s ray %d (family %d): o %.9g %.9g %.9g d %.9g %.9g %.9g: "
				       "brute prim %u t %.9g, ref prim %u t %.9g\n", name, i, i % 8,
				       r.o.x, r.o.y, r.o.z, r.d.x, r.d.y, r.d.z, hb.prim, hb.t, ha.prim, ha.t);
			}
			miss_h++;
		}
		hits += b;
		int ghost = hit_ghost(s, &r, &hb);
		if (accel_ref_occluded(&ta.acc, &r) != geom_brute_occluded(s, &r) && !ghost)
			miss_o++;
		if (b && !ghost && (i & 3) == 0) {
			struct ray r2 = r;
			r2.tmax = hb.t;          /* t <= tmax: still the same hit */
			struct hit h2, h3;
			if (!accel_ref_intersect(&ta.acc, &r2, &h2) || !hit_same(&h2, &hb) ||
			    !accel_ref_occluded(&ta.acc, &r2))
				miss_tmax++;
			r2.tmax = nextafterf(hb.t, -GL_INF);   /* just before: whatever brute says */
			int b3 = geom_brute_intersect(s, &r2, &h3);
			if ((accel_ref_intersect(&ta.acc, &r2, &h2) != b3 || !hit_same(&h2, &h3) ||
			     accel_ref_occluded(&ta.acc, &r2) != geom_brute_occluded(s, &r2)) &&
			    !hit_ghost_ok(s, &r2, &h2, &h3))
				miss_tmax++;
		}
	}
	T_CHECK(miss_h == 0, "%s: %d of %d nearest hits differ from brute force", name, miss_h, nrays);
	T_CHECK(miss_o == 0, "%s: %d of %d occlusion answers differ", name, miss_o, nrays);
	T_CHECK(miss_tmax == 0, "%s: %d tmax-limit checks differ", name, miss_tmax);
	T_CHECK(hits > nrays / 20, "%s: rays hit something (%d of %d)", name, hits, nrays);
	/* ghosts come from the grazing family (1 ray in 8) only, and are rare there */
	T_CHECK(ghosts <= nrays / 80, "%s: %d ghost hits (ray in a triangle's plane)", name, ghosts);
	printf("# %s: %u tris, %u nodes, %u leaves, depth %u, %d rays, %d hits, %d ghost hits\n", name,
	       s->ntris, ta.acc.nnodes, ta.acc.nleaves, ta.acc.depth, nrays, hits, ghosts);
	ta_free(&ta);
}

static void test_memory(const struct scene *s)
{
	struct scene_counts c;
	memset(&c, 0, sizeof c);
	c.ntris = s->ntris;
	const int layouts[5] = { ACCEL_REF, ACCEL_FAST, ACCEL_COMPACT, ACCEL_FAST, ACCEL_COMPACT };
	const int quality[5] = { ACCEL_QUALITY_MEDIUM, ACCEL_QUALITY_HIGH, ACCEL_QUALITY_HIGH, ACCEL_QUALITY_MEDIUM,
				 ACCEL_QUALITY_MEDIUM };
	size_t high = accel_bytes(&c, ACCEL_QUALITY_HIGH) + accel_scratch_bytes(&c, ACCEL_QUALITY_HIGH);
	size_t medium = accel_bytes(&c, ACCEL_QUALITY_MEDIUM) + accel_scratch_bytes(&c, ACCEL_QUALITY_MEDIUM);
	T_CHECK(medium <= high, "the medium quality plans no more than the high one (%zu, %zu)", medium, high);
	unsigned char *block = malloc(high + 64);
	for (int li = 0; li < 5; li++) {
		enum accel_quality q = (enum accel_quality)quality[li];
		size_t plan = accel_bytes(&c, q) + accel_scratch_bytes(&c, q);
		struct arena a;
		struct accel acc;
		struct rt_err e;
		/* an odd start address and exactly the plan */
		arena_init(&a, block + 3, plan);
		arena_alloc(&a, 5, 1);
		size_t mark = arena_mark(&a);
		arena_init(&a, block + 3, plan + mark);
		arena_alloc(&a, 5, 1);
		int rc = accel_build_layout(&acc, s, (enum accel_layout)layouts[li], (enum accel_quality)quality[li], &a, &e);
		T_CHECK(rc == 0, "%s: plan of %zu bytes suffices: %s", accel_layout_name(layouts[li]),
			plan, rc ? e.msg : "");
		T_CHECK(a.used - mark <= accel_bytes(&c, q), "%s/%s: kept %zu <= accel_bytes %zu",
			accel_layout_name(layouts[li]), accel_quality_name(q), a.used - mark, accel_bytes(&c, q));
		T_CHECK(a.peak - mark <= plan, "%s: peak %zu <= plan %zu",
			accel_layout_name(layouts[li]), a.peak - mark, plan);
		T_CHECK(a.used - mark >= acc.bytes && acc.bytes > 0, "%s: bytes %zu accounted",
			accel_layout_name(layouts[li]), acc.bytes);
		/* too small: a clean runtime error, the arena as it was */
		const size_t sizes[4] = { 0, 100, plan / 10, a.used - mark - 1 };
		int clean = 0;
		for (int k = 0; k < 4; k++) {
			struct arena b;
			arena_init(&b, block, sizes[k]);
			memset(&e, 0, sizeof e);
			rc = accel_build_layout(&acc, s, (enum accel_layout)layouts[li], (enum accel_quality)quality[li], &b,
						&e);
			clean += rc != 0 && e.code == 1 && strstr(e.msg, "out of memory") && b.used == 0;
		}
		T_CHECK(clean == 4, "%s: arenas too small fail with a clear message (%d of 4): %s",
			accel_layout_name(layouts[li]), clean, e.msg);
	}
	free(block);
}

int main(void)
{
	int em = t_emulated();
	struct tscene ts;

	ts_synthetic(&ts, 1, em ? 300 : 3000, 1);
	compare_ref("synthetic", &ts.s, em ? 2000 : 10000, 11);
	test_memory(&ts.s);
	ts_free(&ts);
	ts_slivers(&ts, 5, 1100, 64, 0.3f);   /* spatial splits add references: the plan still holds */
	test_memory(&ts.s);
	ts_free(&ts);

	/* tiny and empty scenes */
	ts_synthetic(&ts, 2, 1, 0);
	compare_ref("tiny", &ts.s, 2000, 12);
	ts.s.ntris = 1;
	compare_ref("one triangle", &ts.s, 2000, 13);
	ts_free(&ts);
	ts_synthetic(&ts, 3, 0, 1);
	ts.s.ntris = 0;
	compare_ref("shapes only", &ts.s, 2000, 14);
	ts_free(&ts);

	/* all centroids coincide (the halving fallback) */
	ts_init(&ts, 64, 64);
	for (int i = 0; i < 40; i++) {
		float f = 0.1f * (float)(i + 1);
		uint32_t a = ts_v(&ts, v3_make(-f, 0, 0)), b = ts_v(&ts, v3_make(f, 0, 0));
		uint32_t c = ts_v(&ts, v3_make(0, f, 0)), d = ts_v(&ts, v3_make(0, -f, 0));
		ts_tri(&ts, a, b, c);
		ts_tri(&ts, a, d, b);
	}
	compare_ref("concentric", &ts.s, 4000, 15);
	ts_free(&ts);

	static const char *meshes[4] = { "meshes/teapot.obj", "meshes/CornellBox-Original.obj",
					 "meshes/stanford-bunny.obj", "meshes/sponza.obj" };
	for (int m = 0; m < 4; m++) {
		if (em && m >= 2) {
			T_SKIP("%s: brute force too slow under emulation (teapot and Cornell box only)", meshes[m]);
			continue;
		}
		const char *path = t_shared(meshes[m]);
		if (!path) {
			T_SKIP("%s not found under GLINT_SHARED", meshes[m]);
			continue;
		}
		if (ts_obj(&ts, path)) {
			T_CHECK(0, "cannot read %s", path);
			continue;
		}
		int nr = em ? (m == 0 ? 800 : 1000) : m < 2 ? 10000 : 600;
		compare_ref(meshes[m], &ts.s, nr, 100 + (uint32_t)m);
		if (m == 0 && !em)
			test_memory(&ts.s);
		ts_free(&ts);
	}
	return t_done();
}
