/* progress.c - a one-line progress bar on stderr, only on a terminal.
 *
 *   [##########----------]  50.0%   12.34 Mrays/s    64 spp   0:42 left
 *
 * Drawn with a carriage return and erase-to-end-of-line, so the line is
 * rewritten in place; nothing at all when stderr is a pipe or file (logs stay
 * clean). Redraws are limited to ~10 per second so a fast loop costs nothing.
 * The line fits the terminal's width (TIOCGWINSZ at each draw; a SIGWINCH
 * draws at once): the bar shrinks first, then the rate, the spp and the time
 * left are dropped, so an update never wraps. The caller (one thread)
 * handles --quiet. */
#define _POSIX_C_SOURCE 200809L
#include "plat.h"
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

#define BAR_CELLS 24

#define BAR_MIN 4

static double last_draw = -1.0;
static int drawn;
static volatile sig_atomic_t resized;
static int winch_installed;

static void on_winch(int sig)
{
	(void)sig;
	resized = 1;
}

int plat_progress_format(char *buf, size_t cap, double fraction, double mrays_per_s,
			 double seconds_left)
{
	return plat_progress_fit(buf, cap, 0, fraction, mrays_per_s, seconds_left, -1);
}

int plat_progress_fit(char *buf, size_t cap, int cols, double fraction, double mrays_per_s,
		      double seconds_left, int spp)
{
	if (!(fraction >= 0.0))
		fraction = 0.0;
	if (fraction > 1.0)
		fraction = 1.0;
	char left[32];
	if (seconds_left >= 0.0 && seconds_left < 360000.0) {
		long s = (long)(seconds_left + 0.5);
		if (s >= 3600)
			snprintf(left, sizeof left, "%ld:%02ld:%02ld left", s / 3600, s / 60 % 60, s % 60);
		else
			snprintf(left, sizeof left, "%ld:%02ld left", s / 60, s % 60);
	} else {
		snprintf(left, sizeof left, "--:-- left");
	}
	char pct[16], rate[32], samples[24];
	snprintf(pct, sizeof pct, "%5.1f%%", 100.0 * fraction);
	snprintf(rate, sizeof rate, "  %8.2f Mrays/s", mrays_per_s >= 0.0 ? mrays_per_s : 0.0);
	if (spp >= 0)
		snprintf(samples, sizeof samples, "  %5d spp", spp);
	else
		samples[0] = '\0';
	char tail[40];
	snprintf(tail, sizeof tail, "  %s", left);
	/* what fits in cols - 1 (the last column would wrap on some terminals):
	 * drop the pieces of least use first, then shrink the bar */
	const char *parts[3] = { rate, samples, tail };
	int room = cols > 0 ? cols - 1 : 1 << 20;
	int len = (int)(strlen(pct) + strlen(rate) + strlen(samples) + strlen(tail));
	for (int k = 0; k < 3 && len + 2 + BAR_MIN > room; k++) {
		len -= (int)strlen(parts[k]);
		parts[k] = "";
	}
	int cells = room - len - 3;   /* "[", "] " */
	if (cells > BAR_CELLS)
		cells = BAR_CELLS;
	char bar[BAR_CELLS + 4];
	if (cells >= BAR_MIN) {
		int full = (int)(fraction * cells + 1e-9);
		bar[0] = '[';
		for (int i = 0; i < cells; i++)
			bar[1 + i] = i < full ? '#' : '-';
		bar[1 + cells] = ']';
		bar[2 + cells] = ' ';
		bar[3 + cells] = '\0';
	} else {
		bar[0] = '\0';
	}
	int n = snprintf(buf, cap, "%s%s%s%s%s", bar, pct, parts[0], parts[1], parts[2]);
	if (n < 0)
		return 0;
	if (cols > 0 && n > room && room >= 0 && (size_t)room < cap) {
		buf[room] = '\0';   /* a terminal narrower than the percentage */
		n = room;
	}
	return n < (int)cap ? n : (int)cap - 1;
}

/* The terminal's columns, 80 when it does not say. */
static int term_cols(void)
{
	struct winsize ws;
	if (ioctl(2, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0)
		return ws.ws_col;
	return 80;
}

void plat_progress(double fraction, double mrays_per_s, double seconds_left, int spp)
{
	if (!isatty(2))
		return;
	if (!winch_installed) {
		struct sigaction sa;
		memset(&sa, 0, sizeof sa);
		sa.sa_handler = on_winch;
		sigemptyset(&sa.sa_mask);
		sa.sa_flags = SA_RESTART;
		sigaction(SIGWINCH, &sa, NULL);
		winch_installed = 1;
	}
	double now = plat_now();
	if (fraction < 1.0 && !resized && last_draw >= 0.0 && now - last_draw < 0.1)
		return;
	resized = 0;
	last_draw = now;
	char line[160];
	plat_progress_fit(line, sizeof line, term_cols(), fraction, mrays_per_s, seconds_left, spp);
	fprintf(stderr, "\r%s\033[K", line);
	fflush(stderr);
	drawn = 1;
}

void plat_progress_done(void)
{
	if (drawn && isatty(2)) {
		fputs("\r\033[K", stderr);
		fflush(stderr);
	}
	drawn = 0;
	last_draw = -1.0;
}
