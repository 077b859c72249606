/* accel_kern.h - the kernels' entry points, internal to accel*.c. Calls go
 * down only: the face (accel.c, every query of accel.h) calls the stream,
 * packet, any-hit and single-ray kernels; the stream kernel (accel_stream.c)
 * hands its groups to the packet, any-hit, block and single-ray kernels;
 * packets and blocks hand their last lanes and thin lists to the single-ray
 * kernel (accel_single.c), which calls nothing above it. The build
 * (accel_build.c) calls no kernel. Every entry assumes the 4-wide tree
 * (acc->qnodes); the face sends the other layout to accel_ref.c. */
#ifndef GLINT_ACCEL_KERN_H
#define GLINT_ACCEL_KERN_H

#include "accel_node.h"

/* One thread's scratch for the batch queries (accel.h's struct accel_ws),
 * laid out by accel_ws_init in the caller's memory: this header, then the
 * octant sort's and the block traversal's state, each 64-byte aligned. */
struct accel_sort;    /* accel_stream.c */
struct accel_block;   /* accel_block.c */
struct accel_ws {
	uint32_t last_occluder;      /* accel_anyhit.c's shadow cache: a triangle id (any id is correct) */
	struct accel_sort *sort;
	struct accel_block *block;
};

/* ---- accel_single.c: one ray ---- */
int accel_single_intersect(const struct accel *acc, const struct ray *r, struct hit *h);
int accel_single_occluded(const struct accel *acc, const struct ray *r);
/* From subtree `start` (count cnt when a compact leaf): the closest hit
 * improving h, which may already hold one, and any hit; for the kernels
 * that hand rays over (x: the ray's struct ray1). */
void accel_closest1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, struct hit *h,
		     uint32_t start, uint32_t cnt);
int accel_any1x(const struct accel *acc, const struct ray *r, const struct ray1 *x, uint32_t start, uint32_t cnt);

/* ---- accel_packet.c, accel_anyhit.c: packets (any n >= 0, as accel.h's queries) ---- */
void accel_packet_intersect(const struct accel *acc, const struct ray *r, int n, struct hit *h);
void accel_anyhit_occluded(const struct accel *acc, struct accel_ws *ws, const struct ray *r, int n, uint8_t *occ);
/* Rays in an any-hit packet (accel_anyhit.c): 16 where vf16 is one register
 * (AVX-512), else ACCEL_PACKET; streams form their shadow packets to it. */
#define ACCEL_ANY_PACKET (GLINT_SIMD_NATIVE16 ? 16 : ACCEL_PACKET)

/* ---- accel_stream.c: a batch, reordered (mode: AUTO, PACKET or BLOCK) ---- */
/* One of hits and occ is NULL: closest hit or any hit. */
void accel_stream_trace(const struct accel *acc, struct accel_ws *ws, const struct ray *rays, struct hit *hits,
			uint8_t *occ, int n, enum accel_mode mode);
size_t accel_sort_bytes(void);   /* sizeof(struct accel_sort) */

/* ---- accel_block.c: blocks of one octant ---- */
/* The stream's octant sort takes ACCEL_STREAM_SORT rays at a time
 * (accel_stream.c), and hands the block traversal blocks of up to
 * ACCEL_STREAM_BLOCK rays of one octant: by default a quarter of the sort,
 * as one octant's share of diffuse bounces is about an eighth (larger
 * blocks were cut there: 8192 took the instructions of 4096). A node's
 * decode and the pushes of its children are paid once per block, so
 * larger blocks pay them for more rays: sponza-interior's bounces in block
 * mode, callgrind at 512x512, 1413.3 instructions per ray with 1024,
 * 1301.4 with 2048 and 1225.0 with 4096 (measured with a 4-wide root test
 * in stream_init, since taken back: 1246.0 with 4096 now); in time, one build at a time on
 * one core, alternating, 1024x1024, 4096 against 1024: bounce block 1.22x,
 * bounce stream 1.21x, the bunny's bounce block 1.12x, shadow block 1.04x
 * (best of 4-6 runs each). It costs 0.29 MiB more per thread. The
 * integrators' streams are ITG_BATCH (1024) rays; a batch of 4096, which
 * would fill the blocks, rendered sponza-interior no faster (path, one
 * thread, 320x200 at 8 spp, best of 3: 1.64 s against 1.67) for 1.1 MiB more per
 * thread, and is not taken. */
#ifndef ACCEL_STREAM_SORT
#define ACCEL_STREAM_SORT 16384
#endif
#ifndef ACCEL_STREAM_BLOCK
#define ACCEL_STREAM_BLOCK (ACCEL_STREAM_SORT / 4)
#endif
/* rays[map[0..n)] in blocks of up to ACCEL_STREAM_BLOCK down the tree
 * together; results to hits[map[i]] or occ[map[i]]. */
void accel_block_closest(const struct accel *acc, struct accel_block *b, const struct ray *rays, const uint32_t *map,
			 struct hit *hits, int n);
void accel_block_any(const struct accel *acc, struct accel_block *b, const struct ray *rays, const uint32_t *map,
		     uint8_t *occ, int n);
size_t accel_block_bytes(void);  /* sizeof(struct accel_block) */

#endif
