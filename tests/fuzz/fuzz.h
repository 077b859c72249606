/* fuzz.h - what the libFuzzer targets of tests/fuzz share.
 *
 * glint reads its inputs by path (platform/file.c, rfile.c, image.c), so a
 * target hands it bytes as files that live in memory: each input file is a
 * memfd (memfd_create), rewritten in place for every execution, and reached
 * through a symlink IN.EXT -> /proc/self/fd/N in a directory of this process
 * (/dev/shm/glint-fuzz-PID, the "root"). Each execution runs in the root
 * (fz_enter, fz_leave), so the parser sees a plain relative name ("in.scn")
 * and its includes resolve
 * in the root too: beside the in.* links, the root holds a symlink to every
 * file of tests/data and tests/fuzz/fixtures, so that `mesh tri.obj` or
 * `mtllib mats.mtl` in an input names a fixed fixture. Files an execution
 * creates (outputs of merge, bench, the command line) are removed after it,
 * so every input runs against the same root and a crash reproduces alone.
 *
 * One input holds several files: fz_split cuts it at the line FZ_SEP
 * ("#--8<--" alone on a line; a comment in scene, OBJ and MTL syntax), which
 * libFuzzer's memmem hook learns from the seed corpus.
 *
 * fz_scene_run is what every scene-reading target ends in: the two loading
 * passes, the memory plan main makes, the BVH (layout and quality from the
 * input's hash), the light table, then the kernels on a handful of rays
 * (camera rays and rays across the scene's box, closest and any hit, single,
 * packet and stream) and a tiny render (4x3 pixels, 1 spp, depth <= 4) with
 * a method from the hash: the scene-to-BVH-to-kernels path where fuzzing
 * found bugs before. */
#ifndef GLINT_FUZZ_H
#define GLINT_FUZZ_H

#ifndef _GNU_SOURCE
#define _GNU_SOURCE   /* memfd_create, memmem; before any libc header */
#endif
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../../src/arena.h"
#include "../../src/load.h"
#include "../../src/accel.h"
#include "../../src/cam.h"
#include "../../src/film.h"
#include "../../src/itg.h"
#include "../../src/light.h"
#include "../../src/render.h"
#include "../../src/smp.h"
#include "../../platform/plat.h"
#include "../tws.h"

#ifndef FUZZ_DATA
#error "build with -DFUZZ_DATA=\"/abs/tests/data\" -DFUZZ_FIXTURES=\"/abs/tests/fuzz/fixtures\" (make fuzz)"
#endif

/* Every target uses some of these helpers. */
#define FZ_FN static __attribute__((unused))

#define FZ_SEP "\n#--8<--\n"
#define FZ_FILES_MAX 4

struct fz_file {
	const char *name;   /* the link in the root, e.g. "in.scn" */
	int fd;
};

static char fz_root[64];
static int fz_verbose;   /* FUZZ_VERBOSE=1: say what each input did (for corpus work) */
static struct fz_file fz_files[FZ_FILES_MAX];
static int fz_nfiles;

FZ_FN void fz_die(const char *what)
{
	fprintf(stderr, "fuzz: %s: %s\n", what, strerror(errno));
	abort();
}

FZ_FN void fz_rm_tree(const char *dir)
{
	DIR *d = opendir(dir);
	if (!d)
		return;
	struct dirent *de;
	char p[512];
	while ((de = readdir(d)))
		if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..")) {
			snprintf(p, sizeof p, "%s/%s", dir, de->d_name);
			unlink(p);
		}
	closedir(d);
	rmdir(dir);
}

FZ_FN void fz_cleanup(void)
{
	if (fz_root[0])
		fz_rm_tree(fz_root);
}

/* Roots of processes that died without cleaning up (a crash). */
FZ_FN void fz_rm_stale(void)
{
	DIR *d = opendir("/dev/shm");
	if (!d)
		return;
	struct dirent *de;
	while ((de = readdir(d))) {
		long pid;
		char p[300];
		if (sscanf(de->d_name, "glint-fuzz-%ld", &pid) == 1 && pid > 0 && kill((pid_t)pid, 0) != 0 &&
		    errno == ESRCH) {
			snprintf(p, sizeof p, "/dev/shm/%s", de->d_name);
			fz_rm_tree(p);
		}
	}
	closedir(d);
}

