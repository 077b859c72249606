/* err.c - filling struct rt_err. */
#include "err.h"
#include <stdio.h>

static int fill(struct rt_err *e, int code, const char *fmt, va_list ap)
{
	if (e) {
		vsnprintf(e->msg, sizeof e->msg, fmt, ap);
		e->code = code;
	}
	return -1;
}

int rt_fail(struct rt_err *e, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fill(e, 2, fmt, ap);
	va_end(ap);
	return -1;
}

int rt_fail_rt(struct rt_err *e, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fill(e, 1, fmt, ap);
	va_end(ap);
	return -1;
}
