/* obj.c - Wavefront OBJ and MTL files (see obj.h for the subset read).
 *
 * MTL to glint materials, in this order:
 *   Ke != 0                        emission ke = Ke (in addition to what follows)
 *   illum 4, 6, 7 or d < 1         glass, ior Ni (1.5 when absent or <= 0)
 *   illum 3 or 5 with Ks != 0      mirror (ks = Ks) when Kd is black, else glossy
 *                                  (exponent Ns, 1000 when Ns <= 0)
 *   Ks != 0 and Ns > 0             glossy, exponent Ns
 *   otherwise                      diffuse Kd
 * Kd and Ks are clamped to [0,1] (exporters write odd values), Ns to at most
 * MAT_EXPONENT_MAX; Kd defaults to 0.8 grey. Negative colours are errors. */
#include "obj.h"
#include "../platform/plat.h"
#include <stdio.h>
#include <string.h>

/* ---- transforms ---- */

static v3 xf_point(const struct obj_xform *T, v3 p)
{
	if (!T)
		return p;
	float in[3] = { p.x, p.y, p.z }, o[3];
	for (int i = 0; i < 3; i++)
		o[i] = T->m[i][0] * in[0] + T->m[i][1] * in[1] + T->m[i][2] * in[2] + T->t[i];
	return v3_make(o[0], o[1], o[2]);
}

/* Normals go through the inverse transpose, i.e. the cofactor matrix divided
 * by the determinant (the sign matters, the scale does not). */
static void xf_normal_matrix(const struct obj_xform *T, float nm[3][3], float *det)
{
	const float (*m)[3] = T->m;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
			nm[i][j] = m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1];
		}
	*det = m[0][0] * nm[0][0] + m[0][1] * nm[0][1] + m[0][2] * nm[0][2];
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			nm[i][j] /= *det;
}

static v3 xf_normal(const struct obj_xform *T, float nm[3][3], v3 n)
{
	if (!T)
		return n;
	v3 o = v3_make(nm[0][0] * n.x + nm[0][1] * n.y + nm[0][2] * n.z,
		       nm[1][0] * n.x + nm[1][1] * n.y + nm[1][2] * n.z,
		       nm[2][0] * n.x + nm[2][1] * n.y + nm[2][2] * n.z);
	float l = v3_len(o);
	return l > 0.0f ? v3_scale(o, 1.0f / l) : o;
}

/* ---- MTL ---- */

struct mtl {
	char name[MAT_NAME_MAX];
	size_t len;
	int open;
	v3 kd, ks, ke;
	float ns, ni, d;
	long illum;
};

static void mtl_start(struct mtl *t)
{
	t->open = 1;
	t->kd = v3_splat(0.8f);
	t->ks = t->ke = v3_splat(0.0f);
	t->ns = 0.0f;
	t->ni = 0.0f;
	t->d = 1.0f;
	t->illum = -1;
}

static float clamp01(float x) { return x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x; }

static int mtl_flush(struct lex *L, struct mtl *t)
{
	if (!t->open)
		return 0;
	t->open = 0;
	struct material m;
	memset(&m, 0, sizeof m);
	m.kd = v3_make(clamp01(t->kd.x), clamp01(t->kd.y), clamp01(t->kd.z));
	v3 ks = v3_make(clamp01(t->ks.x), clamp01(t->ks.y), clamp01(t->ks.z));
	m.ke = t->ke;
	m.ior = 1.5f;
	if (t->illum == 4 || t->illum == 6 || t->illum == 7 || t->d < 1.0f) {
		m.kind = MAT_GLASS;
		m.ior = t->ni > 0.0f ? t->ni : 1.5f;
		m.ks = v3_splat(1.0f);
		m.kd = v3_splat(0.0f);
	} else if ((t->illum == 3 || t->illum == 5) && !v3_is_zero(ks)) {
		if (v3_is_zero(m.kd)) {
			m.kind = MAT_MIRROR;
			m.ks = ks;
		} else {
			m.kind = MAT_GLOSSY;
			m.ks = ks;
			m.exponent = t->ns > 0.0f ? fminf(t->ns, MAT_EXPONENT_MAX) : 1000.0f;
		}
	} else if (!v3_is_zero(ks) && t->ns > 0.0f) {
		m.kind = MAT_GLOSSY;
		m.ks = ks;
		m.exponent = fminf(t->ns, MAT_EXPONENT_MAX);
	} else {
		m.kind = MAT_DIFFUSE;
	}
	uint16_t idx;
	return lex_mat_add(L, t->name, t->len, &m, !v3_is_zero(m.ke), v3_splat(0.0f), &idx);
}

