/* light.c - light sampling and selection (the manual is in light.h).
 *
 * Each kind's code is grouped here: point lights, then the area lights
 * (emissive triangles, spheres and disks, which share sampling by area; a
 * sphere seen from outside is sampled in its cone). The functions light.h
 * declares only pick the kind's code, one switch each, so a new kind is its
 * group and a case in each switch (and its enum entry and fields in
 * light.h). */
#include "light.h"
#include "scene.h"
#include "geom.h"
#include <string.h>

static const char *const light_select_names[LSEL_COUNT] = {
	[LSEL_ALL] = "all",
	[LSEL_UNIFORM] = "uniform",
	[LSEL_POWER] = "power",
};

int light_select_from_name(const char *name)
{
	for (int m = 0; m < LSEL_COUNT; m++)
		if (strcmp(name, light_select_names[m]) == 0)
			return m;
	return -1;
}

const char *light_select_name(int mode)
{
	return mode >= 0 && mode < LSEL_COUNT ? light_select_names[mode] : "?";
}

/* ---- point lights: a point of intensity I (delta) ---- */

static v3 point_power(const struct light *l)
{
	return v3_scale(l->intensity, 4.0f * GL_PI);
}

static int point_sample(const struct light *l, v3 x, struct light_sample *out)
{
	v3 d = v3_sub(l->p, x);
	float d2 = v3_dot(d, d);
	if (!(d2 > 0.0f))
		return 0;
	out->dist = sqrtf(d2);
	out->wi = v3_scale(d, 1.0f / out->dist);
	out->p = l->p;
	out->err = 0.0f;
	out->n = v3_neg(out->wi);
	out->L = v3_scale(l->intensity, 1.0f / d2);
	out->pdf = 1.0f;
	out->delta = 1;
	return 1;
}

/* A uniform direction over the sphere from the point (u3, u4). */
static int point_emit(const struct light *l, float u3, float u4, struct light_emit *out)
{
	float z = 1.0f - 2.0f * u3, sr = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * GL_PI * u4;
	out->p = l->p;
	out->err = 0.0f;
	out->d = v3_make(sr * cosf(phi), sr * sinf(phi), z);
	out->n = out->d;
	out->Le = l->intensity;
	out->pdf_pos = 1.0f;
	out->pdf_dir = 0.25f * GL_INV_PI;
	out->delta = 1;
	return 1;
}

/* ---- area lights: an emissive triangle (LIGHT_TRI) or shape (LIGHT_SHAPE) ---- */

static int area_twosided(const struct scene *s, const struct light *l)
{
	uint32_t m = l->kind == LIGHT_TRI ? s->tri_mat[l->index] : s->shapes[l->index].mat;
	return s->mats[m].twosided;
}

static float area_area(const struct scene *s, const struct light *l)
{
	if (l->kind == LIGHT_TRI) {
		const uint32_t *t = s->tri + 3 * l->index;
		v3 c = v3_cross(v3_sub(s->pos[t[1]], s->pos[t[0]]), v3_sub(s->pos[t[2]], s->pos[t[0]]));
		return 0.5f * v3_len(c);
	}
	const struct shape *sh = &s->shapes[l->index];
	return sh->kind == SHAPE_SPHERE ? 4.0f * GL_PI * sh->r * sh->r : GL_PI * sh->r * sh->r;
}

static v3 area_power(const struct scene *s, const struct light *l)
{
	float faces = area_twosided(s, l) ? 2.0f : 1.0f;
	return v3_scale(l->radiance, GL_PI * area_area(s, l) * faces);
}

static uint32_t area_prim(const struct light *l)
{
	return l->kind == LIGHT_TRI ? l->index : (PRIM_SHAPE | l->index);
}

/* Uniform point on the unit disk (polar, area-preserving). */
static void disk_point(float u1, float u2, float *x, float *y)
{
	float r = sqrtf(u1), phi = 2.0f * GL_PI * u2;
	*x = r * cosf(phi);
	*y = r * sinf(phi);
}

