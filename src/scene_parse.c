/* scene_parse.c - the glint scene format.
 *
 * A scene file is text, one directive per line. Words are separated by blanks;
 * '#' starts a comment that runs to the end of the line; blank lines are
 * ignored. Numbers are decimal (1, -2.5, 1e-3); inf and nan are refused.
 * Names are 1 to 31 characters without blanks or '#'. A material must be
 * defined before a line uses it, and only once. Later image, spp, depth, env
 * and camera lines replace earlier ones. Lengths are in scene units, radiance
 * in W/(sr m^2), light power in watts.
 *
 *   image W H                  image size in pixels, 1..16384 each   (64 48)
 *   spp N                      samples per pixel, >= 1                (1)
 *   depth N                    most bounces a path may take, 0..2^20 (8);
 *                              0: only what the camera ray hits
 *   method NAME                the integrator the scene is made for: auto,
 *                              whitted, distrib, path, path-bsdf, path-nee, light (auto);
 *                              the command line's --method wins
 *   camera eye X Y Z look X Y Z [up X Y Z] fov DEG [aperture R] [focus D] [shutter]
 *                              pinhole unless aperture (thin lens radius) > 0;
 *                              focus defaults to |look - eye|; shutter opens
 *                              the shutter over [0,1) for motion blur; up
 *                              defaults to 0 1 0; fov is vertical, in (0,180).
 *                              Default: eye 0 0 5 look 0 0 0 up 0 1 0 fov 40.
 *   env R G B                  uniform environment radiance          (0 0 0)
 *
 *   material NAME diffuse R G B                 Lambert, albedo in [0,1]
 *   material NAME mirror R G B                  perfect mirror, tint in [0,1]
 *   material NAME glass IOR [R G B]             smooth dielectric, tint (1 1 1)
 *   material NAME glossy KDR KDG KDB KSR KSG KSB exponent E    (or: roughness A)
 *   material NAME emit R G B                    emission only (black otherwise)
 *     then, on any material, in any order:
 *       emit R G B             add emitted radiance
 *       emitpower W [R G B]    emit W watts (times the colour, default 1 1 1)
 *                              in total over every surface using the material:
 *                              after loading, L = W colour / (pi A sides), A the
 *                              total area
 *       twosided               emit from both faces (sides = 2; a sphere then
 *                              also emits inwards); default: the front face,
 *                              a sphere's outside
 *
 *   light point X Y Z WATTS [R G B]      isotropic point light, flux WATTS*colour
 *   sphere X Y Z RADIUS MAT [move DX DY DZ]   the centre moves by D over the shutter
 *   disk X Y Z NX NY NZ RADIUS MAT            emits towards its normal
 *   quad X0 Y0 Z0 X1 Y1 Z1 X2 Y2 Z2 X3 Y3 Z3 MAT
 *                              triangles (0,1,2) and (0,2,3); the front face is
 *                              the side the right-handed normal (1-0)x(2-0)
 *                              points to, i.e. counter-clockwise seen from it
 *   triangle X0 Y0 Z0 X1 Y1 Z1 X2 Y2 Z2 MAT
 *   mesh PATH [mat MAT] [scale S | scale SX SY SZ] [rotate AX AY AZ DEG] [translate X Y Z]
 *                              a Wavefront OBJ (+MTL), PATH relative to this
 *                              file's folder; the transforms apply in the order
 *                              written (several allowed; rotate turns DEG degrees
 *                              right-handedly about the axis); mat replaces the
 *                              OBJ's own materials
 *
 * Errors read "FILE:LINE: what is wrong", naming the token:
 *   scenes/x.scn:7: unknown directive 'sphre'
 *   scenes/x.scn:3: expected a number for radius, got 'abc'
 *   scenes/x.scn:9: unknown material 'glas'
 * Radii must be positive, triangles and quads must have area, normals and
 * rotation axes must be non-zero, colours and powers must not be negative.
 * Coordinates and lengths (positions, radii, moves, translations, aperture,
 * focus) lie within +-1e9 (SCENE_COORD_MAX, after mesh transforms too); the
 * camera must give a frame float can hold (cam_check); a glossy exponent is
 * at most 1e6 and a roughness at least 0.001: sharper lobes overflow float
 * (NaN samples were counted from exponent 1e9 and roughness 1e-5 on). */
#include "scene_parse.h"
#include "obj.h"
#include "cam.h"
#include "../platform/plat.h"
#include <string.h>

