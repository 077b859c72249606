/* lex.c - the loader's bottom layer (lex.h): lines and tokens, numbers,
 * "file:line: " errors, the material-name table and the counted stores that
 * the readers (scene_parse.c, obj.c) call in both passes.
 *
 * Numbers are parsed by hand (lex_float): <stdlib.h> is not used in src/, and
 * a hand parser is several times faster than strtod per token on big meshes.
 * The common case, at most 7-8 significant digits and a small exponent, is
 * exact: m and 10^k are both exact floats, so one IEEE division or
 * multiplication rounds correctly (Clinger 1990, "How to Read Floating Point
 * Numbers Accurately", the fast path). Longer inputs go through double,
 * correctly rounded there, then to float (a double rounding that can miss by
 * one ulp with probability about 2^-29); very long or extreme exponents are
 * scaled in double and may be off by an ulp. */
#include "lex.h"
#include <float.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* ---- numbers ---- */

static const float p10f[11] = { 1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f };
static const double p10d[23] = {
	1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
	1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22
};

static int lower_is(const char *s, size_t n, const char *w)
{
	if (strlen(w) != n)
		return 0;
	for (size_t i = 0; i < n; i++)
		if ((s[i] | 32) != w[i])
			return 0;
	return 1;
}

int lex_float(const char *s, size_t len, float *out)
{
	const char *p = s, *end = s + len;
	int neg = 0;
	if (p < end && (*p == '+' || *p == '-'))
		neg = *p++ == '-';
	size_t rest = (size_t)(end - p);
	if (lower_is(p, rest, "inf") || lower_is(p, rest, "infinity") || lower_is(p, rest, "nan"))
		return 2;
	uint64_t m = 0;
	int nd = 0, digits = 0;
	long e10 = 0;
	for (; p < end && *p >= '0' && *p <= '9'; p++, digits++) {
		if (nd < 19) {
			m = m * 10 + (uint64_t)(*p - '0');
			if (m)
				nd++;
		} else {
			e10++;
		}
	}
	if (p < end && *p == '.') {
		for (p++; p < end && *p >= '0' && *p <= '9'; p++, digits++) {
			if (nd < 19) {
				m = m * 10 + (uint64_t)(*p - '0');
				if (m)
					nd++;
				e10--;
			}
		}
	}
	if (digits == 0)
		return 1;
	if (p < end && (*p == 'e' || *p == 'E')) {
		p++;
		int eneg = 0;
		if (p < end && (*p == '+' || *p == '-'))
			eneg = *p++ == '-';
		if (p == end || *p < '0' || *p > '9')
			return 1;
		long x = 0;
		for (; p < end && *p >= '0' && *p <= '9'; p++)
			if (x < 100000)
				x = x * 10 + (*p - '0');
		e10 += eneg ? -x : x;
	}
	if (p != end)
		return 1;
	float f;
	if (m == 0) {
		f = 0.0f;
	} else {
		while (m % 10 == 0) {
			m /= 10;
			e10++;
		}
		if (m <= (1u << 24) && e10 >= -10 && e10 <= 10) {
			f = (float)m;
			f = e10 < 0 ? f / p10f[-e10] : f * p10f[e10];
		} else if (m <= (1ull << 53) && e10 >= -22 && e10 <= 22) {
			double d = (double)m;
			d = e10 < 0 ? d / p10d[-e10] : d * p10d[e10];
			f = (float)d;
		} else if (e10 > 60) {
			return 2;              /* at least 1e60: beyond float */
		} else if (e10 < -80) {
			f = 0.0f;              /* m < 1e19: below the smallest subnormal */
		} else {
			double d = (double)m;
			long k = e10;
			while (k > 22) { d *= 1e22; k -= 22; }
			while (k < -22) { d /= 1e22; k += 22; }
			d = k < 0 ? d / p10d[-k] : d * p10d[k];
			f = (float)d;
		}
		if (!(f <= FLT_MAX))
			return 2;
	}
	*out = neg ? -f : f;
	return 0;
}

/* ---- messages and tokens ---- */