/* A point of l by area: position, outward/front normal, area. */
static void area_point(const struct scene *s, const struct light *l, float time, float u1, float u2, v3 *p,
		       v3 *n, float *err)
{
	if (l->kind == LIGHT_TRI) {
		const uint32_t *t = s->tri + 3 * l->index;
		v3 p0 = s->pos[t[0]], p1 = s->pos[t[1]], p2 = s->pos[t[2]];
		float su = sqrtf(u1), b1 = 1.0f - su, b2 = u2 * su;
		*p = v3_add(p0, v3_add(v3_scale(v3_sub(p1, p0), b1), v3_scale(v3_sub(p2, p0), b2)));
		*n = v3_norm(v3_cross(v3_sub(p1, p0), v3_sub(p2, p0)));
		*err = l->err;
		return;
	}
	const struct shape *sh = &s->shapes[l->index];
	v3 c = geom_shape_centre(sh, time);
	*err = geom_err(geom_shape_scale(sh, c));
	if (sh->kind == SHAPE_DISK) {
		v3 tt, bb;
		float x, y;
		v3_basis(sh->n, &tt, &bb);
		disk_point(u1, u2, &x, &y);
		*p = v3_add(c, v3_add(v3_scale(tt, x * sh->r), v3_scale(bb, y * sh->r)));
		*n = sh->n;
		return;
	}
	float z = 1.0f - 2.0f * u1, sr = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * GL_PI * u2;
	*n = v3_make(sr * cosf(phi), sr * sinf(phi), z);
	*p = v3_madd(c, *n, sh->r);
}

/* ---- emissive triangles in solid angle (Arvo 1995) ----
 *
 * Seen from x, a triangle is a spherical triangle on the unit sphere of
 * directions; Arvo 1995 ("Stratified Sampling of Spherical Triangles",
 * SIGGRAPH) maps (u1, u2) to a direction uniform in it: u1 picks the area of
 * a sub-triangle A B C' (C' on the arc AC), u2 a point on the arc B C'. The
 * pdf is then 1/Omega, with no d^2/cos factor left to make noise where x is
 * near the light. Triangles rather than quads: a light made of triangles
 * (the Cornell quad, any emissive mesh) is sampled without knowing what they
 * form, and picking one half of a quad by area costs little where the
 * halves subtend similar solid angles.
 *
 * Below TRI_SPH_MIN_SR steradians the triangle is sampled by area as
 * before, for two reasons. Precision: float loses the map for small solid
 * angles (the sub-triangle angles cancel): mapping a 16x16 grid of (u1, u2)
 * cells and measuring each cell's solid angle in double, the cells' density
 * is off by at most 0.03 % at 0.28 sr, 0.5 % (0.2 % rms) at 4e-3 sr, 16 %
 * at 4e-4 sr. Cost: where the triangle subtends little, d^2/cos hardly
 * varies over it and the map costs more than the noise it saves. On
 * cornell.scn (path, 256x256, 256 spp; instructions by callgrind at 64x64)
 * efficiency 1/(relMSE x instructions) was, relative to area sampling
 * alone, -6.5 % with the floor at 4e-3 sr, -3.1 % at 0.05 sr and 0 at 0.2 sr
 * (no vertex of that box sees half its light over 0.2 sr): its light is
 * small and far from most of what it lights. The gain is for lights close
 * to what they light (test_light's close triangle). A cheap bound, Omega <=
 * A / h^2 (h: x's distance to the plane), skips Omega's computation for the
 * triangles clearly under the floor. light_pdf takes the same decision
 * from the same x, so MIS weights stay consistent. */
#define TRI_SPH_MIN_SR 0.05f

/* The unit directions from x to the triangle's vertices and its solid angle
 * (Van Oosterom & Strackee 1983: accurate for small triangles, unlike the
 * angle excess); 1 when the solid angle form applies. */
