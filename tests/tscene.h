/* tscene.h - small scenes built in C for the transport and light tests:
 * quads, spheres, disks and point lights straight into struct scene, then
 * the accelerator, the light table and an integrator context.
 *
 *   tsc_begin(); int m = tsc_mat(MAT_DIFFUSE, kd, ks, ke);  tsc_quad(...);
 *   struct itg_ctx c; tsc_end(&c, SMP_RANDOM, seed);
 */
#ifndef GLINT_TSCENE_H
#define GLINT_TSCENE_H

#include "t.h"
#include "../src/itg.h"
#include "../src/render.h"
#include "../src/light.h"
#include "../src/mat.h"
#include <stdlib.h>
#include "tws.h"

enum { TSC_TRIS = 256, TSC_SHAPES = 16, TSC_MATS = 16, TSC_LIGHTS = 300 };

static struct {
	struct scene s;
	v3 pos[3 * TSC_TRIS];
	uint32_t tri[3 * TSC_TRIS];
	uint16_t tri_mat[TSC_TRIS];
	v3 nrm[3 * TSC_TRIS];             /* vertex normals of tsc_tri_n */
	uint32_t tri_nrm[3 * TSC_TRIS];
	struct shape shapes[TSC_SHAPES];
	struct material mats[TSC_MATS];
	struct light lights[TSC_LIGHTS];
	struct accel acc;
	struct light_table lt;
	struct smp smp;
	struct cam cam;
	struct arena arena;
	unsigned char block[4 << 20];
} tsc;

static inline void tsc_begin(void)
{
	memset(&tsc.s, 0, sizeof tsc.s);
	tsc.s.pos = tsc.pos;
	tsc.s.tri = tsc.tri;
	tsc.s.tri_mat = tsc.tri_mat;
	tsc.s.shapes = tsc.shapes;
	tsc.s.mats = tsc.mats;
	tsc.s.lights = tsc.lights;
	tsc.s.max_depth = -1;
	tsc.s.width = tsc.s.height = 1;
	tsc.s.spp = 1;
	tsc.s.cam.eye = v3_make(0, 0, 5);
	tsc.s.cam.look = v3_make(0, 0, 0);
	tsc.s.cam.up = v3_make(0, 1, 0);
	tsc.s.cam.vfov = 40.0f;
	arena_init(&tsc.arena, tsc.block, sizeof tsc.block);
}

static inline int tsc_mat(int kind, v3 kd, v3 ks, v3 ke)
{
	struct material *m = &tsc.mats[tsc.s.nmats];
	memset(m, 0, sizeof *m);
	m->kind = (uint8_t)kind;
	m->kd = kd;
	m->ks = ks;
	m->ke = ke;
	m->ior = 1.5f;
	return (int)tsc.s.nmats++;
}

static inline void tsc_tri(v3 a, v3 b, v3 c, int mat)
{
	uint32_t k = tsc.s.ntris++, p = tsc.s.npos;
	tsc.pos[p] = a; tsc.pos[p + 1] = b; tsc.pos[p + 2] = c;
	tsc.tri_nrm[3 * k] = tsc.tri_nrm[3 * k + 1] = tsc.tri_nrm[3 * k + 2] = PRIM_NONE;
	tsc.s.npos += 3;
	tsc.tri[3 * k] = p; tsc.tri[3 * k + 1] = p + 1; tsc.tri[3 * k + 2] = p + 2;
	tsc.tri_mat[k] = (uint16_t)mat;
	const struct material *m = &tsc.mats[mat];
	if (!v3_is_zero(m->ke)) {
		struct light *l = &tsc.lights[tsc.s.nlights++];
		memset(l, 0, sizeof *l);
		l->kind = LIGHT_TRI;
		l->index = k;
		l->radiance = m->ke;
		l->area = 0.5f * v3_len(v3_cross(v3_sub(b, a), v3_sub(c, a)));
		l->power = v3_scale(m->ke, GL_PI * l->area * (m->twosided ? 2.0f : 1.0f));
	}
}

/* Triangle a b c with vertex normals na nb nc (not normalised: the
 * interpolation normalises, as for an OBJ's vn). */
static inline void tsc_tri_n(v3 a, v3 b, v3 c, v3 na, v3 nb, v3 nc, int mat)
{
	uint32_t k = tsc.s.ntris, n = tsc.s.nnrm;
	tsc_tri(a, b, c, mat);
	tsc.nrm[n] = na; tsc.nrm[n + 1] = nb; tsc.nrm[n + 2] = nc;
	tsc.s.nnrm += 3;
	tsc.tri_nrm[3 * k] = n; tsc.tri_nrm[3 * k + 1] = n + 1; tsc.tri_nrm[3 * k + 2] = n + 2;
	tsc.s.nrm = tsc.nrm;
	tsc.s.tri_nrm = tsc.tri_nrm;
}

