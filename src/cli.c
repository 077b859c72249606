/* cli.c - option tables and the options rendering and bench share (cli.h). */
#include "cli.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "opt.h"
#include "scene.h"
#include "accel.h"
#include "../platform/plat.h"
#include "../simd/dispatch.h"

#define CLI_SPECS_MAX 96   /* spellings of one command, own and shared */

int cli_bad(struct cli *c, const char *msg, const char *arg)
{
	return rt_fail(c->e, "%s: %s%s%s (see %s --help)", c->cmd, msg, arg ? ": " : "", arg ? arg : "", c->cmd);
}

/* ---- words to numbers ---- */

int cli_int(const char *s, int lo, int hi, int *out)
{
	char *end;
	long v = strtol(s, &end, 10);
	if (end == s || *end || v < lo || v > hi)
		return -1;
	*out = (int)v;
	return 0;
}

/* strtod takes "nan", "inf" and hex floats: only a decimal number passes. */
static int decimal_start(const char *s)
{
	if (*s == '+' || *s == '-')
		s++;
	if (*s == '.')
		s++;
	return *s >= '0' && *s <= '9' && !(s[0] == '0' && (s[1] == 'x' || s[1] == 'X'));
}

int cli_real(const char *s, double *out)
{
	char *end;
	if (!decimal_start(s))
		return -1;
	double v = strtod(s, &end);
	if (*end || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

int cli_v3(const char *const *val, int colour, double out[3])
{
	for (int k = 0; k < 3; k++)
		if (cli_real(val[k], &out[k]) || !(fabs(out[k]) <= SCENE_COORD_MAX) || (colour && out[k] < 0.0))
			return -1;
	return 0;
}

int cli_size(const char *s, size_t *out)
{
	char *end;
	if (!decimal_start(s))
		return -1;
	double v = strtod(s, &end);
	double m = 1.0;
	if (!(v >= 0.0 && v <= 1e15))   /* also refuses NaN, which compares false */
		return -1;
	switch (*end) {
	case 'k': case 'K': m = 1024.0; end++; break;
	case 'm': case 'M': m = 1024.0 * 1024.0; end++; break;
	case 'g': case 'G': m = 1024.0 * 1024.0 * 1024.0; end++; break;
	default: break;
	}
	if (*end == 'i' && m > 1.0)
		end++;
	if (*end == 'B' || *end == 'b')
		end++;
	if (*end || !(v * m <= 1e15))
		return -1;
	*out = (size_t)(v * m);
	return 0;
}

/* ---- the shared options ---- */

void cli_shared_default(struct cli_shared *sh)
{
	*sh = (struct cli_shared){ 0 };
	sh->threads = plat_ncpu();
	if (sh->threads < 1)
		sh->threads = 1;
	sh->layout = ACCEL_FAST;
	sh->quality = ACCEL_QUALITY_HIGH;
}

static int take_help(struct cli *c, const char *const *val)
{
	(void)val;
	for (const char *const *u = c->usage; *u; u++)
		plat_printf("%s", *u);
	return 1;
}

static int take_threads(struct cli *c, const char *const *val)
{
	char msg[64];
	snprintf(msg, sizeof msg, "%s wants 1..256 threads, got", c->name);
	return cli_int(val[0], 1, 256, &c->sh->threads) ? cli_bad(c, msg, val[0]) : 0;
}

static int take_bvh(struct cli *c, const char *const *val)
{
	if ((c->sh->layout = accel_layout_parse(val[0])) < 0)
		return cli_bad(c, "--bvh wants fast, compact or ref, got", val[0]);
	return 0;
}

static int take_bvh_quality(struct cli *c, const char *const *val)
{
	if ((c->sh->quality = accel_quality_parse(val[0])) < 0)
		return cli_bad(c, "--bvh-quality wants high or medium, got", val[0]);
	return 0;
}

static int take_point(struct cli *c, const char *const *val, double out[3], unsigned bit)
{
	if (cli_v3(val, 0, out))
		return rt_fail(c->e, "%s: %s wants X,Y,Z within +-" SCENE_COORD_MAX_TEXT ", got: %s,%s,%s (see %s --help)",
			       c->cmd, c->name, val[0], val[1], val[2], c->cmd);
	c->sh->view.set |= bit;
	return 0;
}

static int take_eye(struct cli *c, const char *const *val) { return take_point(c, val, c->sh->view.eye, CLI_EYE); }
static int take_look(struct cli *c, const char *const *val) { return take_point(c, val, c->sh->view.look, CLI_LOOK); }
static int take_up(struct cli *c, const char *const *val) { return take_point(c, val, c->sh->view.up, CLI_UP); }

static int take_fov(struct cli *c, const char *const *val)
{
	double d;
	if (cli_real(val[0], &d) || !(d > 0.0 && d < 180.0))
		return cli_bad(c, "--fov wants degrees in (0, 180), got", val[0]);
	c->sh->view.fov = d;
	c->sh->view.set |= CLI_FOV;
	return 0;
}

/* --simd: taken while the flags are read, before any SIMD code runs (a
 * BVH and the workspaces are laid out by the ISA that made them). */
static int take_simd(struct cli *c, const char *const *val)
{
	int isa = simd_isa_parse(val[0]);
	if (isa < 0)
		return cli_bad(c, "--simd wants sse, avx2, avx512 or scalar, got", val[0]);
	const char *why = simd_isa_use(isa);
	if (!why)
		return 0;
	char runs[64] = "";
	for (int i = 0; i < SIMD_ISA_COUNT; i++)
		if (simd_isa_runs(i))
			snprintf(runs + strlen(runs), sizeof runs - strlen(runs), "%s%s", *runs ? ", " : "",
				 simd_isa_word(i));
	return rt_fail(c->e, "%s: --simd %s: %s (on this CPU glint runs %s)", c->cmd, val[0], why, runs);
}

const struct cli_opt cli_shared_opts[] = {
	{ "--help", "-h", 0, take_help },
	{ "--threads", "-j", 1, take_threads },
	{ "--bvh", NULL, 1, take_bvh },
	{ "--bvh-quality", NULL, 1, take_bvh_quality },
	{ "--eye", NULL, 3, take_eye },
	{ "--look", NULL, 3, take_look },
	{ "--up", NULL, 3, take_up },
	{ "--fov", NULL, 1, take_fov },
	{ "--simd", NULL, 1, take_simd },
	{ NULL, NULL, 0, NULL }
};

/* ---- the scan ---- */

static const struct cli_opt *lookup(const struct cli_opt *t, const char *name)
{
	for (; t->name; t++)
		if (!strcmp(t->name, name) || (t->alias && !strcmp(t->alias, name)))
			return t;
	return NULL;
}

/* opt.h's spec: every spelling of the command's table, then of the shared
 * one (a shared spelling the command defines itself is the command's). */
static int add_specs(struct opt_spec *spec, int n, const struct cli_opt *t)
{
	for (; t->name && n + 2 < CLI_SPECS_MAX; t++) {
		spec[n++] = (struct opt_spec){ t->name, t->values };
		if (t->alias)
			spec[n++] = (struct opt_spec){ t->alias, t->values };
	}
	return t->name ? -1 : n;
}

/* opt.c's scan errors speak as "glint" (the renderer's command line): a
 * subcommand's speak as it, "glint chart: unknown option: -x (see glint
 * chart --help)". The message is escaped already, so it is moved, not
 * formatted again. */
static void speak_as_cmd(struct cli *c)
{
	static const char head[] = "glint: ", tail[] = " (see glint --help)";
	char *msg = c->e->msg;
	if (!strcmp(c->cmd, "glint") || strncmp(msg, head, sizeof head - 1))
		return;
	char buf[sizeof c->e->msg];
	const char *body = msg + sizeof head - 1;
	size_t n = strlen(body), t = sizeof tail - 1;
	int see = n >= t && !strcmp(body + n - t, tail);
	snprintf(buf, sizeof buf, "%s: %.*s%s%s%s", c->cmd, (int)(see ? n - t : n), body, see ? " (see " : "",
		 see ? c->cmd : "", see ? " --help)" : "");
	memcpy(msg, buf, sizeof buf);
}

int cli_parse(struct cli *c, int argc, char **argv, int first)
{
	struct opt_spec spec[CLI_SPECS_MAX];
	int n = add_specs(spec, 0, c->opts);
	n = n < 0 ? n : add_specs(spec, n, cli_shared_opts);
	if (n < 0)
		return rt_fail_rt(c->e, "%s: internal: more than %d option spellings", c->cmd, CLI_SPECS_MAX);
	spec[n] = (struct opt_spec){ NULL, 0 };
	struct opt_iter it = opt_begin(argc, argv, first);
	const char *name;
	const char *const *val;
	int k;
	while ((k = opt_next(&it, spec, &name, &val, c->e)) > 0) {
		int rc;
		if (k == OPT_OPERAND) {
			rc = c->operand(c, val[0]);
		} else {
			const struct cli_opt *o = lookup(c->opts, name);
			if (!o)
				o = lookup(cli_shared_opts, name);
			c->name = name;
			rc = o->take(c, val);
		}
		if (rc)
			return rc;
	}
	if (k < 0)
		speak_as_cmd(c);
	return k < 0 ? -1 : 0;
}
