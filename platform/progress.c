/* progress.c - a one-line progress bar on stderr, only on a terminal.
 *
 *   [##########----------]  50.0%   12.34 Mrays/s   0:42 left
 *
 * Drawn with a carriage return and erase-to-end-of-line, so the line is
 * rewritten in place; nothing at all when stderr is a pipe or file (logs stay
 * clean). Redraws are limited to ~10 per second so a fast loop costs nothing.
 * The caller (one thread) handles --quiet. */
#define _POSIX_C_SOURCE 200809L
#include "plat.h"
#include <stdio.h>
#include <unistd.h>

#define BAR_CELLS 24

static double last_draw = -1.0;
static int drawn;

int plat_progress_format(char *buf, size_t cap, double fraction, double mrays_per_s,
			 double seconds_left)
{
	if (!(fraction >= 0.0))
		fraction = 0.0;
	if (fraction > 1.0)
		fraction = 1.0;
	char bar[BAR_CELLS + 1];
	int full = (int)(fraction * BAR_CELLS + 1e-9);
	for (int i = 0; i < BAR_CELLS; i++)
		bar[i] = i < full ? '#' : '-';
	bar[BAR_CELLS] = '\0';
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
	int n = snprintf(buf, cap, "[%s] %5.1f%%  %8.2f Mrays/s  %s", bar, 100.0 * fraction,
			 mrays_per_s >= 0.0 ? mrays_per_s : 0.0, left);
	return n < 0 ? 0 : n;
}

void plat_progress(double fraction, double mrays_per_s, double seconds_left)
{
	if (!isatty(2))
		return;
	double now = plat_now();
	if (fraction < 1.0 && last_draw >= 0.0 && now - last_draw < 0.1)
		return;
	last_draw = now;
	char line[160];
	plat_progress_format(line, sizeof line, fraction, mrays_per_s, seconds_left);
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
