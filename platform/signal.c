/* signal.c - SIGINT/SIGTERM as a polled flag.
 *
 * The handler does one thing, an async-signal-safe store to a lock-free
 * atomic int (C11 7.14.1.1 allows exactly this), so render workers on any
 * thread see it with plain atomic loads. SA_RESETHAND restores the default
 * action after the first signal: a second Ctrl-C kills a program that has
 * stopped polling, as a user expects. SA_RESTART keeps reads going. */
#define _POSIX_C_SOURCE 200809L
#include "plat.h"
#include <signal.h>
#include <stdatomic.h>
#include <string.h>

_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "the signal flag must be a lock-free atomic");

static atomic_int caught;

static void on_signal(int sig)
{
	atomic_store_explicit(&caught, sig, memory_order_relaxed);
}

void plat_interrupt_install(void)
{
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sa.sa_flags = SA_RESETHAND | SA_RESTART;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
}

int plat_interrupted(void)
{
	return atomic_load_explicit(&caught, memory_order_relaxed);
}

void plat_interrupt_clear(void)
{
	atomic_store_explicit(&caught, 0, memory_order_relaxed);
}
