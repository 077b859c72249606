/* lex.h - the bottom of the loader: what both readers (scene_parse.c for the
 * glint format, obj.c for Wavefront OBJ + MTL) stand on. Lines and tokens,
 * decimal numbers, "FILE:LINE: what is wrong" errors, the material-name table
 * and the counted stores (positions, normals, triangles, shapes, point
 * lights, materials). It knows nothing of either format nor of the two-pass
 * driver above it (load.c): the line runs load -> readers -> lex.
 *
 * One loader state, two passes. Every reader runs the very same code in both
 * passes; the only difference is L->store. In pass 1 (store = 0) the lex_*
 * stores only count; in pass 2 they write into the arrays that load_store
 * sized from pass 1's counts, and refuse to write past them (a file that
 * changed between the passes fails with an error instead of overflowing).
 * That is what makes "pass 2 stores exactly what pass 1 counted" true by
 * construction rather than by two parsers agreeing.
 *
 * Material names are looked up through a fixed hash table (L->names, no
 * allocation) keyed by name and scope: scope 0 is the scene file, each OBJ
 * read gets a scope of its own, so that two meshes may both have a "default"
 * material. In pass 1 the table is also what tells whether a material emits,
 * which the light count needs before anything is stored. Limits: 3072 names
 * in the table (3/4 of LEX_NAMES_CAP; every MTL material and each OBJ's
 * default grey takes one) and 65535 materials (tri_mat is 16-bit). */
#ifndef GLINT_LEX_H
#define GLINT_LEX_H

#include <stddef.h>
#include <stdint.h>
#include "scene.h"
#include "../platform/plat.h"

#define LEX_NAMES_CAP 4096         /* hash slots; at most 3/4 of them used */
#define LEX_PATH_MAX 1024
/* FNV-1a 64 (Fowler, Noll, Vo) start value of scene.hash */
#define LEX_HASH_BASIS 0xcbf29ce484222325ull

/* Per material while loading (pass 2 scratch, released at the end). */
struct lex_mat {
	v3 power;                  /* emitpower W*colour, or 0 */
	double area;               /* total emitting area * sides of surfaces using it */
	uint8_t emits;             /* ke != 0 or emitpower > 0 */
	uint8_t by_power;          /* ke comes from power at the end */
};

struct lex {
	int store;                 /* 0: pass 1 (count), 1: pass 2 (store) */
	struct scene_counts n;     /* running counts */
	const struct scene_counts *c;  /* pass 2: what was counted */
	struct scene *s;           /* pass 2 */
	struct lex_mat *lm;        /* pass 2 */
	struct rt_err *e;
	const char *file;          /* for messages */
	int line;
	const char *flag;          /* no file: the command-line flag being read ("glint: FLAG: ") */
	uint32_t scope, nscopes;
	uint32_t nnames;
	uint64_t names[LEX_NAMES_CAP];
	uint64_t hash;             /* pass 2: FNV-1a 64 of the lines read (scene.hash) */
};

/* Errors: "FILE:LINE: " + the message (or "glint: FLAG: " when L->flag
 * names the command-line flag being read, or the message alone); always
 * return -1. */
int lex_fail(struct lex *L, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;

/* The next line that holds a directive: its first token in tok/len, the
 * rest of the line in *rest, L->line set. 1: a directive; 0: end of file;
 * -1: a read error (in L->e). */
int lex_next(struct lex *L, struct plat_lines *lr, const char **rest, const char **tok, size_t *len);
/* Folds one line into L->hash (pass 2), as lex_next does with each line it reads. */
void lex_hash_line(struct lex *L, const char *line);
/* Tokens: skips blanks, stops at end or '#'. Returns 0 when no token is left. */
int lex_tok(const char **p, const char **tok, size_t *len);
/* Token comparison with a C string. */
int lex_is(const char *tok, size_t len, const char *word);

/* Parses the whole token [s, s+len) as a decimal float. Returns 0 ok,
 * 1 not a number, 2 not finite (inf, nan, or out of float range). */
int lex_float(const char *s, size_t len, float *out);
/* Numbers and integers from the line, with errors naming the token and what
 * it was for ("expected a number for radius, got 'abc'"). */
int lex_num(struct lex *L, const char **p, const char *what, float *out);
int lex_nums(struct lex *L, const char **p, const char *what, float *out, int n);
int lex_int(struct lex *L, const char **p, const char *what, long lo, long hi, long *out);
/* n numbers that are coordinates or lengths: within +-SCENE_COORD_MAX. */
int lex_coords(struct lex *L, const char **p, const char *what, float *out, int n);
int lex_coords_ok(struct lex *L, const float *v, int n, const char *what);
/* The next token must not exist. */
int lex_end(struct lex *L, const char **p, const char *what);

/* dir(base) + rel into out (rel as is when absolute or base has no folder). */
int lex_path(struct lex *L, const char *base, const char *rel, size_t len, char *out, size_t cap);

/* Materials. lex_mat_add stores m (pass 2) under name in the current scope and
 * returns its index through *idx. lex_mat_find: 1 found, 0 not. */
int lex_mat_add(struct lex *L, const char *name, size_t len, const struct material *m,
		int emits, v3 power, uint16_t *idx);
int lex_mat_find(struct lex *L, const char *name, size_t len, uint32_t scope, uint16_t *idx, int *emits);

/* Geometry. Indices returned are scene-wide. */
int lex_pos(struct lex *L, v3 p, uint32_t *idx);
int lex_nrm(struct lex *L, v3 n);
/* A triangle over scene-wide position indices; nrm NULL or 3 scene-wide
 * normal indices (PRIM_NONE allowed only as "none at all"). */
int lex_tri(struct lex *L, const uint32_t v[3], const uint32_t *nrm, uint16_t mat, int emits);
int lex_shape(struct lex *L, const struct shape *sh, int emits);
/* An isotropic point light of flux power (W per channel), I = power/(4 pi). */
int lex_point(struct lex *L, v3 p, v3 power);

#endif