#define SHOW(t, n) (int)((n) > 40 ? 40 : (n)), (t)

static int peek_num(const char *p)
{
	const char *t;
	size_t n;
	float f;
	return lex_tok(&p, &t, &n) && lex_float(t, n, &f) != 1;
}

/* Whether [w, w+n) is one of the words of list ("a, b, c"). */
static int word_in(const char *list, const char *w, size_t n)
{
	for (const char *p = list;;) {
		size_t k = strcspn(p, ",");
		if (k == n && memcmp(p, w, n) == 0)
			return 1;
		if (p[k] == '\0')
			return 0;
		p += k + 1;
		p += strspn(p, " ");
	}
}

static int nonneg3(struct lex *L, const float *c, const char *what)
{
	for (int i = 0; i < 3; i++)
		if (c[i] < 0.0f)
			return lex_fail(L, "%s must not be negative, got %g", what, (double)c[i]);
	return 0;
}

static int albedo3(struct lex *L, const char **p, const char *what, v3 *out)
{
	float c[3];
	if (lex_nums(L, p, what, c, 3))
		return -1;
	for (int i = 0; i < 3; i++)
		if (c[i] < 0.0f || c[i] > 1.0f)
			return lex_fail(L, "%s must be in [0,1], got %g", what, (double)c[i]);
	*out = v3_make(c[0], c[1], c[2]);
	return 0;
}

static int name_tok(struct lex *L, const char **p, const char *what, const char **t, size_t *n)
{
	if (!lex_tok(p, t, n))
		return lex_fail(L, "missing %s", what);
	if (*n >= MAT_NAME_MAX)
		return lex_fail(L, "%s '%.*s' longer than %d characters", what, SHOW(*t, *n), MAT_NAME_MAX - 1);
	return 0;
}

static int use_mat(struct lex *L, const char **p, uint16_t *mat, int *emits)
{
	const char *t;
	size_t n;
	if (name_tok(L, p, "material name", &t, &n))
		return -1;
	if (!lex_mat_find(L, t, n, 0, mat, emits))
		return lex_fail(L, "unknown material '%.*s'", SHOW(t, n));
	return 0;
}

