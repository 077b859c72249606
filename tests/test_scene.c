/* test_scene.c - scene loading: the glint format, OBJ/MTL, lights, memory plan,
 * and clear file:line errors on malformed input. Fixtures in tests/data/. */
#include "t.h"
#include "../src/load.h"
#include "../src/lex.h"
#include "../src/itg.h"
#include "../platform/plat.h"
#include <stdint.h>
#include <unistd.h>

#define M_PI 3.14159265358979323846

/* One loaded scene and the block it lives in. */
struct loaded {
	struct scene s;
	struct scene_counts c;
	struct arena a;
	void *block;
	size_t bytes;
	struct rt_err err;
};

static void unload(struct loaded *l)
{
	free(l->block);
	l->block = NULL;
}

/* Counts, plans and loads path; returns 0 on success (l->err otherwise). */
static int load(const char *path, struct loaded *l)
{
	memset(l, 0, sizeof *l);
	if (load_count(path, NULL, &l->c, &l->err))
		return -1;
	l->bytes = load_bytes(&l->c);
	l->block = malloc(l->bytes ? l->bytes : 1);
	arena_init(&l->a, l->block, l->bytes);
	return load_store(path, NULL, &l->c, &l->a, &l->s, &l->err);
}

static int starts(const char *s, const char *prefix) { return strncmp(s, prefix, strlen(prefix)) == 0; }

static v3 tri_vertex(const struct scene *s, uint32_t k, int i) { return s->pos[s->tri[3 * k + i]]; }

static int v3_near(v3 a, v3 b, float tol)
{
	return fabsf(a.x - b.x) <= tol && fabsf(a.y - b.y) <= tol && fabsf(a.z - b.z) <= tol;
}

/* ---- the glint format ---- */

static void test_defaults(void)
{
	struct loaded l;
	int rc = load("tests/data/empty.scn", &l);
	T_CHECK(rc == 0, "empty scene loads: %s", rc ? l.err.msg : "");
	if (rc == 0) {
		struct scene d;
		load_defaults(&d);
		T_CHECK(l.s.width == 64 && l.s.height == 48 && l.s.spp == 1 && l.s.max_depth == 8,
			"defaults image 64x48 spp 1 depth 8, got %dx%d %d %d", l.s.width, l.s.height, l.s.spp, l.s.max_depth);
		T_CHECK(v3_is_zero(l.s.env) && v3_near(l.s.cam.eye, v3_make(0, 0, 5), 0) &&
			v3_near(l.s.cam.look, v3_make(0, 0, 0), 0) && v3_near(l.s.cam.up, v3_make(0, 1, 0), 0) &&
			l.s.cam.vfov == 40.0f && l.s.cam.aperture == 0.0f && l.s.cam.shutter == 0.0f,
			"default env 0 and camera eye (0,0,5) look 0 up y fov 40 pinhole");
		T_CHECK(d.width == 64 && d.cam.vfov == 40.0f, "load_defaults agrees");
		T_CHECK(l.s.ntris == 0 && l.s.nshapes == 0 && l.s.nlights == 0 && l.s.nmats == 0, "nothing in it");
	}
	unload(&l);
}

static void test_camera_and_overrides(void)
{
	struct loaded l;
	int rc = load("tests/data/camera.scn", &l);
	T_CHECK(rc == 0, "camera.scn loads: %s", rc ? l.err.msg : "");
	if (rc == 0) {
		T_CHECK(l.s.width == 33 && l.s.height == 22, "the later image line wins: %dx%d", l.s.width, l.s.height);
		T_CHECK(l.s.spp == 7 && l.s.max_depth == 3, "spp 7 depth 3");
		T_CHECK(v3_near(l.s.env, v3_make(0.1f, 0.2f, 0.3f), 0), "env");
		const struct camera *c = &l.s.cam;
		T_CHECK(v3_near(c->eye, v3_make(1, 2, 3), 0) && v3_near(c->look, v3_make(1, 2, 0), 0) &&
			v3_near(c->up, v3_make(1, 0, 0), 0), "the later camera wins");
		T_CHECK(c->vfov == 30.0f && c->aperture == 0.25f && c->focus == 7.0f && c->shutter == 1.0f,
			"fov 30 aperture 0.25 focus 7 shutter (%g %g %g %g)", c->vfov, c->aperture, c->focus, c->shutter);
	}
	unload(&l);
}