static int tri_spherical(v3 x, v3 p0, v3 p1, v3 p2, v3 *a, v3 *b, v3 *c, float *omega)
{
	/* Omega <= A / h^2 (h: x's distance to the plane), with A = |nf| / 2
	 * and h = nf.(x - p0) / |nf|: no need for Omega when that is small */
	v3 nf = v3_cross(v3_sub(p1, p0), v3_sub(p2, p0));
	float hn = v3_dot(nf, v3_sub(x, p0)), nn = v3_dot(nf, nf);
	if (nn * sqrtf(nn) < 2.0f * TRI_SPH_MIN_SR * hn * hn)
		return 0;
	*a = v3_sub(p0, x);
	*b = v3_sub(p1, x);
	*c = v3_sub(p2, x);
	float la = v3_len(*a), lb = v3_len(*b), lc = v3_len(*c);
	if (!(la > 0.0f && lb > 0.0f && lc > 0.0f))
		return 0;
	*a = v3_scale(*a, 1.0f / la);
	*b = v3_scale(*b, 1.0f / lb);
	*c = v3_scale(*c, 1.0f / lc);
	float num = fabsf(v3_dot(*a, v3_cross(*b, *c)));
	float den = 1.0f + v3_dot(*a, *b) + v3_dot(*b, *c) + v3_dot(*c, *a);
	*omega = 2.0f * atan2f(num, den);
	return *omega >= TRI_SPH_MIN_SR && isfinite(*omega);
}

/* v - (v.u) u normalized (u unit): the direction of v off u. */
static v3 tri_off(v3 v, v3 u)
{
	return v3_norm(v3_madd(v, u, -v3_dot(v, u)));
}

/* Arvo's map: the direction for (u1, u2) in spherical triangle abc of solid
 * angle omega. */
static v3 tri_sph_dir(v3 a, v3 b, v3 c, float omega, float u1, float u2)
{
	/* the angle at a between the arcs ab and ac: from the planes' normals */
	v3 nab = v3_norm(v3_cross(a, b)), nac = v3_norm(v3_cross(a, c));
	float cos_al = v3_dot(nab, nac), sin_al = v3_len(v3_cross(nab, nac));
	float ah = u1 * omega;                    /* the sub-triangle's area */
	float sa = sinf(ah), ca = cosf(ah);
	float s = sa * cos_al - ca * sin_al;      /* sin(ah - alpha) */
	float t = ca * cos_al + sa * sin_al;      /* cos(ah - alpha) */
	float uu = t - cos_al, vv = s + sin_al * v3_dot(a, b);
	float den = (vv * s + uu * t) * sin_al;
	float q = den != 0.0f ? ((vv * t - uu * s) * cos_al - vv) / den : 1.0f;
	q = fminf(1.0f, fmaxf(-1.0f, q));
	v3 ch = v3_add(v3_scale(a, q), v3_scale(tri_off(c, a), sqrtf(fmaxf(0.0f, 1.0f - q * q))));
	/* along the arc from b to ch: 1 - cos theta from |ch - b|^2 / 2, which
	 * keeps its digits where ch is near b */
	v3 dcb = v3_sub(ch, b);
	float omz = u2 * 0.5f * v3_dot(dcb, dcb);
	float z = 1.0f - omz, sz = sqrtf(fmaxf(0.0f, omz * (2.0f - omz)));
	return v3_add(v3_scale(b, z), v3_scale(tri_off(ch, b), sz));
}

/* Triangle light l sampled in solid angle from x: 1 and out (point on the
 * triangle, found from the direction by its barycentrics), 0 when the form
 * does not apply (*use_area) or the point sends nothing towards x. */
