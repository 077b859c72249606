/* test_render.c - the render loop: adaptive sampling stops where samples
 * agree and goes on where they do not; regions; bad regions fail; the
 * threads' workspaces are sized by method and checked. */
#include "tscene.h"
#include "../src/render.h"

static float image[3 * 32 * 16];
static unsigned char film_mem[1 << 16];

static size_t up64(size_t n) { return (n + 63) & ~(size_t)63; }

int main(void)
{
	/* left half of the view: a diffuse floor under an area light (noisy with
	 * BSDF sampling, which finds the light by chance); right half: the empty
	 * environment (every sample equal) */
	tsc_begin();
	tsc.s.width = 32, tsc.s.height = 16;
	tsc.s.cam = (struct camera){ { 0, 0, 3 }, { 0, 0, 0 }, { 0, 1, 0 }, 60, 0, 0, 0 };
	tsc.s.env = v3_splat(0.5f);
	int white = tsc_mat(MAT_DIFFUSE, v3_splat(0.8f), v3_splat(0), v3_splat(0));
	int lamp = tsc_mat(MAT_DIFFUSE, v3_splat(0), v3_splat(0), v3_splat(2));
	tsc_quad(v3_make(-10, -10, 0), v3_make(0, -10, 0), v3_make(0, 10, 0), v3_make(-10, 10, 0), white);
	tsc_quad(v3_make(-3.5f, -2, 1), v3_make(-3.5f, 2, 1), v3_make(-2.5f, 2, 1), v3_make(-2.5f, -2, 1), lamp);
	struct itg_ctx c;
	tsc_end(&c, SMP_SOBOL, 3);
	smp_init(&tsc.smp, SMP_SOBOL, 3, 256);
	struct arena a;
	arena_init(&a, film_mem, sizeof film_mem);
	struct film f;
	struct rt_err e;
	T_CHECK(film_init(&f, 32, 16, 0, &a, &e) == 0, "film");
	struct render_opts o;
	render_opts_default(&o, 32, 16);
	o.method = ITG_PATH_BSDF;   /* finds the small light by chance: noisy */
	o.spp = 256;
	o.threads = 2;
	o.adaptive = 0.05f;
	o.adaptive_min = 16;
	tsc_render_ws(&o);
	struct render_stats st;
	T_CHECK(render_run(&c, &o, &f, image, &st, &e) == 0, "render");
	uint32_t env_max = 0, floor_min = 1u << 30;
	for (int y = 0; y < 16; y++) {
		env_max = f.count[y * 32 + 31] > env_max ? f.count[y * 32 + 31] : env_max;
		floor_min = f.count[y * 32 + 0] < floor_min ? f.count[y * 32 + 0] : floor_min;
	}
	/* the sky's samples all agree: it stops at the first check past the minimum (passes 1,2,4,8,16) */
	T_CHECK(env_max <= 31, "adaptive: the constant sky stops early (%u samples)", env_max);
	T_CHECK(floor_min > 4 * env_max, "adaptive: the noisy floor goes on (%u vs %u samples)", floor_min, env_max);
	printf("adaptive: sky stopped at %u samples, floor took at least %u\n", env_max, floor_min);
	T_NEAR(image[3 * 31], 0.5, 0.0, "the stopped sky pixel is still exactly the sky");

	/* a region renders only its pixels */
	film_clear(&f);
	o.adaptive = 0.0f;
	o.spp = 2;
	o.x0 = 4, o.y0 = 2, o.x1 = 9, o.y1 = 5;
	T_CHECK(render_run(&c, &o, &f, image, &st, &e) == 0, "region render");
	int outside = 0, inside = 0;
	for (int y = 0; y < 16; y++)
		for (int x = 0; x < 32; x++) {
			int in = x >= 4 && x < 9 && y >= 2 && y < 5;
			if (in && f.count[y * 32 + x] == 2) inside++;
			if (!in && f.count[y * 32 + x] != 0) outside++;
		}
	T_CHECK(inside == 15 && outside == 0, "region: %d of 15 inside, %d outside", inside, outside);
	o.x1 = 40;
	T_CHECK(render_run(&c, &o, &f, image, &st, &e) != 0 && strstr(e.msg, "outside"),
		"a region off the image fails: %s", e.msg);

	/* workspaces: each method's integrator part and no more; too few bytes
	 * for the threads, or none, fail before anything renders */
	o.x1 = 9;
	T_CHECK(render_ws_bytes(ITG_WHITTED) == render_ws_bytes(ITG_LIGHT) + up64(itg_ws_bytes(ITG_WHITTED)) &&
		render_ws_bytes(ITG_PATH) == render_ws_bytes(ITG_LIGHT) + up64(itg_ws_bytes(ITG_PATH)) &&
		itg_ws_bytes(ITG_LIGHT) == 0 && itg_ws_bytes(ITG_WHITTED) < itg_ws_bytes(ITG_PATH) &&
		render_ws_bytes(ITG_AUTO) == render_ws_bytes(ITG_PATH) && render_ws_bytes(ITG_PATH) % 64 == 0,
		"workspace sizes: whitted %zu, path %zu, light %zu, any %zu bytes", render_ws_bytes(ITG_WHITTED),
		render_ws_bytes(ITG_PATH), render_ws_bytes(ITG_LIGHT), render_ws_bytes(ITG_AUTO));
	T_CHECK(render_ws_plan(3, ITG_WHITTED) == 3 * render_ws_bytes(ITG_WHITTED), "three threads, three workspaces");
	film_clear(&f);
	size_t bytes = o.ws_bytes;
	o.ws_bytes = render_ws_plan(o.threads, o.method) - 1;
	T_CHECK(render_run(&c, &o, &f, image, &st, &e) != 0 && e.code == 1 && strstr(e.msg, "workspaces"),
		"a workspace one byte short fails: %s", e.msg);
	o.ws = NULL, o.ws_bytes = bytes;
	T_CHECK(render_run(&c, &o, &f, image, &st, &e) != 0 && strstr(e.msg, "workspaces"),
		"no workspace fails: %s", e.msg);
	int touched = 0;
	for (int i = 0; i < 32 * 16; i++)
		touched += f.count[i] != 0;
	T_CHECK(touched == 0, "a refused render leaves the film as it was (%d pixels touched)", touched);
	/* exactly the plan renders, for one method's size and threads */
	o.method = ITG_WHITTED;
	o.threads = 3;
	o.ws_bytes = render_ws_plan(3, ITG_WHITTED);
	o.ws = aligned_alloc(64, o.ws_bytes);   /* a multiple of 64, as checked above */
	T_CHECK(o.ws && render_run(&c, &o, &f, image, &st, &e) == 0 && st.spp_done == 2,
		"whitted in exactly its three workspaces: %s", e.msg);
	free(o.ws);
	return t_done();
}
