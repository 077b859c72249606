/* embree_peer.c - the benchmark peer: BENCH.md's ray sets traced by Embree 3.
 *
 * Not part of glint: tests/bench.sh builds it only when Embree is installed
 * (libembree-dev), against libglint.a for the OBJ loader, the ray sets
 * (src/bench_rays.c, the very code `glint bench` uses) and the thread pool:
 *
 *   cc -O2 -I src tests/embree_peer.c BUILD/libglint.a -lembree3 -lm -lpthread
 *
 *   embree_peer MESH.obj [--camera EX EY EZ LX LY LZ VFOV --light X Y Z]
 *               [--view NAME] [--size N] [--threads N] [--reps N] [--quality high|medium]
 *
 * It prints glint bench's line shapes (BVH / CHECK / RESULT) with tracer=embree:
 * layouts high, medium and compact (RTC_SCENE_FLAG_COMPACT, medium quality)
 * built on one thread (device config threads=1; bytes = what the device
 * holds after the commit, from the memory monitor, excluding our vertex and
 * index buffers), then each set traced with the high-quality BVH (--quality
 * medium: the medium one, for a like-for-like run beside glint's medium) in mode
 * single (rtcIntersect1 / rtcOccluded1), packet (rtcIntersect8 /
 * rtcOccluded8: 4x2 pixel tiles for primary rays, 8 consecutive rays
 * otherwise), coherent (the same packets in a context flagged
 * RTC_INTERSECT_CONTEXT_FLAG_COHERENT, which Embree's hybrid traversal takes
 * as leave to keep the 8 rays together with a frustum per packet in place of
 * its switch to single rays) and coherent16 (rtcIntersect16 / rtcOccluded16
 * in a coherent context: 4x4 pixel tiles for primary rays, 16 consecutive
 * rays otherwise; on AVX-512 a field of the 16 rays is one register), on 1
 * and N threads, median of --reps runs. Secondary rays come from Embree's
 * own single-ray primary hits. Every run but the first single one is
 * compared with it: a CHECK line with mode= and differ= (rays whose
 * primitive or occlusion differs; t_differ: whose t differs by more than a
 * rounding) per mode, as glint bench prints. */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <embree3/rtcore.h>
#include "../src/load.h"
#include "../src/bench_rays.h"
#include "../platform/plat.h"

/* Embree 3 declares plain structs in C */
typedef struct RTCRay RTCRay;
typedef struct RTCRayHit RTCRayHit;
typedef struct RTCRayHit8 RTCRayHit8;
typedef struct RTCRayHit16 RTCRayHit16;
typedef struct RTCIntersectContext RTCIntersectContext;

#define CHUNK 1024
enum { SET_PRIMARY, SET_BOUNCE, SET_SHADOW };
static const char *const set_names[] = { "primary", "bounce", "shadow" };
enum { MODE_SINGLE, MODE_PACKET, MODE_COHERENT, MODE_COHERENT16, MODES };
static const char *const mode_names[MODES] = { "single", "packet", "coherent", "coherent16" };

/* Embree's RTCRayHitN layout, the same at 8 and 16 lanes: field f of lane k
 * at f * width + k (what the C++-only RTCRayN_* / RTCHitN_* accessors do),
 * so one fill serves both packet widths */
enum { F_ORG_X, F_ORG_Y, F_ORG_Z, F_TNEAR, F_DIR_X, F_DIR_Y, F_DIR_Z, F_TIME, F_TFAR, F_MASK, F_ID, F_FLAGS,
       F_NG_X, F_NG_Y, F_NG_Z, F_U, F_V, F_PRIM, F_GEOM, F_INST };
_Static_assert(offsetof(RTCRayHit8, hit.instID) == 4 * 8 * F_INST, "RTCRayHit8 layout");
_Static_assert(offsetof(RTCRayHit16, hit.instID) == 4 * 16 * F_INST, "RTCRayHit16 layout");
union packet { RTCRayHit8 p8; RTCRayHit16 p16; };

static ssize_t mem_now;
static bool monitor(void *ptr, ssize_t bytes, bool post)
{
	(void)ptr; (void)post;
	__atomic_add_fetch(&mem_now, bytes, __ATOMIC_RELAXED);
	return true;
}

struct peer {
	RTCScene scene;
	const float *rays;       /* 8 floats per ray */
	float *t;                /* closest: t, INFINITY on a miss */
	uint32_t *prim;          /* closest: primitive id or ~0 */
	uint8_t *occ;            /* occlusion */
	uint32_t n;
	int occluded, mode, tiles, w, h, nthreads;
};

