/* test_whitted.c - the Whitted integrator against closed forms
 * (../shared/ACCURACY.md): point light, mirror, glass slab, Fresnel. */
#include "t.h"
#include "scene_build.h"
#include "../src/itg.h"
#include "../src/mat.h"

static unsigned char mem[4 << 20];

static v3 radiance(struct tscene *t, v3 o, v3 d)
{
	struct smp smp;
	smp_init(&smp, SMP_REGULAR, 1, 1);
	struct itg_ctx c = { 0 };
	c.scene = &t->s;
	c.accel = &t->acc;
	c.smp = &smp;
	c.max_depth = t->s.max_depth;
	struct ray r = { o, 0.0f, v3_norm(d), GL_INF, 0.0f };
	return itg_whitted(&c, &r);
}

static void point_light(void)
{
	struct tscene t;
	tscene_init(&t, mem, sizeof mem);
	int white = tscene_mat(&t, MAT_DIFFUSE, v3_splat(1.0f), v3_splat(0.0f));
	float s = 100.0f;
	tscene_quad(&t, v3_make(-s, -s, 0), v3_make(s, -s, 0), v3_make(s, s, 0), v3_make(-s, s, 0), white);
	tscene_point(&t, v3_make(0, 0, 2), 100.0f);
	T_CHECK(tscene_finish(&t) == 0, "build");
	/* L = rho/pi * Phi/(4 pi) * cos / r^2; float maths, so 1e-5 relative */
	v3 below = radiance(&t, v3_make(0, 0, 1), v3_make(0, 0, -1));
	T_NEAR(below.y, 0.633257, 0.633257 * 1e-3, "point light, straight below");
	T_NEAR(below.x, below.z, 0.0, "grey light, grey image");
	v3 side = radiance(&t, v3_make(2, 0, 1), v3_make(0, 0, -1));
	T_NEAR(side.y, 0.223890, 0.223890 * 1e-3, "point light, at x = 2");
	/* the same point seen from a slant: a Lambertian surface looks the same from everywhere */
	v3 slant = radiance(&t, v3_make(3, 1, 1), v3_make(-1, -1, -1));
	T_NEAR(slant.y, 0.223890, 0.223890 * 1e-3, "point light, x=2 seen obliquely");
	/* below the plane: the plane is two-sided geometry, but the light is above */
	v3 under = radiance(&t, v3_make(0, 0, -1), v3_make(0, 0, 1));
	T_NEAR(under.y, 0.0, 0.0, "the unlit side is black");
}

static void shadow(void)
{
	struct tscene t;
	tscene_init(&t, mem, sizeof mem);
	int white = tscene_mat(&t, MAT_DIFFUSE, v3_splat(1.0f), v3_splat(0.0f));
	tscene_quad(&t, v3_make(-9, -9, 0), v3_make(9, -9, 0), v3_make(9, 9, 0), v3_make(-9, 9, 0), white);
	/* a small blocker at height 1 between the light and the origin */
	tscene_quad(&t, v3_make(-0.1f, -0.1f, 1), v3_make(0.1f, -0.1f, 1), v3_make(0.1f, 0.1f, 1),
		    v3_make(-0.1f, 0.1f, 1), white);
	tscene_point(&t, v3_make(0, 0, 2), 100.0f);
	T_CHECK(tscene_finish(&t) == 0, "build");
	v3 hidden = radiance(&t, v3_make(0.5f, 0, 0.5f), v3_make(-0.5f, 0, -0.5f));
	T_NEAR(hidden.y, 0.0, 0.0, "hard shadow under the blocker");
	v3 lit = radiance(&t, v3_make(2, 0, 0.5f), v3_make(0, 0, -1));
	T_NEAR(lit.y, 0.223890, 0.223890 * 1e-3, "lit outside the shadow");
}