static int d_material(struct lex *L, const char *p)
{
	const char *name, *t;
	size_t nn, n;
	uint16_t idx;
	int em;
	if (name_tok(L, &p, "material name", &name, &nn))
		return -1;
	if (lex_mat_find(L, name, nn, 0, &idx, &em))
		return lex_fail(L, "material '%.*s' already defined", SHOW(name, nn));
	if (!lex_tok(&p, &t, &n))
		return lex_fail(L, "missing material kind after '%.*s' (diffuse, mirror, glass, glossy or emit)", SHOW(name, nn));
	struct material m;
	memset(&m, 0, sizeof m);
	m.ior = 1.5f;
	int have_emit = 0, have_power = 0;
	v3 power = v3_splat(0.0f);
	if (lex_is(t, n, "diffuse")) {
		m.kind = MAT_DIFFUSE;
		if (albedo3(L, &p, "diffuse albedo", &m.kd))
			return -1;
	} else if (lex_is(t, n, "mirror")) {
		m.kind = MAT_MIRROR;
		if (albedo3(L, &p, "mirror colour", &m.ks))
			return -1;
	} else if (lex_is(t, n, "glass")) {
		m.kind = MAT_GLASS;
		if (lex_num(L, &p, "index of refraction", &m.ior))
			return -1;
		if (!(m.ior > 0.0f))
			return lex_fail(L, "index of refraction must be positive, got %g", (double)m.ior);
		m.ks = v3_splat(1.0f);
		if (peek_num(p) && albedo3(L, &p, "glass tint", &m.ks))
			return -1;
	} else if (lex_is(t, n, "glossy")) {
		m.kind = MAT_GLOSSY;
		if (albedo3(L, &p, "glossy diffuse albedo", &m.kd) || albedo3(L, &p, "glossy specular colour", &m.ks))
			return -1;
		if (!lex_tok(&p, &t, &n))
			return lex_fail(L, "glossy material needs 'exponent E' or 'roughness A'");
		if (lex_is(t, n, "exponent")) {
			if (lex_num(L, &p, "exponent", &m.exponent))
				return -1;
			if (!(m.exponent > 0.0f))
				return lex_fail(L, "exponent must be positive, got %g", (double)m.exponent);
			if (!(m.exponent <= MAT_EXPONENT_MAX))
				return lex_fail(L, "exponent must be at most 1e6 (a sharper lobe is a mirror), got %g",
					       (double)m.exponent);
		} else if (lex_is(t, n, "roughness")) {
			if (lex_num(L, &p, "roughness", &m.roughness))
				return -1;
			if (!(m.roughness > 0.0f))
				return lex_fail(L, "roughness must be positive, got %g", (double)m.roughness);
			if (!(m.roughness >= MAT_ROUGHNESS_MIN))
				return lex_fail(L, "roughness must be at least 0.001 (a sharper lobe is a mirror), got %g",
					       (double)m.roughness);
		} else {
			return lex_fail(L, "expected 'exponent' or 'roughness', got '%.*s'", SHOW(t, n));
		}
	} else if (lex_is(t, n, "emit")) {
		float c[3];
		m.kind = MAT_DIFFUSE;
		if (lex_nums(L, &p, "emitted radiance", c, 3) || nonneg3(L, c, "emitted radiance"))
			return -1;
		m.ke = v3_make(c[0], c[1], c[2]);
		have_emit = 1;
	} else {
		return lex_fail(L, "unknown material kind '%.*s' (diffuse, mirror, glass, glossy or emit)", SHOW(t, n));
	}
	while (lex_tok(&p, &t, &n)) {
		if (lex_is(t, n, "emit")) {
			float c[3];
			if (have_emit)
				return lex_fail(L, "emit given twice");
			if (lex_nums(L, &p, "emitted radiance", c, 3) || nonneg3(L, c, "emitted radiance"))
				return -1;
			m.ke = v3_make(c[0], c[1], c[2]);
			have_emit = 1;
		} else if (lex_is(t, n, "emitpower")) {
			float w, c[3] = { 1.0f, 1.0f, 1.0f };
			if (have_power)
				return lex_fail(L, "emitpower given twice");
			if (lex_num(L, &p, "emitted power", &w))
				return -1;
			if (w < 0.0f)
				return lex_fail(L, "emitted power must not be negative, got %g", (double)w);
			if (peek_num(p) && (lex_nums(L, &p, "emitted power colour", c, 3) || nonneg3(L, c, "emitted power colour")))
				return -1;
			power = v3_make(w * c[0], w * c[1], w * c[2]);
			have_power = 1;
		} else if (lex_is(t, n, "twosided")) {
			m.twosided = 1;
		} else {
			return lex_fail(L, "unknown material option '%.*s' (emit, emitpower or twosided)", SHOW(t, n));
		}
	}
	if (have_emit && have_power)
		return lex_fail(L, "material '%.*s' has both emit and emitpower", SHOW(name, nn));
	int emits = !v3_is_zero(m.ke) || !v3_is_zero(power);
	uint32_t save = L->scope;
	L->scope = 0;
	int rc = lex_mat_add(L, name, nn, &m, emits, power, &idx);
	L->scope = save;
	return rc;
}

static int d_camera(struct lex *L, const char *p, struct camera *out)
{
	struct camera c;
	memset(&c, 0, sizeof c);
	c.up = v3_make(0.0f, 1.0f, 0.0f);
	int have_eye = 0, have_look = 0, have_fov = 0, have_focus = 0;
	const char *t;
	size_t n;
	float v[3];
	while (lex_tok(&p, &t, &n)) {
		if (lex_is(t, n, "eye")) {
			if (lex_coords(L, &p, "camera eye", v, 3))
				return -1;
			c.eye = v3_make(v[0], v[1], v[2]);
			have_eye = 1;
		} else if (lex_is(t, n, "look")) {
			if (lex_coords(L, &p, "camera look", v, 3))
				return -1;
			c.look = v3_make(v[0], v[1], v[2]);
			have_look = 1;
		} else if (lex_is(t, n, "up")) {
			if (lex_nums(L, &p, "camera up", v, 3))
				return -1;
			c.up = v3_make(v[0], v[1], v[2]);
		} else if (lex_is(t, n, "fov")) {
			if (lex_num(L, &p, "fov", &c.vfov))
				return -1;
			if (!(c.vfov > 0.0f && c.vfov < 180.0f))
				return lex_fail(L, "fov must be in (0,180) degrees, got %g", (double)c.vfov);
			have_fov = 1;
		} else if (lex_is(t, n, "aperture")) {
			if (lex_coords(L, &p, "aperture", &c.aperture, 1))
				return -1;
			if (c.aperture < 0.0f)
				return lex_fail(L, "aperture must not be negative, got %g", (double)c.aperture);
		} else if (lex_is(t, n, "focus")) {
			if (lex_coords(L, &p, "focus", &c.focus, 1))
				return -1;
			if (!(c.focus > 0.0f))
				return lex_fail(L, "focus must be positive, got %g", (double)c.focus);
			have_focus = 1;
		} else if (lex_is(t, n, "shutter")) {
			c.shutter = 1.0f;
		} else {
			return lex_fail(L, "unknown camera word '%.*s' (eye, look, up, fov, aperture, focus, shutter)", SHOW(t, n));
		}
	}
	if (!have_eye || !have_look || !have_fov)
		return lex_fail(L, "camera needs eye, look and fov");
	const char *bad = cam_check(&c);
	if (bad)
		return lex_fail(L, "camera %s", bad);
	if (!have_focus)
		c.focus = v3_len(v3_sub(c.look, c.eye));
	*out = c;
	return 0;
}

