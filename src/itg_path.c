/* itg_path.c - path tracing (Kajiya 1986, "The Rendering Equation").
 *
 * itg_path: at every vertex with a non-delta lobe, next-event estimation (a
 * point on a light chosen by c->light_select, one shadow ray) and a BSDF
 * sample that continues the path; an emitter the BSDF sample hits is counted
 * with the power-heuristic weight against the light sampling that could have
 * found it (Veach & Guibas 1995, "Optimally Combining Sampling Techniques
 * for Monte Carlo Rendering"). After delta lobes (mirror, glass) and for the
 * camera ray, emission counts fully. Point lights are found only by NEE.
 * The uniform environment is found only by BSDF sampling (weight 1).
 *
 * itg_path_bsdf: BSDF sampling alone, emission counted wherever a path hits
 * it. No point lights (they cannot be hit). The reference.
 *
 * itg_path_nee: light sampling alone: NEE at full weight, and an emitter
 * that a BSDF sample from a non-delta vertex hits counts nothing (what NEE
 * could have found; emitters it cannot, the environment and those behind a
 * delta lobe, still count fully). The second single strategy of Veach's
 * comparison, beside itg_path_bsdf, for the scenes where one of them fails.
 *
 * Both: c->max_depth is the most bounces (scattering events) a path may
 * have: max_depth 0 shows emitters only, 1 direct light; < 0 is unlimited.
 * Russian roulette from the fourth vertex on, survival min(0.95, max beta / 0.25)
 * (path_survive).
 * Each vertex takes a fixed block of sample dimensions (whatever branches
 * run), so low-discrepancy samplers stay aligned across paths:
 * 1 light pick + 2 light point (x n lights, at most 64, for LSEL_ALL) + 3 BSDF +
 * 1 roulette. */
#include "itg_util.h"

/* LSEL_ALL: sample pairs per vertex; lights past this many reuse them (k % NEE_PAIRS) */
#define NEE_PAIRS 64
/* shadow rays queued before they are traced as one stream */
#ifndef SHADOW_QUEUE
#define SHADOW_QUEUE ITG_BATCH
#endif
_Static_assert(ITG_BATCH <= 65536 && SHADOW_QUEUE >= 1, "16-bit path numbers in the shadow queue");

/* One path of a batch: its state between bounces. */
struct path {
	struct ray ray;        /* the ray to trace next */
	v3 L, beta;            /* radiance so far, throughput */
	v3 beta_nee, nee;      /* this vertex's throughput and its unoccluded NEE terms */
	v3 x_prev;             /* the previous vertex (MIS of an emitter hit) */
	float pdf_prev;        /* the BSDF sample that led here */
	int specular, alive, did_nee;
};

/* Shadow rays of a batch's vertices, each with the term it adds to its
 * path's NEE sum when unoccluded, traced as one stream. */
struct shadow_queue {
	struct ray r[SHADOW_QUEUE];
	v3 term[SHADOW_QUEUE];
	uint16_t path[SHADOW_QUEUE];
	uint8_t occ[SHADOW_QUEUE];
	int n;
};

/* The queued rays traced; each path's NEE sum takes its unoccluded terms in
 * the order they were queued, which is the order of its lights. */
static void shadow_flush(struct itg_ctx *c, struct path *p, struct shadow_queue *q)
{
	if (!q->n)
		return;
	accel_occluded_stream(c[0].accel, c[0].aws, q->r, q->occ, q->n);
	for (int i = 0; i < q->n; i++) {
		c[q->path[i]].rays++;
		c[q->path[i]].shadow++;
		c[q->path[i]].occluded += q->occ[i] != 0;
		if (!q->occ[i])
			p[q->path[i]].nee = v3_add(p[q->path[i]].nee, q->term[i]);
	}
	q->n = 0;
}

/* Russian roulette's survival probability after `depth` bounces, for
 * throughput beta (which carries the earlier survivals' 1/q): none for the
 * first three, then min(0.95, max(beta) / PATH_RR_REF). Surviving whole
 * while the throughput is above PATH_RR_REF, rather than with probability
 * max(beta) as before, spends the rays where roulette's own variance costs
 * most (Veach 1997 ch. 10.4.1: its efficiency is what to tune). Measured on
 * cornell.scn 256x256, 64 spp against a 4096 spp reference, efficiency
 * 1/(relMSE x CPU time) 142 -> 184; later starts or no roulette at all
 * (154) paid less. The 0.95 cap ends paths that lose nothing per bounce
 * (mirrors, an albedo-1 furnace) under unlimited depth. */
#define PATH_RR_REF 0.25f

static float path_survive(v3 beta, int depth)
{
	if (depth < 3)
		return 1.0f;
	return fminf(0.95f, v3_maxc(beta) * (1.0f / PATH_RR_REF));
}