/* Kd/Ks/Ke: one number (grey) or three. */
static int mtl_colour(struct lex *L, const char **p, const char *what, v3 *out)
{
	float c[3];
	if (lex_num(L, p, what, &c[0]))
		return -1;
	const char *q = *p, *t;
	size_t n;
	if (lex_tok(&q, &t, &n)) {
		if (lex_nums(L, p, what, &c[1], 2))
			return -1;
	} else {
		c[1] = c[2] = c[0];
	}
	if (c[0] < 0.0f || c[1] < 0.0f || c[2] < 0.0f)
		return lex_fail(L, "%s must not be negative", what);
	*out = v3_make(c[0], c[1], c[2]);
	return 0;
}

static int mtl_read(struct lex *L, const char *path)
{
	struct plat_lines lr;
	struct rt_err tmp;
	if (plat_lines_open(&lr, path, &tmp)) {
		/* a missing MTL is not an error, but it is said (once, in the
		 * counting pass): everything of it renders the default grey */
		if (!L->store)
			plat_eprintf("%s:%d: warning: %s; using grey\n", L->file ? L->file : "?", L->line, tmp.msg);
		return 0;
	}
	const char *save_file = L->file;
	int save_line = L->line, rc = 0;
	L->file = path;
	struct mtl t;
	memset(&t, 0, sizeof t);
	for (;;) {
		const char *p, *w;
		size_t n;
		int r = lex_next(L, &lr, &p, &w, &n);
		if (r <= 0) { rc = r; break; }
		if (lex_is(w, n, "newmtl")) {
			const char *name;
			size_t nl;
			if ((rc = mtl_flush(L, &t)) != 0)
				break;
			if (!lex_tok(&p, &name, &nl)) {
				rc = lex_fail(L, "newmtl without a name");
				break;
			}
			if (nl >= MAT_NAME_MAX) {
				rc = lex_fail(L, "material name '%.*s' longer than %d characters", (int)nl, name, MAT_NAME_MAX - 1);
				break;
			}
			mtl_start(&t);
			memcpy(t.name, name, nl);
			t.name[nl] = '\0';
			t.len = nl;
			continue;
		}
		if (!t.open)
			continue;          /* statements before the first newmtl */
		if (lex_is(w, n, "Kd"))
			rc = mtl_colour(L, &p, "Kd", &t.kd);
		else if (lex_is(w, n, "Ks"))
			rc = mtl_colour(L, &p, "Ks", &t.ks);
		else if (lex_is(w, n, "Ke"))
			rc = mtl_colour(L, &p, "Ke", &t.ke);
		else if (lex_is(w, n, "Ns"))
			rc = lex_num(L, &p, "Ns", &t.ns);
		else if (lex_is(w, n, "Ni"))
			rc = lex_num(L, &p, "Ni", &t.ni);
		else if (lex_is(w, n, "d"))
			rc = lex_num(L, &p, "d", &t.d);
		else if (lex_is(w, n, "illum"))
			rc = lex_int(L, &p, "illum", 0, 10, &t.illum);
		if (rc)
			break;
	}
	if (rc == 0)
		rc = mtl_flush(L, &t);
	plat_lines_close(&lr);
	L->file = save_file;
	L->line = save_line;
	return rc;
}

/* ---- OBJ ---- */

/* One signed integer at *s (before end). 0: none there. */
static int scan_int(const char **s, const char *end, long long *v)
{
	const char *p = *s;
	int neg = 0;
	if (p < end && (*p == '-' || *p == '+'))
		neg = *p++ == '-';
	if (p == end || *p < '0' || *p > '9')
		return 0;
	long long x = 0;
	for (; p < end && *p >= '0' && *p <= '9'; p++)
		if (x < (1ll << 40))
			x = x * 10 + (*p - '0');
	*v = neg ? -x : x;
	*s = p;
	return 1;
}

/* OBJ index i (1-based, or negative from the end) among count so far. */
static int resolve(struct lex *L, long long i, uint32_t count, const char *what, uint32_t *out)
{
	if (i == 0)
		return lex_fail(L, "%s index 0 in face (OBJ indices start at 1)", what);
	long long k = i > 0 ? i - 1 : (long long)count + i;
	if (k < 0 || k >= (long long)count)
		return lex_fail(L, "%s index %lld out of range (%u %s%s so far)", what, i, count, what,
			       count == 1 ? "" : "s");
	*out = (uint32_t)k;
	return 0;
}

struct corner {
	uint32_t v, n;   /* scene-wide; n = PRIM_NONE without a normal */
};

struct objst {
	uint32_t base_v, nv, base_n, nn, nt;
	int mat_override, override_emits;
	int cur_set;           /* a usemtl that was found is in effect */
	uint16_t cur, def;
	int cur_emits, def_made;
	int flip;
};