static int positive(struct lex *L, float r, const char *what)
{
	if (r < 0.0f)
		return lex_fail(L, "negative %s %g", what, (double)r);
	if (!(r > 0.0f))
		return lex_fail(L, "%s must be positive, got %g", what, (double)r);
	return 0;
}

static float area2(v3 a, v3 b, v3 c) { return v3_len(v3_cross(v3_sub(b, a), v3_sub(c, a))); }

static int d_sphere(struct lex *L, const char *p)
{
	float c[4];
	struct shape sh;
	int emits;
	memset(&sh, 0, sizeof sh);
	if (lex_coords(L, &p, "sphere centre", c, 3) || lex_num(L, &p, "radius", &c[3]) || positive(L, c[3], "radius") ||
	    use_mat(L, &p, &sh.mat, &emits))
		return -1;
	sh.kind = SHAPE_SPHERE;
	sh.c = v3_make(c[0], c[1], c[2]);
	sh.r = c[3];
	const char *t;
	size_t n;
	if (lex_tok(&p, &t, &n)) {
		float d[3];
		if (!lex_is(t, n, "move"))
			return lex_fail(L, "unexpected '%.*s' after sphere (only 'move DX DY DZ')", SHOW(t, n));
		if (lex_coords(L, &p, "sphere motion", d, 3) || lex_end(L, &p, "sphere motion"))
			return -1;
		sh.vel = v3_make(d[0], d[1], d[2]);
	}
	return lex_shape(L, &sh, emits);
}

static int d_disk(struct lex *L, const char *p)
{
	float c[7];
	struct shape sh;
	int emits;
	memset(&sh, 0, sizeof sh);
	if (lex_coords(L, &p, "disk centre", c, 3) || lex_nums(L, &p, "disk normal", c + 3, 3) ||
	    lex_num(L, &p, "radius", &c[6]) || positive(L, c[6], "radius") ||
	    use_mat(L, &p, &sh.mat, &emits) || lex_end(L, &p, "disk"))
		return -1;
	/* normalised in double: any finite non-zero vector is a direction */
	double nx = c[3], ny = c[4], nz = c[5], nl = sqrt(nx * nx + ny * ny + nz * nz);
	if (!(nl > 0.0))
		return lex_fail(L, "disk normal is zero");
	sh.kind = SHAPE_DISK;
	sh.c = v3_make(c[0], c[1], c[2]);
	sh.n = v3_make((float)(nx / nl), (float)(ny / nl), (float)(nz / nl));
	sh.r = c[6];
	return lex_shape(L, &sh, emits);
}