int lex_fail(struct lex *L, const char *fmt, ...)
{
	char msg[400];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	if (L->file)
		return rt_fail(L->e, "%s:%d: %s", L->file, L->line, msg);
	if (L->flag)
		return rt_fail(L->e, "glint: %s: %s", L->flag, msg);
	return rt_fail(L->e, "%s", msg);
}

static int is_blank(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f'; }

/* FNV-1a, 64 bits (Fowler, Noll, Vo): a consistency check, not a defence
 * (LEX_HASH_BASIS is its start value). */
#define FNV64_PRIME 0x100000001b3ull

static uint64_t fnv64_line(uint64_t h, const char *line)
{
	for (const unsigned char *p = (const unsigned char *)line; *p; p++)
		h = (h ^ *p) * FNV64_PRIME;
	return (h ^ '\n') * FNV64_PRIME;
}

void lex_hash_line(struct lex *L, const char *line)
{
	if (L->store)
		L->hash = fnv64_line(L->hash, line);
}

int lex_next(struct lex *L, struct plat_lines *lr, const char **rest, const char **tok, size_t *len)
{
	for (;;) {
		const char *line;
		int r = plat_lines_next(lr, &line, L->e);
		if (r <= 0)
			return r;
		lex_hash_line(L, line);
		L->line = lr->lineno;
		*rest = line;
		if (lex_tok(rest, tok, len))
			return 1;
	}
}

int lex_tok(const char **p, const char **tok, size_t *len)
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

int lex_is(const char *tok, size_t len, const char *word)
{
	return strlen(word) == len && memcmp(tok, word, len) == 0;
}

/* Tokens in messages are cut at 40 characters. */
#define TOK_SHOW(t, n) (int)((n) > 40 ? 40 : (n)), (t)

int lex_num(struct lex *L, const char **p, const char *what, float *out)
{
	const char *t;
	size_t n;
	if (!lex_tok(p, &t, &n))
		return lex_fail(L, "missing number for %s", what);
	int rc = lex_float(t, n, out);
	if (rc == 1)
		return lex_fail(L, "expected a number for %s, got '%.*s'", what, TOK_SHOW(t, n));
	if (rc == 2)
		return lex_fail(L, "%s must be a finite number, got '%.*s'", what, TOK_SHOW(t, n));
	return 0;
}

int lex_nums(struct lex *L, const char **p, const char *what, float *out, int n)
{
	for (int i = 0; i < n; i++)
		if (lex_num(L, p, what, &out[i]))
			return -1;
	return 0;
}

int lex_coords_ok(struct lex *L, const float *v, int n, const char *what)
{
	for (int i = 0; i < n; i++)
		if (!(fabsf(v[i]) <= SCENE_COORD_MAX))
			return lex_fail(L, "%s %g is beyond the coordinate limit of +-" SCENE_COORD_MAX_TEXT, what,
				       (double)v[i]);
	return 0;
}

int lex_coords(struct lex *L, const char **p, const char *what, float *out, int n)
{
	if (lex_nums(L, p, what, out, n))
		return -1;
	return lex_coords_ok(L, out, n, what);
}

int lex_int(struct lex *L, const char **p, const char *what, long lo, long hi, long *out)
{
	const char *t;
	size_t n;
	if (!lex_tok(p, &t, &n))
		return lex_fail(L, "missing integer for %s", what);
	size_t i = 0;
	int neg = 0;
	if (t[0] == '+' || t[0] == '-')
		neg = t[i++] == '-';
	if (i == n)
		return lex_fail(L, "expected an integer for %s, got '%.*s'", what, TOK_SHOW(t, n));
	long long v = 0;
	int big = 0;
	for (; i < n; i++) {
		if (t[i] < '0' || t[i] > '9')
			return lex_fail(L, "expected an integer for %s, got '%.*s'", what, TOK_SHOW(t, n));
		if (v < 1000000000000LL)
			v = v * 10 + (t[i] - '0');
		else
			big = 1;
	}
	if (neg)
		v = -v;
	if (big || v < lo || v > hi)
		return lex_fail(L, "%s must be between %ld and %ld, got '%.*s'", what, lo, hi, TOK_SHOW(t, n));
	*out = (long)v;
	return 0;
}

int lex_end(struct lex *L, const char **p, const char *what)
{
	const char *t;
	size_t n;
	if (lex_tok(p, &t, &n))
		return lex_fail(L, "unexpected '%.*s' after %s", TOK_SHOW(t, n), what);
	return 0;
}

int lex_path(struct lex *L, const char *base, const char *rel, size_t len, char *out, size_t cap)
{
	size_t dir = 0;
	if (rel[0] != '/') {
		const char *slash = strrchr(base, '/');
		if (slash)
			dir = (size_t)(slash - base) + 1;
	}
	if (dir + len + 1 > cap)
		return lex_fail(L, "path '%.*s' too long", TOK_SHOW(rel, len));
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
static uint32_t name_slot(struct lex *L, const char *name, size_t len, uint32_t scope, int *found)
{
	uint64_t h = name_hash(name, len, scope), key = SLOT_KEY(h);
	uint32_t i = (uint32_t)h & (LEX_NAMES_CAP - 1);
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
		i = (i + 1) & (LEX_NAMES_CAP - 1);
	}
}

int lex_mat_find(struct lex *L, const char *name, size_t len, uint32_t scope, uint16_t *idx, int *emits)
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
static int changed(struct lex *L)
{
	lex_fail(L, "file changed while loading");
	if (L->e)
		L->e->code = 1;
	return -1;
}

int lex_mat_add(struct lex *L, const char *name, size_t len, const struct material *m,
	       int emits, v3 power, uint16_t *idx)
{
	if (len >= MAT_NAME_MAX)
		return lex_fail(L, "material name '%.*s' longer than %d characters", TOK_SHOW(name, len), MAT_NAME_MAX - 1);
	if (L->n.nmats >= 0xFFFF)
		return lex_fail(L, "too many materials (at most %d)", 0xFFFF);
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
		if (L->nnames >= LEX_NAMES_CAP / 4 * 3)
			return lex_fail(L, "too many material names (at most %d)", LEX_NAMES_CAP / 4 * 3);
		L->nnames++;
	}
	/* a later definition of the same name (MTL files do this) wins */
	L->names[i] = SLOT_KEY(name_hash(name, len, L->scope)) | ((uint64_t)(emits != 0) << 16) | k;
	*idx = (uint16_t)k;
	return 0;
}

