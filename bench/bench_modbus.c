/*
 * bench_modbus.c: Modbus TCP load from libmodbus client threads.
 *
 * Throughput: for every case and client count, each of C threads (already
 * connected) does N requests back to back; requests/s = C*N / time from
 * the common start to the last thread's end. Every repetition runs every
 * target in turn (alternating the order), so daemon and baseline see the
 * same machine noise; the figure is the median over the repetitions and
 * the ratio is target / baseline.
 *
 *   bench_modbus --target daemon=PORT --target baseline=PORT
 *       [--case fc3:10:125 ...] [--clients 1,4,16] [--requests N]
 *       [--total N] [--repeat R] [--staller MS] [--latency] [--vs-all]
 *
 * --total N: N requests per run shared by the clients (at least 20 each),
 * for client counts up to 1000. --latency adds the p50 and p99 of every
 * request's round trip. --vs-all prints, besides the ratio to the last
 * target, the first target's ratio to every other one (name_vs_other).
 * With a PID, the target's peak RSS (VmHWM) is printed at the end.
 *
 * With --staller, one more client runs beside them: a PLC on a bad link
 * that sends each request's header, stalls MS milliseconds, then sends the
 * rest. A server that blocks in modbus_receive() stalls every client with
 * it; the figures get the suffix _stall.
 *
 * Load: C clients each polling every P ms (two FC 4 reads of 125 from
 * input 0), for S seconds, while the CPU time of the watched processes
 * is sampled (/proc/PID/task/N/schedstat for the total, /proc/PID/stat
 * utime and stime for the kernel's share); before it, I seconds with the
 * clients connected but silent.
 *
 *   bench_modbus --load --port PORT --clients 16 --period-ms 10
 *       --seconds S [--idle-seconds I] --watch daemon=PID --watch mock=PID
 */
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <modbus.h>

#include "bench.h"

#define MAX_TARGETS 4
#define MAX_CASES   8
#define MAX_CLIENTS 1024
#define MAX_COUNTS  8
#define MAX_REPEAT  64

struct target {
	char name[32];
	unsigned port;
	pid_t pid;
};

struct bcase {
	unsigned fc, addr, qty;
};

struct worker {
	pthread_t th;
	modbus_t *ctx;
	const struct bcase *c;
	unsigned requests;
	pthread_barrier_t *go;
	uint64_t end_ns;
	unsigned errors;
	int first_errno;
	double *rt_us;		/* throughput: each request's round trip */
	/* load mode */
	unsigned period_ms;
	uint64_t start_ns, stop_ns;
	double *lat_us;		/* per poll, both reads */
	size_t n_lat, cap_lat;
	unsigned late;		/* polls that started a period late */
};

static int
do_request(modbus_t *ctx, const struct bcase *c, uint16_t *regs,
    uint8_t *bits)
{
	switch (c->fc) {
	case 1:
		return modbus_read_bits(ctx, (int)c->addr, (int)c->qty, bits);
	case 2:
		return modbus_read_input_bits(ctx, (int)c->addr, (int)c->qty,
		    bits);
	case 3:
		return modbus_read_registers(ctx, (int)c->addr, (int)c->qty,
		    regs);
	case 4:
		return modbus_read_input_registers(ctx, (int)c->addr,
		    (int)c->qty, regs);
	case 16:
		return modbus_write_registers(ctx, (int)c->addr, (int)c->qty,
		    regs);
	default:
		errno = EINVAL;
		return -1;
	}
}

static void *
throughput_thread(void *arg)
{
	struct worker *w = arg;
	uint16_t regs[MODBUS_MAX_READ_REGISTERS];
	uint8_t bits[MODBUS_MAX_READ_BITS];
	unsigned i;

	for (i = 0; i < MODBUS_MAX_READ_REGISTERS; i++)
		regs[i] = (uint16_t)i;
	pthread_barrier_wait(w->go);
	for (i = 0; i < w->requests; i++) {
		uint64_t t0 = w->rt_us != NULL ? th_now_ns() : 0;

		if (do_request(w->ctx, w->c, regs, bits) == -1) {
			if (w->errors++ == 0)
				w->first_errno = errno;
		}
		if (w->rt_us != NULL)
			w->rt_us[i] = (double)(th_now_ns() - t0) / 1e3;
	}
	w->end_ns = th_now_ns();
	return NULL;
}