static void set_ray(RTCRay *r, const float *rec)
{
	r->org_x = rec[0], r->org_y = rec[1], r->org_z = rec[2];
	r->dir_x = rec[3], r->dir_y = rec[4], r->dir_z = rec[5];
	r->tnear = rec[6], r->tfar = rec[7];
	r->time = 0.0f, r->mask = 0xFFFFFFFFu, r->id = 0, r->flags = 0;
}

static void one(const struct peer *p, uint32_t i, RTCIntersectContext *ctx)
{
	const float *rec = p->rays + 8 * (size_t)i;
	if (p->occluded) {
		RTCRay r;
		set_ray(&r, rec);
		rtcOccluded1(p->scene, ctx, &r);
		p->occ[i] = r.tfar < 0.0f;
	} else {
		RTCRayHit rh;
		set_ray(&rh.ray, rec);
		rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
		rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
		rtcIntersect1(p->scene, ctx, &rh);
		int hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
		p->t[i] = hit ? rh.ray.tfar : INFINITY;
		p->prim[i] = hit ? rh.hit.primID : 0xFFFFFFFFu;
	}
}

/* Traces count (<= width) rays idx[] as one packet of width 8 or 16; the
 * unused lanes repeat the first ray and are masked off. */
static void packet(const struct peer *p, const uint32_t *idx, int count, int width, RTCIntersectContext *ctx)
{
	_Alignas(64) int valid[16];
	_Alignas(64) union packet rh;   /* rtcIntersect16 wants 64-byte alignment, 8 wants 32 */
	float *f = (float *)&rh;
	unsigned *u = (unsigned *)&rh;
	size_t w = (size_t)width;
	for (int k = 0; k < width; k++) {
		valid[k] = k < count ? -1 : 0;
		const float *rec = p->rays + 8 * (size_t)idx[k < count ? k : 0];
		f[F_ORG_X * w + k] = rec[0], f[F_ORG_Y * w + k] = rec[1], f[F_ORG_Z * w + k] = rec[2];
		f[F_DIR_X * w + k] = rec[3], f[F_DIR_Y * w + k] = rec[4], f[F_DIR_Z * w + k] = rec[5];
		f[F_TNEAR * w + k] = rec[6], f[F_TFAR * w + k] = rec[7];
		f[F_TIME * w + k] = 0.0f, u[F_MASK * w + k] = 0xFFFFFFFFu, u[F_ID * w + k] = 0, u[F_FLAGS * w + k] = 0;
		u[F_GEOM * w + k] = RTC_INVALID_GEOMETRY_ID;
		u[F_INST * w + k] = RTC_INVALID_GEOMETRY_ID;
	}
	if (p->occluded) {
		if (width == 16)
			rtcOccluded16(valid, p->scene, ctx, &rh.p16.ray);
		else
			rtcOccluded8(valid, p->scene, ctx, &rh.p8.ray);
		for (int k = 0; k < count; k++)
			p->occ[idx[k]] = f[F_TFAR * w + k] < 0.0f;
	} else {
		if (width == 16)
			rtcIntersect16(valid, p->scene, ctx, &rh.p16);
		else
			rtcIntersect8(valid, p->scene, ctx, &rh.p8);
		for (int k = 0; k < count; k++) {
			int hit = u[F_GEOM * w + k] != RTC_INVALID_GEOMETRY_ID;
			p->t[idx[k]] = hit ? f[F_TFAR * w + k] : INFINITY;
			p->prim[idx[k]] = hit ? u[F_PRIM * w + k] : 0xFFFFFFFFu;
		}
	}
}