static int tri_sample_sph(const struct scene *s, const struct light *l, v3 x, float u1, float u2,
			  struct light_sample *out, int *use_area)
{
	const uint32_t *tv = s->tri + 3 * l->index;
	v3 p0 = s->pos[tv[0]], p1 = s->pos[tv[1]], p2 = s->pos[tv[2]];
	v3 e1 = v3_sub(p1, p0), e2 = v3_sub(p2, p0), a, b, c;
	v3 nf = v3_cross(e1, e2);
	float h = v3_dot(nf, v3_sub(x, p0));      /* x in front of the face when > 0 */
	*use_area = 0;
	if (h == 0.0f || (h < 0.0f && !area_twosided(s, l)))
		return 0;
	float omega;
	if (!tri_spherical(x, p0, p1, p2, &a, &b, &c, &omega)) {
		*use_area = 1;
		return 0;
	}
	v3 w = tri_sph_dir(a, b, c, omega, u1, u2);
	/* the point where w meets the triangle, in barycentrics (Moller &
	 * Trumbore 1997), kept inside so that it is a point of the light */
	v3 pv = v3_cross(w, e2);
	float det = v3_dot(e1, pv);
	if (det == 0.0f)
		return 0;
	v3 tv0 = v3_sub(x, p0), qv = v3_cross(tv0, e1);
	float b1 = v3_dot(tv0, pv) / det, b2 = v3_dot(w, qv) / det;
	b1 = fminf(1.0f, fmaxf(0.0f, b1));
	b2 = fminf(1.0f - b1, fmaxf(0.0f, b2));
	v3 p = v3_add(p0, v3_add(v3_scale(e1, b1), v3_scale(e2, b2)));
	v3 d = v3_sub(p, x);
	float d2 = v3_dot(d, d);
	if (!(d2 > 0.0f))
		return 0;
	out->dist = sqrtf(d2);
	out->wi = v3_scale(d, 1.0f / out->dist);
	v3 n = v3_norm(nf);
	out->n = h > 0.0f ? n : v3_neg(n);
	out->p = p;
	out->err = l->err;
	out->L = l->radiance;
	out->pdf = 1.0f / omega;
	return 1;
}

/* The sphere of l when x sees it from outside (it is then sampled in the
 * cone it subtends), else NULL. */
static const struct shape *area_cone(const struct scene *s, const struct light *l)
{
	if (l->kind == LIGHT_SHAPE && s->shapes[l->index].kind == SHAPE_SPHERE)
		return &s->shapes[l->index];
	return NULL;
}

static int area_sample(const struct scene *s, const struct light *l, v3 x, float time, float u1, float u2,
		       struct light_sample *out)
{
	out->delta = 0;
	const struct shape *sh = area_cone(s, l);
	if (sh) {
		v3 c = geom_shape_centre(sh, time);
		v3 dc = v3_sub(c, x);
		float dc2 = v3_dot(dc, dc), r2 = sh->r * sh->r;
		if (dc2 > r2 * 1.00001f) {
			/* the cone towards the sphere: 1 - cos(theta_max) in a form that
			 * keeps its digits for small, distant spheres */
			float dist_c = sqrtf(dc2);
			float sin2max = r2 / dc2, cosmax = sqrtf(fmaxf(0.0f, 1.0f - sin2max));
			float one_m = sin2max / (1.0f + cosmax);
			float omc = u1 * one_m;                 /* 1 - cos(theta) */
			float ct = 1.0f - omc, st = sqrtf(fmaxf(0.0f, omc * (2.0f - omc)));
			v3 ax = v3_scale(dc, 1.0f / dist_c), tt, bb;
			v3_basis(ax, &tt, &bb);
			float phi = 2.0f * GL_PI * u2;
			v3 w = v3_norm(v3_add(v3_scale(ax, ct), v3_add(v3_scale(tt, st * cosf(phi)), v3_scale(bb, st * sinf(phi)))));
			/* nearest intersection with the sphere along w, without
			 * cancellation (Haines et al., Ray Tracing Gems ch. 7): the
			 * discriminant r^2 - dc2 st^2 = dc2 (sin2max - st^2) with
			 * sin2max = one_m (2 - one_m) and st^2 = omc (2 - omc), a
			 * difference of squares taken apart, then the near root
			 * (dc2 - r2) / (b + sqrt(disc)) rather than b - sqrt(disc),
			 * and the point reprojected onto the sphere */
			float b = dist_c * ct;
			float disc = dc2 * (one_m - omc) * (2.0f - one_m - omc);
			float t = (dc2 - r2) / (b + sqrtf(fmaxf(0.0f, disc)));
			v3 q = v3_sub(v3_madd(x, w, t), c);
			float ql = v3_len(q);
			out->n = ql > 0.0f ? v3_scale(q, 1.0f / ql) : v3_neg(w);
			out->p = v3_madd(c, out->n, sh->r);
			out->err = geom_err(geom_shape_scale(sh, c));
			out->wi = w;
			out->dist = t;
			out->L = l->radiance;
			out->pdf = 1.0f / (2.0f * GL_PI * one_m);
			return out->pdf > 0.0f && isfinite(out->pdf);
		}
	}
	if (l->kind == LIGHT_TRI) {
		int use_area;
		int ok = tri_sample_sph(s, l, x, u1, u2, out, &use_area);
		if (!use_area)
			return ok;
	}
	v3 p, n;
	float err;
	area_point(s, l, time, u1, u2, &p, &n, &err);
	v3 d = v3_sub(p, x);
	float d2 = v3_dot(d, d);
	if (!(d2 > 0.0f))
		return 0;
	float dist = sqrtf(d2);
	v3 w = v3_scale(d, 1.0f / dist);
	float cl = -v3_dot(n, w);
	if (cl <= 0.0f) {
		if (!area_twosided(s, l))
			return 0;
		n = v3_neg(n);
		cl = -cl;
	}
	if (cl < 1e-7f)
		return 0;
	out->wi = w;
	out->dist = dist;
	out->p = p;
	out->n = n;
	out->err = err;
	out->L = l->radiance;
	out->pdf = d2 / (area_area(s, l) * cl);
	return 1;
}

