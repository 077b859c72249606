/* init.c - PID 1 of the framebuffer test VM (tests/fbvm/run.sh).
 *
 * Mounts devtmpfs and proc, loads the modules listed in /modules (lines
 * "PATH PARAMS", dependencies first; e.g. the bochs DRM driver), waits for
 * /dev/fb0, switches the console to
 * KD_GRAPHICS (so the text console does not draw over the picture), runs
 *   /glint /scene.scn <args from /args, one per line> --fb /dev/fb0
 * and reports on the serial console:
 *   GLINT-FB-INFO xres yres bpp stride roff rlen goff glen boff blen
 *   GLINT-FB-RC <exit status>
 *   GLINT-FB-AFTER yoffset yres_virtual   (where the display was left)
 * then waits for the host to take QEMU's screendump and power it off.
 * Static, libc only; test code. */
#define _GNU_SOURCE
#include <fcntl.h>
#include <linux/fb.h>
#include <linux/kd.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static void say(const char *s)
{
	int fd = open("/dev/console", O_WRONLY | O_NOCTTY);
	if (fd >= 0) {
		if (write(fd, s, strlen(s)) < 0) {
		}
		close(fd);
	}
}

int main(void)
{
	mkdir("/dev", 0755);
	mkdir("/proc", 0755);
	mkdir("/tmp", 01777);
	mount("devtmpfs", "/dev", "devtmpfs", 0, NULL);
	mount("proc", "/proc", "proc", 0, NULL);
	char line[256];
	static char mods[4096];
	int mf = open("/modules", O_RDONLY);
	ssize_t mn = mf >= 0 ? read(mf, mods, sizeof mods - 1) : 0;
	if (mn > 0) {
		mods[mn] = 0;
		char *save = NULL;
		for (char *l = strtok_r(mods, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
			char *params = strchr(l, ' ');
			if (params)
				*params++ = 0;
			int fd = open(l, O_RDONLY);
			if (fd < 0 || syscall(SYS_finit_module, fd, params ? params : "", 0) != 0) {
				snprintf(line, sizeof line, "GLINT-FB-ERROR cannot load %s\n", l);
				say(line);
			}
			if (fd >= 0)
				close(fd);
		}
	}
	int fb = -1;
	for (int i = 0; i < 150 && fb < 0; i++) {
		fb = open("/dev/fb0", O_RDWR);
		if (fb < 0)
			nanosleep(&(struct timespec){ 0, 100000000 }, NULL);
	}
	if (fb < 0) {
		say("GLINT-FB-ERROR no /dev/fb0\n");
	} else {
		struct fb_var_screeninfo v;
		struct fb_fix_screeninfo f;
		if (ioctl(fb, FBIOGET_VSCREENINFO, &v) == 0 && ioctl(fb, FBIOGET_FSCREENINFO, &f) == 0) {
			snprintf(line, sizeof line, "GLINT-FB-INFO %u %u %u %u %u %u %u %u %u %u %s\n", v.xres, v.yres,
				 v.bits_per_pixel, f.line_length, v.red.offset, v.red.length, v.green.offset,
				 v.green.length, v.blue.offset, v.blue.length, f.id);
			say(line);
		}
		close(fb);
	}
	int tty = open("/dev/tty0", O_RDWR);
	if (tty >= 0)
		ioctl(tty, KDSETMODE, KD_GRAPHICS);
	char *argv[32];
	static char buf[2048];
	int argc = 0;
	argv[argc++] = "/glint";
	argv[argc++] = "/scene.scn";
	int a = open("/args", O_RDONLY);
	ssize_t n = a >= 0 ? read(a, buf, sizeof buf - 1) : 0;
	if (n > 0) {
		buf[n] = 0;
		for (char *p = strtok(buf, "\n"); p && argc < 28; p = strtok(NULL, "\n"))
			argv[argc++] = p;
	}
	argv[argc++] = "--fb";
	argv[argc++] = "/dev/fb0";
	argv[argc] = NULL;
	pid_t pid = fork();
	if (pid == 0) {
		int s = open("/dev/console", O_WRONLY | O_NOCTTY);
		if (s >= 0) {
			dup2(s, 1);
			dup2(s, 2);
		}
		execv("/glint", argv);
		_exit(127);
	}
	int st = 0;
	waitpid(pid, &st, 0);
	snprintf(line, sizeof line, "GLINT-FB-RC %d\n", WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st));
	say(line);
	fb = open("/dev/fb0", O_RDWR);
	struct fb_var_screeninfo v;
	if (fb >= 0 && ioctl(fb, FBIOGET_VSCREENINFO, &v) == 0) {
		snprintf(line, sizeof line, "GLINT-FB-AFTER %u %u\n", v.yoffset, v.yres_virtual);
		say(line);
	}
	for (;;)
		pause();
}
