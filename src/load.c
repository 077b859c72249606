/* load.c - scene loading (load.h): the two passes, the memory plan, lights
 * and bounds.
 *
 * load_count runs the reader (scene_parse.c for the glint format, obj.c for
 * a lone .obj) with store = 0, which only counts; load_bytes turns the
 * counts into the exact worst case of the arena_alloc calls below; load_store
 * takes those arrays and runs the same reader again with store = 1. The
 * lights are built at the end from the stored triangles and shapes (and the
 * point lights the file named), so their number is known from pass 1 too.
 *
 * Memory taken from the arena, in this order (each 16-byte aligned; arrays of
 * zero length are not taken): materials, positions, normals (only when some
 * triangle has vertex normals), triangle indices, triangle normal indices
 * (same condition), triangle materials, triangle error bounds, shapes,
 * lights; then per-material
 * scratch (emitpower bookkeeping) that is given back before load_store
 * returns, so it counts towards the peak only. */
#include "load.h"
#include "lex.h"
#include "obj.h"
#include "scene_parse.h"
#include "geom.h"
#include <stdio.h>
#include <string.h>

#define LOAD_ALIGN 16

/* The loader's state: the lexer's (counts, stores, messages) and what only
 * the driver needs. */
struct load {
	struct lex x;
	int bare_obj;              /* loading a lone .obj */
	int flag_lights;           /* lights the command line added (--light) */
	int auto_light;            /* the bare OBJ's automatic light is lights[0] */
};

/* Tokens in messages are cut at 40 characters (as lex.c does). */
#define TOK_SHOW(t, n) (int)((n) > 40 ? 40 : (n)), (t)

void load_defaults(struct scene *s)
{
	memset(s, 0, sizeof *s);
	s->width = 64;
	s->height = 48;
	s->spp = 1;
	s->max_depth = 8;
	s->env = v3_splat(0.0f);
	s->cam.eye = v3_make(0.0f, 0.0f, 5.0f);
	s->cam.look = v3_make(0.0f, 0.0f, 0.0f);
	s->cam.up = v3_make(0.0f, 1.0f, 0.0f);
	s->cam.vfov = 40.0f;
	s->cam.aperture = 0.0f;
	s->cam.focus = 5.0f;
	s->cam.shutter = 0.0f;
	s->bounds = box3_empty();
}

/* ---- the memory plan ---- */

static size_t add_sat(size_t a, size_t b) { return a > (size_t)-1 - b ? (size_t)-1 : a + b; }

static size_t arr_bytes(uint64_t n, size_t elem)
{
	if (n == 0)
		return 0;
	if (n > ((size_t)-1 - LOAD_ALIGN) / elem)
		return (size_t)-1;
	return (size_t)n * elem;
}

static size_t need(size_t bytes) { return bytes ? add_sat(bytes, LOAD_ALIGN - 1) : 0; }

/* The arrays in allocation order; the last one is scratch. */
enum { A_MATS, A_POS, A_NRM, A_TRI, A_TRI_NRM, A_TRI_MAT, A_TRI_ERR, A_SHAPES, A_LIGHTS, A_SCRATCH, A_N };

static void plan(const struct scene_counts *c, size_t bytes[A_N])
{
	bytes[A_MATS] = arr_bytes(c->nmats, sizeof(struct material));
	bytes[A_POS] = arr_bytes(c->npos, sizeof(v3));
	bytes[A_NRM] = c->has_normals ? arr_bytes(c->nnrm, sizeof(v3)) : 0;
	bytes[A_TRI] = arr_bytes((uint64_t)c->ntris * 3, sizeof(uint32_t));
	bytes[A_TRI_NRM] = c->has_normals ? arr_bytes((uint64_t)c->ntris * 3, sizeof(uint32_t)) : 0;
	bytes[A_TRI_MAT] = arr_bytes(c->ntris, sizeof(uint16_t));
	bytes[A_TRI_ERR] = arr_bytes(c->ntris, sizeof(float));
	bytes[A_SHAPES] = arr_bytes(c->nshapes, sizeof(struct shape));
	bytes[A_LIGHTS] = arr_bytes((uint64_t)c->npoints + c->nemit_tris + c->nemit_shapes, sizeof(struct light));
	bytes[A_SCRATCH] = arr_bytes(c->nmats, sizeof(struct lex_mat));
}

