/* th_time.c: monotonic time, sleeps and bounded waits (harness.h). */
#include <errno.h>
#include <time.h>

#include "harness.h"

uint64_t
th_now_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

uint64_t
th_now_us(void)
{
	return th_now_ns() / 1000u;
}

uint64_t
th_now_ms(void)
{
	return th_now_ns() / 1000000u;
}

void
th_sleep_ms(unsigned ms)
{
	struct timespec ts = {(time_t)(ms / 1000),
	    (long)(ms % 1000) * 1000000L};

	while (nanosleep(&ts, &ts) == -1 && errno == EINTR)
		;
}

bool
th_wait(bool (*cond)(void *), void *arg, unsigned timeout_ms)
{
	uint64_t end = th_now_ms() + timeout_ms;

	for (;;) {
		if (cond(arg))
			return true;
		if (th_now_ms() >= end)
			return false;
		th_sleep_ms(5);
	}
}