/* Quad a b c d (counter-clockwise seen from its front). */
static inline void tsc_quad(v3 a, v3 b, v3 c, v3 d, int mat)
{
	tsc_tri(a, b, c, mat);
	tsc_tri(a, c, d, mat);
}

static inline void tsc_shape(int kind, v3 c, float r, v3 n, int mat)
{
	uint32_t k = tsc.s.nshapes++;
	struct shape *sh = &tsc.shapes[k];
	memset(sh, 0, sizeof *sh);
	sh->kind = (uint8_t)kind;
	sh->mat = (uint16_t)mat;
	sh->c = c;
	sh->r = r;
	sh->n = n;
	const struct material *m = &tsc.mats[mat];
	if (!v3_is_zero(m->ke)) {
		struct light *l = &tsc.lights[tsc.s.nlights++];
		memset(l, 0, sizeof *l);
		l->kind = LIGHT_SHAPE;
		l->index = k;
		l->radiance = m->ke;
		l->area = kind == SHAPE_SPHERE ? 4.0f * GL_PI * r * r : GL_PI * r * r;
		l->power = v3_scale(m->ke, GL_PI * l->area * (m->twosided ? 2.0f : 1.0f));
	}
}

static inline void tsc_point(v3 p, float watts)
{
	struct light *l = &tsc.lights[tsc.s.nlights++];
	memset(l, 0, sizeof *l);
	l->kind = LIGHT_POINT;
	l->p = p;
	l->intensity = v3_splat(watts / (4.0f * GL_PI));
	l->power = v3_splat(watts);
}

/* A large horizontal floor z = 0 facing +z. */
static inline void tsc_floor(int mat, float half)
{
	tsc_quad(v3_make(-half, -half, 0), v3_make(half, -half, 0), v3_make(half, half, 0), v3_make(-half, half, 0), mat);
}

/* An integrator workspace any method can run in (ctx->iws), kept for the
 * test's life: the one-sample forms run one at a time on this thread. */
static inline void *tsc_iws(void)
{
	static void *ws;
	if (!ws && !(ws = aligned_alloc(64, (itg_ws_bytes(ITG_AUTO) + 63) & ~(size_t)63))) {
		printf("FAIL integrator workspace: out of memory\n");
		exit(1);
	}
	return ws;
}

/* The threads' workspaces render_run takes for o (its method and threads),
 * kept for the test's life and grown when a render needs more. */
static inline void tsc_render_ws(struct render_opts *o)
{
	static void *ws;
	static size_t bytes;
	size_t need = render_ws_plan(o->threads, o->method);
	if (need > bytes) {
		free(ws);
		bytes = (need + 63) & ~(size_t)63;
		if (!(ws = aligned_alloc(64, bytes))) {
			printf("FAIL render workspaces: out of memory\n");
			exit(1);
		}
	}
	o->ws = ws, o->ws_bytes = bytes;
}

static inline void tsc_end(struct itg_ctx *c, int sampler, uint32_t seed)
{
	struct rt_err e;
	box3 b = box3_empty();
	for (uint32_t i = 0; i < tsc.s.npos; i++)
		b = box3_grow(b, tsc.pos[i]);
	for (uint32_t i = 0; i < tsc.s.nshapes; i++) {
		b = box3_grow(b, v3_sub(tsc.shapes[i].c, v3_splat(tsc.shapes[i].r)));
		b = box3_grow(b, v3_add(tsc.shapes[i].c, v3_splat(tsc.shapes[i].r)));
	}
	tsc.s.bounds = b;
	if (accel_build(&tsc.acc, &tsc.s, &tsc.arena, &e) || light_table_build(&tsc.lt, &tsc.s, &tsc.arena, &e)) {
		printf("FAIL scene build: %s\n", e.msg);
		exit(1);
	}
	smp_init(&tsc.smp, sampler, seed, 1);
	cam_init(&tsc.cam, &tsc.s.cam, tsc.s.width, tsc.s.height);
	memset(c, 0, sizeof *c);
	c->scene = &tsc.s;
	c->accel = &tsc.acc;
	c->aws = tws();
	c->smp = &tsc.smp;
	c->cam = &tsc.cam;
	c->lights = &tsc.lt;
	c->light_select = LSEL_POWER;
	c->max_depth = -1;
	c->iws = tsc_iws();
}

static inline struct ray tsc_ray(v3 from, v3 to)
{
	struct ray r;
	r.o = from;
	r.d = v3_norm(v3_sub(to, from));
	r.tmin = 0.0f;
	r.tmax = GL_INF;
	r.time = 0.0f;
	return r;
}

#endif