static void test_lights(void)
{
	struct loaded l;
	int rc = load("tests/data/lights.scn", &l);
	T_CHECK(rc == 0, "lights.scn loads: %s", rc ? l.err.msg : "");
	if (rc != 0) {
		unload(&l);
		return;
	}
	const struct scene *s = &l.s;
	T_CHECK(s->ntris == 4 && s->nshapes == 3, "4 triangles, 3 shapes: %u %u", s->ntris, s->nshapes);
	/* 1 point + 4 emissive triangles + emissive sphere + disk */
	T_CHECK(s->nlights == 7, "7 lights, got %u", s->nlights);
	T_CHECK(l.c.npoints == 1 && l.c.nemit_tris == 4 && l.c.nemit_shapes == 2, "counted in pass 1");
	if (s->nlights != 7) {
		unload(&l);
		return;
	}
	const struct light *pl = &s->lights[0];
	T_CHECK(pl->kind == LIGHT_POINT && v3_near(pl->p, v3_make(0, 10, 0), 0), "point light first");
	T_NEAR(pl->power.y, 50.0, 1e-4, "point light power = watts * colour");
	T_NEAR(pl->intensity.x, 100.0 / (4.0 * M_PI), 1e-4, "I = Phi / (4 pi)");
	T_NEAR(pl->intensity.z, 25.0 / (4.0 * M_PI), 1e-5, "I = Phi / (4 pi), blue");

	/* unit quad, emit 1: each triangle area 0.5, power pi*A*Le; the pair pi;
	 * the same quad twosided emits twice as much */
	double pw = 0, pw2 = 0, area = 0;
	int kinds = 1;
	for (int i = 1; i <= 4; i++) {
		const struct light *lt = &s->lights[i];
		kinds &= lt->kind == LIGHT_TRI && lt->index == (uint32_t)(i - 1);
		kinds &= lt->radiance.x == 1.0f && lt->radiance.z == 1.0f;
		if (i <= 2) {
			pw += lt->power.x;
			area += lt->area;
		} else {
			pw2 += lt->power.z;
		}
	}
	T_CHECK(kinds, "triangle lights in triangle order with radiance 1");
	T_NEAR(area, 1.0, 1e-6, "the quad's two triangles have area 1");
	T_NEAR(pw, M_PI, 1e-5, "1x1 quad with emit 1 1 1 has power pi per channel");
	T_NEAR(pw2, 2.0 * M_PI, 1e-5, "twosided: 2 pi");

	/* emitpower 100 on a sphere of radius 0.5: L = 100 / (pi * 4 pi R^2) */
	const struct light *sl = &s->lights[5];
	double r = 0.5, want = 100.0 / (M_PI * 4.0 * M_PI * r * r);
	T_CHECK(sl->kind == LIGHT_SHAPE && sl->index == 0, "sphere light is shape 0");
	T_NEAR(sl->radiance.x, want, want * 1e-5, "emitpower 100 -> radiance 100/(pi 4 pi R^2)");
	T_NEAR(s->mats[s->shapes[0].mat].ke.y, want, want * 1e-5, "and the material's ke says so");
	T_NEAR(sl->power.z, 100.0, 1e-3, "sphere light power back to 100 W");
	T_NEAR(sl->area, 4.0 * M_PI * r * r, 1e-5, "sphere area 4 pi R^2");
	T_CHECK(v3_is_zero(s->mats[s->shapes[0].mat].kd) == 0, "emitpower keeps the diffuse albedo");

	/* one-sided disk, radius 2, emitpower 10 * (1, 0.5, 0) */
	const struct light *dl = &s->lights[6];
	double dwant = 10.0 / (M_PI * M_PI * 4.0);
	T_CHECK(dl->kind == LIGHT_SHAPE && dl->index == 1 && s->shapes[1].kind == SHAPE_DISK, "disk light is shape 1");
	T_NEAR(dl->radiance.x, dwant, dwant * 1e-5, "disk radiance red");
	T_NEAR(dl->radiance.y, 0.5 * dwant, dwant * 1e-5, "disk radiance green");
	T_CHECK(dl->radiance.z == 0.0f, "disk radiance blue 0");
	T_NEAR(dl->power.x, 10.0, 1e-4, "disk power pi * pi R^2 * Le = 10 W");
	T_CHECK(v3_near(s->shapes[1].n, v3_make(0, -1, 0), 0), "disk normal unit -y");

	/* the moving sphere at (0,0,-3) r 1, moving by (4,0,0): bounds at both ends */
	T_CHECK(v3_near(s->shapes[2].vel, v3_make(4, 0, 0), 0), "motion stored");
	T_NEAR(s->bounds.hi.x, 5.5, 1e-6, "bounds reach the emitter sphere's right side");
	T_NEAR(s->bounds.lo.z, -4.0, 1e-6, "bounds reach the moving sphere's back");
	T_NEAR(s->bounds.lo.x, -2.0, 1e-6, "bounds: disk reaches x = -2 (its rim)");
	T_NEAR(s->bounds.hi.y, 5.0, 1e-6, "bounds: the flat disk at y = 5");
	unload(&l);
}

/* ---- OBJ ---- */

static void test_fan(void)
{
	struct loaded l;
	int rc = load("tests/data/poly.obj", &l);
	T_CHECK(rc == 0, "poly.obj loads: %s", rc ? l.err.msg : "");
	if (rc == 0) {
		static const uint32_t want[5][3] = { { 0, 1, 2 }, { 0, 2, 3 }, { 4, 5, 6 }, { 4, 6, 7 }, { 4, 7, 8 } };
		T_CHECK(l.s.ntris == 5 && l.s.npos == 9, "quad + pentagon = 5 triangles over 9 vertices: %u %u", l.s.ntris, l.s.npos);
		int bad = 0;
		for (uint32_t k = 0; k < 5 && k < l.s.ntris; k++)
			for (int i = 0; i < 3; i++)
				bad += l.s.tri[3 * k + i] != want[k][i];
		T_CHECK(bad == 0, "fan (0,k,k+1): %d wrong indices", bad);
		T_CHECK(l.s.tri_nrm == NULL && l.s.nrm == NULL, "no normals stored when none are used");
		T_CHECK(l.s.nmats == 1 && l.s.mats[0].kind == MAT_DIFFUSE && l.s.mats[0].kd.x == 0.8f,
			"no mtllib: one default grey diffuse 0.8");
		T_CHECK(v3_near(tri_vertex(&l.s, 4, 2), v3_make(0, 1, 1), 0), "pentagon's last triangle ends at its 5th vertex");
	}
	unload(&l);
}

static void test_negative(void)
{
	struct loaded l;
	int rc = load("tests/data/neg.obj", &l);
	T_CHECK(rc == 0, "neg.obj loads: %s", rc ? l.err.msg : "");
	if (rc == 0) {
		static const uint32_t want[4][3] = { { 0, 1, 2 }, { 0, 2, 3 }, { 4, 5, 6 }, { 0, 1, 6 } };
		int bad = 0;
		T_CHECK(l.s.ntris == 4, "4 triangles, got %u", l.s.ntris);
		for (uint32_t k = 0; k < 4 && k < l.s.ntris; k++)
			for (int i = 0; i < 3; i++)
				bad += l.s.tri[3 * k + i] != want[k][i];
		T_CHECK(bad == 0, "negative indices resolve from the last vertex read: %d wrong", bad);
	}
	unload(&l);
}

static void test_forms(void)
{
	struct loaded l;
	int rc = load("tests/data/forms.obj", &l);
	T_CHECK(rc == 0, "forms.obj loads: %s", rc ? l.err.msg : "");
	if (rc == 0) {
		const struct scene *s = &l.s;
		T_CHECK(s->ntris == 4 && l.c.nuv == 3 && s->nnrm == 2, "4 tris, 3 vt counted, 2 normals: %u %u %u",
			s->ntris, l.c.nuv, s->nnrm);
		T_CHECK(s->tri_nrm != NULL && s->nrm != NULL, "normals stored");
		if (s->tri_nrm) {
			const uint32_t *n = s->tri_nrm;
			T_CHECK(n[0] == 0 && n[1] == 1 && n[2] == 0, "v/vt/vn normals (%u %u %u)", n[0], n[1], n[2]);
			T_CHECK(n[3] == 1 && n[4] == 0 && n[5] == 1, "v//vn normals");
			T_CHECK(n[6] == PRIM_NONE && n[7] == PRIM_NONE && n[8] == PRIM_NONE, "v/vt: no normals");
			T_CHECK(n[9] == PRIM_NONE, "v: no normals");
			T_CHECK(s->tri[3] == 0 && s->tri[4] == 2 && s->tri[5] == 3, "v//vn positions");
			T_CHECK(v3_near(s->nrm[1], v3_make(0, 0.6f, 0.8f), 0), "normal stored as read");
		}
	}
	unload(&l);
}

