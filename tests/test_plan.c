/* test_plan.c - the memory plan (src/plan.h): a render set up in exactly the
 * planned block never runs short (the arena's peak stays within the plan),
 * for every scene glint ships, both BVH qualities and layouts, the light
 * tracer's splat film and a caller's extra buffers; the total is the sum the
 * header states; and a bench-style plan that keeps its scratch holds the
 * rays and hits bench takes after a build. */
#include "t.h"
#include "../src/setup.h"
#include "../src/plan.h"

static const char *const scenes[] = {
	"scenes/cornell.scn", "scenes/default.scn", "scenes/dof.scn", "scenes/fail_caustic.scn",
	"scenes/fail_manylights.scn", "scenes/fail_mirror.scn", "scenes/fail_tinylight.scn",
	"scenes/furnace.scn", "scenes/glossy.scn", "scenes/motion.scn", "scenes/veach-mis.scn",
	"scenes/whitted.scn",
};

/* Sets up path in a block of exactly the plan and checks the peak against it. */
static void check_render(const char *path, int layout, int quality, int splat, size_t extra)
{
	struct rt_err e = { "", 0 };
	struct setup su;
	struct setup_opts so = SETUP_OPTS_DEFAULT;
	so.scene = path;
	so.layout = layout, so.quality = quality, so.splat = splat;
	so.extra = extra;
	so.threads = 2;
	int ok = setup_plan(&su, &so, &e) == 0 && setup_open(&su, &e) == 0 && setup_build(&su, &e) == 0;
	T_CHECK(ok, "%s (layout %d, quality %d, splat %d): set up in its planned block: %s", path, layout, quality,
		splat, e.msg);
	if (ok) {
		void *p = extra ? arena_alloc(&su.arena, extra - 63, 64) : NULL;   /* the caller's arena_need(extra - 63, 64) */
		T_CHECK(!extra || p, "%s: the extra %zu bytes fit after the build", path, extra);
		T_CHECK(su.arena.peak <= su.plan.total, "%s: peak %zu within the plan %zu", path, su.arena.peak,
			su.plan.total);
		/* the least setup_open accepts is a floor of what the run took */
		T_CHECK(su.plan.least <= su.arena.peak, "%s: the least %zu within the peak %zu", path, su.plan.least,
			su.arena.peak);
		const struct plan *pl = &su.plan;
		size_t ws = pl->threads * pl->per_thread;   /* the threads' workspaces: one 64-aligned piece */
		T_CHECK(ws > 0 && su.ws_bytes <= ws, "%s: workspaces %zu planned for the %zu taken", path, ws, su.ws_bytes);
		size_t after = pl->lights + pl->film + pl->image + arena_need(ws, 64) + pl->extra;
		size_t want = pl->scene + pl->accel + (pl->scratch > after ? pl->scratch : after) + PLAN_SLACK;
		T_CHECK(pl->total == want && su.budget == pl->total, "%s: total %zu is the items' sum %zu", path,
			pl->total, want);
	}
	setup_free(&su);
}

int main(void)
{
	/* every layout at its quality: the plan is the layout's own */
	for (size_t i = 0; i < sizeof scenes / sizeof *scenes; i++) {
		check_render(scenes[i], ACCEL_FAST, ACCEL_QUALITY_HIGH, 0, 0);
		check_render(scenes[i], ACCEL_FAST, ACCEL_QUALITY_MEDIUM, 0, 0);
		check_render(scenes[i], ACCEL_COMPACT, ACCEL_QUALITY_HIGH, 0, 0);
		check_render(scenes[i], ACCEL_REF, ACCEL_QUALITY_HIGH, 0, 0);
	}
	check_render("scenes/cornell.scn", ACCEL_COMPACT, ACCEL_QUALITY_MEDIUM, 1, 0);
	check_render("scenes/cornell.scn", ACCEL_REF, ACCEL_QUALITY_HIGH, 1, arena_need(1 << 20, 64));
	const char *teapot = t_shared("meshes/teapot.obj");
	if (teapot && !t_emulated()) {
		check_render(teapot, ACCEL_FAST, ACCEL_QUALITY_HIGH, 0, 0);
		check_render(teapot, ACCEL_COMPACT, ACCEL_QUALITY_MEDIUM, 1, 0);
		check_render(teapot, ACCEL_REF, ACCEL_QUALITY_HIGH, 0, 0);
	} else {
		T_SKIP("meshes/teapot.obj: not found, or emulated (a 6320-triangle build)");
	}

	/* a plan that keeps its scratch: the item sum, and the buffers fit after a build */
	struct scene_counts c;
	struct rt_err e = { "", 0 };
	T_CHECK(load_count("scenes/cornell.scn", NULL, &c, &e) == 0, "count cornell.scn: %s", e.msg);
	struct plan p;
	plan_scene(&p, &c, ACCEL_ANY_LAYOUT, ACCEL_QUALITY_HIGH);
	p.keep_scratch = 1;
	size_t n = 4096;
	plan_add(&p, n * sizeof(struct ray), 64);
	plan_add(&p, n * sizeof(struct hit), 64);
	T_CHECK(plan_total(&p) == p.scene + p.accel + p.scratch + arena_need(n * sizeof(struct ray), 64) +
					  arena_need(n * sizeof(struct hit), 64) + PLAN_SLACK,
		"a kept scratch is summed, not reused (%zu)", p.total);
	static unsigned char block[4 << 20];
	T_CHECK(p.total <= sizeof block, "cornell's bench plan fits the test's block (%zu)", p.total);
	struct arena a;
	arena_init(&a, block, p.total);
	struct scene s;
	struct accel acc;
	int ok = p.total <= sizeof block && load_store("scenes/cornell.scn", NULL, &c, &a, &s, &e) == 0 &&
		 accel_build_layout(&acc, &s, ACCEL_FAST, ACCEL_QUALITY_HIGH, &a, &e) == 0;
	T_CHECK(ok, "cornell.scn loads and builds in the bench plan: %s", e.msg);
	T_CHECK(ok && arena_alloc(&a, n * sizeof(struct ray), 64) && arena_alloc(&a, n * sizeof(struct hit), 64),
		"the rays and hits fit after the build");
	T_CHECK(a.peak <= p.total, "bench plan: peak %zu within %zu", a.peak, p.total);
	return t_done();
}
