/* err.c - filling struct rt_err.
 *
 * A message quotes input (tokens, names, paths), and input may hold bytes a
 * terminal acts on: an ESC sequence in a directive name would recolour or
 * retitle the user's terminal, a newline would break the one-line rule. So
 * every message is escaped here, in the one place all of them pass through:
 * C0 controls and DEL become \xNN, and so does any byte that is not part of
 * well-formed UTF-8 or that encodes a C1 control (U+0080..U+009F, which
 * some terminals obey as well). Printable ASCII and other UTF-8 stay. */
#include "err.h"
#include <stdio.h>

/* Length of the well-formed UTF-8 sequence at s (1..4), or 0 when the byte at
 * s does not start one (or starts a C1 control). */
static size_t utf8_len(const unsigned char *s)
{
	unsigned char c = s[0];
	size_t n;
	unsigned lo = 0x80, hi = 0xBF;   /* the second byte's range (RFC 3629, table 3-7 of Unicode) */
	if (c < 0xC2)
		return 0;
	if (c < 0xE0) {
		n = 2;
		if (c == 0xC2 && s[1] < 0xA0)
			return 0;                /* U+0080..U+009F: C1 controls */
	} else if (c < 0xF0) {
		n = 3;
		if (c == 0xE0) lo = 0xA0;
		if (c == 0xED) hi = 0x9F;        /* no surrogates */
	} else if (c < 0xF5) {
		n = 4;
		if (c == 0xF0) lo = 0x90;
		if (c == 0xF4) hi = 0x8F;
	} else {
		return 0;
	}
	if (s[1] < lo || s[1] > hi)
		return 0;
	for (size_t i = 2; i < n; i++)
		if (s[i] < 0x80 || s[i] > 0xBF)
			return 0;
	return n;
}

size_t rt_escape(char *dst, size_t cap, const char *src)
{
	static const char hex[] = "0123456789abcdef";
	const unsigned char *s = (const unsigned char *)src;
	size_t o = 0;
	if (cap == 0)
		return 0;
	while (*s) {
		size_t n = 1;
		int plain = *s >= 0x20 && *s < 0x7f;
		if (*s >= 0x80 && (n = utf8_len(s)) != 0)
			plain = 1;
		else if (!plain)
			n = 1;
		if (plain) {
			if (o + n >= cap)
				break;
			for (size_t i = 0; i < n; i++)
				dst[o++] = (char)s[i];
		} else {
			if (o + 4 >= cap)
				break;
			dst[o++] = '\\';
			dst[o++] = 'x';
			dst[o++] = hex[*s >> 4];
			dst[o++] = hex[*s & 15];
		}
		s += n;
	}
	dst[o] = '\0';
	return o;
}

static int fill(struct rt_err *e, int code, const char *fmt, va_list ap)
{
	if (e) {
		char raw[sizeof e->msg];
		vsnprintf(raw, sizeof raw, fmt, ap);
		rt_escape(e->msg, sizeof e->msg, raw);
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