static int face_mat(struct lex *L, struct objst *o, uint16_t *mat, int *emits)
{
	if (o->mat_override >= 0) {
		*mat = (uint16_t)o->mat_override;
		*emits = o->override_emits;
		return 0;
	}
	if (o->cur_set) {
		*mat = o->cur;
		*emits = o->cur_emits;
		return 0;
	}
	if (!o->def_made) {
		struct material m;
		memset(&m, 0, sizeof m);
		m.kind = MAT_DIFFUSE;
		m.kd = v3_splat(0.8f);
		m.ior = 1.5f;
		if (lex_mat_add(L, "(default)", 9, &m, 0, v3_splat(0.0f), &o->def))
			return -1;
		o->def_made = 1;
	}
	*mat = o->def;
	*emits = 0;
	return 0;
}

static int obj_face(struct lex *L, struct objst *o, const char *p)
{
	struct corner first = { 0, 0 }, prev = { 0, 0 };
	int count = 0;
	uint16_t mat = 0;
	int emits = 0;
	const char *t;
	size_t n;
	while (lex_tok(&p, &t, &n)) {
		const char *s = t, *end = t + n;
		long long iv, it, in;
		struct corner c;
		if (!scan_int(&s, end, &iv))
			return lex_fail(L, "bad face vertex '%.*s'", (int)(n > 40 ? 40 : n), t);
		if (resolve(L, iv, o->nv, "vertex", &c.v))
			return -1;
		c.v += o->base_v;
		c.n = PRIM_NONE;
		if (s < end && *s == '/') {
			s++;
			if (s < end && *s != '/') {
				if (!scan_int(&s, end, &it))
					return lex_fail(L, "bad face vertex '%.*s'", (int)(n > 40 ? 40 : n), t);
				uint32_t dummy;
				if (resolve(L, it, o->nt, "texture coordinate", &dummy))
					return -1;
			}
			if (s < end && *s == '/') {
				s++;
				if (!scan_int(&s, end, &in))
					return lex_fail(L, "bad face vertex '%.*s'", (int)(n > 40 ? 40 : n), t);
				if (resolve(L, in, o->nn, "normal", &c.n))
					return -1;
				c.n += o->base_n;
			}
		}
		if (s != end)
			return lex_fail(L, "bad face vertex '%.*s'", (int)(n > 40 ? 40 : n), t);
		if (count == 0) {
			first = c;
			if (face_mat(L, o, &mat, &emits))
				return -1;
		} else if (count >= 2) {
			/* fan (0, k, k+1): triangle k-1 of this polygon */
			uint32_t v[3] = { first.v, prev.v, c.v };
			uint32_t nr[3] = { first.n, prev.n, c.n };
			if (o->flip) {
				v[1] = c.v; v[2] = prev.v;
				nr[1] = c.n; nr[2] = prev.n;
			}
			int hasn = nr[0] != PRIM_NONE && nr[1] != PRIM_NONE && nr[2] != PRIM_NONE;
			if (lex_tri(L, v, hasn ? nr : NULL, mat, emits))
				return -1;
		}
		prev = c;
		count++;
	}
	if (count < 3)
		return lex_fail(L, "face with %d vertices (needs at least 3)", count);
	return 0;
}

/* Statement keywords of the OBJ format (Wavefront's "Object Files" appendix:
 * vertex data, elements, grouping, display and free-form statements). The
 * reader ignores all but v, vt, vn, f, usemtl and mtllib, but a file whose
 * statements are mostly none of these is not an OBJ file. */
static int obj_keyword(const char *w, size_t n)
{
	static const char *const kw[] = {
		"v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "mg", "usemtl", "mtllib",
		"cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim", "hole",
		"scrv", "sp", "end", "con", "bevel", "c_interp", "d_interp", "lod", "usemap",
		"maplib", "shadow_obj", "trace_obj", "ctech", "stech", "call", "csh", "fo", "res",
	};
	for (size_t i = 0; i < sizeof kw / sizeof kw[0]; i++)
		if (lex_is(w, n, kw[i]))
			return 1;
	return 0;
}

