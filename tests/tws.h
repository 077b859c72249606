/* tws.h - the tests' accel workspace for the batch queries (accel.h): the
 * tests trace on one thread, so one is made, 64-byte aligned as
 * accel_ws_init asks, and kept for the program's life. */
#ifndef GLINT_TESTS_TWS_H
#define GLINT_TESTS_TWS_H

#include <stdio.h>
#include <stdlib.h>
#include "../src/accel.h"

static inline struct accel_ws *tws(void)
{
	static struct accel_ws *ws;
	if (!ws) {
		void *m = aligned_alloc(64, (accel_ws_bytes() + 63) & ~(size_t)63);
		if (!m) {
			printf("FAIL: no memory for the accel workspace\n");
			exit(1);
		}
		ws = accel_ws_init(m);
	}
	return ws;
}

#endif