/* How a path finds emitters: NEE with MIS (itg_path), BSDF hits alone
 * (itg_path_bsdf), NEE alone (itg_path_nee). */
enum { FIND_BSDF, FIND_MIS, FIND_NEE };

/* NEE at sf for path i with the sample numbers u[0] (pick), u[1..2] (point)
 * or, for LSEL_ALL, u[1+2k..2+2k] per light: a shadow ray per light
 * sample that can contribute, queued with its term. */
static void nee(struct itg_ctx *c, struct path *p, int i, struct shadow_queue *q, const struct surf *sf,
		const struct mat_bsdf *b, v3 wo, float time, const float *u, int find)
{
	const struct scene *s = c[i].scene;
	uint32_t n = s->nlights;
	if (n == 0 || !c[i].lights)
		return;
	int all = light_select_visits_all(c[i].light_select);
	uint32_t k0, k1;
	float pmf;
	itg_light_range(&c[i], u[0], &k0, &k1, &pmf);
	for (uint32_t k = k0; k < k1; k++) {
		const struct light *l = &s->lights[k];
		const float *uu = all ? u + 1 + 2 * (k % NEE_PAIRS) : u + 1;
		struct light_sample ls;
		if (!light_sample(s, l, sf->p, time, uu[0], uu[1], &ls))
			continue;
		/* the folded lobes of shading normals (mat.h); flat: f and wi.ns */
		float cs;
		v3 f = mat_bsdf_sn_eval(b, wo, ls.wi, &cs);
		if (cs <= 0.0f || v3_dot(ls.wi, sf->ng) <= 0.0f || v3_is_zero(f))
			continue;
		float pl = ls.pdf * pmf;
		float w = ls.delta || find == FIND_NEE ? 1.0f : itg_power(pl, mat_bsdf_sn_pdf(b, wo, ls.wi));
		if (q->n == SHADOW_QUEUE)
			shadow_flush(c, p, q);
		q->r[q->n] = itg_shadow_ray(sf, &ls, time);
		q->term[q->n] = v3_scale(v3_mul(f, ls.L), cs * w / pl);
		q->path[q->n] = (uint16_t)i;
		q->n++;
	}
}

/* Path i at the vertex its ray found (h): emission, the end of the path or
 * its NEE (queued) and the next ray. */
static void vertex(struct itg_ctx *c, struct path *p, int i, const struct hit *h, struct shadow_queue *q,
		   int depth, int find)
{
	struct path *pt = &p[i];
	const struct scene *s = c[i].scene;
	pt->did_nee = 0;
	if (h->prim == PRIM_NONE) {
		pt->L = v3_add(pt->L, v3_mul(pt->beta, s->env));
		pt->alive = 0;
		return;
	}
	struct surf sf;
	geom_surface(s, &pt->ray, h, &sf);
	const struct material *m = &s->mats[sf.mat];
	v3 wo = v3_neg(pt->ray.d);
	v3 le = itg_emitted(m, &sf);
	if (!v3_is_zero(le)) {
		float w = 1.0f;
		if (find != FIND_BSDF && !pt->specular && c[i].lights) {
			uint32_t li = light_table_find(c[i].lights, sf.prim);
			if (li != UINT32_MAX) {
				float pl = light_table_pmf(c[i].lights, c[i].light_select, li) *
					   light_pdf(s, &s->lights[li], pt->x_prev, sf.p, sf.ng, pt->ray.time);
				w = find == FIND_NEE ? 0.0f : itg_power(pt->pdf_prev, pl);
			}
		}
		pt->L = v3_add(pt->L, v3_scale(v3_mul(pt->beta, le), w));
	}
	if (depth >= itg_depth_cap(&c[i])) {
		pt->alive = 0;
		return;
	}
	/* this vertex's sample numbers, drawn whatever is used */
	uint32_t nl = s->nlights;
	uint32_t nee_dims = light_select_visits_all(c[i].light_select) ? 1 + 2 * (nl < NEE_PAIRS ? nl : NEE_PAIRS) : 3;
	float u[1 + 2 * NEE_PAIRS + 4];
	uint32_t nd = find != FIND_BSDF ? nee_dims : 0;
	itg_next_n(&c[i], nd + 4, u);
	/* the lobes once for the NEE terms and the BSDF sample */
	struct mat_frame fr = { sf.ns, sf.ng };
	struct mat_bsdf b;
	mat_bsdf_init(&b, m, MAT_LOBE_ALL, &fr);
	if (find != FIND_BSDF && (b.have & (MAT_LOBE_DIFFUSE | MAT_LOBE_GLOSSY))) {
		pt->did_nee = 1;
		pt->beta_nee = pt->beta;
		pt->nee = v3_splat(0.0f);
		nee(c, p, i, q, &sf, &b, wo, pt->ray.time, u, find);
	}
	pt->alive = 0;
	struct bsdf_sample bs;
	if (!mat_bsdf_sn_sample(&b, wo, sf.front, MAT_RADIANCE, u[nd], u[nd + 1], u[nd + 2], &bs))
		return;
	/* a sample through the geometric surface from the wrong side leaks light */
	float gn = v3_dot(bs.wi, sf.ng);
	if ((bs.lobe == MAT_LOBE_REFRACT) ? gn >= 0.0f : gn <= 0.0f)
		return;
	pt->beta = v3_mul(pt->beta, bs.weight);
	pt->specular = bs.delta;
	pt->pdf_prev = bs.pdf;
	pt->x_prev = sf.p;
	float qs = path_survive(pt->beta, depth + 1);
	if (qs < 1.0f) {
		if (u[nd + 3] >= qs)
			return;
		pt->beta = v3_scale(pt->beta, 1.0f / qs);
	}
	if (v3_is_zero(pt->beta))
		return;
	pt->ray = ray_spawn(&sf, bs.wi, pt->ray.time);
	pt->alive = 1;
}

