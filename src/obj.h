/* obj.h - Wavefront OBJ + MTL reading: a reader of the loader, called by
 * load.c for a lone .obj and by scene_parse.c for a `mesh` line; it stands on
 * lex.h (tokens, numbers, the counted stores) and calls nothing above it.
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

#include "lex.h"

/* A mesh transform: p' = m p + t, normals through the inverse transpose. */
struct obj_xform {
	float m[3][3];
	float t[3];
};

/* Reads one OBJ (and its MTL files). T may be NULL (identity); mat_override
 * is a scene material index or -1 (then the OBJ's own materials are used). */
int obj_read(struct lex *L, const char *path, const struct obj_xform *T, int mat_override, int override_emits);

#endif