static int d_poly(struct lex *L, const char *p, int nv)
{
	float c[12];
	v3 v[4];
	uint16_t mat;
	int emits;
	if (lex_coords(L, &p, nv == 4 ? "quad vertex" : "triangle vertex", c, 3 * nv) || use_mat(L, &p, &mat, &emits) ||
	    lex_end(L, &p, nv == 4 ? "quad" : "triangle"))
		return -1;
	for (int i = 0; i < nv; i++)
		v[i] = v3_make(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
	if (nv == 3 && !(area2(v[0], v[1], v[2]) > 0.0f))
		return lex_fail(L, "zero-area triangle");
	if (nv == 4) {
		float a0 = area2(v[0], v[1], v[2]), a1 = area2(v[0], v[2], v[3]);
		if (!(a0 > 0.0f) && !(a1 > 0.0f))
			return lex_fail(L, "zero-area quad");
		if (!(a0 > 0.0f) || !(a1 > 0.0f))
			return lex_fail(L, "degenerate quad: triangle (%s) has zero area", a0 > 0.0f ? "0,2,3" : "0,1,2");
	}
	uint32_t idx[4];
	for (int i = 0; i < nv; i++)
		if (lex_pos(L, v[i], &idx[i]))
			return -1;
	uint32_t t0[3] = { idx[0], idx[1], idx[2] };
	if (lex_tri(L, t0, NULL, mat, emits))
		return -1;
	if (nv == 3)
		return 0;
	uint32_t t1[3] = { idx[0], idx[2], idx[3] };
	return lex_tri(L, t1, NULL, mat, emits);
}

static int d_light(struct lex *L, const char *p)
{
	const char *t;
	size_t n;
	float c[7] = { 0, 0, 0, 0, 1, 1, 1 };
	if (!lex_tok(&p, &t, &n))
		return lex_fail(L, "missing light kind (point)");
	if (!lex_is(t, n, "point"))
		return lex_fail(L, "unknown light kind '%.*s' (point; area lights are emissive materials)", SHOW(t, n));
	if (lex_coords(L, &p, "light position", c, 3) || lex_num(L, &p, "light power", &c[3]))
		return -1;
	if (c[3] < 0.0f)
		return lex_fail(L, "light power must not be negative, got %g", (double)c[3]);
	if (peek_num(p) && (lex_nums(L, &p, "light colour", c + 4, 3) || nonneg3(L, c + 4, "light colour")))
		return -1;
	if (lex_end(L, &p, "light"))
		return -1;
	return lex_point(L, v3_make(c[0], c[1], c[2]), v3_make(c[3] * c[4], c[3] * c[5], c[3] * c[6]));
}

/* T <- A T (A applied after what T already does). */
static void xf_then(struct obj_xform *T, const float a[3][3], const float at[3])
{
	struct obj_xform r;
	for (int i = 0; i < 3; i++) {
		for (int j = 0; j < 3; j++)
			r.m[i][j] = a[i][0] * T->m[0][j] + a[i][1] * T->m[1][j] + a[i][2] * T->m[2][j];
		r.t[i] = a[i][0] * T->t[0] + a[i][1] * T->t[1] + a[i][2] * T->t[2] + at[i];
	}
	*T = r;
}

static int d_mesh(struct lex *L, const char *p, const char *scene_path)
{
	const char *path, *t;
	size_t pn, n;
	char full[LEX_PATH_MAX];
	if (!lex_tok(&p, &path, &pn))
		return lex_fail(L, "missing mesh path");
	if (lex_path(L, scene_path, path, pn, full, sizeof full))
		return -1;
	struct obj_xform T;
	static const float id[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } }, zero3[3] = { 0, 0, 0 };
	memcpy(T.m, id, sizeof id);
	memset(T.t, 0, sizeof T.t);
	int any = 0, ovr = -1, ovr_emits = 0;
	while (lex_tok(&p, &t, &n)) {
		float a[3][3], v[4];
		memcpy(a, id, sizeof a);
		if (lex_is(t, n, "mat")) {
			uint16_t m;
			if (use_mat(L, &p, &m, &ovr_emits))
				return -1;
			ovr = m;
		} else if (lex_is(t, n, "scale")) {
			if (lex_num(L, &p, "scale", &v[0]))
				return -1;
			v[1] = v[2] = v[0];
			if (peek_num(p) && lex_nums(L, &p, "scale", v + 1, 2))
				return -1;
			if (v[0] == 0.0f || v[1] == 0.0f || v[2] == 0.0f)
				return lex_fail(L, "scale must not be zero");
			a[0][0] = v[0]; a[1][1] = v[1]; a[2][2] = v[2];
			xf_then(&T, (const float (*)[3])a, zero3);
			any = 1;
		} else if (lex_is(t, n, "rotate")) {
			if (lex_nums(L, &p, "rotation axis", v, 3) || lex_num(L, &p, "rotation angle", &v[3]))
				return -1;
			/* Rodrigues: R = cI + s[k]x + (1-c) k k^T, in double for accuracy */
			double kx = v[0], ky = v[1], kz = v[2], kl = sqrt(kx * kx + ky * ky + kz * kz);
			if (!(kl > 0.0))
				return lex_fail(L, "rotation axis is zero");
			kx /= kl; ky /= kl; kz /= kl;
			double ang = (double)v[3] * (3.14159265358979323846 / 180.0), c = cos(ang), s = sin(ang), u = 1.0 - c;
			double r[3][3] = {
				{ c + u * kx * kx, u * kx * ky - s * kz, u * kx * kz + s * ky },
				{ u * ky * kx + s * kz, c + u * ky * ky, u * ky * kz - s * kx },
				{ u * kz * kx - s * ky, u * kz * ky + s * kx, c + u * kz * kz },
			};
			for (int i = 0; i < 3; i++)
				for (int j = 0; j < 3; j++)
					a[i][j] = (float)r[i][j];
			xf_then(&T, (const float (*)[3])a, zero3);
			any = 1;
		} else if (lex_is(t, n, "translate")) {
			if (lex_coords(L, &p, "translation", v, 3))
				return -1;
			xf_then(&T, (const float (*)[3])a, v);
			any = 1;
		} else {
			return lex_fail(L, "unknown mesh option '%.*s' (mat, scale, rotate, translate)", SHOW(t, n));
		}
	}
	return obj_read(L, full, any ? &T : NULL, ovr, ovr_emits);
}