static float area_pdf(const struct scene *s, const struct light *l, v3 x, v3 y, v3 ny, float time)
{
	const struct shape *sh = area_cone(s, l);
	if (sh) {
		v3 dc = v3_sub(geom_shape_centre(sh, time), x);
		float dc2 = v3_dot(dc, dc), r2 = sh->r * sh->r;
		if (dc2 > r2 * 1.00001f) {
			float sin2max = r2 / dc2, cosmax = sqrtf(fmaxf(0.0f, 1.0f - sin2max));
			return 1.0f / (2.0f * GL_PI * (sin2max / (1.0f + cosmax)));
		}
	}
	if (l->kind == LIGHT_TRI) {
		const uint32_t *tv = s->tri + 3 * l->index;
		v3 a, b, c;
		float omega;
		if (tri_spherical(x, s->pos[tv[0]], s->pos[tv[1]], s->pos[tv[2]], &a, &b, &c, &omega))
			return 1.0f / omega;
	}
	v3 d = v3_sub(y, x);
	float d2 = v3_dot(d, d);
	float cl = fabsf(v3_dot(ny, d)) / sqrtf(d2);
	if (cl < 1e-7f)
		return 0.0f;
	return d2 / (area_area(s, l) * cl);
}

static int area_emit(const struct scene *s, const struct light *l, float time, float u1, float u2, float u3,
		     float u4, struct light_emit *out)
{
	v3 p, n;
	float err;
	area_point(s, l, time, u1, u2, &p, &n, &err);
	float pside = 1.0f;
	if (area_twosided(s, l)) {
		/* either face with probability 1/2: u3 is reused for the direction */
		pside = 0.5f;
		if (u3 < 0.5f) {
			n = v3_neg(n);
			u3 = 2.0f * u3;
		} else {
			u3 = 2.0f * u3 - 1.0f;
		}
		if (u3 >= 1.0f)
			u3 = 0x1.fffffep-1f;
	}
	/* cosine-weighted about n */
	v3 tt, bb;
	v3_basis(n, &tt, &bb);
	float x, y;
	disk_point(u3, u4, &x, &y);
	float z = sqrtf(fmaxf(0.0f, 1.0f - x * x - y * y));
	if (z <= 0.0f)
		return 0;
	out->p = p;
	out->err = err;
	out->n = n;
	out->d = v3_norm(v3_add(v3_scale(n, z), v3_add(v3_scale(tt, x), v3_scale(bb, y))));
	out->Le = l->radiance;
	out->pdf_pos = 1.0f / area_area(s, l);
	out->pdf_dir = pside * z * GL_INV_PI;
	out->delta = 0;
	return 1;
}

