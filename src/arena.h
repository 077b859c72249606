/* arena.h - the one block of memory glint renders in.
 *
 * The embedder hands in a block once (main sizes it from the scene, or takes
 * --mem); every module then takes memory with arena_alloc. Nothing calls malloc
 * after start-up. Temporaries (BVH build scratch) are taken after a mark and
 * released by arena_reset. `peak` records the high-water mark for --stats.
 *
 *   struct arena a; arena_init(&a, block, size);
 *   float *f = arena_alloc(&a, n * sizeof *f, 16);   // NULL when it does not fit
 *   size_t m = arena_mark(&a); ...scratch...; arena_reset(&a, m);
 */
#ifndef GLINT_ARENA_H
#define GLINT_ARENA_H

#include <stddef.h>

struct arena {
	unsigned char *base;
	size_t size;   /* bytes in the block */
	size_t used;   /* bytes taken now */
	size_t peak;   /* most bytes ever taken */
};

void arena_init(struct arena *a, void *block, size_t size);
/* size bytes aligned to align (a power of two); NULL when the block is full. */
void *arena_alloc(struct arena *a, size_t size, size_t align);
/* Like arena_alloc, zero-filled. */
void *arena_zalloc(struct arena *a, size_t size, size_t align);
static inline size_t arena_mark(const struct arena *a) { return a->used; }
static inline void arena_reset(struct arena *a, size_t mark) { a->used = mark; }

#ifdef GLINT_FAULT_INJECT
/* Test hook, compiled only with -DGLINT_FAULT_INJECT (tests/test_fault.c
 * builds arena.c so; the product has no trace of it): arena_alloc counts its
 * calls in arena_fault_calls and fails the one whose count equals
 * arena_fault_at (0: none), as a full block would. */
extern unsigned long arena_fault_at, arena_fault_calls;
#endif

/* Bytes arena_alloc(size, align) can take in the worst case; sums of these
 * make a memory plan that is never short. */
static inline size_t arena_need(size_t size, size_t align) { return size + align - 1; }

#endif
