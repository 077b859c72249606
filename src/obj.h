/* obj.h - Wavefront OBJ + MTL reading, and the loader state that the scene
 * parser (scene_parse.c), the OBJ reader (obj.c) and scene.c share.
 *
 * This is an internal header of the scene module: nothing outside scene.c,
 * scene_parse.c and obj.c needs it (tests use obj_num to check the number
 * parser against the C library).
 *
 * One loader, two passes. Every reader runs the very same code in both
 * passes; the only difference is ld.store. In pass 1 (store = 0) the
 * ld_* calls only count; in pass 2 they write into the arrays that scene_load
 * sized from pass 1's counts, and refuse to write past them (a file that
 * changed between the passes fails with an error instead of overflowing).
 * That is what makes "pass 2 stores exactly what pass 1 counted" true by
 * construction rather than by two parsers agreeing.
 *
 * Material names are looked up through a fixed hash table (ld.names, no
 * allocation) keyed by name and scope: scope 0 is the scene file, each OBJ
 * read gets a scope of its own, so that two meshes may both have a "default"
 * material. In pass 1 the table is also what tells whether a material emits,
 * which the light count needs before anything is stored. Limits: 3072 names
 * in the table (3/4 of LD_NAMES_CAP; every MTL material and each OBJ's
 * default grey takes one) and 65535 materials (tri_mat is 16-bit).
 *
 * OBJ subset read (http://paulbourke.net/dataformats/obj/): v (x y z, extra
 * numbers such as w or vertex colours ignored), vt (counted only), vn, f with
 * v, v/vt, v//vn and v/vt/vn corners and negative (relative) indices;
 * polygons are fan-triangulated (0,k,k+1), so triangle k of the file is
 * primitive k; mtllib (relative to the OBJ's folder; a missing MTL file is
 * not an error), usemtl (an unknown name gets the default grey diffuse 0.8);
 * o, g, s, l, p and anything else ignored. Indices must refer to vertices
 * already read. An OBJ with no face is an error, and so is one where more
 * than half of the statements (lines with a token) are not OBJ keywords
 * (obj_keyword): a note or a log saved as .obj is refused, not rendered
 * black. Binary files stop at their first control byte (the line reader). MTL: newmtl, Kd, Ks, Ke, Ns, Ni, d, illum, mapped as
 * described in obj.c. */
#ifndef GLINT_OBJ_H
#define GLINT_OBJ_H

#include <stddef.h>
#include <stdint.h>
#include "scene.h"
#include "../platform/plat.h"

#define LD_NAMES_CAP 4096          /* hash slots; at most 3/4 of them used */
#define LD_PATH_MAX 1024

/* Per material while loading (pass 2 scratch, released at the end). */
struct ld_mat {
	v3 power;                  /* emitpower W*colour, or 0 */
	double area;               /* total emitting area * sides of surfaces using it */
	uint8_t emits;             /* ke != 0 or emitpower > 0 */
	uint8_t by_power;          /* ke comes from power at the end */
};

/* A mesh transform: p' = m p + t, normals through the inverse transpose. */
struct ld_xform {
	float m[3][3];
	float t[3];
};

struct ld {
	int store;                 /* 0: pass 1 (count), 1: pass 2 (store) */
	struct scene_counts n;     /* running counts */
	const struct scene_counts *c;  /* pass 2: what was counted */
	struct scene *s;           /* pass 2 */
	struct ld_mat *lm;         /* pass 2 */
	struct rt_err *e;
	const char *file;          /* for messages */
	int line;
	uint32_t scope, nscopes;
	int bare_obj;              /* loading a lone .obj */
	uint32_t nnames;
	uint64_t names[LD_NAMES_CAP];
	uint64_t hash;             /* pass 2: FNV-1a 64 of the lines read (scene.hash) */
};

/* Errors: "FILE:LINE: " + the message; always return -1. */
int ld_fail(struct ld *L, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;

/* The next line that holds a directive: its first token in tok/len, the
 * rest of the line in *rest, L->line set. 1: a directive; 0: end of file;
 * -1: a read error (in L->e). */
int ld_next(struct ld *L, struct plat_lines *lr, const char **rest, const char **tok, size_t *len);
/* Tokens: skips blanks, stops at end or '#'. Returns 0 when no token is left. */
int ld_tok(const char **p, const char **tok, size_t *len);
/* Token comparison with a C string. */
int ld_is(const char *tok, size_t len, const char *word);

/* Parses the whole token [s, s+len) as a decimal float. Returns 0 ok,
 * 1 not a number, 2 not finite (inf, nan, or out of float range). */
int obj_num(const char *s, size_t len, float *out);
/* Numbers and integers from the line, with errors naming the token and what
 * it was for ("expected a number for radius, got 'abc'"). */
int ld_num(struct ld *L, const char **p, const char *what, float *out);
int ld_nums(struct ld *L, const char **p, const char *what, float *out, int n);
int ld_int(struct ld *L, const char **p, const char *what, long lo, long hi, long *out);
/* n numbers that are coordinates or lengths: within +-SCENE_COORD_MAX. */
int ld_coords(struct ld *L, const char **p, const char *what, float *out, int n);
int ld_coords_ok(struct ld *L, const float *v, int n, const char *what);
/* The next token must not exist. */
int ld_end(struct ld *L, const char **p, const char *what);

/* Materials. ld_mat_add stores m (pass 2) under name in the current scope and
 * returns its index through *idx. ld_mat_find: 1 found, 0 not. */
int ld_mat_add(struct ld *L, const char *name, size_t len, const struct material *m,
	       int emits, v3 power, uint16_t *idx);
int ld_mat_find(struct ld *L, const char *name, size_t len, uint32_t scope, uint16_t *idx, int *emits);

/* Geometry. Indices returned are scene-wide. */
int ld_pos(struct ld *L, v3 p, uint32_t *idx);
int ld_nrm(struct ld *L, v3 n);
/* A triangle over scene-wide position indices; nrm NULL or 3 scene-wide
 * normal indices (PRIM_NONE allowed only as "none at all"). */
int ld_tri(struct ld *L, const uint32_t v[3], const uint32_t *nrm, uint16_t mat, int emits);
int ld_shape(struct ld *L, const struct shape *sh, int emits);
int ld_point(struct ld *L, v3 p, v3 power);

/* dir(base) + rel into out (rel as is when absolute or base has no folder). */
int ld_path(struct ld *L, const char *base, const char *rel, size_t len, char *out, size_t cap);

/* Reads one OBJ (and its MTL files). T may be NULL (identity); mat_override
 * is a scene material index or -1 (then the OBJ's own materials are used). */
int obj_read(struct ld *L, const char *path, const struct ld_xform *T, int mat_override, int override_emits);

/* The glint scene format (scene_parse.c). */
int scene_parse(struct ld *L, const char *path);

#endif
