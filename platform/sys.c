/* sys.c - clock, CPU count, threads and console output. */
#define _POSIX_C_SOURCE 200809L
#include "plat.h"
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>

double plat_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int plat_ncpu(void)
{
	long n = sysconf(_SC_NPROCESSORS_ONLN);
	return n < 1 ? 1 : (int)n;
}

#define PLAT_THREADS_MAX 256

struct thread_arg {
	plat_thread_fn fn;
	void *ctx;
	int index;
};

static void *thread_main(void *p)
{
	struct thread_arg *a = p;
	a->fn(a->ctx, a->index);
	return NULL;
}

int plat_threads_run(int n, plat_thread_fn fn, void *ctx)
{
	pthread_t th[PLAT_THREADS_MAX];
	struct thread_arg args[PLAT_THREADS_MAX];
	int started = 0;
	if (n > PLAT_THREADS_MAX)
		n = PLAT_THREADS_MAX;
	for (int i = 1; i < n; i++) {
		args[i] = (struct thread_arg){ fn, ctx, i };
		if (pthread_create(&th[i], NULL, thread_main, &args[i]) != 0)
			break;
		started = i;
	}
	fn(ctx, 0);
	for (int i = 1; i <= started; i++)
		pthread_join(th[i], NULL);
	return started + 1;
}

void plat_eprintf(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
}

void plat_printf(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vfprintf(stdout, fmt, ap);
	va_end(ap);
	fflush(stdout);
}

int plat_stderr_is_tty(void)
{
	return isatty(2);
}