FZ_FN void fz_link_dir(const char *src)
{
	DIR *d = opendir(src);
	if (!d)
		fz_die(src);
	struct dirent *de;
	char from[512], to[512];
	while ((de = readdir(d))) {
		if (de->d_name[0] == '.')
			continue;
		snprintf(from, sizeof from, "%s/%s", src, de->d_name);
		snprintf(to, sizeof to, "%s/%s", fz_root, de->d_name);
		if (symlink(from, to) && errno != EEXIST)
			fz_die(to);
	}
	closedir(d);
}

/* The root, the fixtures and the in-memory files named in names[] (NULL
 * ended). Also sends stdout to /dev/null: merge, diff, bench and --help
 * print there. */
FZ_FN void fz_init(const char *const *names)
{
	fz_verbose = getenv("FUZZ_VERBOSE") != NULL;
	fz_rm_stale();
	snprintf(fz_root, sizeof fz_root, "/dev/shm/glint-fuzz-%ld", (long)getpid());
	fz_rm_tree(fz_root);
	if (mkdir(fz_root, 0700))
		fz_die(fz_root);
	atexit(fz_cleanup);
	fz_link_dir(FUZZ_DATA);
	fz_link_dir(FUZZ_FIXTURES);
	for (fz_nfiles = 0; names[fz_nfiles]; fz_nfiles++) {
		struct fz_file *f = &fz_files[fz_nfiles];
		char to[512], fdp[64];
		f->name = names[fz_nfiles];
		f->fd = memfd_create(f->name, 0);
		if (f->fd < 0)
			fz_die("memfd_create");
		snprintf(fdp, sizeof fdp, "/proc/%ld/fd/%d", (long)getpid(), f->fd);
		snprintf(to, sizeof to, "%s/%s", fz_root, f->name);
		unlink(to);
		if (symlink(fdp, to))
			fz_die(to);
	}
	int devnull = open("/dev/null", O_WRONLY);
	if (devnull >= 0) {
		fflush(stdout);
		dup2(devnull, 1);
		close(devnull);
	}
}

/* Each execution runs in the root (fz_enter ... fz_leave): libFuzzer's own
 * paths (corpus, artifacts) stay relative to where it was started. */
static int fz_home = -1;

FZ_FN void fz_enter(void)
{
	if (fz_home < 0 && (fz_home = open(".", O_RDONLY | O_DIRECTORY)) < 0)
		fz_die("open .");
	if (chdir(fz_root))
		fz_die(fz_root);
}

FZ_FN void fz_leave(void)
{
	if (fchdir(fz_home))
		fz_die("fchdir");
}

/* In-memory file k now holds exactly data[0, n). */
FZ_FN void fz_put(int k, const uint8_t *data, size_t n)
{
	int fd = fz_files[k].fd;
	if (ftruncate(fd, 0))
		fz_die("ftruncate");
	size_t done = 0;
	while (done < n) {
		ssize_t w = pwrite(fd, data + done, n - done, (off_t)done);
		if (w <= 0)
			fz_die("pwrite");
		done += (size_t)w;
	}
}

/* Removes what the last execution created in the root (anything that is
 * not one of the symlinks made at start). */
FZ_FN void fz_reset_root(void)
{
	DIR *d = opendir(".");
	if (!d)
		return;
	struct dirent *de;
	struct stat st;
	int removed = 0;
	while ((de = readdir(d)))
		if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..") && lstat(de->d_name, &st) == 0 &&
		    !S_ISLNK(st.st_mode)) {
			if (S_ISDIR(st.st_mode))
				fz_rm_tree(de->d_name);
			else
				unlink(de->d_name);
			removed++;
		}
	closedir(d);
	if (removed) {   /* an output renamed over a fixture's link replaced the link */
		fz_link_dir(FUZZ_DATA);
		fz_link_dir(FUZZ_FIXTURES);
	}
}

/* Cuts data at FZ_SEP into at most max sections; returns their count. */
FZ_FN int fz_split(const uint8_t *data, size_t n, const uint8_t **part, size_t *len, int max)
{
	const size_t sl = sizeof FZ_SEP - 1;
	int k = 0;
	while (k < max - 1) {
		const uint8_t *s = memmem(data, n, FZ_SEP, sl);
		if (!s)
			break;
		part[k] = data;
		len[k] = (size_t)(s - data);   /* a text section keeps its last newline: FZ_SEP starts with one more */
		k++;
		n -= (size_t)(s - data) + sl;
		data = s + sl;
	}
	part[k] = data;
	len[k] = n;
	return k + 1;
}