/* ---- the kinds' dispatch ---- */

/* The primitive id l emits from (light_table_find), PRIM_NONE for a point. */
static uint32_t light_prim(const struct light *l)
{
	switch (l->kind) {
	case LIGHT_TRI:
	case LIGHT_SHAPE:
		return area_prim(l);
	}
	return PRIM_NONE;
}

v3 light_power(const struct scene *s, const struct light *l)
{
	switch (l->kind) {
	case LIGHT_POINT:
		return point_power(l);
	case LIGHT_TRI:
	case LIGHT_SHAPE:
		return area_power(s, l);
	}
	return v3_splat(0.0f);
}

v3 light_le(const struct scene *s, const struct light *l, v3 ny, v3 w)
{
	switch (l->kind) {
	case LIGHT_TRI:
	case LIGHT_SHAPE:
		if (v3_dot(ny, w) > 0.0f || area_twosided(s, l))
			return l->radiance;
		break;
	case LIGHT_POINT:
		return l->radiance;   /* not meant for points (light.h); as a two-sided light */
	}
	return v3_splat(0.0f);
}

int light_sample(const struct scene *s, const struct light *l, v3 x, float time, float u1, float u2,
		 struct light_sample *out)
{
	switch (l->kind) {
	case LIGHT_POINT:
		return point_sample(l, x, out);
	case LIGHT_TRI:
	case LIGHT_SHAPE:
		return area_sample(s, l, x, time, u1, u2, out);
	}
	return 0;
}

float light_pdf(const struct scene *s, const struct light *l, v3 x, v3 y, v3 ny, float time)
{
	switch (l->kind) {
	case LIGHT_TRI:
	case LIGHT_SHAPE:
		return area_pdf(s, l, x, y, ny, time);
	case LIGHT_POINT:
		break;   /* no direction finds a point */
	}
	return 0.0f;
}

int light_emit(const struct scene *s, const struct light *l, float time, float u1, float u2, float u3,
	       float u4, struct light_emit *out)
{
	switch (l->kind) {
	case LIGHT_POINT:
		return point_emit(l, u3, u4, out);
	case LIGHT_TRI:
	case LIGHT_SHAPE:
		return area_emit(s, l, time, u1, u2, u3, u4, out);
	}
	return 0;
}

size_t light_table_bytes(uint32_t n)
{
	size_t m = n ? n : 1;
	/* persistent: prob, alias, pmf, prim, prim_light; scratch: two work lists */
	return arena_need(m * sizeof(float), 16) * 2 + arena_need(m * sizeof(uint32_t), 16) * 3 +
	       arena_need(m * sizeof(uint32_t), 16) * 2 + arena_need(m * sizeof(double), 16);
}