/* The stalling client: header, pause, rest, read the answer; until stop. */
struct staller {
	pthread_t th;
	unsigned port;
	unsigned stall_ms;
	volatile int stop;
	unsigned done;
};

static void *
staller_thread(void *arg)
{
	struct staller *st = arg;
	static const uint8_t req[12] = {0, 1, 0, 0, 0, 6, 1, 3, 0, 10, 0, 10};
	uint8_t rsp[64];
	struct timespec ts = {(time_t)(st->stall_ms / 1000),
	    (long)(st->stall_ms % 1000) * 1000000L};
	int fd = th_connect((uint16_t)st->port);

	if (fd == -1)
		return NULL;
	while (!st->stop) {
		if (th_write_full(fd, req, 7) == -1)
			break;
		nanosleep(&ts, NULL);
		if (th_write_full(fd, req + 7, 5) == -1 ||
		    th_read_full(fd, rsp, 9 + 20) == -1)
			break;
		st->done++;
	}
	close(fd);
	return NULL;
}

/*
 * One run: requests/s, or -1 when a connection or request failed; *cpu_us
 * gets the server's CPU microseconds per request (0 without a PID).
 */
static double
run_throughput(const struct target *t, const struct bcase *c,
    unsigned clients, unsigned requests, unsigned stall_ms, double *cpu_us,
    double *p50, double *p99)
{
	static struct worker w[MAX_CLIENTS];
	struct staller st;
	double *all = NULL;
	pthread_barrier_t go;
	uint64_t start, end = 0, cpu0 = 0, cpu1 = 0;
	unsigned i, errors = 0;
	double rate;

	memset(w, 0, sizeof(w));
	pthread_barrier_init(&go, NULL, clients + 1);
	for (i = 0; i < clients; i++) {
		w[i].ctx = th_modbus_connect((uint16_t)t->port, 2000);
		if (w[i].ctx == NULL) {
			fprintf(stderr, "bench_modbus: %s: cannot connect to "
			    "port %u\n", t->name, t->port);
			exit(1);
		}
		w[i].c = c;
		w[i].requests = requests;
		w[i].go = &go;
	}
	if (p50 != NULL) {
		all = calloc((size_t)clients * requests, sizeof(double));
		if (all == NULL)
			exit(1);
		for (i = 0; i < clients; i++)
			w[i].rt_us = all + (size_t)i * requests;
	}
	memset(&st, 0, sizeof(st));
	st.port = t->port;
	st.stall_ms = stall_ms;
	if (stall_ms > 0)
		pthread_create(&st.th, NULL, staller_thread, &st);
	for (i = 0; i < clients; i++)
		pthread_create(&w[i].th, NULL, throughput_thread, &w[i]);
	if (t->pid > 0)
		cpu0 = bn_proc_cpu_ns(t->pid);
	start = th_now_ns();
	pthread_barrier_wait(&go);
	for (i = 0; i < clients; i++) {
		pthread_join(w[i].th, NULL);
		if (w[i].end_ns > end)
			end = w[i].end_ns;
	}
	if (t->pid > 0)
		cpu1 = bn_proc_cpu_ns(t->pid);
	if (stall_ms > 0) {
		st.stop = 1;
		pthread_join(st.th, NULL);
	}
	for (i = 0; i < clients; i++) {
		if (w[i].errors > 0) {
			fprintf(stderr, "bench_modbus: %s fc%u: %u errors (%s)\n",
			    t->name, c->fc, w[i].errors,
			    modbus_strerror(w[i].first_errno));
			errors += w[i].errors;
		}
		modbus_close(w[i].ctx);
		modbus_free(w[i].ctx);
	}
	pthread_barrier_destroy(&go);
	if (all != NULL) {
		*p50 = bn_quantile(all, (size_t)clients * requests, 0.50);
		*p99 = bn_quantile(all, (size_t)clients * requests, 0.99);
		free(all);
	}
	if (errors > 0)
		return -1.0;
	rate = (double)clients * requests / ((double)(end - start) / 1e9);
	*cpu_us = (double)(cpu1 - cpu0) / 1e3 / ((double)clients * requests);
	return rate;
}

static const char *
case_label(const struct bcase *c, char *buf, size_t len)
{
	const char *what = c->fc == 1 ? "coils" : c->fc == 2 ? "di" :
	    c->fc == 16 ? "wr" : "regs";

	snprintf(buf, len, "fc%u_%u%s", c->fc, c->qty, what);
	return buf;
}