size_t load_bytes(const struct scene_counts *c)
{
	size_t bytes[A_N], total = 0;
	plan(c, bytes);
	for (int i = 0; i < A_N; i++)
		total = add_sat(total, need(bytes[i]));
	return total;
}

/* ---- the two passes ---- */

int load_is_obj(const char *path)
{
	size_t n = strlen(path);
	if (n < 4)
		return 0;
	const char *x = path + n - 4;
	return x[0] == '.' && (x[1] | 32) == 'o' && (x[2] | 32) == 'b' && (x[3] | 32) == 'j';
}

/* The n comma-separated numbers of a flag's value into v ("1,2,3"). */
static int flag_nums(struct lex *L, const char *kind, const char *form, const char *t, size_t len, float *v, int n)
{
	const char *end = t + len;
	for (int i = 0; i < n; i++) {
		const char *q = memchr(t, ',', (size_t)(end - t));
		if (!q)
			q = end;
		if ((i < n - 1) != (q < end) || q == t)
			return lex_fail(L, "%s wants %s, got '%.*s'", kind, form, TOK_SHOW(end - len, len));
		int rc = lex_float(t, (size_t)(q - t), &v[i]);
		if (rc == 1)
			return lex_fail(L, "expected a number in %s, got '%.*s'", form, TOK_SHOW(t, (size_t)(q - t)));
		if (rc == 2)
			return lex_fail(L, "%s must hold finite numbers, got '%.*s'", form, TOK_SHOW(t, (size_t)(q - t)));
		t = q + (q < end);
	}
	return 0;
}

/* One light from the command line, "KIND NUMBERS", read after the scene as
 * if it ended the file: a point light (X,Y,Z,WATTS, what `light point X Y Z
 * WATTS` is) or a uniform sky (R,G,B radiance, added to the scene's env). */
static int flag_light(struct load *D, const char *line)
{
	struct lex *L = &D->x;
	const char *p = line, *kind, *nums, *t;
	size_t kn, nn, n;
	float v[4];
	lex_hash_line(L, line);   /* part files of other lights are other scenes */
	if (strchr(line, '#'))
		return lex_fail(L, "'#' in '%s'", line);
	if (!lex_tok(&p, &kind, &kn) || !lex_tok(&p, &nums, &nn))
		return lex_fail(L, "wants point X,Y,Z,WATTS or sky R,G,B, got '%s'", line);
	if (lex_tok(&p, &t, &n))
		return lex_fail(L, "unexpected '%.*s' after '%.*s %.*s'", TOK_SHOW(t, n), TOK_SHOW(kind, kn),
				TOK_SHOW(nums, nn));
	if (lex_is(kind, kn, "point")) {
		if (flag_nums(L, "point", "X,Y,Z,WATTS", nums, nn, v, 4))
			return -1;
		if (v[3] < 0.0f)
			return lex_fail(L, "light power must not be negative, got %g", (double)v[3]);
		D->flag_lights++;
		return lex_point(L, v3_make(v[0], v[1], v[2]), v3_splat(v[3]));
	}
	if (lex_is(kind, kn, "sky")) {
		if (flag_nums(L, "sky", "R,G,B", nums, nn, v, 3))
			return -1;
		for (int i = 0; i < 3; i++)
			if (v[i] < 0.0f)
				return lex_fail(L, "sky radiance must not be negative, got %g", (double)v[i]);
		D->flag_lights++;
		if (L->store)
			L->s->env = v3_add(L->s->env, v3_make(v[0], v[1], v[2]));
		return 0;
	}
	return lex_fail(L, "unknown light kind '%.*s' (point X,Y,Z,WATTS or sky R,G,B)", TOK_SHOW(kind, kn));
}

