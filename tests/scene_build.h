/* scene_build.h - building small scenes in C for tests (no parser needed).
 *
 *   static unsigned char mem[1 << 20]; struct tscene t; tscene_init(&t, mem, sizeof mem);
 *   int m = tscene_mat(&t, MAT_DIFFUSE, v3_splat(1), v3_splat(0));
 *   tscene_quad(&t, p0, p1, p2, p3, m); tscene_point(&t, p, 100.0f);
 *   tscene_finish(&t);   // builds the accel; t.s and t.acc are ready
 */
#ifndef GLINT_TSCENE_H
#define GLINT_TSCENE_H

#include "../src/scene.h"
#include "../src/accel.h"

#define TS_MAX_TRIS 256
#define TS_MAX_MATS 16
#define TS_MAX_LIGHTS 16
#define TS_MAX_SHAPES 16

struct tscene {
	struct scene s;
	struct accel acc;
	struct arena arena;
	struct material mats[TS_MAX_MATS];
	v3 pos[3 * TS_MAX_TRIS];
	uint32_t tri[3 * TS_MAX_TRIS];
	uint16_t tri_mat[TS_MAX_TRIS];
	struct light lights[TS_MAX_LIGHTS];
	struct shape shapes[TS_MAX_SHAPES];
};

static inline void tscene_init(struct tscene *t, void *mem, size_t size)
{
	memset(t, 0, sizeof *t);
	scene_defaults(&t->s);
	t->s.mats = t->mats;
	t->s.pos = t->pos;
	t->s.tri = t->tri;
	t->s.tri_mat = t->tri_mat;
	t->s.lights = t->lights;
	t->s.shapes = t->shapes;
	t->s.bounds = box3_empty();
	arena_init(&t->arena, mem, size);
}

static inline int tscene_mat(struct tscene *t, int kind, v3 albedo, v3 emit)
{
	struct material *m = &t->mats[t->s.nmats];
	memset(m, 0, sizeof *m);
	m->kind = (uint8_t)kind;
	m->kd = kind == MAT_DIFFUSE || kind == MAT_GLOSSY ? albedo : v3_splat(0.0f);
	m->ks = kind == MAT_DIFFUSE ? v3_splat(0.0f) : albedo;
	m->ke = emit;
	m->ior = 1.5f;
	return (int)t->s.nmats++;
}

static inline void tscene_tri(struct tscene *t, v3 a, v3 b, v3 c, int mat)
{
	uint32_t k = t->s.ntris++, v = t->s.npos;
	t->pos[v] = a; t->pos[v + 1] = b; t->pos[v + 2] = c;
	t->s.npos += 3;
	t->tri[3 * k] = v; t->tri[3 * k + 1] = v + 1; t->tri[3 * k + 2] = v + 2;
	t->tri_mat[k] = (uint16_t)mat;
	t->s.bounds = box3_grow(box3_grow(box3_grow(t->s.bounds, a), b), c);
	const struct material *m = &t->mats[mat];
	if (!v3_is_zero(m->ke)) {
		struct light *l = &t->lights[t->s.nlights++];
		memset(l, 0, sizeof *l);
		l->kind = LIGHT_TRI;
		l->index = k;
		l->radiance = m->ke;
		l->area = 0.5f * v3_len(v3_cross(v3_sub(b, a), v3_sub(c, a)));
		l->power = v3_scale(m->ke, GL_PI * l->area * (m->twosided ? 2.0f : 1.0f));
	}
}

/* quad p0..p3 as (0,1,2), (0,2,3); front face right-handed */
static inline void tscene_quad(struct tscene *t, v3 p0, v3 p1, v3 p2, v3 p3, int mat)
{
	tscene_tri(t, p0, p1, p2, mat);
	tscene_tri(t, p0, p2, p3, mat);
}

static inline void tscene_point(struct tscene *t, v3 p, float watts)
{
	struct light *l = &t->lights[t->s.nlights++];
	memset(l, 0, sizeof *l);
	l->kind = LIGHT_POINT;
	l->p = p;
	l->power = v3_splat(watts);
	l->intensity = v3_splat(watts / (4.0f * GL_PI));
}

static inline void tscene_sphere(struct tscene *t, v3 c, float r, int mat)
{
	struct shape *sh = &t->shapes[t->s.nshapes];
	memset(sh, 0, sizeof *sh);
	sh->kind = SHAPE_SPHERE;
	sh->c = c;
	sh->r = r;
	sh->mat = (uint16_t)mat;
	t->s.bounds = box3_grow(box3_grow(t->s.bounds, v3_sub(c, v3_splat(r))), v3_add(c, v3_splat(r)));
	const struct material *m = &t->mats[mat];
	if (!v3_is_zero(m->ke)) {
		struct light *l = &t->lights[t->s.nlights++];
		memset(l, 0, sizeof *l);
		l->kind = LIGHT_SHAPE;
		l->index = t->s.nshapes;
		l->radiance = m->ke;
		l->area = 4.0f * GL_PI * r * r;
		l->power = v3_scale(m->ke, GL_PI * l->area);
	}
	t->s.nshapes++;
}

static inline int tscene_finish(struct tscene *t)
{
	struct rt_err e;
	int rc = accel_build(&t->acc, &t->s, &t->arena, &e);
	if (rc)
		printf("tscene: %s\n", e.msg);
	return rc;
}

#endif