/* The first target against every other one: name_vs_other lines. */
static void
throughput_vs(const char *base, const struct target *tg, size_t n_tg,
    const double *v, const char *unit, bool have_pid)
{
	char name[128];
	size_t t;

	for (t = 1; t < n_tg; t++) {
		if (have_pid && (tg[0].pid <= 0 || tg[t].pid <= 0))
			continue;
		if (v[t] <= 0)
			continue;
		snprintf(name, sizeof(name), "%s_%s_vs_%s", base, tg[0].name,
		    tg[t].name);
		bn_figure(name, v[0], unit, v[0] / v[t]);
	}
}

static int
throughput_main(struct target *tg, size_t n_tg, struct bcase *cs, size_t n_cs,
    unsigned *counts, size_t n_counts, unsigned requests, unsigned total,
    unsigned repeat, unsigned stall_ms, bool latency, bool vs_all)
{
	const char *sfx = stall_ms > 0 ? "_stall" : "";
	double res[MAX_TARGETS][MAX_REPEAT], med[MAX_TARGETS];
	double cpu[MAX_TARGETS][MAX_REPEAT], cmed[MAX_TARGETS];
	double l50[MAX_TARGETS][MAX_REPEAT], m50[MAX_TARGETS];
	double l99[MAX_TARGETS][MAX_REPEAT], m99[MAX_TARGETS];
	char label[32], name[128], base[96];
	size_t ci, k, t, r;
	unsigned per;

	for (ci = 0; ci < n_cs; ci++)
		for (k = 0; k < n_counts; k++) {
			for (r = 0; r < repeat; r++)
				for (t = 0; t < n_tg; t++) {
					/* alternate the order between runs */
					size_t ti = r % 2 == 0 ? t :
					    n_tg - 1 - t;

					per = total == 0 ? requests :
					    total / counts[k] < 20 ? 20 :
					    total / counts[k];
					res[ti][r] = run_throughput(&tg[ti],
					    &cs[ci], counts[k], per,
					    stall_ms, &cpu[ti][r],
					    latency ? &l50[ti][r] : NULL,
					    latency ? &l99[ti][r] : NULL);
					if (res[ti][r] < 0)
						return 1;
				}
			for (t = 0; t < n_tg; t++) {
				med[t] = bn_median(res[t], repeat);
				cmed[t] = bn_median(cpu[t], repeat);
				m50[t] = latency ? bn_median(l50[t], repeat) : 0;
				m99[t] = latency ? bn_median(l99[t], repeat) : 0;
			}
			case_label(&cs[ci], label, sizeof(label));
			/* the last target is the baseline */
			for (t = 0; t < n_tg; t++) {
				snprintf(name, sizeof(name), "modbus_%s_%uc%s_%s",
				    label, counts[k], sfx, tg[t].name);
				bn_figure(name, med[t], "req/s",
				    med[t] / med[n_tg - 1]);
			}
			for (t = 0; t < n_tg; t++) {
				if (tg[t].pid <= 0)
					continue;
				snprintf(name, sizeof(name),
				    "modbus_%s_%uc%s_%s_cpu", label, counts[k],
				    sfx, tg[t].name);
				bn_figure(name, cmed[t], "us/req",
				    tg[n_tg - 1].pid > 0 && cmed[n_tg - 1] > 0 ?
				    cmed[t] / cmed[n_tg - 1] : -1);
			}
			for (t = 0; latency && t < n_tg; t++) {
				snprintf(name, sizeof(name), "modbus_%s_%uc%s_%s_p50",
				    label, counts[k], sfx, tg[t].name);
				bn_figure(name, m50[t], "us", m50[t] / m50[n_tg - 1]);
				snprintf(name, sizeof(name), "modbus_%s_%uc%s_%s_p99",
				    label, counts[k], sfx, tg[t].name);
				bn_figure(name, m99[t], "us", m99[t] / m99[n_tg - 1]);
			}
			if (!vs_all || n_tg < 3)
				continue;
			snprintf(base, sizeof(base), "modbus_%s_%uc%s", label,
			    counts[k], sfx);
			throughput_vs(base, tg, n_tg, med, "req/s", false);
			snprintf(name, sizeof(name), "%s_cpu", base);
			throughput_vs(name, tg, n_tg, cmed, "us/req", true);
			if (latency) {
				snprintf(name, sizeof(name), "%s_p99", base);
				throughput_vs(name, tg, n_tg, m99, "us", false);
			}
		}
	for (t = 0; t < n_tg; t++) {
		long kb = tg[t].pid > 0 ? th_proc_vm_kb(tg[t].pid, "VmHWM") : -1;

		if (kb < 0)
			continue;
		snprintf(name, sizeof(name), "modbus_peak_rss_%s", tg[t].name);
		bn_figure(name, (double)kb, "kB", -1);
	}
	return 0;
}

