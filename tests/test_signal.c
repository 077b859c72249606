/* test_signal.c - the interrupt flag and the progress bar.
 *
 * SIGINT and SIGTERM raised at ourselves set the flag to the signal number
 * (also when sent from another thread's kill), and the handler resets
 * itself so a second signal is fatal (checked in a child process, whose
 * exit status must be "killed by SIGINT"). The progress bar: its text
 * (percent, rate, spp, time left, bar length), that it fits every width
 * from 1 to 120 columns, that it draws on a terminal (a pseudo-terminal
 * stands in) within the terminal's width and again at once after SIGWINCH,
 * and stays silent on a file. */
#define _XOPEN_SOURCE 700
#include "t.h"
#include <sys/ioctl.h>
#include "../platform/plat.h"
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

int main(void)
{
	T_CHECK(plat_interrupted() == 0, "no signal yet");
	plat_interrupt_install();
	raise(SIGINT);
	T_CHECK(plat_interrupted() == SIGINT, "SIGINT sets the flag: %d", plat_interrupted());
	plat_interrupt_clear();
	T_CHECK(plat_interrupted() == 0, "cleared");
	plat_interrupt_install();
	kill(getpid(), SIGTERM);
	T_CHECK(plat_interrupted() == SIGTERM, "SIGTERM by kill sets the flag: %d", plat_interrupted());
	plat_interrupt_clear();

	/* Second SIGINT is fatal: in a child. */
	pid_t pid = fork();
	if (pid == 0) {
		plat_interrupt_install();
		raise(SIGINT);
		if (plat_interrupted() != SIGINT)
			_exit(3);
		raise(SIGINT); /* default action now: killed */
		_exit(4);
	}
	int st = 0;
	if (pid > 0 && waitpid(pid, &st, 0) == pid)
		T_CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT, "second SIGINT kills (status %d)", st);
	else
		T_SKIP("fork not available");

	/* Bar text. */
	char buf[200];
	int n = plat_progress_format(buf, sizeof buf, 0.5, 12.345, 62.0);
	T_CHECK(n == (int)strlen(buf) && strstr(buf, " 50.0%") && strstr(buf, "12.35 Mrays/s") &&
			strstr(buf, "1:02 left"),
		"half way: '%s'", buf);
	const char *bar = strchr(buf, '[');
	int hashes = 0, cells = 0;
	for (const char *p = bar + 1; *p && *p != ']'; p++)
		hashes += *p == '#', cells++;
	T_CHECK(cells > 0 && hashes * 2 == cells, "half the bar filled: %d of %d", hashes, cells);
	plat_progress_format(buf, sizeof buf, 1.0, 0.0, 0.0);
	T_CHECK(strstr(buf, "100.0%") && strstr(buf, "0:00 left") && !strchr(buf, '-'), "complete: '%s'", buf);
	plat_progress_format(buf, sizeof buf, -3.0, 1.0, -1.0);
	T_CHECK(strstr(buf, "  0.0%") && strstr(buf, "--:-- left"), "clamped, unknown time: '%s'", buf);
	plat_progress_format(buf, sizeof buf, 0.25, 1.0, 3725.0);
	T_CHECK(strstr(buf, "1:02:05 left") != NULL, "hours: '%s'", buf);
	/* Fitted to a terminal: never past cols - 1; the bar shrinks first, then
	 * the rate, the spp and the time left go, the percentage stays. */
	n = plat_progress_fit(buf, sizeof buf, 0, 0.5, 12.345, 62.0, 256);
	T_CHECK(strstr(buf, "  256 spp") && strstr(buf, "12.35 Mrays/s") && strstr(buf, "[#"), "spp shown: '%s'", buf);
	int wide = n, fit_bad = 0;
	for (int cols = 1; cols <= 120; cols++) {
		int k = plat_progress_fit(buf, sizeof buf, cols, 0.5, 12.345, 62.0, 256);
		fit_bad += k != (int)strlen(buf) || k > cols - 1 || (cols > wide && k != wide) ||
			   (cols >= 8 && !strstr(buf, "50.0%"));
	}
	T_CHECK(fit_bad == 0, "%d widths in 1..120 where the bar overran cols - 1 or lost its percentage", fit_bad);
	plat_progress_fit(buf, sizeof buf, 40, 0.5, 12.345, 62.0, 256);
	T_CHECK(strstr(buf, "50.0%") && strlen(buf) <= 39, "40 columns: '%s'", buf);

	/* Silent on a file. */
	int saved = dup(2);
	char tmp[] = "/tmp/glint-test-progress-XXXXXX";
	int fd = mkstemp(tmp);
	if (fd >= 0 && saved >= 0) {
		dup2(fd, 2);
		plat_progress(0.3, 1.0, 5.0, 8);
		plat_progress_done();
		fflush(stderr);
		dup2(saved, 2);
		off_t len = lseek(fd, 0, SEEK_END);
		T_CHECK(len == 0, "nothing on a non-terminal stderr (%ld bytes)", (long)len);
		close(fd);
		remove(tmp);
	}
	/* Drawn on a terminal. */
	int m = posix_openpt(O_RDWR | O_NOCTTY);
	const char *name = m >= 0 && grantpt(m) == 0 && unlockpt(m) == 0 ? ptsname(m) : NULL;
	int sl = name ? open(name, O_RDWR | O_NOCTTY) : -1;
	if (sl >= 0 && saved >= 0) {
		dup2(sl, 2);
		plat_progress(0.75, 3.5, 10.0, 64);
		plat_progress(0.76, 3.5, 10.0, 64); /* within 0.1 s: not redrawn */
		plat_progress_done();
		fflush(stderr);
		dup2(saved, 2);
		char got[512];
		ssize_t k = 0, r;
		fcntl(m, F_SETFL, O_NONBLOCK);
		nanosleep(&(struct timespec){ 0, 20000000 }, NULL);
		while (k < (ssize_t)sizeof got - 1 && (r = read(m, got + k, sizeof got - 1 - (size_t)k)) > 0)
			k += r;
		got[k > 0 ? k : 0] = '\0';
		T_CHECK(strstr(got, " 75.0%") && strstr(got, "3.50 Mrays/s") && !strstr(got, "76.0%"),
			"bar drawn once on a terminal: '%s'", got);
		T_CHECK(strstr(got, "\r\033[K") != NULL, "bar line cleared when done");
		/* a 30-column terminal: the drawn line fits; a resize redraws at once */
		struct winsize ws = { .ws_row = 24, .ws_col = 30 };
		if (ioctl(sl, TIOCSWINSZ, &ws) == 0) {
			dup2(sl, 2);
			plat_progress(0.5, 3.5, 10.0, 64);
			ws.ws_col = 60;
			ioctl(sl, TIOCSWINSZ, &ws);
			raise(SIGWINCH);   /* as the terminal sends it; the bar redraws within the 0.1 s */
			plat_progress(0.51, 3.5, 10.0, 64);
			plat_progress_done();
			fflush(stderr);
			dup2(saved, 2);
			k = 0;
			nanosleep(&(struct timespec){ 0, 20000000 }, NULL);
			while (k < (ssize_t)sizeof got - 1 && (r = read(m, got + k, sizeof got - 1 - (size_t)k)) > 0)
				k += r;
			got[k > 0 ? k : 0] = '\0';
			/* the first line: from its \r to the erase */
			const char *a = strstr(got, " 50.0%"), *b = strstr(got, " 51.0%");
			const char *line = a ? a : got;
			while (line > got && line[-1] != '\r')
				line--;
			const char *end = a ? strstr(a, "\033[K") : NULL;
			T_CHECK(a && end && end - line <= 29, "30 columns: the bar fits (%d chars): '%s'",
				a && end ? (int)(end - line) : -1, got);
			T_CHECK(b != NULL, "a SIGWINCH redraws at once: '%s'", got);
		} else {
			T_SKIP("TIOCSWINSZ not available on this pseudo-terminal");
		}
		close(sl);
	} else {
		T_SKIP("no pseudo-terminal here");
	}
	if (m >= 0)
		close(m);
	return t_done();
}