static void test_mtl(void)
{
	struct loaded l;
	int rc = load("tests/data/mats.obj", &l);
	T_CHECK(rc == 0, "mats.obj loads: %s", rc ? l.err.msg : "");
	if (rc != 0) {
		unload(&l);
		return;
	}
	const struct scene *s = &l.s;
	/* 7 from the MTL + the default for the unknown usemtl */
	T_CHECK(s->nmats == 8, "8 materials, got %u", s->nmats);
	T_CHECK(s->ntris == 9, "9 triangles, got %u", s->ntris);
	if (s->ntris != 9 || s->nmats != 8) {
		unload(&l);
		return;
	}
	const struct material *m = s->mats;
	const uint16_t *tm = s->tri_mat;
	T_CHECK(strcmp(m[tm[0]].name, "white") == 0 && m[tm[0]].kind == MAT_DIFFUSE &&
		v3_near(m[tm[0]].kd, v3_make(0.5f, 0.6f, 0.7f), 0), "Kd -> diffuse");
	T_CHECK(tm[1] == tm[2] && v3_near(m[tm[1]].ke, v3_make(2, 3, 4), 0), "Ke -> emission");
	T_CHECK(m[tm[3]].kind == MAT_MIRROR && v3_near(m[tm[3]].ks, v3_make(0.9f, 0.8f, 0.7f), 0), "illum 3, Kd black -> mirror");
	T_CHECK(m[tm[4]].kind == MAT_GLASS && m[tm[4]].ior == 1.33f, "illum 7 -> glass, ior Ni");
	T_CHECK(m[tm[5]].kind == MAT_GLASS && m[tm[5]].ior == 1.5f, "d < 1 -> glass, default ior 1.5");
	T_CHECK(m[tm[6]].kind == MAT_GLOSSY && m[tm[6]].exponent == 50.0f && m[tm[6]].ks.x == 0.5f, "Ks + Ns -> glossy");
	T_CHECK(m[tm[7]].kind == MAT_DIFFUSE && v3_near(m[tm[7]].kd, v3_splat(0.25f), 0), "Kd with one number is grey");
	T_CHECK(m[tm[8]].kind == MAT_DIFFUSE && v3_near(m[tm[8]].kd, v3_splat(0.8f), 0) && tm[8] != tm[0],
		"unknown usemtl -> default grey 0.8");
	/* the lamp is a 2x1 quad: two LIGHT_TRIs of area 1, power pi*A*Ke */
	T_CHECK(s->nlights == 2, "2 triangle lights, got %u", s->nlights);
	if (s->nlights == 2) {
		double a = s->lights[0].area + s->lights[1].area;
		T_CHECK(s->lights[0].kind == LIGHT_TRI && s->lights[0].index == 1 && s->lights[1].index == 2, "lamp triangles");
		T_NEAR(a, 2.0, 1e-6, "lamp area 2");
		T_NEAR(s->lights[0].power.z + s->lights[1].power.z, M_PI * 2.0 * 4.0, 1e-4, "lamp power pi A Ke (blue)");
		T_NEAR(s->lights[1].radiance.y, 3.0, 0, "lamp radiance = Ke");
	}
	unload(&l);

	rc = load("tests/data/nomtl.obj", &l);
	T_CHECK(rc == 0, "a missing MTL is not an error: %s", rc ? l.err.msg : "");
	if (rc == 0) {
		T_CHECK(l.s.nmats == 1 && l.s.mats[0].kd.y == 0.8f && l.s.ntris == 1, "default grey");
		/* no emitter: the automatic point light, irradiance pi at the centre */
		T_CHECK(l.s.nlights == 1 && l.s.lights[0].kind == LIGHT_POINT, "one point light added");
		if (l.s.nlights == 1) {
			v3 c = box3_centre(l.s.bounds);
			v3 d = v3_sub(l.s.lights[0].p, c);
			double e = l.s.lights[0].intensity.x / v3_dot(d, d);
			T_NEAR(e, M_PI, 1e-4, "I / d^2 = pi at C");
		}
	}
	unload(&l);
}

static void test_transforms(void)
{
	struct loaded l;
	int rc = load("tests/data/xform.scn", &l);
	T_CHECK(rc == 0, "xform.scn loads: %s", rc ? l.err.msg : "");
	if (rc != 0 || l.s.ntris != 3) {
		T_CHECK(0, "3 triangles");
		unload(&l);
		return;
	}
	const struct scene *s = &l.s;
	/* scale 2, then 90 degrees about z ((x,y) -> (-y,x)), then +1 in x */
	T_CHECK(v3_near(tri_vertex(s, 0, 0), v3_make(1, 2, 0), 1e-6f) && v3_near(tri_vertex(s, 0, 1), v3_make(-1, 0, 0), 1e-6f) &&
		v3_near(tri_vertex(s, 0, 2), v3_make(1, 0, 2), 1e-6f), "scale, rotate, translate in order");
	T_CHECK(s->tri_nrm && v3_near(s->nrm[s->tri_nrm[0]], v3_make(0, 1, 0), 1e-6f), "normal rotated");
	/* translate then scale: (1,0,0) -> (1,0,5)*(1,2,3) = (1,0,15) */
	T_CHECK(v3_near(tri_vertex(s, 1, 0), v3_make(1, 0, 15), 1e-6f) && v3_near(tri_vertex(s, 1, 1), v3_make(0, 2, 15), 1e-6f),
		"translate then non-uniform scale");
	T_CHECK(strcmp(s->mats[s->tri_mat[1]].name, "m") == 0, "mat overrides");
	T_CHECK(s->nmats == 3, "scene m + a default per OBJ without override: %u", s->nmats);
	/* a mirroring scale keeps the front face outward: the winding is swapped */
	v3 n0 = v3_cross(v3_sub(tri_vertex(s, 0, 1), tri_vertex(s, 0, 0)), v3_sub(tri_vertex(s, 0, 2), tri_vertex(s, 0, 0)));
	v3 n2 = v3_cross(v3_sub(tri_vertex(s, 2, 1), tri_vertex(s, 2, 0)), v3_sub(tri_vertex(s, 2, 2), tri_vertex(s, 2, 0)));
	v3 sn = s->nrm[s->tri_nrm[6]];
	T_CHECK(v3_dot(n2, sn) > 0 && v3_dot(n0, s->nrm[s->tri_nrm[0]]) > 0, "geometric and shading normals agree after a mirror");
	T_CHECK(v3_near(sn, v3_make(-1, 0, 0), 1e-6f), "mirrored normal (-1,0,0)");
	unload(&l);
}

