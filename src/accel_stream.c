/* accel_stream.c - ray streams: the entry points that take a batch of rays
 * and may reorder it.
 *
 * A batch is cut into chunks, bucketed by direction octant and traced as
 * packets of 3 to 8 coherent rays (16 for any hit where vf16 is one
 * register: ACCEL_ANY_PACKET; coherent(): from one point, or from
 * several points in nearly one direction; accel_packet.c and accel_anyhit.c trace them); the
 * other rays (all of them on an ISA where packets do not pay, simd.h: armv7
 * NEON) are gathered for the block traversal (accel_block.c),
 * ACCEL_STREAM_BLOCK at a time, in octant order. */
#include "accel_kern.h"

#define CHUNK 64

/* Rays are worth a packet when they leave one point (a pinhole camera's
 * rays) with directions within ~25 degrees of the first one's, or leave
 * several points (neighbouring pixels' shadow rays to one light) within ~4
 * degrees: they then mostly visit the same nodes. Measured with spatial
 * splits (stream mode, one thread, alternating runs): shadow rays 1.29x on
 * sponza-interior, 1.66x on sponza, 1.13x on the teapot, 0.92x on the bunny,
 * whose dense triangles part the rays at once; diffuse bounces, which seldom
 * agree within 4 degrees, stayed at the block traversal (0.94-1.0x).
 * Without spatial splits the block traversal had won even for the shadow
 * rays. Criteria on squared cosines (no square roots). */
#define PACKET_CONE_ONE_POINT 0.81f    /* cos^2 of ~25 degrees */
#define PACKET_CONE_MANY_POINTS 0.995f /* cos^2 of ~4 degrees */
static int coherent(const struct ray *cr, const uint8_t *idx, int n)
{
	const struct ray *r0 = &cr[idx[0]];
	v3 d0 = r0->d;
	float l0 = v3_dot(d0, d0), cone = PACKET_CONE_ONE_POINT;
	for (int i = 1; i < n; i++) {
		const struct ray *r = &cr[idx[i]];
		if (r->o.x != r0->o.x || r->o.y != r0->o.y || r->o.z != r0->o.z)
			cone = PACKET_CONE_MANY_POINTS;
	}
	for (int i = 1; i < n; i++) {
		v3 d = cr[idx[i]].d;
		float c = v3_dot(d0, d);
		if (!(c > 0.0f) || c * c < cone * l0 * v3_dot(d, d))
			return 0;
	}
	return 1;
}

/* The smallest group traced as a packet; fewer rays go singly. */
#define PACKET_MIN 3

static inline int octant(const struct ray *r)
{
	return (signbit(r->d.x) != 0) | (signbit(r->d.y) != 0) << 1 | (signbit(r->d.z) != 0) << 2;
}

/* Sorts a chunk's indices by octant (counting sort: stable, so the input's
 * own coherence, e.g. pixel order, is kept inside each octant). */
static void chunk_sort(const struct ray *rays, int n, uint8_t *idx, int *bucket_end)
{
	int cnt[8] = { 0 }, pos[8];
	uint8_t oc[CHUNK];
	for (int i = 0; i < n; i++)
		cnt[oc[i] = (uint8_t)octant(&rays[i])]++;
	for (int o = 0, acc = 0; o < 8; o++) {
		pos[o] = acc;
		acc += cnt[o];
		bucket_end[o] = acc;
	}
	for (int i = 0; i < n; i++)
		idx[pos[oc[i]]++] = (uint8_t)i;
}

/* The next group of a chunk sorted by octant: up to `width` rays of one
 * octant from position i, gathered into p; where the whole run is not
 * coherent and width is over ACCEL_PACKET, the first ACCEL_PACKET may be.
 * Returns how many to trace as a packet (0: trace rays[idx[i]] singly). */
static int stream_group(const struct ray *cr, const uint8_t *idx, int i, int end, enum accel_mode mode,
			int width, struct ray *p)
{
	int k = end - i < width ? end - i : width;
	if (k < PACKET_MIN || (mode == ACCEL_MODE_AUTO && !GLINT_SIMD_PACKETS_PAY))
		return 0;
	if (mode != ACCEL_MODE_PACKET && !coherent(cr, idx + i, k)) {
		if (k <= ACCEL_PACKET || !coherent(cr, idx + i, ACCEL_PACKET))
			return 0;
		k = ACCEL_PACKET;
	}
	for (int j = 0; j < k; j++)
		p[j] = cr[idx[i + j]];
	return k;
}

/* Rays of a batch waiting for the block traversal (accel_block.c). */
struct pending { uint32_t map[ACCEL_STREAM_BLOCK]; int n, oct; struct accel_block *blk; };

static inline void pending_flush(struct pending *q, const struct accel *acc, const struct ray *rays,
				 struct hit *hits, uint8_t *occ)
{
	if (q->n && hits)
		accel_block_closest(acc, q->blk, rays, q->map, hits, q->n);
	else if (q->n)
		accel_block_any(acc, q->blk, rays, q->map, occ, q->n);
	q->n = 0;
}

/* Ray i, of octant oct, for the block traversal: a block holds one octant
 * (accel_block.c then picks each node's near and far planes once for it). */