/* ---- geometry ---- */

int lex_pos(struct lex *L, v3 p, uint32_t *idx)
{
	if (L->n.npos >= 0xFFFFFFF0u)
		return lex_fail(L, "too many vertices");
	float c[3] = { p.x, p.y, p.z };
	if (lex_coords_ok(L, c, 3, "vertex coordinate"))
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

int lex_nrm(struct lex *L, v3 n)
{
	if (L->n.nnrm >= 0xFFFFFFF0u)
		return lex_fail(L, "too many normals");
	uint32_t k = L->n.nnrm++;
	if (L->store && L->c->has_normals) {
		if (k >= L->c->nnrm)
			return changed(L);
		L->s->nrm[k] = n;
	}
	return 0;
}

int lex_tri(struct lex *L, const uint32_t v[3], const uint32_t *nrm, uint16_t mat, int emits)
{
	if (L->n.ntris >= 0x7FFFFFFFu)
		return lex_fail(L, "too many triangles");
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

int lex_shape(struct lex *L, const struct shape *sh, int emits)
{
	if (L->n.nshapes >= 0x7FFFFFFFu)
		return lex_fail(L, "too many shapes");
	v3 c1 = v3_add(sh->c, sh->vel);
	float c[7] = { sh->c.x, sh->c.y, sh->c.z, c1.x, c1.y, c1.z, sh->r };
	if (lex_coords_ok(L, c, 3, "centre") || lex_coords_ok(L, c + 3, 3, "centre after the move") ||
	    lex_coords_ok(L, c + 6, 1, "radius"))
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

int lex_point(struct lex *L, v3 p, v3 power)
{
	if (L->n.npoints >= 0x7FFFFFFFu)
		return lex_fail(L, "too many lights");
	float c[3] = { p.x, p.y, p.z };
	if (lex_coords_ok(L, c, 3, "light position"))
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