static void worker(void *vp, int index)
{
	const struct peer *p = vp;
	RTCIntersectContext ctx;
	rtcInitIntersectContext(&ctx);
	if (p->mode == MODE_COHERENT || p->mode == MODE_COHERENT16)
		ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
	int width = p->mode == MODE_COHERENT16 ? 16 : 8;
	if (p->tiles) {   /* 4x2 tiles over row pairs, 4x4 over row quadruples */
		int th = width / 4;
		for (int y0 = th * index; y0 < p->h; y0 += th * p->nthreads)
			for (int x0 = 0; x0 < p->w; x0 += 4) {
				uint32_t idx[16];
				int c = 0;
				for (int dy = 0; dy < th; dy++)
					for (int dx = 0; dx < 4; dx++)
						if (y0 + dy < p->h && x0 + dx < p->w)
							idx[c++] = (uint32_t)((y0 + dy) * p->w + x0 + dx);
				packet(p, idx, c, width, &ctx);
			}
		return;
	}
	uint32_t nc = (p->n + CHUNK - 1) / CHUNK;
	for (uint32_t c = (uint32_t)index; c < nc; c += (uint32_t)p->nthreads) {
		uint32_t lo = c * CHUNK, hi = lo + CHUNK < p->n ? lo + CHUNK : p->n;
		if (p->mode == MODE_SINGLE) {
			for (uint32_t i = lo; i < hi; i++)
				one(p, i, &ctx);
		} else {
			for (uint32_t i = lo; i < hi; i += (uint32_t)width) {
				uint32_t idx[16];
				int cnt = 0;
				for (uint32_t k = i; k < hi && k < i + (uint32_t)width; k++)
					idx[cnt++] = k;
				packet(p, idx, cnt, width, &ctx);
			}
		}
	}
}

/* hits (or occluded rays) and the sum of their t, as the CHECK lines give them */
static uint32_t tally(const struct peer *p, double *sum)
{
	uint32_t hits = 0;
	*sum = 0.0;
	for (uint32_t i = 0; i < p->n; i++) {
		if (p->occluded)
			hits += p->occ[i];
		else if (p->prim[i] != 0xFFFFFFFFu)
			hits++, *sum += p->t[i];
	}
	return hits;
}

/* Rays whose primitive (or occlusion) differs from the reference; *dt: whose
 * t differs by more than a few ulps, a miss against a hit included, so a
 * different triangle at the same t (a tie on a shared edge) counts in the
 * first only. */
static uint32_t differ(const struct peer *p, const float *rt, const uint32_t *rp, const uint8_t *ro, uint32_t *dt)
{
	uint32_t d = 0;
	*dt = 0;
	for (uint32_t i = 0; i < p->n; i++) {
		if (p->occluded) {
			d += p->occ[i] != ro[i];
		} else {
			d += p->prim[i] != rp[i];
			*dt += p->t[i] != rt[i] && !(fabsf(p->t[i] - rt[i]) <= 1e-6f * fabsf(rt[i]));
		}
	}
	return d;
}

static double timed(struct peer *p)
{
	double t0 = plat_now();
	if (p->nthreads == 1) {
		worker(p, 0);
	} else {
		int got = plat_threads_run(p->nthreads, worker, p);
		for (int i = got; i < p->nthreads; i++)
			worker(p, i);
	}
	return plat_now() - t0;
}

static int cmpd(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static RTCScene build(RTCDevice dev, const float *verts, uint32_t npos, const uint32_t *tri, uint32_t ntris,
		      enum RTCBuildQuality q, int compact, double *ms, size_t *bytes)
{
	RTCScene sc = rtcNewScene(dev);
	rtcSetSceneFlags(sc, compact ? RTC_SCENE_FLAG_COMPACT : RTC_SCENE_FLAG_NONE);
	rtcSetSceneBuildQuality(sc, q);
	RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
	rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, verts, 0, 12, npos);
	rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, tri, 0, 12, ntris);
	rtcSetGeometryBuildQuality(g, q);
	rtcCommitGeometry(g);
	rtcAttachGeometry(sc, g);
	rtcReleaseGeometry(g);
	ssize_t m0 = mem_now;
	double t0 = plat_now();
	rtcCommitScene(sc);
	*ms = (plat_now() - t0) * 1e3;
	*bytes = (size_t)(mem_now - m0);
	return sc;
}

static int num(const char *s, double *out)
{
	char *end;
	*out = strtod(s, &end);
	return end == s || *end;
}

