/* fuzz_cmdline.c - the command line: glint's option parser and what it
 * drives, on argument lists cut from the input at NUL or newline bytes.
 *
 * main.c is compiled into this target with main renamed, so its static
 * parse_args is reachable. Every input is parsed; a list that parses is then
 * run as glint would run it (render, bench, merge or diff) in the root of
 * fuzz.h, where the files are the fixtures of tests/data and
 * tests/fuzz/fixtures, with caps that keep an execution small:
 *   - render: `--size 8x6 --spp 1 --depth 4 -j 1 --quiet` go in front of
 *     the input's arguments (a later flag wins), and a list asking for more
 *     than 64x64 pixels, 4 spp, depth 8 or 2 threads is parsed only;
 *   - bench: `--size 4 --reps 1 --threads 1` go in front, and more than
 *     --size 32, --reps 2 or 2 threads is parsed only;
 *   - an argument with '/' (other than a --tile K/N) is refused: nothing
 *     outside the root is read or written (/dev/stdin would block);
 *   - --fb is parsed only, never run: a fixture must not be mapped and
 *     written, and main's `static struct ui` would keep the last run's
 *     framebuffer pointer (harmless in a process that renders once). */
#define _GNU_SOURCE   /* fuzz.h: memfd_create, memmem; before main.c's libc headers */
#define main glint_main
#include "../../src/main.c"
#undef main
#include <strings.h>
#include "fuzz.h"

#define FZ_ARGS 40

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc, (void)argv;
	static const char *const names[] = { NULL };
	fz_init(names);
	fz_writes = 1;
	return 0;
}

static int is_tile(const char *s)
{
	const char *p = s;
	while (*p >= '0' && *p <= '9')
		p++;
	if (p == s || *p++ != '/' || !*p)
		return 0;
	while (*p >= '0' && *p <= '9')
		p++;
	return *p == '\0';
}

static int too_big(int argc, char **argv, const char *flag, long most)
{
	for (int i = 1; i + 1 < argc; i++)
		if (!strcmp(argv[i], flag) && strtol(argv[i + 1], NULL, 10) > most)
			return 1;
	return 0;
}

/* 1 when the render list may run (parse_args said yes and it is small). */
static int render_ok(int argc, char **argv)
{
	struct options o;
	struct rt_err e = { "", 0 };
	if (parse_args(argc, argv, &o, &e))
		return 0;
	return (long)o.width * o.height <= 64 * 64 && o.spp <= 4 && o.depth <= 8 && o.sh.threads <= 2 && !o.fb;
}

static void fz_one(const uint8_t *data, size_t size)
{
	static char buf[8192];
	if (size >= sizeof buf)
		return;
	memcpy(buf, data, size);
	buf[size] = '\0';
	char *args[FZ_ARGS];
	int nargs = 0;
	for (char *p = buf; p <= buf + size && nargs < FZ_ARGS;) {
		char *q = p;
		while (q < buf + size && *q != '\n' && *q != '\0')
			q++;
		*q = '\0';
		args[nargs++] = p;
		p = q + 1;
	}
	if (nargs > 0 && args[nargs - 1][0] == '\0' && (size == 0 || data[size - 1] == '\n' || data[size - 1] == '\0'))
		nargs--;   /* a trailing separator ends the list */
	for (int i = 0; i < nargs; i++)
		if (strchr(args[i], '/') && !is_tile(args[i]))
			return;

	/* the option parser alone, on the list as given */
	char *argv[FZ_ARGS + 16];
	int argc = 0;
	argv[argc++] = "glint";
	for (int i = 0; i < nargs; i++)
		argv[argc++] = args[i];
	argv[argc] = NULL;
	const char *cmd = argc > 1 ? argv[1] : "";
	int sub = !strcmp(cmd, "bench") || !strcmp(cmd, "merge") || !strcmp(cmd, "diff");
	if (!sub) {
		struct options o;
		struct rt_err e = { "", 0 };
		(void)parse_args(argc, argv, &o, &e);
	}

	/* the whole command, capped */
	char *run[FZ_ARGS + 16];
	int n = 0;
	run[n++] = "glint";
	if (!strcmp(cmd, "bench")) {
		static char *const caps[] = { "--size", "4", "--reps", "1", "--threads", "1" };
		run[n++] = "bench";
		for (size_t k = 0; k < sizeof caps / sizeof *caps; k++)
			run[n++] = caps[k];
		for (int i = 2; i < argc; i++)
			run[n++] = argv[i];
		run[n] = NULL;
		if (too_big(n, run, "--size", 32) || too_big(n, run, "--reps", 2) ||
		    too_big(n, run, "--threads", 2) || too_big(n, run, "-j", 2))
			return;
	} else if (sub) {
		for (int i = 1; i < argc; i++)
			run[n++] = argv[i];
		run[n] = NULL;
	} else {
		static char *const caps[] = { "--size", "8x6", "--spp", "1", "--depth", "4", "-j", "1", "--quiet" };
		for (size_t k = 0; k < sizeof caps / sizeof *caps; k++)
			run[n++] = caps[k];
		for (int i = 1; i < argc; i++)
			run[n++] = argv[i];
		run[n] = NULL;
		if (!render_ok(n, run))
			return;
	}
	int rc = glint_main(n, run);
	if (fz_verbose)
		fprintf(stderr, "fuzz: %s: exit %d\n", run[1] ? run[1] : "", rc);
}
