/* opt.h - GNU-style command lines, for rendering and every subcommand.
 *
 *   static const struct opt_spec spec[] = { { "--spp", 1 }, { "-j", 1 },
 *                                           { "--threads", 1 }, { "-q", 0 }, { 0 } };
 *   struct opt_iter it = opt_begin(argc, argv, 1);
 *   const char *name, **val;
 *   int k;
 *   while ((k = opt_next(&it, spec, &name, &val, e)) > 0)
 *           if (k == OPT_OPERAND) ... val[0] ... else if (!strcmp(name, "--spp")) ... val[0] ...
 *   if (k < 0) ... e holds "glint: unknown option: --bogus (see glint --help)"
 *
 * Accepted forms: --name VALUE and --name=VALUE; -x VALUE, -xVALUE, and
 * short flags bundled (-qj2: -q, then -j 2); "--" ends the options (what
 * follows is operands, even when it starts with -); a lone "-" is an
 * operand. An option of n > 1 values takes the next n words (--camera EX EY
 * EZ LX LY LZ VFOV), or one word of n values separated by commas, after =
 * or as the next word (--eye=1,2,3, --eye 1,2,3). name is the spec's spelling, so callers
 * compare against one string per option whatever form was typed. Errors,
 * the same wherever the option stands: an unknown option, a missing value, a
 * value given to a flag. */
#ifndef GLINT_OPT_H
#define GLINT_OPT_H

#include "err.h"

#define OPT_VALUES_MAX 8

struct opt_spec {
	const char *name;   /* "--long" or "-x" */
	int values;         /* 0 for a flag */
};

struct opt_iter {
	int argc;
	char **argv;
	int i;                  /* next word */
	const char *bundle;     /* the rest of a bundle of short flags, or NULL */
	int operands_only;      /* after "--" */
	char split[256];        /* a comma-separated value, cut into words */
	const char *vals[OPT_VALUES_MAX];
};

enum { OPT_END = 0, OPT_OPTION = 1, OPT_OPERAND = 2 };

/* Starts at argv[first]. */
struct opt_iter opt_begin(int argc, char **argv, int first);
/* The next option (OPT_OPTION: *name, and (*val)[0..values-1]) or operand
 * (OPT_OPERAND: (*val)[0]); OPT_END; -1 with e set. */
int opt_next(struct opt_iter *it, const struct opt_spec *spec, const char **name, const char *const **val,
	     struct rt_err *e);

#endif
