/* scene.h - what is rendered: camera, image settings, materials, lights and
 * geometry, all living in the arena.
 *
 * Geometry is one indexed triangle mesh for the whole scene (quads and OBJ
 * meshes are triangulated into it, transforms applied at load) plus a short
 * list of analytic shapes (spheres, disks) that stay exact for glass and for
 * area lights. Primitive ids: a triangle is its index k (the k-th triangle of
 * the scene, which for a lone OBJ is the k-th after fan triangulation); a
 * shape is PRIM_SHAPE | its index.
 *
 * Types only: the loader that fills them is load.h (two passes: count, then
 * store), over the readers scene_parse.c and obj.c and the lexer lex.h. */
#ifndef GLINT_SCENE_H
#define GLINT_SCENE_H

#include <stddef.h>
#include <stdint.h>
#include "vec.h"
/* err.h and arena.h are not needed here, but headers above (accel.h, bvh.h,
 * light.h, ...) lean on them arriving through scene.h */
#include "err.h"
#include "arena.h"
#include "mat.h"      /* struct material and its kinds */
#include "light.h"    /* struct light and its kinds */

/* The largest coordinate or length a scene may hold, |x| <= 1e9: then a
 * triangle's edge is at most 2e9 per axis, its cross product at most 8e18 per
 * axis, and that cross product's squared length (3 * 6.4e37, what
 * normalising it takes) still below FLT_MAX = 3.4e38. A bound of 1e18 would
 * keep squares and cross products finite but not the normal's length. */
#define SCENE_COORD_MAX 1e9f
#define SCENE_COORD_MAX_TEXT "1e9"

/* The names a scene's `method` line may give: the parser accepts these and
 * prints them, the integrators' table (itg_method_from_name) maps them, and
 * test_scene checks that the two agree. */
#define SCENE_METHOD_NAMES "auto, whitted, distrib, path, path-bsdf, path-nee, light"
#define SCENE_METHOD_NAME_MAX 16   /* longer than any of them, with the NUL */

#define PRIM_SHAPE 0x80000000u
#define PRIM_NONE  0xFFFFFFFFu
enum shape_kind { SHAPE_SPHERE, SHAPE_DISK };

struct shape {
	uint8_t kind;          /* enum shape_kind */
	uint16_t mat;
	v3 c;                  /* centre at shutter time 0 */
	float r;               /* radius */
	v3 n;                  /* disk: unit normal, the emitting side */
	v3 vel;                /* motion over the shutter: centre(t) = c + vel*t, t in [0,1) */
};

struct camera {
	v3 eye, look, up;
	float vfov;            /* vertical field of view, degrees */
	float aperture;        /* thin lens radius; 0 = pinhole */
	float focus;           /* focus distance along the view direction */
	float shutter;         /* 0 = no motion blur, otherwise the shutter is open over [0,1) */
};

/* What pass 1 finds; pass 2 stores exactly this much. */
struct scene_counts {
	uint32_t nmats, npos, nnrm, nuv, ntris, nshapes, npoints;
	uint32_t nemit_tris, nemit_shapes;   /* emissive triangles/shapes: the area lights */
	uint8_t has_normals;                /* some triangle carries vertex normals */
	uint32_t width, height;             /* the last `image` line (0: none), so the film can be planned */
	/* the last `method` line's name, one of SCENE_METHOD_NAMES ("": none);
	 * the command line resolves it (itg_method_from_name), so that the
	 * loader need not know the integrators */
	char method_name[SCENE_METHOD_NAME_MAX];
};

/* The most bounces a scene's `depth` line or --depth may ask for (0 is the
 * least: only what the camera ray hits). The integrators' memory does not
 * grow with it (itg.h, ITG_STACK); the time a path may take does. */
#define SCENE_DEPTH_MAX (1 << 20)

struct scene {
	struct camera cam;
	int width, height;     /* image size in pixels */
	int spp;               /* samples per pixel */
	int max_depth;         /* most bounces a path may take, 0..SCENE_DEPTH_MAX */
	v3 env;                /* uniform environment radiance (black by default) */

	struct material *mats; uint32_t nmats;
	v3 *pos;               uint32_t npos;
	v3 *nrm;               uint32_t nnrm;
	uint32_t *tri;         /* 3 position indices per triangle */
	uint32_t *tri_nrm;     /* 3 normal indices per triangle (PRIM_NONE: none), or NULL */
	uint16_t *tri_mat;     /* material per triangle */
	float *tri_err;        /* geom_err of each triangle's geom_tri_scale, set by the loader (4 B per
				* triangle: geom_surface took 50 instructions a hit for it); NULL in a
				* scene built by hand, which geom_surface then computes per hit. Whoever
				* moves pos after loading must recompute it (load_tri_err) */
	uint32_t ntris;
	struct shape *shapes;  uint32_t nshapes;
	struct light *lights;  uint32_t nlights;
	box3 bounds;           /* of all geometry (at shutter open and close) */
	/* Content hash: FNV-1a 64 over every line the loader read (the scene
	 * file, then each OBJ/MTL as its directive includes it, in load order),
	 * each line as the line reader gives it (without CR/LF) followed by one
	 * LF. Part files carry it so that merge refuses parts of other scenes;
	 * a reader that takes a file through anything but lex_next must fold its
	 * bytes in too. */
	uint64_t hash;
};

#endif
