/* test_file.c - atomic writes and the names of their temporaries.
 *
 * plat_tmp_is_stale recognises exactly .NAME.glint-PID-XXXXXX for the
 * target NAME and calls it stale only when PID no longer runs (a reaped
 * child) or is our own; plat_write_atomic replaces the file whole when the
 * writer succeeds and, when it fails midway, leaves the old bytes and no
 * temporary in the folder; plat_check_writable removes a dead writer's
 * temporary and nothing else. */
#define _XOPEN_SOURCE 700
#define _FILE_OFFSET_BITS 64   /* readdir on 32-bit targets (file.c) */
#include "t.h"
#include "../platform/plat.h"
#include <dirent.h>
#include <stdio.h>
#include <sys/wait.h>
#include <unistd.h>

struct payload {
	const char *text;
	int fail_after;          /* writes before the writer reports failure; -1 never */
};

static int write_text(struct plat_out *o, void *ctx)
{
	const struct payload *p = ctx;
	for (int i = 0; p->text[i]; i++) {
		if (i == p->fail_after)
			return -1;
		if (plat_out_write(o, p->text + i, 1))
			return -1;
	}
	return 0;
}

static int read_back(const char *path, char *buf, size_t cap)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return -1;
	size_t n = fread(buf, 1, cap - 1, f);
	buf[n] = '\0';
	fclose(f);
	return (int)n;
}

static int entries(const char *dir)
{
	DIR *d = opendir(dir);
	int n = 0;
	struct dirent *de;
	while (d && (de = readdir(d)) != NULL)
		n += de->d_name[0] != '.' || (de->d_name[1] != '\0' && strcmp(de->d_name, ".."));
	if (d)
		closedir(d);
	return n;
}

int main(void)
{
	char name[64];
	long me = (long)getpid();
	snprintf(name, sizeof name, ".a.ppm.glint-%ld-Ab3xYz", me);
	T_CHECK(plat_tmp_is_stale(name, "a.ppm"), "our own pid's temporary is stale: %s", name);
	T_CHECK(!plat_tmp_is_stale(name, "b.ppm"), "not another target's");
	T_CHECK(!plat_tmp_is_stale(name + 1, "a.ppm"), "not without the leading dot");
	snprintf(name, sizeof name, ".a.ppm.glint-%ld-Ab3xYz7", me);
	T_CHECK(!plat_tmp_is_stale(name, "a.ppm"), "not with 7 random characters");
	snprintf(name, sizeof name, ".a.ppm.glint-%ld-Ab3x.z", me);
	T_CHECK(!plat_tmp_is_stale(name, "a.ppm"), "not with a dot among them");
	T_CHECK(!plat_tmp_is_stale(".a.ppm.glint--Ab3xYz", "a.ppm"), "not without a pid");
	T_CHECK(!plat_tmp_is_stale(".a.ppm.tmp.1", "a.ppm"), "not the old pattern");
	snprintf(name, sizeof name, ".a.ppm.glint-%ld-Ab3xYz", (long)getppid());
	T_CHECK(!plat_tmp_is_stale(name, "a.ppm"), "a running writer's (our parent) is not stale");
	pid_t child = fork();
	if (child == 0)
		_exit(0);
	if (child > 0 && waitpid(child, NULL, 0) == child) {
		snprintf(name, sizeof name, ".a.ppm.glint-%ld-Ab3xYz", (long)child);
		T_CHECK(plat_tmp_is_stale(name, "a.ppm"), "a reaped child's is stale");
	} else {
		T_SKIP("fork not available");
	}

	char dir[] = "/tmp/glint-test-file-XXXXXX";
	if (!mkdtemp(dir)) {
		T_SKIP("no temporary folder");
		return t_done();
	}
	char path[256], buf[256];
	snprintf(path, sizeof path, "%s/out.txt", dir);
	struct rt_err e;
	struct payload good = { "the old image", -1 }, torn = { "a new image, cut short", 5 };
	T_CHECK(plat_write_atomic(path, write_text, &good, &e) == 0, "write: %s", e.msg);
	T_CHECK(read_back(path, buf, sizeof buf) == 13 && !strcmp(buf, "the old image"), "written whole: '%s'", buf);
	T_CHECK(plat_write_atomic(path, write_text, &torn, &e) != 0 && e.code == 1, "a failing writer fails (code 1)");
	T_CHECK(strstr(e.msg, "out.txt: write failed") != NULL, "says so: %s", e.msg);
	T_CHECK(read_back(path, buf, sizeof buf) == 13 && !strcmp(buf, "the old image"), "old bytes kept: '%s'", buf);
	T_CHECK(entries(dir) == 1, "no temporary left: %d entries", entries(dir));

	/* a dead writer's temporary goes, a live one's and a look-alike stay */
	char stale[300], live[300], other[300];
	snprintf(stale, sizeof stale, "%s/.out.txt.glint-%ld-Qq1234", dir, me);
	snprintf(live, sizeof live, "%s/.out.txt.glint-%ld-Qq1234", dir, (long)getppid());
	snprintf(other, sizeof other, "%s/.out.txt.glint-%ld-Qq12345", dir, me);
	const char *made[] = { stale, live, other };
	for (int i = 0; i < 3; i++) {
		FILE *f = fopen(made[i], "wb");
		if (f)
			fclose(f);
	}
	T_CHECK(plat_check_writable(path, &e) == 0, "check: %s", e.msg);
	T_CHECK(access(stale, F_OK) != 0, "the dead writer's temporary is removed");
	T_CHECK(access(live, F_OK) == 0 && access(other, F_OK) == 0, "the live one and the look-alike stay");
	T_CHECK(entries(dir) == 3, "nothing else appeared: %d entries", entries(dir));
	remove(live);
	remove(other);
	remove(path);
	rmdir(dir);
	return t_done();
}