/* The batch's paths in lock step (a wavefront: Laine, Karras, Aila 2013,
 * "Megakernels Considered Harmful", HPG): each bounce traces the rays of
 * the live paths as one stream, then their shadow rays as another, so that
 * the accelerator's stream kernels (accel.h) take them together. Every
 * path does what a path traced alone does, in the same order (emission,
 * then the NEE sum, then the BSDF sample), so the result is the same to the
 * bit. h0: the camera rays' hits, or NULL to trace them here. The
 * wavefront is the thread's workspace (c[0].iws, itg_ws_bytes): 219 KiB
 * with ITG_BATCH 1024, off the stack. */
struct wavefront {
	struct path p[ITG_BATCH];
	struct ray rb[ITG_BATCH];
	struct hit hb[ITG_BATCH];
	int live[ITG_BATCH];
	struct shadow_queue q;
};

size_t itg_path_ws_bytes(void) { return sizeof(struct wavefront); }

static void trace(struct itg_ctx *c, const struct ray *r0, const struct hit *h0, int n, v3 *out, int find)
{
	struct wavefront *wf = c[0].iws;
	struct path *p = wf->p;
	struct ray *rb = wf->rb;
	struct hit *hb = wf->hb;
	int *live = wf->live;
	struct shadow_queue *qp = &wf->q;
	for (int i = 0; i < n; i++) {
		p[i] = (struct path){ .ray = r0[i], .L = v3_splat(0.0f), .beta = v3_splat(1.0f), .x_prev = r0[i].o,
				      .specular = 1, .alive = 1 };
	}
	/* the live paths in ascending order: all of them, then at each bounce
	 * the survivors of the last list (no scan over the dead ones) */
	int k = 0;
	for (int i = 0; i < n; i++)
		live[k++] = i;
	for (int depth = 0;; depth++) {
		if (depth > 0) {
			int kk = 0;
			for (int j = 0; j < k; j++)
				if (p[live[j]].alive)
					live[kk++] = live[j];
			k = kk;
		}
		if (!k)
			break;
		if (depth == 0 && h0) {
			for (int j = 0; j < k; j++)
				hb[j] = h0[live[j]];
		} else {
			for (int j = 0; j < k; j++)
				rb[j] = p[live[j]].ray;
			accel_intersect_stream(c[0].accel, c[0].aws, rb, hb, k);
		}
		qp->n = 0;
		for (int j = 0; j < k; j++) {
			c[live[j]].rays++;
			vertex(c, p, live[j], &hb[j], qp, depth, find);
		}
		shadow_flush(c, p, qp);
		for (int j = 0; j < k; j++) {
			struct path *pt = &p[live[j]];
			if (pt->did_nee)
				pt->L = v3_add(pt->L, v3_mul(pt->beta_nee, pt->nee));
		}
	}
	for (int i = 0; i < n; i++)
		out[i] = p[i].L;
}

void itg_path_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L)
{
	trace(c, r, h, n, L, FIND_MIS);
}

void itg_path_bsdf_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L)
{
	trace(c, r, h, n, L, FIND_BSDF);
}

void itg_path_nee_batch(struct itg_ctx *c, const struct ray *r, const struct hit *h, int n, v3 *L)
{
	trace(c, r, h, n, L, FIND_NEE);
}

static v3 trace_one(struct itg_ctx *c, const struct ray *r, int find)
{
	v3 L;
	trace(c, r, NULL, 1, &L, find);
	return L;
}

v3 itg_path(struct itg_ctx *c, const struct ray *r) { return trace_one(c, r, FIND_MIS); }
v3 itg_path_bsdf(struct itg_ctx *c, const struct ray *r) { return trace_one(c, r, FIND_BSDF); }
v3 itg_path_nee(struct itg_ctx *c, const struct ray *r) { return trace_one(c, r, FIND_NEE); }