static int flag_lights(struct load *D, const struct load_extra *x)
{
	struct lex *L = &D->x;
	if (!x)
		return 0;
	L->file = NULL;
	L->flag = "--light";
	for (int i = 0; i < x->nlights; i++)
		if (flag_light(D, x->lights[i]))
			return -1;
	L->flag = NULL;
	return 0;
}

static int run(struct load *D, const char *path, const struct load_extra *x)
{
	struct lex *L = &D->x;
	if (!load_is_obj(path))
		return scene_parse(L, path) || flag_lights(D, x) ? -1 : 0;
	D->bare_obj = 1;
	L->n.width = 320;   /* the bare-OBJ image size (see the automatic camera) */
	L->n.height = 240;
	L->scope = ++L->nscopes;
	if (obj_read(L, path, NULL, -1, 0) || flag_lights(D, x))
		return -1;
	L->file = NULL;
	/* no emitter and no light from the command line: one point light,
	 * placed once the bounds are known */
	if (L->n.nemit_tris == 0 && D->flag_lights == 0) {
		D->auto_light = 1;
		return lex_point(L, v3_splat(0.0f), v3_splat(0.0f));
	}
	return 0;
}

int load_count(const char *path, const struct load_extra *x, struct scene_counts *c, struct rt_err *e)
{
	struct load D;
	memset(&D, 0, sizeof D);
	D.x.e = e;
	if (run(&D, path, x))
		return -1;
	*c = D.x.n;
	if (load_bytes(c) == (size_t)-1)
		return rt_fail(e, "%s: scene too large for this machine", path);
	return 0;
}

static float tri_area(const struct scene *s, uint32_t k)
{
	const uint32_t *t = s->tri + 3 * (size_t)k;
	v3 n = v3_cross(v3_sub(s->pos[t[1]], s->pos[t[0]]), v3_sub(s->pos[t[2]], s->pos[t[0]]));
	return 0.5f * v3_len(n);
}

static float shape_area(const struct shape *sh)
{
	return sh->kind == SHAPE_SPHERE ? 4.0f * GL_PI * sh->r * sh->r : GL_PI * sh->r * sh->r;
}

/* Sides that emit: one, or two for a twosided material (a twosided sphere
 * also emits inwards, which a furnace room needs). */
static float shape_sides(const struct scene *s, const struct shape *sh)
{
	return s->mats[sh->mat].twosided ? 2.0f : 1.0f;
}

static box3 shape_box(const struct shape *sh)
{
	v3 ext;
	if (sh->kind == SHAPE_SPHERE) {
		ext = v3_splat(sh->r);
	} else {
		/* a disk of radius r with unit normal n reaches r*sqrt(1-n_i^2) along axis i */
		v3 n = sh->n;
		ext = v3_make(sh->r * sqrtf(fmaxf(0.0f, 1.0f - n.x * n.x)),
			      sh->r * sqrtf(fmaxf(0.0f, 1.0f - n.y * n.y)),
			      sh->r * sqrtf(fmaxf(0.0f, 1.0f - n.z * n.z)));
	}
	box3 b = box3_empty();
	v3 c1 = v3_add(sh->c, sh->vel);
	b = box3_grow(b, v3_sub(sh->c, ext));
	b = box3_grow(b, v3_add(sh->c, ext));
	b = box3_grow(b, v3_sub(c1, ext));
	b = box3_grow(b, v3_add(c1, ext));
	return b;
}

