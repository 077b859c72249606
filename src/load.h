/* load.h - the two-pass load of a scene into the arena: count, plan, store.
 *
 * Loading is two passes over the files so that the arena can be sized before
 * anything is stored:
 *
 *   struct scene_counts c; load_count(path, NULL, &c, &err);    // pass 1: counts only
 *   size_t need = load_bytes(&c);                               // part of the memory plan
 *   load_store(path, NULL, &c, &arena, &scene, &err);           // pass 2: stores
 *
 * A path ending in .obj is a Wavefront OBJ (+MTL) with an automatic camera
 * framing its bounding box (obj.c); anything else is the glint scene format
 * (scene_parse.c). This is the top of the loader: it drives the two readers,
 * which call down into lex.h, never back up. */
#ifndef GLINT_LOAD_H
#define GLINT_LOAD_H

#include <stddef.h>
#include "scene.h"
#include "arena.h"
#include "err.h"

/* Lights the command line adds (glint --light KIND VALUES), read in both
 * passes after the scene as if they ended its file, each a line "KIND
 * VALUES": "point X,Y,Z,WATTS" (a light point X Y Z WATTS line: an isotropic
 * point light of that flux) or "sky R,G,B" (a uniform environment of that
 * radiance, added to the scene's env). On a bare OBJ they take the place of
 * the automatic light, which is only placed when nothing else lights it.
 * Errors read "glint: --light: what is wrong". x may be NULL: none. */
#define LOAD_LIGHTS_MAX 32
#define LOAD_LIGHT_LINE 128        /* bytes of one line, with the NUL */
struct load_extra {
	const char *const *lights;
	int nlights;
};

/* 1 when path names a bare OBJ model (ends in .obj, any case): loaded with
 * an automatic camera and light, not as a scene file. */
int load_is_obj(const char *path);
int load_count(const char *path, const struct load_extra *x, struct scene_counts *c, struct rt_err *e);
size_t load_bytes(const struct scene_counts *c);
/* x must be what load_count counted. */
int load_store(const char *path, const struct load_extra *x, const struct scene_counts *c, struct arena *a,
	       struct scene *s, struct rt_err *e);
/* s->tri_err from the positions (load_store does it; a caller that moves
 * them after loading calls it again). Nothing when s->tri_err is NULL. */
void load_tri_err(struct scene *s);

/* What a loaded scene can show, for the command line to act on before it
 * renders: -1 (error in e, code 2) when the image is sure to be black,
 * because nothing emits (no light with power > 0, no emitting surface, a black
 * env) or there is no geometry and a black env; 1 (a warning in e->msg,
 * code 0) for an env with no geometry, which renders but only as a flat
 * colour; 0 otherwise. */
int load_check(const struct scene *s, const char *path, struct rt_err *e);

/* Defaults a scene file may override (also used for a bare OBJ). */
void load_defaults(struct scene *s);

#endif
