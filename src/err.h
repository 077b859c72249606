/* err.h - the one error type: a human sentence, "file:line: what is wrong".
 *
 * Functions return int status (0 ok, non-zero failure) and fill a struct
 * rt_err on failure. This header is shared with platform/, so it includes
 * only <stdarg.h> and <stddef.h>. Messages are stored escaped (rt_escape):
 * input quoted in them cannot reach the terminal as control bytes. */
#ifndef GLINT_ERR_H
#define GLINT_ERR_H

#include <stdarg.h>
#include <stddef.h>

struct rt_err {
	char msg[512];
	int code;      /* exit status the message calls for: 1 runtime, 2 usage/input */
};

/* Formats the message (printf-style) into e, sets e->code = 2 and returns -1. */
int rt_fail(struct rt_err *e, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;
/* Same, with exit code 1 (runtime failure, e.g. out of memory, I/O). */
int rt_fail_rt(struct rt_err *e, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;

/* src into dst (cap bytes, always terminated) with C0 controls, DEL, bytes
 * outside well-formed UTF-8 and C1 controls written as \xNN; cut at a whole
 * character. Returns the length written. */
size_t rt_escape(char *dst, size_t cap, const char *src);

#endif
