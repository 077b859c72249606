/* scene_parse.h - the glint scene format's reader (the directives are listed
 * in scene_parse.c, README.md and glint.5). A reader of the loader: load.c
 * drives it in both passes; it calls down into obj.c for `mesh` lines and
 * into lex.h for tokens and the counted stores, never back up. */
#ifndef GLINT_SCENE_PARSE_H
#define GLINT_SCENE_PARSE_H

#include "lex.h"

/* Reads the scene file at path into L (counts or stores, as L->store says). */
int scene_parse(struct lex *L, const char *path);

#endif