/* ---- load ---- */

static void
ts_add_ns(struct timespec *ts, uint64_t ns)
{
	uint64_t t = (uint64_t)ts->tv_sec * 1000000000u + (uint64_t)ts->tv_nsec +
	    ns;

	ts->tv_sec = (time_t)(t / 1000000000u);
	ts->tv_nsec = (long)(t % 1000000000u);
}

static void *
load_thread(void *arg)
{
	struct worker *w = arg;
	uint16_t regs[MODBUS_MAX_READ_REGISTERS];
	struct timespec next;
	uint64_t period = (uint64_t)w->period_ms * 1000000u, t0, t1;

	pthread_barrier_wait(w->go);
	next.tv_sec = (time_t)(w->start_ns / 1000000000u);
	next.tv_nsec = (long)(w->start_ns % 1000000000u);
	while (th_now_ns() < w->stop_ns) {
		t0 = th_now_ns();
		if (modbus_read_input_registers(w->ctx, 0, 125, regs) == -1 ||
		    modbus_read_input_registers(w->ctx, 125, 125, regs) == -1) {
			if (w->errors++ == 0)
				w->first_errno = errno;
		}
		t1 = th_now_ns();
		if (w->n_lat < w->cap_lat)
			w->lat_us[w->n_lat++] = (double)(t1 - t0) / 1e3;
		ts_add_ns(&next, period);
		if ((uint64_t)next.tv_sec * 1000000000u +
		    (uint64_t)next.tv_nsec < t1) {
			/* behind: start again from now */
			w->late++;
			next.tv_sec = (time_t)(t1 / 1000000000u);
			next.tv_nsec = (long)(t1 % 1000000000u);
			continue;
		}
		while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next,
		    NULL) == EINTR)
			;
	}
	return NULL;
}

