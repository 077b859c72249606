/* cli.h - command lines as tables: one entry and one handler per option,
 * over opt.h's GNU-style scanner. The options that rendering (main.c) and
 * glint bench (bench.c) share are one table here (cli_shared_opts: --help,
 * -j/--threads, --bvh, --bvh-quality and the camera --eye/--look/--up/--fov),
 * so they are spelled, checked and reported alike; each command adds a table
 * of its own, searched first.
 *
 *   static int take_spp(struct cli *c, const char *const *val)
 *   {
 *           struct options *o = c->own;
 *           return cli_int(val[0], 1, 1 << 24, &o->spp) ? cli_bad(c, "--spp wants a count >= 1, got", val[0]) : 0;
 *   }
 *   static const struct cli_opt render_opts[] = { { "--spp", NULL, 1, take_spp }, ..., { NULL, NULL, 0, NULL } };
 *   struct cli c = { "glint", usage_text, render_opts, &o, &o.sh, take_scene, e };
 *   int rc = cli_parse(&c, argc, argv, 1);   // 0 go on, 1 --help answered, -1 e set
 *
 * Adding an option is one entry in a table, one handler, one help line.
 * Messages: "CMD: what is wrong: VALUE (see CMD --help)" (cli_bad), exit 2. */
#ifndef GLINT_CLI_H
#define GLINT_CLI_H

#include <stddef.h>
#include "err.h"

/* The camera from the command line, over the scene's (or bench's default view). */
enum { CLI_EYE = 1, CLI_LOOK = 2, CLI_UP = 4, CLI_FOV = 8 };
struct cli_view {
	double eye[3], look[3], up[3];
	double fov;                 /* vertical, degrees */
	unsigned set;               /* CLI_* bits of what was given */
};

/* What the shared options fill. */
struct cli_shared {
	int threads;                /* -j, --threads: 1..256 (default: online CPUs) */
	int layout, quality;        /* --bvh, --bvh-quality: enum accel_layout, enum accel_quality */
	struct cli_view view;
};

struct cli;
struct cli_opt {
	const char *name, *alias;   /* "--threads" and "-j"; alias may be NULL */
	int values;                 /* 0 for a flag, else how many words it takes */
	/* 0 go on, 1 stop with exit 0 (--help answered), -1 with c->e set */
	int (*take)(struct cli *c, const char *const *val);
};

struct cli {
	const char *cmd;                  /* "glint", "glint bench": messages start with it */
	const char *const *usage;         /* what --help prints: its parts, NULL-ended (C11 bounds one
	                                   * string literal at 4095 bytes) */
	const struct cli_opt *opts;       /* the command's own options, ended by a NULL name */
	void *own;                        /* what its handlers fill */
	struct cli_shared *sh;            /* what the shared handlers fill */
	int (*operand)(struct cli *c, const char *word);   /* 0 or -1, as take */
	struct rt_err *e;
	const char *name;                 /* the option being handled, as its table spells it */
};

extern const struct cli_opt cli_shared_opts[];

/* The shared options' defaults. */
void cli_shared_default(struct cli_shared *sh);
/* Scans argv[first..] and calls each option's handler (the command's own
 * table first, then cli_shared_opts) and c->operand for each operand. */
int cli_parse(struct cli *c, int argc, char **argv, int first);
/* "CMD: msg: arg (see CMD --help)" in c->e (arg may be NULL); returns -1. */
int cli_bad(struct cli *c, const char *msg, const char *arg);

/* Words to numbers; 0 ok, -1 otherwise. */
int cli_int(const char *s, int lo, int hi, int *out);       /* decimal integer in lo..hi */
int cli_real(const char *s, double *out);                   /* finite decimal number, nothing after */
int cli_size(const char *s, size_t *out);                   /* bytes: 64M, 1.5GiB, 4096 */
/* Three numbers: a point within +-SCENE_COORD_MAX, or (colour) each >= 0. */
int cli_v3(const char *const *val, int colour, double out[3]);

#endif