FZ_FN uint32_t fz_hash(const uint8_t *d, size_t n)
{
	uint32_t h = 2166136261u;
	for (size_t i = 0; i < n; i++)
		h = (h ^ d[i]) * 16777619u;
	return h;
}

/* ---- scene to BVH to kernels ---- */

#define FZ_W 4
#define FZ_H 3
#define FZ_RAYS 64   /* = ACCEL_GROUP: one camera group */

/* Rays from the camera through a grid and from the box's corners across
 * it, plus a few with zero direction components. */
FZ_FN int fz_rays(const struct scene *s, const struct cam *cam, struct ray *r)
{
	int n = 0;
	for (int y = 0; y < 8; y++)
		for (int x = 0; x < 4; x++)
			r[n++] = cam_ray(cam, (x + 0.5f) * FZ_W / 4.0f, (y + 0.5f) * FZ_H / 8.0f, 0.5f, 0.5f, 0.25f);
	box3 b = s->bounds;
	v3 lo = b.lo, hi = b.hi;
	if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z))
		lo = hi = v3_splat(0.0f);
	v3 c = v3_scale(v3_add(lo, hi), 0.5f);
	for (int k = 0; n < FZ_RAYS; k++, n++) {
		v3 o = v3_make(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z);
		v3 t = k < 8 ? c : v3_make(k & 8 ? c.x : o.x, k & 16 ? c.y : o.y, c.z);
		v3 d = v3_sub(t, o);
		if (k & 16) /* axis-parallel and zero components */
			d = v3_make(k & 1 ? 0.0f : d.x, 0.0f, d.z == 0.0f ? 1.0f : d.z);
		float l = v3_len(d);
		r[n].o = o;
		r[n].d = l > 0.0f && l < GL_INF ? v3_scale(d, 1.0f / l) : v3_make(0.0f, 0.0f, 1.0f);
		r[n].tmin = 0.0f;
		r[n].tmax = k & 32 ? l : GL_INF;
		r[n].time = 0.5f;
	}
	return n;
}

/* The accel workspace of fz_kernels' batch queries: one, made once. */
FZ_FN void fz_kernels(const struct accel *acc, const struct ray *r, int n)
{
	struct hit h[FZ_RAYS];
	uint8_t occ[FZ_RAYS];
	for (int i = 0; i < n; i++) {
		(void)accel_intersect(acc, &r[i], &h[i]);
		(void)accel_occluded(acc, &r[i]);
		if (acc->nodes)
			(void)accel_ref_intersect(acc, &r[i], &h[i]);
	}
	accel_intersect_packet(acc, tws(), r, 32, h);          /* the camera group */
	accel_intersect_packet(acc, tws(), r + 32, n - 32, h); /* the rest, 8 at a time */
	accel_occluded_packet(acc, tws(), r, n, occ);
	static const enum accel_mode modes[] = { ACCEL_MODE_AUTO, ACCEL_MODE_SINGLE, ACCEL_MODE_PACKET,
						 ACCEL_MODE_BLOCK };
	for (int m = 0; m < 4; m++) {
		accel_intersect_stream_mode(acc, tws(), r, h, n, modes[m]);
		accel_occluded_stream_mode(acc, tws(), r, occ, n, modes[m]);
	}
}

FZ_FN void fz_say(const char *what, int rc, const struct rt_err *e)
{
	if (fz_verbose)
		fprintf(stderr, "fuzz: %s: %s\n", what, rc ? e->msg : "ok");
}

/* Loads the scene at path (a .scn or a bare .obj) the way glint does and
 * traces it. Returns 0 when it loaded, -1 on an input error (fine). */