static int
load_main(const struct target *port, struct target *watch, size_t n_watch,
    unsigned clients, unsigned period_ms, unsigned seconds,
    unsigned idle_seconds)
{
	static struct worker w[MAX_CLIENTS];
	pthread_barrier_t go;
	double cpu0[MAX_TARGETS], cpu1[MAX_TARGETS], idle[MAX_TARGETS];
	double us0[MAX_TARGETS], us1[MAX_TARGETS], sy0[MAX_TARGETS],
	    sy1[MAX_TARGETS];
	double *all, wall, expected;
	size_t i, n_all = 0;
	unsigned errors = 0, late = 0;
	uint64_t t_idle0, t0, t1;
	char name[192];

	memset(w, 0, sizeof(w));
	pthread_barrier_init(&go, NULL, clients + 1);
	for (i = 0; i < clients; i++) {
		w[i].ctx = th_modbus_connect((uint16_t)port->port, 2000);
		if (w[i].ctx == NULL) {
			fprintf(stderr, "bench_modbus: cannot connect to %u\n",
			    port->port);
			return 1;
		}
		w[i].go = &go;
		w[i].period_ms = period_ms;
		w[i].cap_lat = (size_t)seconds * 1000u / period_ms + 16;
		w[i].lat_us = calloc(w[i].cap_lat, sizeof(double));
	}
	/* feed only: clients connected, silent */
	if (idle_seconds > 0) {
		t_idle0 = th_now_ns();
		for (i = 0; i < n_watch; i++)
			cpu0[i] = (double)bn_proc_cpu_ns(watch[i].pid) / 1e9;
		th_sleep_ms(idle_seconds * 1000);
		wall = (double)(th_now_ns() - t_idle0) / 1e9;
		for (i = 0; i < n_watch; i++)
			idle[i] = 100.0 * ((double)bn_proc_cpu_ns(
			    watch[i].pid) / 1e9 - cpu0[i]) / wall;
		for (i = 0; i < n_watch; i++) {
			snprintf(name, sizeof(name), "load_feedonly_cpu_%s",
			    watch[i].name);
			bn_figure(name, idle[i], "%cpu", idle[n_watch - 1] > 0 ?
			    idle[i] / idle[n_watch - 1] : -1);
		}
	}
	for (i = 0; i < clients; i++)
		pthread_create(&w[i].th, NULL, load_thread, &w[i]);
	t0 = th_now_ns() + 20000000u;	/* threads start together */
	for (i = 0; i < clients; i++) {
		/* stagger the clients over one period, as PLCs would be */
		w[i].start_ns = t0 + (uint64_t)period_ms * 1000000u * i / clients;
		w[i].stop_ns = t0 + (uint64_t)seconds * 1000000000u;
	}
	pthread_barrier_wait(&go);
	{
		struct timespec ts = {(time_t)(t0 / 1000000000u),
		    (long)(t0 % 1000000000u)};

		while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts,
		    NULL) == EINTR)
			;
	}
	for (i = 0; i < n_watch; i++) {
		cpu0[i] = (double)bn_proc_cpu_ns(watch[i].pid) / 1e9;
		bn_proc_cpu_split(watch[i].pid, &us0[i], &sy0[i]);
	}
	for (i = 0; i < clients; i++)
		pthread_join(w[i].th, NULL);
	t1 = th_now_ns();
	for (i = 0; i < n_watch; i++) {
		cpu1[i] = (double)bn_proc_cpu_ns(watch[i].pid) / 1e9;
		bn_proc_cpu_split(watch[i].pid, &us1[i], &sy1[i]);
	}
	wall = (double)(t1 - t0) / 1e9;

	all = calloc((size_t)clients * w[0].cap_lat, sizeof(double));
	for (i = 0; i < clients; i++) {
		memcpy(all + n_all, w[i].lat_us, w[i].n_lat * sizeof(double));
		n_all += w[i].n_lat;
		errors += w[i].errors;
		late += w[i].late;
		modbus_close(w[i].ctx);
		modbus_free(w[i].ctx);
		free(w[i].lat_us);
	}
	for (i = 0; i < n_watch; i++) {
		double c = 100.0 * (cpu1[i] - cpu0[i]) / wall,
		    base = 100.0 * (cpu1[n_watch - 1] - cpu0[n_watch - 1]) /
		    wall;

		snprintf(name, sizeof(name), "load_cpu_%s", watch[i].name);
		bn_figure(name, c, "%cpu", base > 0 ? c / base : -1);
	}
	for (i = 0; i < n_watch; i++) {
		double u = us1[i] - us0[i], y = sy1[i] - sy0[i];

		snprintf(name, sizeof(name), "load_cpu_kernel_share_%s",
		    watch[i].name);
		bn_figure(name, u + y > 0 ? 100.0 * y / (u + y) : 0.0, "%", -1);
	}
	for (i = 0; i < n_watch; i++) {
		long hwm = th_proc_vm_kb(watch[i].pid, "VmHWM"),
		    base = th_proc_vm_kb(watch[n_watch - 1].pid, "VmHWM");

		snprintf(name, sizeof(name), "load_peak_rss_%s", watch[i].name);
		bn_figure(name, (double)hwm, "kB",
		    base > 0 ? (double)hwm / (double)base : -1);
	}
	expected = (double)clients * 1000.0 / period_ms;
	bn_figure("load_polls", (double)n_all / wall, "polls/s",
	    ((double)n_all / wall) / expected);
	bn_figure("load_poll_p50", bn_quantile(all, n_all, 0.50), "us", -1);
	bn_figure("load_poll_p99", bn_quantile(all, n_all, 0.99), "us", -1);
	bn_figure("load_poll_max", bn_quantile(all, n_all, 1.0), "us", -1);
	bn_figure("load_polls_late", (double)late, "polls", -1);
	free(all);
	pthread_barrier_destroy(&go);
	if (errors > 0) {
		fprintf(stderr, "bench_modbus: load: %u failed polls\n", errors);
		return 1;
	}
	return 0;
}

static void
usage(void)
{
	fprintf(stderr,
	    "usage: bench_modbus --target NAME=PORT ... [--case FC:ADDR:QTY ...]\n"
	    "           [--clients 1,4,16] [--requests N] [--repeat R] "
	    "[--staller MS]\n"
	    "           [--total N] [--latency] [--vs-all]\n"
	    "       bench_modbus --load --port PORT [--clients 16] "
	    "[--period-ms 10]\n"
	    "           [--seconds 30] [--idle-seconds 10] "
	    "--watch NAME=PID ...\n"
	    "The last target (and the last watched process) is the baseline.\n");
	exit(64);
}

