/* test_fault.c - allocation faults: the start-up that main.c runs (count,
 * plan, load, BVH build, light table, film, image) is repeated with its Nth
 * arena allocation failing, for every N that start-up makes, on a scene of
 * quads (the Cornell box), a scene of OBJ meshes with transforms and a bare
 * OBJ with an MTL, and for each BVH layout. Each run must either fail with a
 * message and a non-zero code, or (where the allocation was an optional one,
 * such as the fast layout's decoded top levels) succeed with an accelerator
 * that gives the very hits of the run without a fault, and leave no file
 * open (the lowest free descriptor is the same after each run: LeakSanitizer
 * does not see a FILE left open, glibc keeps it listed). Under ASan this also
 * shows that no failure path crashes, overruns or leaks memory.
 *
 * The hook: arena.c is compiled into this test with GLINT_FAULT_INJECT (see
 * arena.h), so the product's arena.o, which the library holds, stays without
 * it; the linker takes arena_* from here and never pulls arena.o in. */
#define GLINT_FAULT_INJECT 1
#include "../src/arena.c"
#include "t.h"
#include "../src/load.h"
#include "../src/accel.h"
#include "../src/light.h"
#include "../src/film.h"
#include "../src/cam.h"
#include <fcntl.h>
#include <unistd.h>

enum { W = 16, H = 12 };

struct run {
	void *block;
	struct arena a;
	struct scene s;
	struct accel acc;
	struct light_table lt;
	struct film film;
	float *image;
	struct rt_err e;
};

/* main.c's start-up with its memory plan (make_plan), at a small image size. */
static int start(const char *path, int layout, int splat, struct run *r)
{
	memset(r, 0, sizeof *r);
	struct scene_counts c;
	if (load_count(path, NULL, &c, &r->e))
		return -1;
	enum accel_quality q = ACCEL_QUALITY_HIGH;
	size_t lights = light_table_bytes(c.npoints + c.nemit_tris + c.nemit_shapes);
	size_t film = film_bytes(W, H, splat), image = arena_need((size_t)W * H * 3 * sizeof(float), 16);
	size_t scratch = accel_scratch_bytes(&c, q), after = lights + film + image;
	size_t total = load_bytes(&c) + accel_bytes(&c, q) + (scratch > after ? scratch : after) + 256;
	r->block = malloc(total);
	if (!r->block)
		return rt_fail_rt(&r->e, "test: malloc");
	arena_init(&r->a, r->block, total);
	if (load_store(path, NULL, &c, &r->a, &r->s, &r->e) ||
	    accel_build_layout(&r->acc, &r->s, (enum accel_layout)layout, q, &r->a, &r->e) ||
	    light_table_build(&r->lt, &r->s, &r->a, &r->e) || film_init(&r->film, W, H, splat, &r->a, &r->e))
		return -1;
	r->image = arena_alloc(&r->a, (size_t)W * H * 3 * sizeof(float), 16);
	if (!r->image)
		return rt_fail_rt(&r->e, "glint: image does not fit the memory budget");
	return 0;
}

/* The camera rays' nearest hits, one per pixel. */
static void camera_hits(const struct run *r, struct hit *out)
{
	struct cam cam;
	cam_init(&cam, &r->s.cam, W, H);
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			struct ray ray = cam_ray(&cam, (float)x + 0.5f, (float)y + 0.5f, 0.5f, 0.5f, 0.0f);
			struct hit *h = &out[y * W + x];
			memset(h, 0, sizeof *h);
			if (!accel_intersect(&r->acc, &ray, h))
				h->prim = PRIM_NONE;
		}
}

static int same_hits(const struct hit *a, const struct hit *b)
{
	for (int i = 0; i < W * H; i++)
		if (a[i].prim != b[i].prim || (a[i].prim != PRIM_NONE && memcmp(&a[i].t, &b[i].t, sizeof a[i].t)))
			return 0;
	return 1;
}

/* The descriptor the next open takes: the lowest free one. */
static int next_fd(void)
{
	int fd = open("/dev/null", O_RDONLY);
	if (fd >= 0)
		close(fd);
	return fd;
}

static void faults(const char *path, int layout, int splat)
{
	static struct hit want[W * H], got[W * H];
	struct run r;
	arena_fault_at = 0;
	arena_fault_calls = 0;
	int rc = start(path, layout, splat, &r);
	unsigned long calls = arena_fault_calls;
	T_CHECK(rc == 0, "%s (%s): loads without a fault: %s", path, accel_layout_name(layout), r.e.msg);
	if (rc) {
		free(r.block);
		return;
	}
	camera_hits(&r, want);
	free(r.block);

	unsigned long failed = 0, survived = 0, bad = 0, open_files = 0;
	int fd0 = next_fd();
	for (unsigned long n = 1; n <= calls; n++) {
		arena_fault_calls = 0;
		arena_fault_at = n;
		rc = start(path, layout, splat, &r);
		arena_fault_at = 0;
		if (next_fd() != fd0 && open_files++ == 0)
			printf("  allocation %lu of %lu: a file was left open\n", n, calls);
		if (rc) {
			failed++;
			/* one line, a runtime failure (the budget, not the input) */
			if (!(r.e.msg[0] && !strchr(r.e.msg, '\n') && r.e.code == 1) && bad++ == 0)
				printf("  allocation %lu of %lu: code %d, '%s'\n", n, calls, r.e.code, r.e.msg);
		} else {
			survived++;
			camera_hits(&r, got);
			if (!same_hits(want, got) && bad++ == 0)
				printf("  allocation %lu of %lu failed, the load went on and its hits differ\n", n, calls);
		}
		free(r.block);
	}
	printf("%s, %s%s: %lu allocations; failing each: %lu clean errors, %lu loads that went on\n", path,
	       accel_layout_name(layout), splat ? ", splat film" : "", calls, failed, survived);
	T_CHECK(calls >= 8 && bad == 0, "%s (%s): every one of %lu allocation faults is a clean error or harmless (%lu not)",
		path, accel_layout_name(layout), calls, bad);
	T_CHECK(open_files == 0, "%s (%s): no file left open after a fault (%lu runs left one)", path,
		accel_layout_name(layout), open_files);
	T_CHECK(failed >= calls / 2, "%s (%s): most faults are errors (%lu of %lu)", path, accel_layout_name(layout),
		failed, calls);
}

int main(void)
{
	static const char *const paths[] = { "scenes/cornell.scn", "tests/data/xform.scn", "tests/data/mats.obj" };
	for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++)
		for (int layout = ACCEL_FAST; layout <= ACCEL_REF; layout++)
			faults(paths[i], layout, 0);
	faults("scenes/cornell.scn", ACCEL_FAST, 1);   /* light tracing's film */
	/* a mesh big enough for the fast layout's decoded top levels (optional:
	 * when that allocation fails the accelerator works without them) */
	const char *teapot = t_shared("meshes/teapot.obj");
	if (!teapot)
		T_SKIP("../shared/meshes/teapot.obj not found (GLINT_SHARED)");
	else if (t_emulated())
		T_SKIP("teapot under emulation: the small scenes above suffice");
	else {
		static char path[4096];
		snprintf(path, sizeof path, "%s", teapot);
		faults(path, ACCEL_FAST, 0);
	}
	return t_done();
}