int scene_parse(struct lex *L, const char *path)
{
	struct plat_lines lr;
	if (plat_lines_open(&lr, path, L->e))
		return -1;
	L->file = path;
	L->scope = 0;
	struct scene *s = L->store ? L->s : NULL;
	int rc = 0;
	for (;;) {
		const char *p, *t;
		size_t n;
		long a, b;
		int r = lex_next(L, &lr, &p, &t, &n);
		if (r <= 0) { rc = r; break; }
		if (lex_is(t, n, "image")) {
			if ((rc = lex_int(L, &p, "image width", 1, 16384, &a)) || (rc = lex_int(L, &p, "image height", 1, 16384, &b)) ||
			    (rc = lex_end(L, &p, "image")))
				break;
			if (s) { s->width = (int)a; s->height = (int)b; }
			L->n.width = (uint32_t)a;   /* planned before loading (main.c) */
			L->n.height = (uint32_t)b;
		} else if (lex_is(t, n, "spp")) {
			if ((rc = lex_int(L, &p, "spp", 1, 1L << 30, &a)) || (rc = lex_end(L, &p, "spp")))
				break;
			if (s) s->spp = (int)a;
		} else if (lex_is(t, n, "method")) {
			const char *name;
			size_t nn;
			if (!lex_tok(&p, &name, &nn)) {
				rc = lex_fail(L, "method needs a name (" SCENE_METHOD_NAMES ")");
				break;
			}
			if (!word_in(SCENE_METHOD_NAMES, name, nn)) {
				rc = lex_fail(L, "unknown method '%.*s' (" SCENE_METHOD_NAMES ")", (int)nn, name);
				break;
			}
			if ((rc = lex_end(L, &p, "method")))
				break;
			/* planned before loading: light tracing's film splats */
			memcpy(L->n.method_name, name, nn);
			L->n.method_name[nn] = '\0';
		} else if (lex_is(t, n, "depth")) {
			if ((rc = lex_int(L, &p, "depth", 0, SCENE_DEPTH_MAX, &a)) || (rc = lex_end(L, &p, "depth")))
				break;
			if (s) s->max_depth = (int)a;
		} else if (lex_is(t, n, "camera")) {
			struct camera c;
			if ((rc = d_camera(L, p, &c)))
				break;
			if (s) s->cam = c;
		} else if (lex_is(t, n, "env")) {
			float c[3];
			if ((rc = lex_nums(L, &p, "environment radiance", c, 3)) || (rc = nonneg3(L, c, "environment radiance")) ||
			    (rc = lex_end(L, &p, "env")))
				break;
			if (s) s->env = v3_make(c[0], c[1], c[2]);
		} else if (lex_is(t, n, "material")) {
			rc = d_material(L, p);
		} else if (lex_is(t, n, "light")) {
			rc = d_light(L, p);
		} else if (lex_is(t, n, "sphere")) {
			rc = d_sphere(L, p);
		} else if (lex_is(t, n, "disk")) {
			rc = d_disk(L, p);
		} else if (lex_is(t, n, "quad")) {
			rc = d_poly(L, p, 4);
		} else if (lex_is(t, n, "triangle")) {
			rc = d_poly(L, p, 3);
		} else if (lex_is(t, n, "mesh")) {
			rc = d_mesh(L, p, path);
		} else {
			rc = lex_fail(L, "unknown directive '%.*s'", SHOW(t, n));
		}
		if (rc)
			break;
	}
	plat_lines_close(&lr);
	return rc;
}