/* ---- errors ---- */

struct bad {
	const char *path, *prefix, *says;
};

static void test_errors(void)
{
	static const struct bad cases[] = {
		{ "tests/data/bad_directive.scn", "tests/data/bad_directive.scn:3:", "unknown directive 'sphre'" },
		{ "tests/data/bad_number.scn", "tests/data/bad_number.scn:3:", "expected a number for radius, got 'abc'" },
		{ "tests/data/bad_material.scn", "tests/data/bad_material.scn:2:", "unknown material 'glas'" },
		{ "tests/data/bad_order.scn", "tests/data/bad_order.scn:1:", "unknown material 'm'" },
		{ "tests/data/bad_dup.scn", "tests/data/bad_dup.scn:2:", "already defined" },
		{ "tests/data/bad_radius.scn", "tests/data/bad_radius.scn:2:", "negative radius" },
		{ "tests/data/bad_quad.scn", "tests/data/bad_quad.scn:2:", "zero-area quad" },
		{ "tests/data/bad_fov.scn", "tests/data/bad_fov.scn:1:", "fov must be in (0,180)" },
		{ "tests/data/bad_count.scn", "tests/data/bad_count.scn:1:", "missing integer for image height" },
		{ "tests/data/bad_extra.scn", "tests/data/bad_extra.scn:1:", "unexpected '1'" },
		{ "tests/data/bad_nan.scn", "tests/data/bad_nan.scn:2:", "finite number, got 'nan'" },
		{ "tests/data/bad_huge.scn", "tests/data/bad_huge.scn:1:", "got '1e39'" },
		{ "tests/data/bad_int.scn", "tests/data/bad_int.scn:1:", "expected an integer for image height, got '48.5'" },
		{ "tests/data/bad_missing.scn", "tests/data/bad_missing.scn:3:", "no_such_mesh.obj" },
		{ "tests/data/bad_nested.scn", "tests/data/bad_index0.obj:4:", "index 0" },
		{ "tests/data/bad_index0.obj", "tests/data/bad_index0.obj:4:", "vertex index 0" },
		{ "tests/data/bad_range.obj", "tests/data/bad_range.obj:5:", "vertex index 9 out of range" },
		{ "tests/data/bad_negrange.obj", "tests/data/bad_negrange.obj:5:", "vertex index -4 out of range" },
		{ "tests/data/bad_twovert.obj", "tests/data/bad_twovert.obj:3:", "face with 2 vertices" },
		{ "tests/data/bad_number.obj", "tests/data/bad_number.obj:3:", "got 'x'" },
		{ "tests/data/bad_nonfinite.obj", "tests/data/bad_nonfinite.obj:3:", "finite number, got 'inf'" },
		{ "tests/data/bad_normal.obj", "tests/data/bad_normal.obj:5:", "normal index 2 out of range" },
		{ "tests/data/bad_corner.obj", "tests/data/bad_corner.obj:4:", "bad face vertex '2/x'" },
		{ "tests/data/bad_mtl.obj", "tests/data/bad_mtl.mtl:4:", "got 'oops'" },
		{ "tests/data/bad_longline.obj", "tests/data/bad_longline.obj:3:", "line longer than" },
		/* input that used to load and render black, or hang */
		{ "tests/data/noise.obj", "tests/data/noise.obj:", "(not a text file)" },
		{ "tests/data/empty.obj", "tests/data/empty.obj:", "no faces" },
		{ "tests/data/bad_noface.obj", "tests/data/bad_noface.obj:", "no faces" },
		{ "tests/data/bad_notobj.obj", "tests/data/bad_notobj.obj:1:", "not an OBJ file: 3 of its 4 statements" },
		{ "tests/data/bad_nul.scn", "tests/data/bad_nul.scn:2:", "NUL byte" },
		{ "tests/data/bad_nul.obj", "tests/data/bad_nul.obj:2:", "NUL byte" },
		{ "tests/data/bad_ctrl.scn", "tests/data/bad_ctrl.scn:2:", "control byte 0x1b" },
		{ "tests/data/bad_cam_close.scn", "tests/data/bad_cam_close.scn:4:", "camera eye and look are too close" },
		{ "tests/data/bad_cam_up.scn", "tests/data/bad_cam_up.scn:4:", "camera up is too short" },
		{ "tests/data/bad_cam_far.scn", "tests/data/bad_cam_far.scn:4:", "camera eye 3e+38 is beyond the coordinate limit" },
		{ "tests/data/bad_far.scn", "tests/data/bad_far.scn:3:", "triangle vertex 1e+30 is beyond" },
		{ "tests/data/bad_scale.scn", "tests/data/tri.obj:1:", "after the transform of tests/data/bad_scale.scn:2" },
		{ "/dev/zero", "/dev/zero:1:", "NUL byte" },
		{ "tests/data/bad_rough.scn", "tests/data/bad_rough.scn:1:", "roughness must be at least 0.001" },
		{ "tests/data/bad_exponent.scn", "tests/data/bad_exponent.scn:1:", "exponent must be at most 1e6" },
		{ "tests/data/no_such_file.scn", "tests/data/no_such_file.scn:", "cannot open" },
		{ "tests/data/no_such_file.obj", "tests/data/no_such_file.obj:", "cannot open" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct scene_counts c;
		struct rt_err e;
		memset(&e, 0, sizeof e);
		int rc = load_count(cases[i].path, NULL, &c, &e);
		T_CHECK(rc != 0 && e.code == 2 && starts(e.msg, cases[i].prefix) && strstr(e.msg, cases[i].says),
			"%s: want '%s ... %s', got '%s' (code %d)", cases[i].path, cases[i].prefix, cases[i].says, e.msg, e.code);
	}
}

/* An MTL's Ns beyond what float evaluates is clamped, as Kd and Ks are. */
static void test_sharp_mtl(void)
{
	struct loaded l;
	int rc = load("tests/data/sharp.obj", &l);
	T_CHECK(rc == 0 && l.s.nmats == 1 && l.s.mats[0].kind == MAT_GLOSSY && l.s.mats[0].exponent == MAT_EXPONENT_MAX,
		"Ns 1e30 loads as a glossy exponent of %g: %s", rc ? 0.0 : (double)l.s.mats[0].exponent, rc ? l.err.msg : "");
	unload(&l);
}

/* ---- what a loaded scene can show (load_check) ---- */

/* ---- the method line: the loader takes the names of SCENE_METHOD_NAMES and
 * stores the name; the command line resolves it through the integrators'
 * table. The two lists must agree. ---- */

static int write_text(const char *path, const char *text)
{
	FILE *f = fopen(path, "wb");
	if (!f)
		return -1;
	fputs(text, f);
	return fclose(f);
}

static void test_method_names(void)
{
	char list[] = SCENE_METHOD_NAMES, *w = list;
	int words = 0, ok = 1;
	for (;;) {
		size_t k = strcspn(w, ",");
		char end = w[k];
		w[k] = '\0';
		ok &= strlen(w) < SCENE_METHOD_NAME_MAX && itg_method_from_name(w) != -1;
		words++;
		if (end == '\0')
			break;
		w += k + 1;
		w += strspn(w, " ");
	}
	T_CHECK(ok && words == ITG_COUNT + 1, "each of the %d names in SCENE_METHOD_NAMES is a method", words);
	for (int m = 0; m < ITG_COUNT; m++) {
		const char *name = itg_method_name(m), *at = strstr(SCENE_METHOD_NAMES, name);
		size_t n = strlen(name);
		/* as a whole word of the list, not a prefix of one ("path" in "path-nee") */
		while (at && (at[n] != ',' && at[n] != '\0'))
			at = strstr(at + 1, name);
		T_CHECK(at != NULL, "method %s is in SCENE_METHOD_NAMES", name);
	}

	char path[64];
	snprintf(path, sizeof path, "/tmp/glint_test_method.%ld.scn", (long)getpid());
	static const struct { const char *text, *name, *err; } cases[] = {
		{ "image 4 4\n", "", NULL },
		{ "method path-nee\n", "path-nee", NULL },
		{ "method whitted\nmethod light # the last one\n", "light", NULL },
		{ "method auto\n", "auto", NULL },
		{ "image 4 4\nmethod fancy\n", NULL, ":2: unknown method 'fancy' (" SCENE_METHOD_NAMES ")" },
		{ "method path-nee-but-longer-than-16\n", NULL, ":1: unknown method 'path-nee-but-longer-than-16'" },
		{ "method\n", NULL, ":1: method needs a name" },
		{ "method path now\n", NULL, ":1: unexpected 'now' after method" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct scene_counts c;
		struct rt_err e;
		memset(&e, 0, sizeof e);
		int rc = write_text(path, cases[i].text) ? -2 : load_count(path, NULL, &c, &e);
		if (cases[i].name)
			T_CHECK(rc == 0 && strcmp(c.method_name, cases[i].name) == 0, "'%s' loads with method '%s' (rc %d, '%s')",
				cases[i].text, cases[i].name, rc, rc == 0 ? c.method_name : e.msg);
		else
			T_CHECK(rc == -1 && e.code == 2 && starts(e.msg, path) && strstr(e.msg, cases[i].err),
				"'%s' fails with '%s', got '%s'", cases[i].text, cases[i].err, e.msg);
	}
	remove(path);
}

/* ---- lights from the command line (load_extra: --light) ---- */

static int load_x(const char *path, const struct load_extra *x, struct loaded *l)
{
	memset(l, 0, sizeof *l);
	if (load_count(path, x, &l->c, &l->err))
		return -1;
	l->bytes = load_bytes(&l->c);
	l->block = malloc(l->bytes ? l->bytes : 1);
	arena_init(&l->a, l->block, l->bytes);
	return load_store(path, x, &l->c, &l->a, &l->s, &l->err);
}

static void test_flag_lights(void)
{
	char path[64];
	snprintf(path, sizeof path, "/tmp/glint_test_flag.%ld.scn", (long)getpid());
	write_text(path, "material w diffuse 1 1 1\nsphere 0 0 0 1 w\nlight point 0 5 0 10\nenv 0.1 0.1 0.1\n");
	static const char *const three[] = { "point 1,2,3,40", "sky 0.5,0.25,0", "point 0,0,9,0" };
	struct load_extra x = { three, 3 };
	struct loaded a, b;
	int ra = load_x(path, NULL, &a), rb = load_x(path, &x, &b);
	T_CHECK(ra == 0 && rb == 0, "the scene loads with and without the flags (%s)", rb ? b.err.msg : a.err.msg);
	if (ra == 0 && rb == 0) {
		T_CHECK(a.s.nlights == 1 && b.c.npoints == 3 && b.s.nlights == 3, "two point lights added: %u, %u",
			a.s.nlights, b.s.nlights);
		const struct light *l = &b.s.lights[1];
		T_CHECK(l->kind == LIGHT_POINT && v3_near(l->p, v3_make(1, 2, 3), 0) && v3_near(l->power, v3_splat(40), 0) &&
			fabsf(l->intensity.x - 40.0f / (4.0f * (float)M_PI)) <= 1e-6f,
			"--light point 1,2,3,40 is a light point 1 2 3 40 line: I = 40/(4 pi)");
		T_CHECK(v3_near(b.s.lights[0].p, v3_make(0, 5, 0), 0), "the scene's own light stays first");
		T_CHECK(v3_near(b.s.env, v3_make(0.6f, 0.35f, 0.1f), 1e-6f), "--light sky adds to the env: (%g %g %g)",
			(double)b.s.env.x, (double)b.s.env.y, (double)b.s.env.z);
		T_CHECK(a.s.hash != b.s.hash, "the lights from the flags are part of the scene's hash");
		T_CHECK(load_bytes(&b.c) > load_bytes(&a.c), "and of its memory plan");
	}
	unload(&a);
	unload(&b);

	/* a bare OBJ: the flag's light replaces the automatic one, unmoved */
	static const char *const one[] = { "point 0,3,0,7" };
	struct load_extra x1 = { one, 1 };
	ra = load_x("tests/data/tri.obj", NULL, &a);
	rb = load_x("tests/data/tri.obj", &x1, &b);
	T_CHECK(ra == 0 && rb == 0, "a bare OBJ loads with and without the flag");
	if (ra == 0 && rb == 0)
		T_CHECK(a.s.nlights == 1 && b.s.nlights == 1 && v3_near(b.s.lights[0].p, v3_make(0, 3, 0), 0) &&
			v3_near(b.s.lights[0].power, v3_splat(7), 0) && !v3_near(a.s.lights[0].power, v3_splat(7), 0),
			"the OBJ's one light is the flag's, as given");
	unload(&a);
	unload(&b);

	static const char *const bad[][2] = {
		{ "point 1,2", "point wants X,Y,Z,WATTS, got '1,2'" },
		{ "sky 1,2,3,4", "sky wants R,G,B" },
		{ "point 1,2,x,4", "expected a number in X,Y,Z,WATTS, got 'x'" },
		{ "point 1,2,3,-4", "light power must not be negative" },
		{ "sky -1,0,0", "sky radiance must not be negative" },
		{ "lamp 1,2,3", "unknown light kind 'lamp'" },
		{ "point", "wants point X,Y,Z,WATTS or sky R,G,B" },
		{ "point 1,2,3,4 5", "unexpected '5'" },
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		struct load_extra xb = { &bad[i][0], 1 };
		struct scene_counts c;
		struct rt_err e;
		memset(&e, 0, sizeof e);
		int rc = load_count(path, &xb, &c, &e);
		T_CHECK(rc == -1 && e.code == 2 && starts(e.msg, "glint: --light: ") && strstr(e.msg, bad[i][1]),
			"'%s': want 'glint: --light: ...%s', got '%s'", bad[i][0], bad[i][1], e.msg);
	}
	remove(path);
}

static void test_check(void)
{
	static const struct {
		const char *path;
		int want;            /* load_check's verdict */
		const char *says;
	} cases[] = {
		{ "tests/data/empty.scn", -1, "nothing to render" },
		{ "tests/data/bad_nogeom.scn", -1, "nothing to render" },
		{ "tests/data/bad_nolight.scn", -1, "no light" },
		{ "tests/data/envonly.scn", 1, "warning: no geometry" },
		{ "tests/data/lights.scn", 0, "" },
		{ "scenes/cornell.scn", 0, "" },
		{ "scenes/furnace.scn", 0, "" },
		{ "tests/data/mats.obj", 0, "" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct loaded l;
		int rc = load(cases[i].path, &l);
		T_CHECK(rc == 0, "%s loads: %s", cases[i].path, rc ? l.err.msg : "");
		if (rc == 0) {
			struct rt_err e;
			memset(&e, 0, sizeof e);
			int v = load_check(&l.s, cases[i].path, &e);
			int code = v < 0 ? 2 : 0;
			T_CHECK(v == cases[i].want && (v == 0 || (starts(e.msg, cases[i].path) && strstr(e.msg, cases[i].says) &&
								 e.code == code)),
				"%s: load_check %d '%s' (code %d), want %d '%s'", cases[i].path, v, e.msg, e.code,
				cases[i].want, cases[i].says);
		}
		unload(&l);
	}
}

/* ---- the line reader: NUL and control bytes, limits ---- */

static char lines_tmp[64];

static void test_lines(void)
{
	snprintf(lines_tmp, sizeof lines_tmp, "/tmp/glint_test_lines.%ld", (long)getpid());
	/* one of each byte below 0x20 and 0x7f in an otherwise good line */
	int refused = 0, kept = 0;
	for (int c = 0; c < 0x80; c++) {
		if (c >= 0x20 && c < 0x7f)
			continue;
		FILE *f = fopen(lines_tmp, "wb");
		fprintf(f, "# first\nab");
		fputc(c, f);
		fprintf(f, "cd\n");
		fclose(f);
		struct plat_lines lr;
		struct rt_err e;
		memset(&e, 0, sizeof e);
		const char *line = NULL;
		int r1 = -1, r2 = -1;
		if (plat_lines_open(&lr, lines_tmp, &e) == 0) {
			r1 = plat_lines_next(&lr, &line, &e);
			r2 = plat_lines_next(&lr, &line, &e);
			plat_lines_close(&lr);
		}
		int text = c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
		if (text)
			kept += r1 == 1 && r2 == 1;
		else
			refused += r1 == 1 && r2 == -1 && e.code == 2 && starts(e.msg, lines_tmp) && strstr(e.msg, ":2: ") &&
				   strstr(e.msg, c == 0 ? "NUL byte" : "control byte") != NULL;
	}
	remove(lines_tmp);
	T_CHECK(kept == 5 && refused == 28, "tab, LF, CR, VT, FF kept (%d of 5), the other 27 C0 bytes and DEL refused "
		"at their line (%d of 28)", kept, refused);

	/* the longest lines (PLAT_LINE_MAX - 1 bytes before the LF, a CR
	 * included), and a last line without a newline; then one byte more */
	FILE *f = fopen(lines_tmp, "wb");
	for (int i = 0; i < PLAT_LINE_MAX - 2; i++)
		fputc('x', f);
	fprintf(f, "\r\n");
	for (int i = 0; i < PLAT_LINE_MAX - 1; i++)
		fputc('y', f);
	fprintf(f, "\nlast");
	fclose(f);
	struct plat_lines lr;
	struct rt_err e;
	const char *line = NULL;
	size_t len[3] = { 0, 0, 0 };
	int r[4] = { -1, -1, -1, -1 };
	if (plat_lines_open(&lr, lines_tmp, &e) == 0) {
		for (int i = 0; i < 4; i++) {
			r[i] = plat_lines_next(&lr, &line, &e);
			if (i < 3 && r[i] == 1)
				len[i] = strlen(line);
		}
		plat_lines_close(&lr);
	}
	T_CHECK(r[0] == 1 && r[1] == 1 && r[2] == 1 && r[3] == 0 && len[0] == PLAT_LINE_MAX - 2 &&
		len[1] == PLAT_LINE_MAX - 1 && len[2] == 4,
		"lines of %d (CR LF) and %d bytes and a last one without newline read back (%d %d %d %d; %zu %zu %zu)",
		PLAT_LINE_MAX - 2, PLAT_LINE_MAX - 1, r[0], r[1], r[2], r[3], len[0], len[1], len[2]);
	f = fopen(lines_tmp, "wb");
	fprintf(f, "\n");
	for (int i = 0; i < PLAT_LINE_MAX; i++)
		fputc('z', f);
	fclose(f);
	r[0] = r[1] = -1;
	memset(&e, 0, sizeof e);
	if (plat_lines_open(&lr, lines_tmp, &e) == 0) {
		r[0] = plat_lines_next(&lr, &line, &e);
		r[1] = plat_lines_next(&lr, &line, &e);
		plat_lines_close(&lr);
	}
	T_CHECK(r[0] == 1 && r[1] == -1 && e.code == 2 && strstr(e.msg, ":2: line longer than 4095 bytes"),
		"a %d-byte line is refused at its line: '%s'", PLAT_LINE_MAX, e.msg);
	remove(lines_tmp);
}

/* ---- the project's scenes and the memory plan ---- */

static void test_scenes_and_plan(void)
{
	static const char *const scenes[] = { "scenes/default.scn", "scenes/whitted.scn", "scenes/cornell.scn", "scenes/veach-mis.scn",
					      "scenes/furnace.scn",
					      "tests/data/lights.scn", "tests/data/xform.scn", "tests/data/mats.obj" };
	for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
		struct loaded l;
		int rc = load(scenes[i], &l);
		T_CHECK(rc == 0, "%s loads: %s", scenes[i], rc ? l.err.msg : "");
		if (rc != 0) {
			unload(&l);
			continue;
		}
		T_CHECK(l.a.peak <= l.bytes && l.a.used <= l.a.peak, "%s: peak %zu within load_bytes %zu", scenes[i], l.a.peak, l.bytes);
		if (i < 5)
			T_CHECK(l.s.nlights > 0, "%s has lights", scenes[i]);
		/* again into a block one byte short of the peak: a clean failure */
		size_t peak = l.a.peak;
		struct arena a2;
		struct scene s2;
		struct rt_err e2;
		memset(&e2, 0, sizeof e2);
		arena_init(&a2, l.block, peak - 1);
		rc = load_store(scenes[i], NULL, &l.c, &a2, &s2, &e2);
		T_CHECK(rc != 0 && a2.used == 0 && e2.code == 1 && strstr(e2.msg, "needs"),
			"%s: one byte short fails cleanly: rc %d used %zu '%s'", scenes[i], rc, a2.used, e2.msg);
		/* and into exactly the peak: loads again, identically */
		arena_init(&a2, l.block, peak);
		struct scene_counts c = l.c;
		rc = load_store(scenes[i], NULL, &c, &a2, &s2, &e2);
		T_CHECK(rc == 0 && s2.ntris == l.s.ntris && s2.nlights == l.s.nlights, "%s: loads into exactly its peak", scenes[i]);
		/* counts that do not match the file (a file changed between the passes) fail, not overflow */
		if (c.ntris > 0) {
			c.ntris--;
			arena_init(&a2, l.block, l.bytes);
			rc = load_store(scenes[i], NULL, &c, &a2, &s2, &e2);
			T_CHECK(rc != 0 && a2.used == 0 && e2.code == 1 && strstr(e2.msg, "changed"),
				"%s: pass 2 refuses to store beyond pass 1's counts: '%s'", scenes[i], e2.msg);
		}
		unload(&l);
	}

	struct loaded l;
	int rc = load("scenes/veach-mis.scn", &l);
	if (rc == 0) {
		/* four equal-power emitters: power = pi * 4 pi r^2 * L */
		double p0 = 0;
		int same = 1;
		for (uint32_t i = 0; i < 4 && i < l.s.nlights; i++) {
			double p = l.s.lights[i].power.x;
			if (i == 0)
				p0 = p;
			same &= fabs(p - p0) <= 2e-3 * p0;
		}
		T_CHECK(l.s.nlights == 5 && same, "veach: 5 sphere lights, the first four of equal power (%g)", p0);
	}
	unload(&l);
	rc = load("scenes/furnace.scn", &l);
	if (rc == 0) {
		/* a twosided sphere emits on both sides: power 2 pi A Le */
		T_CHECK(l.s.nlights == 1 && l.s.lights[0].kind == LIGHT_SHAPE && l.s.mats[0].twosided, "furnace: one twosided sphere light");
		T_NEAR(l.s.lights[0].power.x, 2.0 * M_PI * 4.0 * M_PI * 100.0, 0.1, "furnace: power 2 pi 4 pi R^2 Le");
	}
	unload(&l);
	rc = load("scenes/cornell.scn", &l);
	if (rc == 0) {
		const struct scene *s = &l.s;
		T_CHECK(s->ntris == 38 && s->npos == 76 && s->nshapes == 0 && s->nmats == 4, "cornell: 19 quads (4 vertices each), 4 materials");
		T_CHECK(s->nlights == 2, "cornell: the light's two triangles, no point light");
		T_CHECK(s->width == 256 && s->height == 256 && s->cam.vfov == 39.3077f, "cornell camera");
		double pw = 0, area = 0;
		int down = 1;
		for (uint32_t i = 0; i < s->nlights && i < 2; i++) {
			const struct light *lt = &s->lights[i];
			pw += lt->power.x;
			area += lt->area;
			v3 n = v3_cross(v3_sub(tri_vertex(s, lt->index, 1), tri_vertex(s, lt->index, 0)),
					v3_sub(tri_vertex(s, lt->index, 2), tri_vertex(s, lt->index, 0)));
			down &= n.y < 0 && n.x == 0 && n.z == 0;
		}
		T_NEAR(area, 130.0 * 105.0, 1e-2, "light area 130 x 105 mm");
		T_NEAR(pw, M_PI * 130.0 * 105.0 * 17.0, 1.0, "light power pi A Le (red)");
		T_CHECK(down, "the light's front face points -y");
		/* every front face looks into the room (walls) or out of its block */
		v3 room = v3_make(278, 274, 280);
		int bad = 0;
		for (uint32_t k = 0; k < s->ntris; k++) {
			v3 p0 = tri_vertex(s, k, 0);
			v3 n = v3_cross(v3_sub(tri_vertex(s, k, 1), p0), v3_sub(tri_vertex(s, k, 2), p0));
			v3 ctr = v3_scale(v3_add(p0, v3_add(tri_vertex(s, k, 1), tri_vertex(s, k, 2))), 1.0f / 3.0f);
			/* walls: the room's centre is in front; block faces: the camera side of the block is */
			int block = k >= 22;
			v3 ref = block ? (k < 32 ? v3_make(186, 82, 168) : v3_make(368, 165, 351)) : room;
			float side = v3_dot(n, v3_sub(ref, ctr));
			bad += block ? side >= 0 : side <= 0;
		}
		T_CHECK(bad == 0, "cornell: %d triangles face the wrong way", bad);
		T_NEAR(s->bounds.hi.x, 556.0, 1e-3, "cornell bounds");
	}
	unload(&l);
}

/* ---- numbers ---- */

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static uint64_t next(void)
{
	uint64_t z = (rng += 0x9E3779B97F4A7C15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

static void test_numbers(void)
{
	int n = t_emulated() ? 20000 : 300000, bad = 0, first = 1;
	char buf[64];
	for (int i = 0; i < n; i++) {
		uint64_t r = next();
		double x = (double)(r >> 11) / 9007199254740992.0;
		int kind = (int)(next() % 6);
		switch (kind) {
		case 0: snprintf(buf, sizeof buf, "%.6f", (x - 0.5) * 40.0); break;
		case 1: snprintf(buf, sizeof buf, "%.9g", (x - 0.5) * 1e4); break;
		case 2: snprintf(buf, sizeof buf, "%.7e", x * pow(10.0, (double)(int)(next() % 60) - 30)); break;
		case 3: snprintf(buf, sizeof buf, "%.17g", x); break;
		case 4: snprintf(buf, sizeof buf, "%d", (int)(next() % 2000001) - 1000000); break;
		default: snprintf(buf, sizeof buf, "%.3f", x * 10.0); break;
		}
		float got = -1.0f, want = strtof(buf, NULL);
		int rc = lex_float(buf, strlen(buf), &got);
		if (rc != 0 || memcmp(&got, &want, sizeof got) != 0) {
			bad++;
			if (first)
				printf("number '%s': got %.9g want %.9g (rc %d)\n", buf, got, want, rc);
			first = 0;
		}
	}
	T_CHECK(bad == 0, "%d of %d numbers differ from strtof", bad, n);
	static const char *const good[] = { "1", "-2.5", "+3.", ".5", "1e3", "1E-3", "-0", "0.000", "00012.5000" };
	static const float gv[] = { 1.0f, -2.5f, 3.0f, 0.5f, 1000.0f, 0.001f, -0.0f, 0.0f, 12.5f };
	static const char *const junk[] = { "", "-", ".", "e5", "1e", "1e+", "1.2.3", "1-2", "abc", "0x10", "1,5" };
	static const char *const inf[] = { "inf", "-INF", "nan", "NaN", "Infinity", "1e39", "-4e38" };
	int ok = 1;
	for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
		float f;
		ok &= lex_float(good[i], strlen(good[i]), &f) == 0 && f == gv[i];
	}
	T_CHECK(ok, "plain numbers");
	ok = 1;
	for (size_t i = 0; i < sizeof junk / sizeof junk[0]; i++) {
		float f;
		ok &= lex_float(junk[i], strlen(junk[i]), &f) == 1;
	}
	T_CHECK(ok, "junk is not a number");
	ok = 1;
	for (size_t i = 0; i < sizeof inf / sizeof inf[0]; i++) {
		float f;
		ok &= lex_float(inf[i], strlen(inf[i]), &f) == 2;
	}
	T_CHECK(ok, "inf, nan and overflow are not finite");
}

/* ---- the shared meshes ---- */

struct mesh_ref {
	const char *rel;
	uint32_t tris, verts;
	float lo[3], hi[3];
	int big;
};

static void test_shared(void)
{
	static const struct mesh_ref refs[] = {
		{ "meshes/CornellBox-Original.obj", 36, 72, { -1.02f, 0, -1.04f }, { 1, 1.99f, 0.99f }, 0 },
		{ "meshes/teapot.obj", 6320, 3644, { -3, 0, -2 }, { 3.434f, 3.15f, 2 }, 0 },
		{ "meshes/stanford-bunny.obj", 69451, 35947, { -0.09469f, 0.032987f, -0.061874f }, { 0.061009f, 0.187321f, 0.0588f }, 1 },
		{ "meshes/sponza.obj", 66454, 39999, { -17.4028f, -0.906689f, -7.79851f }, { 17.4172f, 15.6533f, 7.80149f }, 1 },
	};
	for (size_t i = 0; i < sizeof refs / sizeof refs[0]; i++) {
		const struct mesh_ref *r = &refs[i];
		const char *path = t_shared(r->rel);
		if (!path) {
			T_SKIP("%s not found (GLINT_SHARED)", r->rel);
			continue;
		}
		if (r->big && t_emulated()) {
			T_SKIP("%s: too slow under emulation", r->rel);
			continue;
		}
		char keep[4096];
		snprintf(keep, sizeof keep, "%s", path);
		struct loaded l;
		double t0 = plat_now();
		int rc = load(keep, &l);
		double t1 = plat_now();
		T_CHECK(rc == 0, "%s loads: %s", r->rel, rc ? l.err.msg : "");
		if (rc != 0) {
			unload(&l);
			continue;
		}
		printf("load %s: %u triangles, %u vertices, %.1f ms (both passes), %zu bytes\n", r->rel, l.s.ntris, l.s.npos,
		       1e3 * (t1 - t0), l.bytes);
		T_CHECK(l.s.ntris == r->tris && l.s.npos == r->verts, "%s: %u triangles %u vertices, got %u %u", r->rel,
			r->tris, r->verts, l.s.ntris, l.s.npos);
		v3 lo = v3_make(r->lo[0], r->lo[1], r->lo[2]), hi = v3_make(r->hi[0], r->hi[1], r->hi[2]);
		float tol = 1e-5f * v3_len(v3_sub(hi, lo));
		T_CHECK(v3_near(l.s.bounds.lo, lo, tol) && v3_near(l.s.bounds.hi, hi, tol), "%s: bounding box as SOURCES.md", r->rel);
		/* BENCH.md's default camera and shadow point */
		v3 c = box3_centre(l.s.bounds);
		float R = 0.5f * v3_len(v3_sub(l.s.bounds.hi, l.s.bounds.lo));
		v3 e = v3_make(sinf(GL_PI / 4) * cosf(GL_PI / 6), sinf(GL_PI / 6), cosf(GL_PI / 4) * cosf(GL_PI / 6));
		v3 eye = v3_madd(c, e, R / sinf(20.0f * GL_PI / 180.0f));
		T_CHECK(v3_near(l.s.cam.eye, eye, 1e-4f * R) && v3_near(l.s.cam.look, c, 1e-5f * R) && l.s.cam.vfov == 40.0f &&
			l.s.width == 320 && l.s.height == 240, "%s: automatic camera", r->rel);
		if (i == 0) {
			T_CHECK(l.s.nlights == 1 && l.s.lights[0].kind == LIGHT_POINT &&
				v3_near(l.s.lights[0].p, v3_add(c, v3_scale(v3_make(-0.6f, 1.5f, 0.9f), R)), 1e-4f * R),
				"cornell OBJ without its MTL: the point light at Lp");
		}
		unload(&l);
	}
}

int main(void)
{
	test_defaults();
	test_camera_and_overrides();
	test_lights();
	test_fan();
	test_negative();
	test_forms();
	test_mtl();
	test_transforms();
	test_errors();
	test_method_names();
	test_flag_lights();
	test_check();
	test_sharp_mtl();
	test_lines();
	test_scenes_and_plan();
	test_numbers();
	test_shared();
	return t_done();
}