/* BENCH.md's default camera framing the box, computed in double. */
static void bare_obj_view(struct scene *s, int auto_light)
{
	box3 b = s->bounds;
	double lo[3] = { b.lo.x, b.lo.y, b.lo.z }, hi[3] = { b.hi.x, b.hi.y, b.hi.z };
	double c[3], d2 = 0.0;
	for (int i = 0; i < 3; i++) {
		c[i] = 0.5 * (lo[i] + hi[i]);
		d2 += (hi[i] - lo[i]) * (hi[i] - lo[i]);
	}
	double r = 0.5 * sqrt(d2);
	if (!(r > 0.0))
		r = 1.0;
	const double pi = 3.14159265358979323846;
	double s45 = sin(pi / 4), c45 = cos(pi / 4), s30 = sin(pi / 6), c30 = cos(pi / 6);
	double ev[3] = { s45 * c30, s30, c45 * c30 };
	double dist = r / sin(20.0 * pi / 180.0);
	s->cam.eye = v3_make((float)(c[0] + ev[0] * dist), (float)(c[1] + ev[1] * dist), (float)(c[2] + ev[2] * dist));
	s->cam.look = v3_make((float)c[0], (float)c[1], (float)c[2]);
	s->cam.up = v3_make(0.0f, 1.0f, 0.0f);
	s->cam.vfov = 40.0f;
	s->cam.focus = (float)dist;
	s->width = 320;
	s->height = 240;
	s->spp = 1;
	if (auto_light) {
		/* Lp = C + R(-0.6, 1.5, 0.9) with power for irradiance pi at C:
		 * E = Phi/(4 pi d^2) = pi  =>  Phi = 4 pi^2 d^2 (d^2 = 3.42 R^2) */
		double lp[3] = { c[0] - 0.6 * r, c[1] + 1.5 * r, c[2] + 0.9 * r };
		double phi = 4.0 * pi * pi * (0.36 + 2.25 + 0.81) * r * r;
		struct light *l = &s->lights[0];
		l->p = v3_make((float)lp[0], (float)lp[1], (float)lp[2]);
		l->power = v3_splat((float)phi);
		l->intensity = v3_splat((float)(phi / (4.0 * pi)));
	}
}

/* After pass 2: emitpower radiance, lights, bounds, the bare OBJ's view. */
void load_tri_err(struct scene *s)
{
	if (!s->tri_err)
		return;
	for (uint32_t k = 0; k < s->ntris; k++) {
		const uint32_t *t = s->tri + 3 * k;
		s->tri_err[k] = geom_err(geom_tri_scale(s->pos[t[0]], s->pos[t[1]], s->pos[t[2]]));
	}
}

static int finish(struct load *D)
{
	struct lex *L = &D->x;
	struct scene *s = L->s;
	const struct scene_counts *c = L->c, *n = &L->n;
	if (n->nmats != c->nmats || n->npos != c->npos || n->nnrm != c->nnrm || n->nuv != c->nuv ||
	    n->ntris != c->ntris || n->nshapes != c->nshapes || n->npoints != c->npoints ||
	    n->nemit_tris != c->nemit_tris || n->nemit_shapes != c->nemit_shapes ||
	    n->has_normals != c->has_normals)
		return rt_fail_rt(L->e, "scene changed between counting and loading");
	s->nmats = c->nmats;
	s->npos = c->npos;
	s->nnrm = c->has_normals ? c->nnrm : 0;
	s->ntris = c->ntris;
	s->nshapes = c->nshapes;
	load_tri_err(s);

	/* emitpower: L = W colour / (pi sum(area * sides)) */
	for (uint32_t k = 0; k < s->ntris; k++) {
		struct lex_mat *m = &L->lm[s->tri_mat[k]];
		if (m->by_power)
			m->area += (double)tri_area(s, k) * (s->mats[s->tri_mat[k]].twosided ? 2.0 : 1.0);
	}
	for (uint32_t k = 0; k < s->nshapes; k++) {
		const struct shape *sh = &s->shapes[k];
		struct lex_mat *m = &L->lm[sh->mat];
		if (m->by_power)
			m->area += (double)shape_area(sh) * shape_sides(s, sh);
	}
	for (uint32_t k = 0; k < s->nmats; k++) {
		struct lex_mat *m = &L->lm[k];
		if (m->by_power) {
			double f = m->area > 0.0 ? 1.0 / (3.14159265358979323846 * m->area) : 0.0;
			s->mats[k].ke = v3_make((float)(m->power.x * f), (float)(m->power.y * f), (float)(m->power.z * f));
		}
	}

	uint32_t nl = c->npoints;
	for (uint32_t k = 0; k < s->ntris; k++) {
		uint16_t mi = s->tri_mat[k];
		if (!L->lm[mi].emits)
			continue;
		float area = tri_area(s, k);
		if (!(area > 0.0f))
			continue;   /* an OBJ's degenerate face emits nothing and has no normal to sample */
		struct light *l = &s->lights[nl++];
		memset(l, 0, sizeof *l);
		l->kind = LIGHT_TRI;
		l->index = k;
		l->radiance = s->mats[mi].ke;
		l->area = area;
		l->err = s->tri_err[k];
		l->power = v3_scale(l->radiance, GL_PI * l->area * (s->mats[mi].twosided ? 2.0f : 1.0f));
	}
	for (uint32_t k = 0; k < s->nshapes; k++) {
		const struct shape *sh = &s->shapes[k];
		if (!L->lm[sh->mat].emits)
			continue;
		struct light *l = &s->lights[nl++];
		memset(l, 0, sizeof *l);
		l->kind = LIGHT_SHAPE;
		l->index = k;
		l->p = sh->c;
		l->radiance = s->mats[sh->mat].ke;
		l->area = shape_area(sh);
		l->power = v3_scale(l->radiance, GL_PI * l->area * shape_sides(s, sh));
	}
	s->nlights = nl;

	box3 b = box3_empty();
	for (uint32_t k = 0; k < s->npos; k++)
		b = box3_grow(b, s->pos[k]);
	for (uint32_t k = 0; k < s->nshapes; k++)
		b = box3_union(b, shape_box(&s->shapes[k]));
	s->bounds = b;
	if (D->bare_obj)
		bare_obj_view(s, D->auto_light);
	return 0;
}