int obj_read(struct lex *L, const char *path, const struct obj_xform *T, int mat_override, int override_emits)
{
	struct plat_lines lr;
	struct rt_err tmp;
	if (plat_lines_open(&lr, path, &tmp)) {
		if (L->file)
			return lex_fail(L, "%s", tmp.msg);
		return rt_fail(L->e, "%s", tmp.msg);
	}
	const char *save_file = L->file;
	int save_line = L->line, rc = 0;
	uint32_t save_scope = L->scope;
	L->scope = ++L->nscopes;
	L->file = path;

	struct objst o;
	memset(&o, 0, sizeof o);
	o.base_v = L->n.npos;
	o.base_n = L->n.nnrm;
	o.mat_override = mat_override;
	o.override_emits = override_emits;
	float nm[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } }, det = 1.0f;
	if (T)
		xf_normal_matrix(T, nm, &det);
	o.flip = det < 0.0f;
	uint32_t ntris0 = L->n.ntris, nstmt = 0, nother = 0;
	int other_line = 0;
	char other[41] = "";

	for (;;) {
		const char *p, *w;
		size_t n;
		int r = lex_next(L, &lr, &p, &w, &n);
		if (r <= 0) { rc = r; break; }
		nstmt++;
		if (!obj_keyword(w, n) && nother++ == 0) {
			other_line = L->line;
			memcpy(other, w, n < sizeof other - 1 ? n : sizeof other - 1);
		}
		if (w[0] == 'v' && n == 1) {
			float c[3], extra;
			uint32_t idx;
			if ((rc = lex_coords(L, &p, "vertex", c, 3)) != 0)
				break;
			for (int k = 0; k < 4 && rc == 0; k++) {
				const char *q = p, *t;
				size_t tn;
				if (!lex_tok(&q, &t, &tn))
					break;
				rc = lex_num(L, &p, "vertex", &extra);   /* w or a colour: checked, unused */
			}
			if (rc || (rc = lex_end(L, &p, "vertex")) != 0)
				break;
			if (o.nv == 0xFFFFFFF0u) {
				rc = lex_fail(L, "too many vertices");
				break;
			}
			v3 q = xf_point(T, v3_make(c[0], c[1], c[2]));
			float qc[3] = { q.x, q.y, q.z };
			if (T) {
				char what[128];
				snprintf(what, sizeof what, "vertex coordinate (after the transform of %s:%d)",
					 save_file ? save_file : "the mesh", save_line);
				if ((rc = lex_coords_ok(L, qc, 3, what)) != 0)
					break;
			}
			if ((rc = lex_pos(L, q, &idx)) != 0)
				break;
			o.nv++;
		} else if (w[0] == 'f' && n == 1) {
			if ((rc = obj_face(L, &o, p)) != 0)
				break;
		} else if (lex_is(w, n, "vn")) {
			float c[3];
			if ((rc = lex_coords(L, &p, "normal", c, 3)) != 0 || (rc = lex_end(L, &p, "normal")) != 0)
				break;
			if ((rc = lex_nrm(L, xf_normal(T, nm, v3_make(c[0], c[1], c[2])))) != 0)
				break;
			o.nn++;
		} else if (lex_is(w, n, "vt")) {
			float c[3];
			if ((rc = lex_num(L, &p, "texture coordinate", &c[0])) != 0)
				break;
			for (int k = 1; k < 3 && rc == 0; k++) {
				const char *q = p, *t;
				size_t tn;
				if (!lex_tok(&q, &t, &tn))
					break;
				rc = lex_num(L, &p, "texture coordinate", &c[k]);
			}
			if (rc || (rc = lex_end(L, &p, "texture coordinate")) != 0)
				break;
			L->n.nuv++;
			o.nt++;
		} else if (lex_is(w, n, "usemtl")) {
			const char *name;
			size_t nl;
			o.cur_set = 0;
			if (o.mat_override < 0 && lex_tok(&p, &name, &nl))
				o.cur_set = lex_mat_find(L, name, nl, L->scope, &o.cur, &o.cur_emits);
		} else if (lex_is(w, n, "mtllib")) {
			const char *name;
			size_t nl;
			char mpath[LEX_PATH_MAX];
			while (o.mat_override < 0 && rc == 0 && lex_tok(&p, &name, &nl)) {
				if ((rc = lex_path(L, path, name, nl, mpath, sizeof mpath)) == 0)
					rc = mtl_read(L, mpath);
			}
			if (rc)
				break;
		}
		/* o, g, s, l, p and the rest: ignored */
	}
	plat_lines_close(&lr);
	if (rc == 0 && (uint64_t)nother * 2 > nstmt) {
		L->line = other_line;
		rc = lex_fail(L, "not an OBJ file: %u of its %u statements are not OBJ ones, the first here: '%s'",
			     nother, nstmt, other);
	}
	L->file = save_file;
	L->line = save_line;
	L->scope = save_scope;
	if (rc == 0 && L->n.ntris == ntris0)
		rc = L->file ? lex_fail(L, "%s: no faces (an OBJ needs at least one 'f' line)", path)
			     : rt_fail(L->e, "%s: no faces (an OBJ needs at least one 'f' line)", path);
	return rc;
}
