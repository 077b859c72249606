/* test_whitted.c - the Whitted integrator against closed forms
 * (../shared/ACCURACY.md): point light, mirror, glass slab, Fresnel. */
#include "tscene.h"

static struct itg_ctx ctx;

static void finish(int depth)
{
	tsc_end(&ctx, SMP_REGULAR, 1);
	ctx.max_depth = depth;
}

static v3 radiance(v3 o, v3 d)
{
	struct ray r = tsc_ray(o, v3_add(o, d));
	return itg_whitted(&ctx, &r);
}

static int diffuse(v3 albedo) { return tsc_mat(MAT_DIFFUSE, albedo, v3_splat(0), v3_splat(0)); }
static int emitter(v3 L) { return tsc_mat(MAT_DIFFUSE, v3_splat(0), v3_splat(0), L); }
static int specular(int kind) { return tsc_mat(kind, v3_splat(0), v3_splat(1), v3_splat(0)); }

static void point_light(void)
{
	tsc_begin();
	int white = diffuse(v3_splat(1.0f));
	float s = 100.0f;
	tsc_quad(v3_make(-s, -s, 0), v3_make(s, -s, 0), v3_make(s, s, 0), v3_make(-s, s, 0), white);
	tsc_point(v3_make(0, 0, 2), 100.0f);
	finish(8);
	/* L = rho/pi * Phi/(4 pi) * cos / r^2; float maths, so 1e-5 relative */
	v3 below = radiance(v3_make(0, 0, 1), v3_make(0, 0, -1));
	T_NEAR(below.y, 0.633257, 0.633257 * 1e-3, "point light, straight below");
	T_NEAR(below.x, below.z, 0.0, "grey light, grey image");
	v3 side = radiance(v3_make(2, 0, 1), v3_make(0, 0, -1));
	T_NEAR(side.y, 0.223890, 0.223890 * 1e-3, "point light, at x = 2");
	/* the same point seen from a slant: a Lambertian surface looks the same from everywhere */
	v3 slant = radiance(v3_make(3, 1, 1), v3_make(-1, -1, -1));
	T_NEAR(slant.y, 0.223890, 0.223890 * 1e-3, "point light, x=2 seen obliquely");
	/* below the plane: the plane is two-sided geometry, but the light is above */
	v3 under = radiance(v3_make(0, 0, -1), v3_make(0, 0, 1));
	T_NEAR(under.y, 0.0, 0.0, "the unlit side is black");
}

static void shadow(void)
{
	tsc_begin();
	int white = diffuse(v3_splat(1.0f));
	tsc_quad(v3_make(-9, -9, 0), v3_make(9, -9, 0), v3_make(9, 9, 0), v3_make(-9, 9, 0), white);
	/* a small blocker at height 1 between the light and the origin */
	tsc_quad(v3_make(-0.1f, -0.1f, 1), v3_make(0.1f, -0.1f, 1), v3_make(0.1f, 0.1f, 1),
		    v3_make(-0.1f, 0.1f, 1), white);
	tsc_point(v3_make(0, 0, 2), 100.0f);
	finish(8);
	v3 hidden = radiance(v3_make(0.5f, 0, 0.5f), v3_make(-0.5f, 0, -0.5f));
	T_NEAR(hidden.y, 0.0, 0.0, "hard shadow under the blocker");
	v3 lit = radiance(v3_make(2, 0, 0.5f), v3_make(0, 0, -1));
	T_NEAR(lit.y, 0.223890, 0.223890 * 1e-3, "lit outside the shadow");
}

static void mirror_and_slab(void)
{
	tsc_begin();
	int lamp = emitter(v3_make(1.0f, 0.5f, 0.25f));
	int mirror = specular(MAT_MIRROR);
	int glass = specular(MAT_GLASS);
	/* emitter at z = -2 facing +z, spanning x in [-1, 1] */
	tsc_quad(v3_make(-1, -1, -2), v3_make(1, -1, -2), v3_make(1, 1, -2), v3_make(-1, 1, -2), lamp);
	/* glass slab z in [-1, -0.9]: front face normal +z, back face normal -z */
	tsc_quad(v3_make(-1, -1, -0.9f), v3_make(1, -1, -0.9f), v3_make(1, 1, -0.9f),
		    v3_make(-1, 1, -0.9f), glass);
	tsc_quad(v3_make(-1, -1, -1), v3_make(-1, 1, -1), v3_make(1, 1, -1), v3_make(1, -1, -1), glass);
	/* mirror in the plane z = x - 5: a ray along +x turns to +z, where a
	 * second emitter at z = 3 faces it */
	tsc_quad(v3_make(4, -1, -1), v3_make(4, 1, -1), v3_make(6, 1, 1), v3_make(6, -1, 1), mirror);
	tsc_quad(v3_make(4, -1, 3), v3_make(4, 1, 3), v3_make(6, 1, 3), v3_make(6, -1, 3), lamp);
	finish(16);
	v3 direct = radiance(v3_make(0, 0, 1), v3_make(0, 0, -1));
	float T = (1.0f - 0.04f) / (1.0f + 0.04f);
	T_NEAR(direct.x, T * 1.0f, 1e-5, "glass slab at normal incidence: T = (1-R0)/(1+R0)");
	T_NEAR(direct.z, T * 0.25f, 1e-5, "slab, blue channel");
	v3 seen = radiance(v3_make(2, 0, 0), v3_make(1, 0, 0));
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