int load_check(const struct scene *s, const char *path, struct rt_err *e)
{
	int lit = !v3_is_zero(s->env);
	for (uint32_t k = 0; k < s->nlights && !lit; k++)
		lit = v3_maxc(s->lights[k].power) > 0.0f;
	if (s->ntris == 0 && s->nshapes == 0) {
		if (v3_is_zero(s->env))
			return rt_fail(e, "%s: nothing to render: no geometry (sphere, disk, quad, triangle or mesh) "
				       "and a black env", path);
		rt_fail(e, "%s: warning: no geometry: the image is the env alone", path);
		e->code = 0;
		return 1;
	}
	if (!lit)
		return rt_fail(e, "%s: no light: no light point with power > 0, no emitting material on a "
			       "surface and a black env, so the image would be black", path);
	return 0;
}

int load_store(const char *path, const struct load_extra *x, const struct scene_counts *c, struct arena *a,
	       struct scene *s, struct rt_err *e)
{
	size_t bytes[A_N], marks[A_N];
	void *ptr[A_N];
	size_t mark = arena_mark(a);
	plan(c, bytes);
	for (int i = 0; i < A_N; i++) {
		ptr[i] = NULL;
		marks[i] = arena_mark(a);
		if (bytes[i] == 0)
			continue;
		ptr[i] = arena_alloc(a, bytes[i], LOAD_ALIGN);
		if (!ptr[i]) {
			arena_reset(a, mark);
			return rt_fail_rt(e, "%s: scene needs %zu bytes, arena has %zu free", path,
					  load_bytes(c), a->size - mark);
		}
	}

	load_defaults(s);
	s->mats = ptr[A_MATS];
	s->pos = ptr[A_POS];
	s->nrm = ptr[A_NRM];
	s->tri = ptr[A_TRI];
	s->tri_nrm = ptr[A_TRI_NRM];
	s->tri_mat = ptr[A_TRI_MAT];
	s->tri_err = ptr[A_TRI_ERR];
	s->shapes = ptr[A_SHAPES];
	s->lights = ptr[A_LIGHTS];

	struct load D;
	memset(&D, 0, sizeof D);
	struct lex *L = &D.x;
	L->store = 1;
	L->c = c;
	L->s = s;
	L->lm = ptr[A_SCRATCH];
	L->e = e;
	L->hash = LEX_HASH_BASIS;
	if (run(&D, path, x) || finish(&D)) {
		arena_reset(a, mark);
		return -1;
	}
	s->hash = L->hash;
	/* the scratch was the last allocation: give it back */
	arena_reset(a, marks[A_SCRATCH]);
	return 0;
}
