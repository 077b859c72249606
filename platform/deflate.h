/* deflate.h - a zlib stream (RFC 1950) of deflate blocks (RFC 1951), for
 * the built-in PNG writer and the EXR writer's ZIP blocks.
 *
 *   struct plat_deflate d;                    about 290 KiB: keep it off hot stacks
 *   plat_deflate_begin(&d, sink, ctx);
 *   plat_deflate_feed(&d, bytes, n);          as often as needed
 *   plat_deflate_end(&d);                     final block, Adler-32, last flush
 *
 * The compressed bytes reach sink(ctx, bytes, n) in pieces of up to
 * PLAT_DEFLATE_OUT bytes; a sink returns non-zero to report a failure, which
 * plat_deflate_end returns. The same input gives the same bytes on every
 * target. LZ77 over a 32 KiB window with hash chains and one-step lazy
 * matching (the scheme of zlib's deflate_slow), then per block of up to
 * 16384 symbols whichever of the fixed and a dynamic Huffman code is
 * smaller, the dynamic lengths limited to 15 bits by halving the counts
 * until they fit. */
#ifndef GLINT_DEFLATE_H
#define GLINT_DEFLATE_H

#include <stddef.h>
#include <stdint.h>

enum {
	DEFL_WIN_BITS = 15,
	DEFL_WIN = 1 << DEFL_WIN_BITS,            /* deflate's largest distance, 32 KiB */
	DEFL_BUF = 2 * DEFL_WIN,                  /* the window ring: history plus lookahead */
	DEFL_HASH_BITS = 14,
	DEFL_MIN_MATCH = 3,
	DEFL_MAX_MATCH = 258,
	DEFL_LOOKAHEAD = DEFL_MAX_MATCH + DEFL_MIN_MATCH + 1, /* bytes a step may read ahead */
	DEFL_MAX_CHAIN = 128,                /* candidates tried per position (zlib -6) */
	DEFL_NICE_MATCH = 128,               /* a match this long ends the search */
	DEFL_LAZY_BELOW = 32,                /* a shorter match waits one byte for a longer */
	DEFL_SYMS = 16384,              /* symbols per block */
	PLAT_DEFLATE_OUT = 32768        /* bytes per call of the sink */
};

typedef int (*plat_deflate_sink)(void *ctx, const unsigned char *bytes, size_t n);

struct plat_deflate {
	unsigned char win[DEFL_BUF];         /* 64 KiB: absolute position p at win[p % DEFL_BUF] */
	uint32_t head[1 << DEFL_HASH_BITS];  /* 64 KiB: newest position + 1 with this hash, 0 none */
	uint16_t link[DEFL_WIN];             /* 64 KiB: distance back to the previous one, 0 none */
	uint16_t sym[DEFL_SYMS];        /* 32 KiB: a byte, or 256 + length (259..514) */
	uint16_t dist[DEFL_SYMS];       /* 32 KiB: its distance, 0 for a byte */
	unsigned char out[PLAT_DEFLATE_OUT + 8];
	uint32_t filled, pos;           /* bytes in so far; next byte to code */
	uint32_t adler;
	int nsym, nout, nbits;
	uint64_t bits;
	plat_deflate_sink sink;
	void *sink_ctx;
	int err;
	unsigned char len_code[DEFL_MAX_MATCH + 1]; /* length -> code - 257 */
	unsigned char dist_code[512];          /* see dist_sym */
};

void plat_deflate_begin(struct plat_deflate *d, plat_deflate_sink sink, void *ctx);
void plat_deflate_feed(struct plat_deflate *d, const unsigned char *src, size_t n);
int plat_deflate_end(struct plat_deflate *d);

#endif
