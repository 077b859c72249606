/* opt.c - the GNU-style option scanner of opt.h. */
#include "opt.h"
#include <string.h>

struct opt_iter opt_begin(int argc, char **argv, int first)
{
	struct opt_iter it;
	memset(&it, 0, sizeof it);
	it.argc = argc;
	it.argv = argv;
	it.i = first;
	return it;
}

static int bad(struct rt_err *e, const char *what, const char *arg)
{
	return rt_fail(e, "glint: %s: %s (see glint --help)", what, arg);
}

static const struct opt_spec *find(const struct opt_spec *spec, const char *name, size_t n)
{
	for (; spec->name; spec++)
		if (strlen(spec->name) == n && memcmp(spec->name, name, n) == 0)
			return spec;
	return NULL;
}

/* The values of s: an attached word (after = or a short name), cut at
 * commas when s takes several, else the next s->values words. */
static int take_values(struct opt_iter *it, const struct opt_spec *s, const char *attached, const char *const **val,
		       struct rt_err *e)
{
	int n = s->values;
	if (!attached && n > 1 && it->i < it->argc && strchr(it->argv[it->i], ','))
		attached = it->argv[it->i++];   /* --eye 1,2,3: one word of commas */
	if (attached) {
		if (n == 1) {
			it->vals[0] = attached;
		} else {
			size_t len = strlen(attached);
			if (len >= sizeof it->split)
				return bad(e, "value too long for", s->name);
			memcpy(it->split, attached, len + 1);
			int k = 0;
			for (char *p = it->split;; p++) {
				if (k == n)
					return rt_fail(e, "glint: %s wants %d values, got more: %s (see glint --help)", s->name,
						       n, attached);
				it->vals[k++] = p;
				p = strchr(p, ',');
				if (!p)
					break;
				*p = '\0';
			}
			if (k != n)
				return rt_fail(e, "glint: %s wants %d values separated by commas, got: %s (see glint --help)",
					       s->name, n, attached);
		}
	} else {
		if (it->i + n > it->argc)
			return n == 1 ? bad(e, "missing value for", s->name)
				      : rt_fail(e, "glint: %s wants %d numbers, got %d (see glint --help)", s->name, n,
						it->argc - it->i);
		for (int k = 0; k < n; k++)
			it->vals[k] = it->argv[it->i++];
	}
	*val = it->vals;
	return OPT_OPTION;
}

int opt_next(struct opt_iter *it, const struct opt_spec *spec, const char **name, const char *const **val,
	     struct rt_err *e)
{
	if (it->bundle) {   /* the rest of -abc */
		char flag[3] = { '-', it->bundle[0], '\0' };
		const struct opt_spec *s = find(spec, flag, 2);
		if (!s)
			return bad(e, "unknown option", flag);
		*name = s->name;
		const char *rest = it->bundle + 1;
		it->bundle = NULL;
		if (s->values == 0) {
			if (*rest)
				it->bundle = rest;
			*val = it->vals;
			return OPT_OPTION;
		}
		return take_values(it, s, *rest ? rest : NULL, val, e);
	}
	if (it->i >= it->argc)
		return OPT_END;
	const char *a = it->argv[it->i++];
	if (it->operands_only || a[0] != '-' || a[1] == '\0') {
		it->vals[0] = a;
		*val = it->vals;
		return OPT_OPERAND;
	}
	if (a[1] == '-' && a[2] == '\0') {
		it->operands_only = 1;
		return opt_next(it, spec, name, val, e);
	}
	if (a[1] == '-') {   /* --name or --name=value */
		const char *eq = strchr(a, '=');
		size_t n = eq ? (size_t)(eq - a) : strlen(a);
		const struct opt_spec *s = find(spec, a, n);
		if (!s) {
			char what[128];
			size_t k = n < sizeof what - 1 ? n : sizeof what - 1;
			memcpy(what, a, k);
			what[k] = '\0';
			return bad(e, "unknown option", what);
		}
		*name = s->name;
		if (s->values == 0) {
			if (eq)
				return bad(e, "takes no value", a);
			*val = it->vals;
			return OPT_OPTION;
		}
		return take_values(it, s, eq ? eq + 1 : NULL, val, e);
	}
	it->bundle = a + 1;   /* -x..., one short option at a time */
	return opt_next(it, spec, name, val, e);
}
