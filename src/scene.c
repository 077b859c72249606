/* scene.c - scene loading: the two passes, the memory plan, lights and bounds.
 *
 * scene_count runs the reader (scene_parse.c for the glint format, obj.c for
 * a lone .obj) with ld.store = 0, which only counts; scene_bytes turns the
 * counts into the exact worst case of the arena_alloc calls below; scene_load
 * takes those arrays and runs the same reader again with ld.store = 1. The
 * lights are built at the end from the stored triangles and shapes (and the
 * point lights the file named), so their number is known from pass 1 too.
 *
 * Memory taken from the arena, in this order (each 16-byte aligned; arrays of
 * zero length are not taken): materials, positions, normals (only when some
 * triangle has vertex normals), triangle indices, triangle normal indices
 * (same condition), triangle materials, shapes, lights; then per-material
 * scratch (emitpower bookkeeping) that is given back before scene_load
 * returns, so it counts towards the peak only. */
#include "obj.h"
#include "geom.h"
#include <stdio.h>
#include <string.h>

#define LD_ALIGN 16

void scene_defaults(struct scene *s)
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

/* ---- messages and tokens ---- */

int ld_fail(struct ld *L, const char *fmt, ...)
{
	char msg[400];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	if (L->file)
		return rt_fail(L->e, "%s:%d: %s", L->file, L->line, msg);
	return rt_fail(L->e, "%s", msg);
}

