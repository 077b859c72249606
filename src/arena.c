/* arena.c - bump allocation in one caller-given block. */
#include "arena.h"
#include <stdint.h>
#include <string.h>

#ifdef GLINT_FAULT_INJECT
unsigned long arena_fault_at, arena_fault_calls;
#endif

void arena_init(struct arena *a, void *block, size_t size)
{
	a->base = block;
	a->size = block ? size : 0;
	a->used = 0;
	a->peak = 0;
}

void *arena_alloc(struct arena *a, size_t size, size_t align)
{
#ifdef GLINT_FAULT_INJECT
	if (++arena_fault_calls == arena_fault_at)
		return NULL;
#endif
	uintptr_t p = (uintptr_t)a->base + a->used;
	size_t pad = (size_t)((align - (p & (align - 1))) & (align - 1));
	if (pad > a->size - a->used || size > a->size - a->used - pad)
		return NULL;
	a->used += pad + size;
	if (a->used > a->peak)
		a->peak = a->used;
	return (void *)(p + pad);
}

void *arena_zalloc(struct arena *a, size_t size, size_t align)
{
	void *p = arena_alloc(a, size, align);
	if (p)
		memset(p, 0, size);
	return p;
}