FZ_FN int fz_scene_run(const char *path, uint32_t hash)
{
	struct rt_err e = { "", 0 };
	struct scene_counts c;
	if (load_count(path, NULL, &c, &e)) {
		fz_say("load_count", -1, &e);
		return -1;
	}
	int layout = (int)(hash % 3);                       /* fast, compact, ref */
	int quality = (int)((hash >> 2) & 1);
	int method = (int)((hash >> 3) % (ITG_COUNT + 1));  /* ITG_COUNT: the scene's choice */
	int light = method == ITG_LIGHT;
	size_t need = load_bytes(&c);
	size_t acc_b = accel_bytes(&c, (enum accel_quality)quality), scr = accel_scratch_bytes(&c, (enum accel_quality)quality);
	size_t after = light_table_bytes(c.npoints + c.nemit_tris + c.nemit_shapes) + film_bytes(FZ_W, FZ_H, light) +
		       arena_need((size_t)FZ_W * FZ_H * 3 * sizeof(float), 16) +
		       arena_need(render_ws_plan(1, method == ITG_COUNT ? ITG_AUTO : method), 64);
	if (need == (size_t)-1 || need > ((size_t)256 << 20))
		return -1;
	size_t total = need + acc_b + (scr > after ? scr : after) + 256;
	void *block = plat_mem_alloc(total);
	if (!block)
		abort();
	struct arena a;
	arena_init(&a, block, total);
	struct scene s;
	struct accel acc;
	int rc = -1;
	if (load_store(path, NULL, &c, &a, &s, &e)) {
		fz_say("load_store", -1, &e);
		goto out;
	}
	int built = layout == ACCEL_REF ? accel_build_ref(&acc, &s, &a, &e)
					: accel_build_layout(&acc, &s, (enum accel_layout)layout,
							     (enum accel_quality)quality, &a, &e);
	if (built) {
		/* the plan above is main's: a build that does not fit it is a bug;
		 * other refusals (a tree too deep) are clean errors */
		if (strstr(e.msg, "memory") || strstr(e.msg, "too small")) {
			fprintf(stderr, "fuzz: %s: BVH build failed inside its plan: %s\n", path, e.msg);
			abort();
		}
		goto out;
	}
	struct light_table lt;
	struct film film;
	if (light_table_build(&lt, &s, &a, &e) || film_init(&film, FZ_W, FZ_H, light, &a, &e)) {
		fprintf(stderr, "fuzz: %s: lights or film do not fit the plan: %s\n", path, e.msg);
		abort();
	}
	float *image = arena_alloc(&a, (size_t)FZ_W * FZ_H * 3 * sizeof(float), 16);
	if (!image)
		abort();
	s.width = FZ_W, s.height = FZ_H, s.spp = 1;
	if (s.max_depth < 0 || s.max_depth > 4)
		s.max_depth = 4;   /* deep paths cost time, not coverage (tests/cli_depth.sh has them) */
	struct cam cam;
	cam_init(&cam, &s.cam, s.width, s.height);
	struct ray r[FZ_RAYS];
	fz_kernels(&acc, r, fz_rays(&s, &cam, r));

	if (method == ITG_COUNT)
		method = itg_method_auto(&s);
	struct smp smp;
	smp_init(&smp, (int)((hash >> 8) % 6), 1, 1);
	smp_set_width(&smp, (uint32_t)s.width);
	struct itg_ctx ctx = { 0 };
	ctx.scene = &s;
	ctx.accel = &acc;
	ctx.smp = &smp;
	ctx.cam = &cam;
	ctx.lights = &lt;
	ctx.light_select = (int)((hash >> 12) % LSEL_COUNT);
	ctx.max_depth = s.max_depth;
	struct render_opts ro;
	render_opts_default(&ro, s.width, s.height);
	ro.method = method;
	ro.spp = 1;
	ro.threads = 1;
	ro.ws_bytes = render_ws_plan(1, method);
	ro.ws = arena_alloc(&a, ro.ws_bytes, 64);
	if (!ro.ws) {
		fprintf(stderr, "fuzz: %s: the render's workspace does not fit the plan\n", path);
		abort();
	}
	struct render_stats st;
	if (render_run(&ctx, &ro, &film, image, &st, &e)) {
		fprintf(stderr, "fuzz: %s: render failed: %s\n", path, e.msg);
		abort();
	}
	if (fz_verbose)
		fprintf(stderr, "fuzz: %s: %u triangles, %u shapes, %u lights, bvh %s, %s, %llu rays\n", path,
			s.ntris, s.nshapes, s.nlights, accel_layout_name(acc.layout), itg_method_name(method),
			(unsigned long long)st.rays);
	rc = 0;
out:
	plat_mem_free(block);
	return rc;
}

/* The target's execution (each target file defines it) and libFuzzer's
 * entry around it: in the root, and with the root reset afterwards for the
 * targets whose runs write files (fz_writes). */
static void fz_one(const uint8_t *data, size_t size);
static int fz_writes;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	fz_enter();
	fz_one(data, size);
	if (fz_writes)
		fz_reset_root();
	fz_leave();
	return 0;
}

#endif