static int is_blank(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f'; }

/* FNV-1a, 64 bits (Fowler, Noll, Vo): a consistency check, not a defence. */
#define FNV64_BASIS 0xcbf29ce484222325ull
#define FNV64_PRIME 0x100000001b3ull

static uint64_t fnv64_line(uint64_t h, const char *line)
{
	for (const unsigned char *p = (const unsigned char *)line; *p; p++)
		h = (h ^ *p) * FNV64_PRIME;
	return (h ^ '\n') * FNV64_PRIME;
}

int ld_next(struct ld *L, struct plat_lines *lr, const char **rest, const char **tok, size_t *len)
{
	for (;;) {
		const char *line;
		int r = plat_lines_next(lr, &line, L->e);
		if (r <= 0)
			return r;
		if (L->store)
			L->hash = fnv64_line(L->hash, line);
		L->line = lr->lineno;
		*rest = line;
		if (ld_tok(rest, tok, len))
			return 1;
	}
}

int ld_tok(const char **p, const char **tok, size_t *len)
{
	const char *s = *p;
	while (is_blank(*s))
		s++;
	if (*s == '\0' || *s == '#') {
		*p = s;
		return 0;
	}
	const char *t = s;
	while (*s && !is_blank(*s) && *s != '#')
		s++;
	*tok = t;
	*len = (size_t)(s - t);
	*p = s;
	return 1;
}

int ld_is(const char *tok, size_t len, const char *word)
{
	return strlen(word) == len && memcmp(tok, word, len) == 0;
}

/* Tokens in messages are cut at 40 characters. */
#define TOK_SHOW(t, n) (int)((n) > 40 ? 40 : (n)), (t)

int ld_num(struct ld *L, const char **p, const char *what, float *out)
{
	const char *t;
	size_t n;
	if (!ld_tok(p, &t, &n))
		return ld_fail(L, "missing number for %s", what);
	int rc = obj_num(t, n, out);
	if (rc == 1)
		return ld_fail(L, "expected a number for %s, got '%.*s'", what, TOK_SHOW(t, n));
	if (rc == 2)
		return ld_fail(L, "%s must be a finite number, got '%.*s'", what, TOK_SHOW(t, n));
	return 0;
}

int ld_nums(struct ld *L, const char **p, const char *what, float *out, int n)
{
	for (int i = 0; i < n; i++)
		if (ld_num(L, p, what, &out[i]))
			return -1;
	return 0;
}

int ld_coords_ok(struct ld *L, const float *v, int n, const char *what)
{
	for (int i = 0; i < n; i++)
		if (!(fabsf(v[i]) <= SCENE_COORD_MAX))
			return ld_fail(L, "%s %g is beyond the coordinate limit of +-" SCENE_COORD_MAX_TEXT, what,
				       (double)v[i]);
	return 0;
}

int ld_coords(struct ld *L, const char **p, const char *what, float *out, int n)
{
	if (ld_nums(L, p, what, out, n))
		return -1;
	return ld_coords_ok(L, out, n, what);
}

int ld_int(struct ld *L, const char **p, const char *what, long lo, long hi, long *out)
{
	const char *t;
	size_t n;
	if (!ld_tok(p, &t, &n))
		return ld_fail(L, "missing integer for %s", what);
	size_t i = 0;
	int neg = 0;
	if (t[0] == '+' || t[0] == '-')
		neg = t[i++] == '-';
	if (i == n)
		return ld_fail(L, "expected an integer for %s, got '%.*s'", what, TOK_SHOW(t, n));
	long long v = 0;
	int big = 0;
	for (; i < n; i++) {
		if (t[i] < '0' || t[i] > '9')
			return ld_fail(L, "expected an integer for %s, got '%.*s'", what, TOK_SHOW(t, n));
		if (v < 1000000000000LL)
			v = v * 10 + (t[i] - '0');
		else
			big = 1;
	}
	if (neg)
		v = -v;
	if (big || v < lo || v > hi)
		return ld_fail(L, "%s must be between %ld and %ld, got '%.*s'", what, lo, hi, TOK_SHOW(t, n));
	*out = (long)v;
	return 0;
}

int ld_end(struct ld *L, const char **p, const char *what)
{
	const char *t;
	size_t n;
	if (ld_tok(p, &t, &n))
		return ld_fail(L, "unexpected '%.*s' after %s", TOK_SHOW(t, n), what);
	return 0;
}

int ld_path(struct ld *L, const char *base, const char *rel, size_t len, char *out, size_t cap)
{
	size_t dir = 0;
	if (rel[0] != '/') {
		const char *slash = strrchr(base, '/');
		if (slash)
			dir = (size_t)(slash - base) + 1;
	}
	if (dir + len + 1 > cap)
		return ld_fail(L, "path '%.*s' too long", TOK_SHOW(rel, len));
	memcpy(out, base, dir);
	memcpy(out + dir, rel, len);
	out[dir + len] = '\0';
	return 0;
}

/* ---- material names ----
 * A slot holds bits 63..17 of the name's hash (never all zero), bit 16 the
 * "emits" flag and bits 15..0 the material index. FNV-1a then a splitmix64
 * finaliser; the scope is mixed in so that lookups never cross scopes. */

static uint64_t name_hash(const char *s, size_t n, uint32_t scope)
{
	uint64_t h = 0xcbf29ce484222325ull;
	for (size_t i = 0; i < n; i++) {
		h ^= (unsigned char)s[i];
		h *= 0x100000001b3ull;
	}
	h ^= (uint64_t)scope * 0x9E3779B97F4A7C15ull;
	h ^= h >> 30; h *= 0xbf58476d1ce4e5b9ull;
	h ^= h >> 27; h *= 0x94d049bb133111ebull;
	h ^= h >> 31;
	return h;
}

#define SLOT_KEY(h) (((h) & ~0x1FFFFull) | 0x20000ull)

/* Slot of name (found or the empty one where it would go). */
static uint32_t name_slot(struct ld *L, const char *name, size_t len, uint32_t scope, int *found)
{
	uint64_t h = name_hash(name, len, scope), key = SLOT_KEY(h);
	uint32_t i = (uint32_t)h & (LD_NAMES_CAP - 1);
	for (;;) {
		uint64_t e = L->names[i];
		if (e == 0) {
			*found = 0;
			return i;
		}
		if ((e & ~0x1FFFFull) == key) {
			/* pass 2 confirms the name; pass 1 has no names to compare */
			if (!L->store) {
				*found = 1;
				return i;
			}
			const char *have = L->s->mats[e & 0xFFFF].name;
			if (strlen(have) == len && memcmp(have, name, len) == 0) {
				*found = 1;
				return i;
			}
		}
		i = (i + 1) & (LD_NAMES_CAP - 1);
	}
}

int ld_mat_find(struct ld *L, const char *name, size_t len, uint32_t scope, uint16_t *idx, int *emits)
{
	int found;
	uint32_t i = name_slot(L, name, len, scope, &found);
	if (!found)
		return 0;
	*idx = (uint16_t)(L->names[i] & 0xFFFF);
	*emits = (int)((L->names[i] >> 16) & 1);
	return 1;
}

/* A file that no longer matches pass 1: a runtime failure (exit 1), not bad input. */
static int changed(struct ld *L)
{
	ld_fail(L, "file changed while loading");
	if (L->e)
		L->e->code = 1;
	return -1;
}

int ld_mat_add(struct ld *L, const char *name, size_t len, const struct material *m,
	       int emits, v3 power, uint16_t *idx)
{
	if (len >= MAT_NAME_MAX)
		return ld_fail(L, "material name '%.*s' longer than %d characters", TOK_SHOW(name, len), MAT_NAME_MAX - 1);
	if (L->n.nmats >= 0xFFFF)
		return ld_fail(L, "too many materials (at most %d)", 0xFFFF);
	uint32_t k = L->n.nmats++;
	if (L->store) {
		if (k >= L->c->nmats)
			return changed(L);
		struct material *d = &L->s->mats[k];
		*d = *m;
		memset(d->name, 0, sizeof d->name);
		memcpy(d->name, name, len);
		L->lm[k].power = power;
		L->lm[k].area = 0.0;
		L->lm[k].emits = (uint8_t)(emits != 0);
		L->lm[k].by_power = (uint8_t)!v3_is_zero(power);
	}
	int found;
	uint32_t i = name_slot(L, name, len, L->scope, &found);
	if (!found) {
		if (L->nnames >= LD_NAMES_CAP / 4 * 3)
			return ld_fail(L, "too many material names (at most %d)", LD_NAMES_CAP / 4 * 3);
		L->nnames++;
	}
	/* a later definition of the same name (MTL files do this) wins */
	L->names[i] = SLOT_KEY(name_hash(name, len, L->scope)) | ((uint64_t)(emits != 0) << 16) | k;
	*idx = (uint16_t)k;
	return 0;
}

/* ---- geometry ---- */

int ld_pos(struct ld *L, v3 p, uint32_t *idx)
{
	if (L->n.npos >= 0xFFFFFFF0u)
		return ld_fail(L, "too many vertices");
	float c[3] = { p.x, p.y, p.z };
	if (ld_coords_ok(L, c, 3, "vertex coordinate"))
		return -1;
	uint32_t k = L->n.npos++;
	if (L->store) {
		if (k >= L->c->npos)
			return changed(L);
		L->s->pos[k] = p;
	}
	*idx = k;
	return 0;
}

int ld_nrm(struct ld *L, v3 n)
{
	if (L->n.nnrm >= 0xFFFFFFF0u)
		return ld_fail(L, "too many normals");
	uint32_t k = L->n.nnrm++;
	if (L->store && L->c->has_normals) {
		if (k >= L->c->nnrm)
			return changed(L);
		L->s->nrm[k] = n;
	}
	return 0;
}

int ld_tri(struct ld *L, const uint32_t v[3], const uint32_t *nrm, uint16_t mat, int emits)
{
	if (L->n.ntris >= 0x7FFFFFFFu)
		return ld_fail(L, "too many triangles");
	uint32_t k = L->n.ntris++;
	if (nrm)
		L->n.has_normals = 1;
	if (emits)
		L->n.nemit_tris++;
	if (L->store) {
		if (k >= L->c->ntris || (nrm && !L->c->has_normals))
			return changed(L);
		memcpy(L->s->tri + 3 * (size_t)k, v, 3 * sizeof *v);
		if (L->s->tri_nrm) {
			uint32_t *d = L->s->tri_nrm + 3 * (size_t)k;
			for (int i = 0; i < 3; i++)
				d[i] = nrm ? nrm[i] : PRIM_NONE;
		}
		L->s->tri_mat[k] = mat;
	}
	return 0;
}

int ld_shape(struct ld *L, const struct shape *sh, int emits)
{
	if (L->n.nshapes >= 0x7FFFFFFFu)
		return ld_fail(L, "too many shapes");
	v3 c1 = v3_add(sh->c, sh->vel);
	float c[7] = { sh->c.x, sh->c.y, sh->c.z, c1.x, c1.y, c1.z, sh->r };
	if (ld_coords_ok(L, c, 3, "centre") || ld_coords_ok(L, c + 3, 3, "centre after the move") ||
	    ld_coords_ok(L, c + 6, 1, "radius"))
		return -1;
	uint32_t k = L->n.nshapes++;
	if (emits)
		L->n.nemit_shapes++;
	if (L->store) {
		if (k >= L->c->nshapes)
			return changed(L);
		L->s->shapes[k] = *sh;
	}
	return 0;
}

int ld_point(struct ld *L, v3 p, v3 power)
{
	if (L->n.npoints >= 0x7FFFFFFFu)
		return ld_fail(L, "too many lights");
	float c[3] = { p.x, p.y, p.z };
	if (ld_coords_ok(L, c, 3, "light position"))
		return -1;
	uint32_t k = L->n.npoints++;
	if (L->store) {
		if (k >= L->c->npoints)
			return changed(L);
		struct light *l = &L->s->lights[k];
		memset(l, 0, sizeof *l);
		l->kind = LIGHT_POINT;
		l->index = k;
		l->p = p;
		l->power = power;
		l->intensity = v3_scale(power, 1.0f / (4.0f * GL_PI));
	}
	return 0;
}

/* ---- the memory plan ---- */

static size_t add_sat(size_t a, size_t b) { return a > (size_t)-1 - b ? (size_t)-1 : a + b; }

static size_t arr_bytes(uint64_t n, size_t elem)
{
	if (n == 0)
		return 0;
	if (n > ((size_t)-1 - LD_ALIGN) / elem)
		return (size_t)-1;
	return (size_t)n * elem;
}

static size_t need(size_t bytes) { return bytes ? add_sat(bytes, LD_ALIGN - 1) : 0; }

/* The arrays in allocation order; the last one is scratch. */
enum { A_MATS, A_POS, A_NRM, A_TRI, A_TRI_NRM, A_TRI_MAT, A_SHAPES, A_LIGHTS, A_SCRATCH, A_N };

static void plan(const struct scene_counts *c, size_t bytes[A_N])
{
	bytes[A_MATS] = arr_bytes(c->nmats, sizeof(struct material));
	bytes[A_POS] = arr_bytes(c->npos, sizeof(v3));
	bytes[A_NRM] = c->has_normals ? arr_bytes(c->nnrm, sizeof(v3)) : 0;
	bytes[A_TRI] = arr_bytes((uint64_t)c->ntris * 3, sizeof(uint32_t));
	bytes[A_TRI_NRM] = c->has_normals ? arr_bytes((uint64_t)c->ntris * 3, sizeof(uint32_t)) : 0;
	bytes[A_TRI_MAT] = arr_bytes(c->ntris, sizeof(uint16_t));
	bytes[A_SHAPES] = arr_bytes(c->nshapes, sizeof(struct shape));
	bytes[A_LIGHTS] = arr_bytes((uint64_t)c->npoints + c->nemit_tris + c->nemit_shapes, sizeof(struct light));
	bytes[A_SCRATCH] = arr_bytes(c->nmats, sizeof(struct ld_mat));
}

size_t scene_bytes(const struct scene_counts *c)
{
	size_t bytes[A_N], total = 0;
	plan(c, bytes);
	for (int i = 0; i < A_N; i++)
		total = add_sat(total, need(bytes[i]));
	return total;
}

/* ---- the two passes ---- */

int scene_is_obj(const char *path)
{
	size_t n = strlen(path);
	if (n < 4)
		return 0;
	const char *x = path + n - 4;
	return x[0] == '.' && (x[1] | 32) == 'o' && (x[2] | 32) == 'b' && (x[3] | 32) == 'j';
}

static int run(struct ld *L, const char *path)
{
	if (!scene_is_obj(path))
		return scene_parse(L, path);
	L->bare_obj = 1;
	L->n.width = 320;   /* the bare-OBJ image size (see the automatic camera) */
	L->n.height = 240;
	L->scope = ++L->nscopes;
	if (obj_read(L, path, NULL, -1, 0))
		return -1;
	L->file = NULL;
	/* no emitter: one point light, placed once the bounds are known */
	if (L->n.nemit_tris == 0)
		return ld_point(L, v3_splat(0.0f), v3_splat(0.0f));
	return 0;
}

int scene_count(const char *path, struct scene_counts *c, struct rt_err *e)
{
	struct ld L;
	memset(&L, 0, sizeof L);
	L.e = e;
	if (run(&L, path))
		return -1;
	*c = L.n;
	if (scene_bytes(c) == (size_t)-1)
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
static void bare_obj_view(struct scene *s)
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
	if (s->nlights > 0 && s->lights[0].kind == LIGHT_POINT) {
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
static int finish(struct ld *L)
{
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

	/* emitpower: L = W colour / (pi sum(area * sides)) */
	for (uint32_t k = 0; k < s->ntris; k++) {
		struct ld_mat *m = &L->lm[s->tri_mat[k]];
		if (m->by_power)
			m->area += (double)tri_area(s, k) * (s->mats[s->tri_mat[k]].twosided ? 2.0 : 1.0);
	}
	for (uint32_t k = 0; k < s->nshapes; k++) {
		const struct shape *sh = &s->shapes[k];
		struct ld_mat *m = &L->lm[sh->mat];
		if (m->by_power)
			m->area += (double)shape_area(sh) * shape_sides(s, sh);
	}
	for (uint32_t k = 0; k < s->nmats; k++) {
		struct ld_mat *m = &L->lm[k];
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
		const uint32_t *t = s->tri + 3 * k;
		l->err = geom_err(geom_tri_scale(s->pos[t[0]], s->pos[t[1]], s->pos[t[2]]));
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
	if (L->bare_obj)
		bare_obj_view(s);
	return 0;
}

int scene_check(const struct scene *s, const char *path, struct rt_err *e)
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

int scene_load(const char *path, const struct scene_counts *c, struct arena *a,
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
		ptr[i] = arena_alloc(a, bytes[i], LD_ALIGN);
		if (!ptr[i]) {
			arena_reset(a, mark);
			return rt_fail_rt(e, "%s: scene needs %zu bytes, arena has %zu free", path,
					  scene_bytes(c), a->size - mark);
		}
	}

	scene_defaults(s);
	s->mats = ptr[A_MATS];
	s->pos = ptr[A_POS];
	s->nrm = ptr[A_NRM];
	s->tri = ptr[A_TRI];
	s->tri_nrm = ptr[A_TRI_NRM];
	s->tri_mat = ptr[A_TRI_MAT];
	s->shapes = ptr[A_SHAPES];
	s->lights = ptr[A_LIGHTS];

	struct ld ld, *L = &ld;
	memset(L, 0, sizeof *L);
	L->store = 1;
	L->c = c;
	L->s = s;
	L->lm = ptr[A_SCRATCH];
	L->e = e;
	L->hash = FNV64_BASIS;
	if (run(L, path) || finish(L)) {
		arena_reset(a, mark);
		return -1;
	}
	s->hash = L->hash;
	/* the scratch was the last allocation: give it back */
	arena_reset(a, marks[A_SCRATCH]);
	return 0;
}
