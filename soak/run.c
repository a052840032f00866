/*
 * run.c: the run's clock, its stop flags, the failures it records and
 * the random numbers every client draws from its own seed.
 */
#include "soak_int.h"

uint64_t t_start_us;

/* Seconds since the start, for the messages. */
double
t_rel(void)
{
	return (double)(th_now_us() - t_start_us) / 1e6;
}


void
rng_seed(struct rng *r, uint64_t seed)
{
	r->s = seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
	if (r->s == 0)
		r->s = 1;
}

uint32_t
rng_next(struct rng *r)
{
	uint64_t x = r->s;

	x ^= x >> 12;
	x ^= x << 25;
	x ^= x >> 27;
	r->s = x;
	return (uint32_t)((x * 0x2545F4914F6CDD1Dull) >> 32);
}

/* Uniform in lo..hi, both included. */
unsigned
rng_range(struct rng *r, unsigned lo, unsigned hi)
{
	if (hi <= lo)
		return lo;
	return lo + rng_next(r) % (hi - lo + 1u);
}

atomic_int g_stop;	/* the run is over (or aborted) */
atomic_ullong g_t_end_ms;	/* when the run is to end */
atomic_ullong g_hup_ms;		/* when the last SIGHUP was sent */
atomic_int g_abort;	/* stop at once: a child died */
atomic_int g_healthy;	/* no fault active, recovery confirmed */
atomic_uint g_epoch;	/* bumped whenever a fault is applied */
volatile sig_atomic_t g_signalled;

static pthread_mutex_t fail_mu = PTHREAD_MUTEX_INITIALIZER;
char fail_msgs[MAX_FAIL_MSGS][300];
unsigned n_fail_msgs;
atomic_uint n_fail;

/* Records an assertion that failed; the run goes on, the verdict is FAIL. */
void
failf(const char *fmt, ...)
{
	char msg[280];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	atomic_fetch_add(&n_fail, 1);
	pthread_mutex_lock(&fail_mu);
	if (n_fail_msgs < MAX_FAIL_MSGS)
		snprintf(fail_msgs[n_fail_msgs++], sizeof(fail_msgs[0]),
		    "[%8.3f] %s", t_rel(), msg);
	pthread_mutex_unlock(&fail_mu);
	fprintf(stderr, "soak: [%8.3f] FAIL: %s\n", t_rel(), msg);
}

void
note(int level, const char *fmt, ...)
{
	char msg[400];
	va_list ap;

	if (O.verbose < level)
		return;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	fprintf(stderr, "soak: [%8.3f] %s\n", t_rel(), msg);
}

bool
running(void)
{
	return !atomic_load(&g_stop) && !atomic_load(&g_abort);
}

/* The read-back window was clean: healthy then and now, no fault between. */
bool
window_clean(bool healthy_then, unsigned epoch_then)
{
	return healthy_then && atomic_load(&g_healthy) &&
	    atomic_load(&g_epoch) == epoch_then;
}
