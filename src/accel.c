/* accel.c - the face of accel.h: every ray query, and the scheduler that
 * picks the kernel serving it. The build is accel_build.c's; the kernels
 * are named by the ray form they serve and are called from here only
 * downward (accel_kern.h):
 *
 *   query                          layout ACCEL_REF   4-wide tree
 *   accel_intersect / _occluded    accel_ref.c        accel_single.c
 *   accel_intersect_packet         accel_ref.c        accel_packet.c (WATERTIGHT, n < 2: single)
 *   accel_occluded_packet          accel_ref.c        accel_anyhit.c (WATERTIGHT, n < 2: single)
 *   accel_*_stream(_mode)          accel_ref.c        ACCEL_MODE_SINGLE: accel_single.c, one by one;
 *                                                     AUTO, PACKET, BLOCK: accel_stream.c, which
 *                                                     groups the batch for accel_packet.c,
 *                                                     accel_anyhit.c, accel_block.c and
 *                                                     accel_single.c by the mode (accel.h)
 *   accel_tri_watertight           accel_tri.h's scalar test */
#include "accel_kern.h"
#include "accel_leaf.h"

int accel_intersect(const struct accel *acc, const struct ray *r, struct hit *h)
{
	if (!acc->qnodes) {
		STAT(rays, 1);
		return accel_ref_intersect(acc, r, h);
	}
	return accel_single_intersect(acc, r, h);
}

int accel_occluded(const struct accel *acc, const struct ray *r)
{
	if (!acc->qnodes) {
		STAT(rays, 1);
		return accel_ref_occluded(acc, r);
	}
	return accel_single_occluded(acc, r);
}

void accel_intersect_packet(const struct accel *acc, struct accel_ws *ws, const struct ray *r, int n, struct hit *h)
{
	(void)ws;   /* closest-hit packets keep no state */
	if (!acc->qnodes) {
		for (int i = 0; i < n; i++)
			accel_intersect(acc, &r[i], &h[i]);
		return;
	}
	accel_packet_intersect(acc, r, n, h);
}

void accel_occluded_packet(const struct accel *acc, struct accel_ws *ws, const struct ray *r, int n, uint8_t *occ)
{
	if (!acc->qnodes) {
		for (int i = 0; i < n; i++)
			occ[i] = (uint8_t)accel_occluded(acc, &r[i]);
		return;
	}
	accel_anyhit_occluded(acc, ws, r, n, occ);
}

void accel_intersect_stream_mode(const struct accel *acc, struct accel_ws *ws, const struct ray *rays,
				 struct hit *hits, int n, enum accel_mode mode)
{
	if (mode == ACCEL_MODE_SINGLE || !acc->qnodes) {
		for (int i = 0; i < n; i++)
			accel_intersect(acc, &rays[i], &hits[i]);
		return;
	}
	accel_stream_trace(acc, ws, rays, hits, NULL, n, mode);
}

void accel_occluded_stream_mode(const struct accel *acc, struct accel_ws *ws, const struct ray *rays,
				uint8_t *occ, int n, enum accel_mode mode)
{
	if (mode == ACCEL_MODE_SINGLE || !acc->qnodes) {
		for (int i = 0; i < n; i++)
			occ[i] = (uint8_t)accel_occluded(acc, &rays[i]);
		return;
	}
	accel_stream_trace(acc, ws, rays, NULL, occ, n, mode);
}

void accel_intersect_stream(const struct accel *acc, struct accel_ws *ws, const struct ray *rays, struct hit *hits,
			    int n)
{
	accel_intersect_stream_mode(acc, ws, rays, hits, n, ACCEL_MODE_AUTO);
}

void accel_occluded_stream(const struct accel *acc, struct accel_ws *ws, const struct ray *rays, uint8_t *occ, int n)
{
	accel_occluded_stream_mode(acc, ws, rays, occ, n, ACCEL_MODE_AUTO);
}

/* ---- the workspace (accel_kern.h has its layout) ---- */

static size_t up64(size_t n) { return (n + 63) & ~(size_t)63; }

size_t accel_ws_bytes(void)
{
	return up64(sizeof(struct accel_ws)) + up64(accel_sort_bytes()) + up64(accel_block_bytes());
}

struct accel_ws *accel_ws_init(void *mem)
{
	uint8_t *p = mem;
	memset(p, 0, accel_ws_bytes());   /* as the thread-local state it replaces started */
	struct accel_ws *ws = mem;
	ws->last_occluder = 0;
	ws->sort = (struct accel_sort *)(void *)(p + up64(sizeof *ws));
	ws->block = (struct accel_block *)(void *)(p + up64(sizeof *ws) + up64(accel_sort_bytes()));
	return ws;
}

int accel_tri_watertight(const struct ray *r, v3 p0, v3 p1, v3 p2, float *t, float *u, float *v)
{
	return tri_wt_1(r, p0, p1, p2, t, u, v);
}

/* The calling thread's counters (the debug build's, accel_single.c). */
int accel_stats_take(struct accel_stats *out)
{
#if GLINT_TRAV_STATS
	*out = accel_tstats;
	memset(&accel_tstats, 0, sizeof accel_tstats);
	return 1;
#else
	memset(out, 0, sizeof *out);
	return 0;
#endif
}