static inline void pending_add(struct pending *q, uint32_t i, int oct, const struct accel *acc, const struct ray *rays,
			       struct hit *hits, uint8_t *occ)
{
	if (q->n && oct != q->oct)
		pending_flush(q, acc, rays, hits, occ);
	q->oct = oct;
	q->map[q->n++] = i;
	if (q->n == ACCEL_STREAM_BLOCK)
		pending_flush(q, acc, rays, hits, occ);
}

/* Rays for the block traversal, gathered from up to ACCEL_STREAM_SORT rays
 * of a batch and handed over in octant order (stable), a block to each
 * octant (pending_add), so that a block's rays share the order in which
 * they want a node's children and their near planes: the block goes down
 * in one order for all of them.
 * Measured on sponza-interior (block mode, one thread, against blocks in
 * input order): diffuse bounces 1.48x, shadow rays 1.10x. */
struct accel_sort {
	uint32_t id[ACCEL_STREAM_SORT];   /* the rays, in input order */
	uint8_t oct[ACCEL_STREAM_SORT];   /* and their octants */
	uint16_t ord[ACCEL_STREAM_SORT];  /* sort_flush: indices of id by octant, stable */
	int n;
	struct pending q;                 /* the block being gathered (off the stack) */
};
_Static_assert(ACCEL_STREAM_SORT <= 65536, "accel_sort.ord holds 16-bit indices");

size_t accel_sort_bytes(void) { return sizeof(struct accel_sort); }

static void sort_flush(struct accel_sort *b, const struct accel *acc, const struct ray *rays,
		       struct hit *hits, uint8_t *occ)
{
	/* a counting sort (eight passes over the rays, one per octant, took
	 * 59 instructions per ray on sponza-interior's bounces) */
	int at[9] = { 0 };
	for (int i = 0; i < b->n; i++)
		at[b->oct[i] + 1]++;
	for (int o = 0; o < 8; o++)
		at[o + 1] += at[o];
	int pos[8];
	memcpy(pos, at, sizeof pos);
	for (int i = 0; i < b->n; i++)
		b->ord[pos[b->oct[i]]++] = (uint16_t)i;
	for (int o = 0; o < 8; o++)
		for (int i = at[o]; i < at[o + 1]; i++)
			pending_add(&b->q, b->id[b->ord[i]], o, acc, rays, hits, occ);
	b->n = 0;
}

static inline void sort_add(struct accel_sort *b, uint32_t i, const struct accel *acc,
			    const struct ray *rays, struct hit *hits, uint8_t *occ)
{
	b->id[b->n] = i;
	b->oct[b->n++] = (uint8_t)octant(&rays[i]);
	if (b->n == ACCEL_STREAM_SORT)
		sort_flush(b, acc, rays, hits, occ);
}

/* One batch for either query (hits or occ is NULL): ACCEL_MODE_BLOCK sends
 * every ray to the block traversal; AUTO and PACKET trace the coherent
 * groups of each octant-sorted chunk as packets and the rest (AUTO: by
 * block traversal, PACKET: as single rays). */
void accel_stream_trace(const struct accel *acc, struct accel_ws *ws, const struct ray *rays, struct hit *hits,
			uint8_t *occ, int n, enum accel_mode mode)
{
	struct accel_sort *bs = ws->sort;
	bs->q.blk = ws->block;
	bs->q.n = 0;
	bs->n = 0;
	if (mode == ACCEL_MODE_BLOCK) {
		for (int i = 0; i < n; i++)
			sort_add(bs, (uint32_t)i, acc, rays, hits, occ);
		sort_flush(bs, acc, rays, hits, occ);
		pending_flush(&bs->q, acc, rays, hits, occ);
		return;
	}
	for (int base = 0; base < n; base += CHUNK) {
		int m = n - base < CHUNK ? n - base : CHUNK;
		const struct ray *cr = rays + base;
		uint8_t idx[CHUNK];
		int end[8];
		uint8_t left[CHUNK];   /* AUTO: rays no packet took, for the block traversal in input order */
		memset(left, 0, sizeof left);
		chunk_sort(cr, m, idx, end);
		for (int o = 0, i = 0; o < 8; o++)
			while (i < end[o]) {
				struct ray p[ACCEL_ANY_PACKET];
				int k = stream_group(cr, idx, i, end[o], mode, hits ? ACCEL_PACKET : ACCEL_ANY_PACKET, p);
				if (!k && mode == ACCEL_MODE_AUTO) {
					left[idx[i++]] = 1;
				} else if (!k && hits) {
					accel_single_intersect(acc, &cr[idx[i]], &hits[base + idx[i]]);
					i++;
				} else if (!k) {
					occ[base + idx[i]] = (uint8_t)accel_single_occluded(acc, &cr[idx[i]]);
					i++;
				} else if (hits) {
					struct hit ph[ACCEL_PACKET];
					accel_packet_intersect(acc, p, k, ph);
					for (int j = 0; j < k; j++)
						hits[base + idx[i + j]] = ph[j];
					i += k;
				} else {
					uint8_t po[ACCEL_ANY_PACKET];
					accel_anyhit_occluded(acc, ws, p, k, po);
					for (int j = 0; j < k; j++)
						occ[base + idx[i + j]] = po[j];
					i += k;
				}
			}
		for (int i = 0; i < m; i++)
			if (left[i])
				sort_add(bs, (uint32_t)(base + i), acc, rays, hits, occ);
	}
	sort_flush(bs, acc, rays, hits, occ);
	pending_flush(&bs->q, acc, rays, hits, occ);
}