int main(int argc, char **argv)
{
	const char *mesh = NULL, *view = NULL;
	double cam[7], light[3];
	int has_cam = 0, has_light = 0, size = 1024, threads = plat_ncpu(), reps = 3, traced = 0;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		if (!strcmp(a, "--camera") && i + 7 < argc) {
			for (int k = 0; k < 7; k++)
				if (num(argv[++i], &cam[k])) goto usage;
			has_cam = 1;
		} else if (!strcmp(a, "--light") && i + 3 < argc) {
			for (int k = 0; k < 3; k++)
				if (num(argv[++i], &light[k])) goto usage;
			has_light = 1;
		} else if (!strcmp(a, "--view") && i + 1 < argc) {
			view = argv[++i];
		} else if (!strcmp(a, "--size") && i + 1 < argc) {
			size = atoi(argv[++i]);
		} else if (!strcmp(a, "--threads") && i + 1 < argc) {
			threads = atoi(argv[++i]);
		} else if (!strcmp(a, "--reps") && i + 1 < argc) {
			reps = atoi(argv[++i]);
		} else if (!strcmp(a, "--quality") && i + 1 < argc) {
			i++;
			traced = !strcmp(argv[i], "high") ? 0 : !strcmp(argv[i], "medium") ? 1 : -1;
		} else if (a[0] != '-' && !mesh) {
			mesh = a;
		} else {
			goto usage;
		}
	}
	if (!mesh || size < 1 || threads < 1 || reps < 1 || reps > 15 || traced < 0)
		goto usage;
	if (!view)
		view = has_cam ? "custom" : "default";

	struct rt_err e;
	struct scene_counts c;
	struct scene s;
	if (load_count(mesh, NULL, &c, &e))
		return fprintf(stderr, "%s\n", e.msg), 2;
	size_t need = load_bytes(&c) + 4096;
	void *block = malloc(need);
	struct arena ar;
	arena_init(&ar, block, need);
	if (load_store(mesh, NULL, &c, &ar, &s, &e))
		return fprintf(stderr, "%s\n", e.msg), 2;
	const char *base = strrchr(mesh, '/') ? strrchr(mesh, '/') + 1 : mesh;
	/* Embree reads vertex buffers 16 bytes at a time: one float of padding */
	float *verts = calloc(3 * (size_t)s.npos + 1, sizeof(float));
	memcpy(verts, s.pos, 12 * (size_t)s.npos);

	RTCDevice dev = rtcNewDevice("threads=1");
	if (!dev)
		return fprintf(stderr, "embree_peer: rtcNewDevice failed\n"), 1;
	rtcSetDeviceMemoryMonitorFunction(dev, monitor, NULL);
	static const struct { const char *name; enum RTCBuildQuality q; int compact; } lay[3] = {
		{ "high", RTC_BUILD_QUALITY_HIGH, 0 },
		{ "medium", RTC_BUILD_QUALITY_MEDIUM, 0 },
		{ "compact", RTC_BUILD_QUALITY_MEDIUM, 1 },
	};
	RTCScene scene = NULL;
	for (int l = 0; l < 3; l++) {
		double ms[15];
		size_t bytes = 0;
		for (int r = 0; r < reps; r++) {
			RTCScene sc = build(dev, verts, s.npos, s.tri, s.ntris, lay[l].q, lay[l].compact, &ms[r], &bytes);
			if (l == traced && r == reps - 1)
				scene = sc;
			else
				rtcReleaseScene(sc);
		}
		qsort(ms, (size_t)reps, sizeof ms[0], cmpd);
		printf("BVH mesh=%s tracer=embree layout=%s build_threads=1 build_ms=%.1f nodes=na bytes=%zu "
		       "bytes_per_tri=%.1f\n", base, lay[l].name, ms[reps / 2], bytes, (double)bytes / s.ntris);
	}

	struct bench_rays br;
	if (bench_rays_init(&br, &s.pos[0].x, s.npos, 3, size, size, has_cam ? cam : NULL, has_light ? light : NULL))
		return fprintf(stderr, "embree_peer: degenerate view\n"), 2;
	size_t n = (size_t)size * (size_t)size;
	float *rays = malloc(32 * n), *t = malloc(4 * n), *pt = malloc(4 * n);
	uint32_t *prim = malloc(4 * n), *pp = malloc(4 * n);
	uint8_t *occ = malloc(n);
	/* the set's first single-ray run, which every other run is compared with */
	float *rt = malloc(4 * n);
	uint32_t *rp = malloc(4 * n);
	uint8_t *ro = malloc(n);
	if (!rays || !t || !pt || !prim || !pp || !occ || !rt || !rp || !ro)
		return fprintf(stderr, "embree_peer: out of memory\n"), 2;
	/* written before timing, as glint bench does: no run times fresh pages */
	memset(t, 0, 4 * n); memset(pt, 0, 4 * n); memset(prim, 0, 4 * n); memset(pp, 0, 4 * n); memset(occ, 0, n);
	for (uint32_t i = 0; i < n; i++)
		bench_rays_primary(&br, i, rays + 8 * (size_t)i);
	uint32_t count = (uint32_t)n;
	for (int set = 0; set < 3; set++) {
		if (set > 0) {   /* secondary rays from the single-ray primary hits */
			count = 0;
			for (uint32_t i = 0; i < n; i++) {
				if (pp[i] == 0xFFFFFFFFu)
					continue;
				float v[3][3], rec[8];
				for (int k = 0; k < 3; k++) {
					v3 q = s.pos[s.tri[3 * (size_t)pp[i] + (size_t)k]];
					v[k][0] = q.x, v[k][1] = q.y, v[k][2] = q.z;
				}
				bench_rays_primary(&br, i, rec);
				if (set == SET_BOUNCE)
					bench_rays_bounce(&br, i, rec, pt[i], v[0], v[1], v[2], rays + 8 * (size_t)count);
				else
					bench_rays_shadow(&br, rec, pt[i], v[0], v[1], v[2], rays + 8 * (size_t)count);
				count++;
			}
		}
		for (int mode = 0; mode < MODES; mode++) {
			uint32_t dmax = 0, dtmax = 0;
			int compared = 0;
			struct peer p = { scene, rays, t, prim, occ, count, set == SET_SHADOW, mode,
					  set == SET_PRIMARY && mode != MODE_SINGLE, size, size, 1 };
			for (int ti = 0; ti < (threads > 1 ? 2 : 1); ti++) {
				p.nthreads = ti ? threads : 1;
				double tm[15];
				for (int r = 0; r < reps; r++) {
					if (r == 0 && (mode != MODE_SINGLE || ti > 0)) {
						/* a ray no packet traced would keep the last run's answer: poison */
						memset(t, 0xAA, 4 * (size_t)count);
						memset(prim, 0xAA, 4 * (size_t)count);
						memset(occ, 0xAA, count);
					}
					tm[r] = timed(&p);
					if (mode == MODE_SINGLE && ti == 0 && r == 0) {
						double sum;
						uint32_t hits = tally(&p, &sum);
						if (set == SET_SHADOW)
							printf("CHECK mesh=%s tracer=embree view=%s set=%s rays=%u occluded=%u\n",
							       base, view, set_names[set], count, hits);
						else
							printf("CHECK mesh=%s tracer=embree view=%s set=%s rays=%u hits=%u sum_t=%.4f\n",
							       base, view, set_names[set], count, hits, sum);
						memcpy(rt, t, 4 * (size_t)count);
						memcpy(rp, prim, 4 * (size_t)count);
						memcpy(ro, occ, count);
						if (set == SET_PRIMARY) {
							memcpy(pt, t, 4 * n);
							memcpy(pp, prim, 4 * n);
						}
						continue;
					}
					/* outside the timing, as glint bench does: every other run against it */
					uint32_t dt, d = differ(&p, rt, rp, ro, &dt);
					dmax = d > dmax ? d : dmax;
					dtmax = dt > dtmax ? dt : dtmax;
					compared = 1;
				}
				qsort(tm, (size_t)reps, sizeof tm[0], cmpd);
				double med = tm[reps / 2];
				printf("RESULT mesh=%s tracer=embree view=%s test=%s_%s threads=%d rays=%u mrays=%.2f\n", base,
				       view, set_names[set], mode_names[mode], p.nthreads, count,
				       med > 0 ? count / med * 1e-6 : 0.0);
				fflush(stdout);
			}
			if (!compared)
				continue;
			/* glint bench's per-mode line shape (single: its other runs, threads=all) */
			double sum;
			uint32_t hits = tally(&p, &sum);
			char head[256];
			snprintf(head, sizeof head, "CHECK mesh=%s tracer=embree view=%s set=%s mode=%s%s rays=%u", base,
				 view, set_names[set], mode_names[mode], mode == MODE_SINGLE ? " threads=all" : "", count);
			if (set == SET_SHADOW)
				printf("%s occluded=%u differ=%u\n", head, hits, dmax);
			else
				printf("%s hits=%u sum_t=%.4f differ=%u t_differ=%u\n", head, hits, sum, dmax, dtmax);
		}
	}
	rtcReleaseScene(scene);
	rtcReleaseDevice(dev);
	return 0;
usage:
	fprintf(stderr, "usage: embree_peer MESH.obj [--camera EX EY EZ LX LY LZ VFOV --light X Y Z] "
			"[--view NAME] [--size N] [--threads N] [--reps N] [--quality high|medium]\n");
	return 2;
}