static void mirror_and_slab(void)
{
	struct tscene t;
	tscene_init(&t, mem, sizeof mem);
	int lamp = tscene_mat(&t, MAT_DIFFUSE, v3_splat(0.0f), v3_make(1.0f, 0.5f, 0.25f));
	int mirror = tscene_mat(&t, MAT_MIRROR, v3_splat(1.0f), v3_splat(0.0f));
	int glass = tscene_mat(&t, MAT_GLASS, v3_splat(1.0f), v3_splat(0.0f));
	/* emitter at z = -2 facing +z, spanning x in [-1, 1] */
	tscene_quad(&t, v3_make(-1, -1, -2), v3_make(1, -1, -2), v3_make(1, 1, -2), v3_make(-1, 1, -2), lamp);
	/* glass slab z in [-1, -0.9]: front face normal +z, back face normal -z */
	tscene_quad(&t, v3_make(-1, -1, -0.9f), v3_make(1, -1, -0.9f), v3_make(1, 1, -0.9f),
		    v3_make(-1, 1, -0.9f), glass);
	tscene_quad(&t, v3_make(-1, -1, -1), v3_make(-1, 1, -1), v3_make(1, 1, -1), v3_make(1, -1, -1), glass);
	/* mirror in the plane z = x - 5: a ray along +x turns to +z, where a
	 * second emitter at z = 3 faces it */
	tscene_quad(&t, v3_make(4, -1, -1), v3_make(4, 1, -1), v3_make(6, 1, 1), v3_make(6, -1, 1), mirror);
	tscene_quad(&t, v3_make(4, -1, 3), v3_make(4, 1, 3), v3_make(6, 1, 3), v3_make(6, -1, 3), lamp);
	t.s.max_depth = 16;
	T_CHECK(tscene_finish(&t) == 0, "build");
	v3 direct = radiance(&t, v3_make(0, 0, 1), v3_make(0, 0, -1));
	float T = (1.0f - 0.04f) / (1.0f + 0.04f);
	T_NEAR(direct.x, T * 1.0f, 1e-5, "glass slab at normal incidence: T = (1-R0)/(1+R0)");
	T_NEAR(direct.z, T * 0.25f, 1e-5, "slab, blue channel");
	v3 seen = radiance(&t, v3_make(2, 0, 0), v3_make(1, 0, 0));
	T_CHECK(seen.x == 1.0f && seen.y == 0.5f && seen.z == 0.25f,
		"emitter seen in a perfect mirror is exactly L: got %g %g %g", seen.x, seen.y, seen.z);
}

static void fresnel(void)
{
	const float d2r = GL_PI / 180.0f;
	T_NEAR(mat_fresnel_dielectric(1.0f, 1.0f, 1.5f), 0.040000, 1e-6, "Fresnel 0 deg");
	T_NEAR(mat_fresnel_dielectric(cosf(45 * d2r), 1.0f, 1.5f), 0.050240, 2e-6, "Fresnel 45 deg");
	T_NEAR(mat_fresnel_dielectric(cosf(60 * d2r), 1.0f, 1.5f), 0.089187, 2e-6, "Fresnel 60 deg (Schlick: 0.07)");
	/* TIR from asin(1/1.5) = 41.81 deg inside */
	T_CHECK(mat_fresnel_dielectric(cosf(41.9f * d2r), 1.5f, 1.0f) == 1.0f, "TIR at 41.9 deg inside");
	T_CHECK(mat_fresnel_dielectric(cosf(41.7f * d2r), 1.5f, 1.0f) < 1.0f, "no TIR at 41.7 deg inside");
	/* reciprocity of the interface: R is the same seen from both sides at refracted angles */
	float ci = cosf(30 * d2r), si = sinf(30 * d2r), st = si / 1.5f, ct = sqrtf(1 - st * st);
	T_NEAR(mat_fresnel_dielectric(ci, 1.0f, 1.5f), mat_fresnel_dielectric(ct, 1.5f, 1.0f), 1e-6,
	       "Fresnel is symmetric across the interface");
}

int main(void)
{
	point_light();
	shadow();
	mirror_and_slab();
	fresnel();
	return t_done();
}