static bool
parse_named(const char *s, struct target *t, bool watch)
{
	const char *eq = strchr(s, '=');
	char *end;
	size_t n;

	if (eq == NULL || eq == s)
		return false;
	n = (size_t)(eq - s);
	if (n >= sizeof(t->name))
		n = sizeof(t->name) - 1;
	memcpy(t->name, s, n);
	t->name[n] = '\0';
	t->port = (unsigned)strtoul(eq + 1, &end, 10);
	/* --target NAME=PORT[:PID], --watch NAME=PID */
	t->pid = 0;
	if (watch)
		t->pid = (pid_t)t->port;
	else if (*end == ':')
		t->pid = (pid_t)strtol(end + 1, NULL, 10);
	return true;
}

int
main(int argc, char **argv)
{
	struct target tg[MAX_TARGETS], watch[MAX_TARGETS], port;
	struct bcase cs[MAX_CASES];
	unsigned counts[MAX_COUNTS] = {1, 4, 16};
	size_t n_tg = 0, n_watch = 0, n_cs = 0, n_counts = 3, k;
	unsigned requests = 2000, repeat = 5, period_ms = 10, seconds = 30;
	unsigned idle_seconds = 0, load_clients = 16, stall_ms = 0, total = 0;
	bool load = false, clients_set = false, latency = false, vs_all = false;
	int i;

	memset(&port, 0, sizeof(port));
	for (i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;

		if (strcmp(a, "--load") == 0) {
			load = true;
			continue;
		}
		if (strcmp(a, "--latency") == 0) {
			latency = true;
			continue;
		}
		if (strcmp(a, "--vs-all") == 0) {
			vs_all = true;
			continue;
		}
		if (v == NULL)
			usage();
		i++;
		if (strcmp(a, "--target") == 0 && n_tg < MAX_TARGETS) {
			if (!parse_named(v, &tg[n_tg++], false))
				usage();
		} else if (strcmp(a, "--watch") == 0 && n_watch < MAX_TARGETS) {
			if (!parse_named(v, &watch[n_watch++], true))
				usage();
		} else if (strcmp(a, "--case") == 0 && n_cs < MAX_CASES) {
			if (sscanf(v, "fc%u:%u:%u", &cs[n_cs].fc, &cs[n_cs].addr,
			    &cs[n_cs].qty) != 3)
				usage();
			n_cs++;
		} else if (strcmp(a, "--clients") == 0) {
			n_counts = bn_parse_list(v, counts, MAX_COUNTS);
			clients_set = true;
		} else if (strcmp(a, "--requests") == 0)
			requests = (unsigned)strtoul(v, NULL, 10);
		else if (strcmp(a, "--total") == 0)
			total = (unsigned)strtoul(v, NULL, 10);
		else if (strcmp(a, "--repeat") == 0)
			repeat = (unsigned)strtoul(v, NULL, 10);
		else if (strcmp(a, "--port") == 0)
			port.port = (unsigned)strtoul(v, NULL, 10);
		else if (strcmp(a, "--period-ms") == 0)
			period_ms = (unsigned)strtoul(v, NULL, 10);
		else if (strcmp(a, "--seconds") == 0)
			seconds = (unsigned)strtoul(v, NULL, 10);
		else if (strcmp(a, "--idle-seconds") == 0)
			idle_seconds = (unsigned)strtoul(v, NULL, 10);
		else if (strcmp(a, "--staller") == 0)
			stall_ms = (unsigned)strtoul(v, NULL, 10);
		else
			usage();
	}
	for (k = 0; k < n_counts; k++)
		if (counts[k] < 1 || counts[k] > MAX_CLIENTS)
			usage();
	if (repeat < 1 || repeat > MAX_REPEAT || requests < 1 ||
	    period_ms < 1 || seconds < 1)
		usage();
	if (load) {
		if (clients_set)
			load_clients = counts[0];
		if (port.port == 0 || n_watch == 0)
			usage();
		return load_main(&port, watch, n_watch, load_clients, period_ms,
		    seconds, idle_seconds);
	}
	if (n_tg == 0)
		usage();
	if (n_cs == 0) {
		cs[0] = (struct bcase){3, 10, 125};
		n_cs = 1;
	}
	return throughput_main(tg, n_tg, cs, n_cs, counts, n_counts, requests,
	    total, repeat, stall_ms, latency, vs_all);
}