int light_table_build(struct light_table *t, const struct scene *s, struct arena *a, struct rt_err *e)
{
	uint32_t n = s->nlights, m = n ? n : 1;
	t->n = n;
	t->prob = arena_alloc(a, m * sizeof(float), 16);
	t->pmf = arena_alloc(a, m * sizeof(float), 16);
	t->alias = arena_alloc(a, m * sizeof(uint32_t), 16);
	t->prim = arena_alloc(a, m * sizeof(uint32_t), 16);
	t->prim_light = arena_alloc(a, m * sizeof(uint32_t), 16);
	if (!t->prob || !t->pmf || !t->alias || !t->prim || !t->prim_light)
		return rt_fail_rt(e, "lights: the selection table for %u lights does not fit the memory budget", n);
	size_t mark = arena_mark(a);
	uint32_t *small = arena_alloc(a, m * sizeof(uint32_t), 16);
	uint32_t *large = arena_alloc(a, m * sizeof(uint32_t), 16);
	double *q = arena_alloc(a, m * sizeof(double), 16);
	if (!small || !large || !q)
		return rt_fail_rt(e, "lights: the selection table for %u lights does not fit the memory budget", n);

	double total = 0.0;
	for (uint32_t i = 0; i < n; i++) {
		q[i] = fmax(0.0, (double)v3_lum(light_power(s, &s->lights[i])));
		total += q[i];
	}
	t->total_power = (float)total;
	for (uint32_t i = 0; i < n; i++) {
		q[i] = total > 0.0 ? q[i] / total : 1.0 / n;   /* no power at all: uniform */
		t->pmf[i] = (float)q[i];
		q[i] *= n;
	}
	/* Vose 1991: pair each column under 1 with one over 1 */
	uint32_t ns = 0, nl = 0;
	for (uint32_t i = 0; i < n; i++) {
		if (q[i] < 1.0)
			small[ns++] = i;
		else
			large[nl++] = i;
	}
	while (ns && nl) {
		uint32_t sm = small[--ns], lg = large[nl - 1];
		t->prob[sm] = (float)q[sm];
		t->alias[sm] = lg;
		q[lg] = (q[lg] + q[sm]) - 1.0;
		if (q[lg] < 1.0) {
			nl--;
			small[ns++] = lg;
		}
	}
	/* what is left is 1 up to rounding */
	while (nl) {
		uint32_t i = large[--nl];
		t->prob[i] = 1.0f;
		t->alias[i] = i;
	}
	while (ns) {
		uint32_t i = small[--ns];
		t->prob[i] = 1.0f;
		t->alias[i] = i;
	}

	/* emitter lookup: area lights by primitive id, sorted (Shell sort: no
	 * recursion, no scratch; lights usually arrive in order anyway) */
	uint32_t k = 0;
	for (uint32_t i = 0; i < n; i++) {
		uint32_t prim = light_prim(&s->lights[i]);
		if (prim == PRIM_NONE)
			continue;
		t->prim[k] = prim;
		t->prim_light[k] = i;
		k++;
	}
	t->nprim = k;
	for (uint32_t gap = k / 2; gap > 0; gap /= 2)
		for (uint32_t i = gap; i < k; i++) {
			uint32_t p = t->prim[i], li = t->prim_light[i], j = i;
			for (; j >= gap && t->prim[j - gap] > p; j -= gap) {
				t->prim[j] = t->prim[j - gap];
				t->prim_light[j] = t->prim_light[j - gap];
			}
			t->prim[j] = p;
			t->prim_light[j] = li;
		}
	arena_reset(a, mark);
	return 0;
}

uint32_t light_table_pick(const struct light_table *t, int mode, float u, float *pmf)
{
	uint32_t n = t->n;
	float x = u * (float)n;
	uint32_t i = (uint32_t)x;
	if (i >= n)
		i = n - 1;
	if (mode == LSEL_UNIFORM) {
		*pmf = 1.0f / (float)n;
		return i;
	}
	/* the fraction left in the column decides between it and its alias */
	float frac = x - (float)i;
	uint32_t j = frac < t->prob[i] ? i : t->alias[i];
	*pmf = t->pmf[j];
	return j;
}

float light_table_pmf(const struct light_table *t, int mode, uint32_t i)
{
	if (mode == LSEL_ALL)
		return 1.0f;
	if (mode == LSEL_UNIFORM)
		return 1.0f / (float)t->n;
	return t->pmf[i];
}

uint32_t light_table_find(const struct light_table *t, uint32_t prim)
{
	uint32_t lo = 0, hi = t->nprim;
	while (lo < hi) {
		uint32_t mid = lo + (hi - lo) / 2;
		if (t->prim[mid] < prim)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo < t->nprim && t->prim[lo] == prim ? t->prim_light[lo] : UINT32_MAX;
}
