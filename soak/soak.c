/*
 * soak.c: the fault soak of jakabridge, end to end.
 *
 * Starts jaka-mock (with its control port) and jakabridged as child
 * processes on free loopback ports, then for --seconds runs at once:
 *
 *   - N normal Modbus clients (readers.c) reading status blocks and
 *     toggling their own cabinet DO coils, checking the read-back;
 *   - one mailbox client (mailbox.c) submitting commands and checking
 *     that every seq ends exactly once;
 *   - the slow client, the slowloris share and the malformed client
 *     (slow.c), which none of the above may notice;
 *   - a fault injector on the mock's control port (faults.c) that
 *     applies a random fault every 1-3 s, clears it, and measures how
 *     long the bridge takes to show the mock's true state again;
 *   - a sampler of the daemon's VmRSS and open descriptors (resources.c);
 *   - a TLS share (tls.c): Modbus/TCP Security clients, SIGHUP included.
 *
 * It prints the figures and PASS or FAIL; the exit status is 0 on PASS,
 * 1 on FAIL, 2 when it could not start. See soak/README.md; the files
 * share soak_int.h, and tests/lib/harness.h (time, sockets, children,
 * libmodbus clients) with the tests and the benchmarks.
 */
#include "soak_int.h"

/* What the run leaves for the figures. */
struct outcome {
	uint64_t t_run0;		/* when the clients started, ms */
	bool daemon_alive, daemon_exit_ok;
	uint64_t stop_ms;		/* SIGTERM to exit */
	struct hist *all;		/* every normal client's latencies */
	struct cstats tot;
	uint16_t dreg[4];		/* bridge.modbus_requests, _exceptions */
	uint16_t lreg[6];		/* evictions, frame timeouts, refusals */
	char mstats[400];		/* the mock's stats line */
};

static void
on_signal(int sig)
{
	(void)sig;
	g_signalled = 1;
}

/* --workdir, or a fresh directory under $TMPDIR; -1 when none. */
static int
workdir_make(void)
{
	const char *tmp = getenv("TMPDIR");

	if (O.workdir != NULL) {
		snprintf(g_workdir, sizeof(g_workdir), "%s", O.workdir);
		mkdir(g_workdir, 0755);
		O.keep = true;
		return 0;
	}
	snprintf(g_workdir, sizeof(g_workdir), "%s/jbsoak.XXXXXX",
	    tmp != NULL && *tmp ? tmp : "/tmp");
	if (mkdtemp(g_workdir) == NULL) {
		perror("soak: mkdtemp");
		return -1;
	}
	return 0;
}

/* The mock, then the daemon, until the bridge says it is ready. */
static int
children_start(void)
{
	printf("soak: %u s, seed %lu, %u clients, feed %u ms, work dir %s\n",
	    O.seconds, O.seed, O.clients, O.feed_period_ms, g_workdir);
	printf("soak: daemon %s%s%s\n", O.wrapper ? O.wrapper : "",
	    O.wrapper ? " " : "", O.daemon);
	fflush(stdout);
	if (start_mock() == -1)
		return -1;
	if (start_daemon() == -1 || wait_ready() == -1) {
		fprintf(stderr, "soak: the bridge did not come up within %u "
		    "ms\n", O.ready_ms);
		return -1;
	}
	printf("soak: mock pid %d (commands %u, feed %u, control %u), daemon "
	    "pid %d (Modbus %u), up after %.1f s\n", (int)g_mock_pid,
	    g_cmd_port, g_feed_port, g_ctl_port, (int)g_daemon_pid,
	    g_mb_port, t_rel());
	fflush(stdout);
	return 0;
}

/* Every client and the injector, powered and enabled, then started. */
static int
clients_start(struct outcome *out)
{
	atomic_store(&g_healthy, 1);
	if (readers_setup() == -1 || mbx_setup() == -1 || inj_setup() == -1)
		return -1;
	mbx_power_enable();
	out->t_run0 = th_now_ms();
	atomic_store(&g_t_end_ms, out->t_run0 + (uint64_t)O.seconds * 1000u);
	readers_start();
	mbx_start();
	slow_start();
	inj_start();
	if (tls_start() == -1)
		failf("tls: cannot set up the clients' context");
	return 0;
}

static void
progress_line(void)
{
	char mbx[160];
	long rss, fds;

	mbx_progress(mbx, sizeof(mbx));
	resources_last(&rss, &fds);
	printf("soak: [%5.0f s] requests %llu (late %llu, unanswered %llu), "
	    "%s, faults %llu, rss %ld KiB, fds %ld, failures %u\n", t_rel(),
	    (unsigned long long)atomic_load(&g_answered),
	    (unsigned long long)atomic_load(&g_late),
	    (unsigned long long)atomic_load(&g_unanswered), mbx,
	    inj_injected(), rss, fds, atomic_load(&n_fail));
	fflush(stdout);
}

/* Until the end (or a signal, or a child's death): samples, progress. */
static void
watch(struct outcome *out)
{
	uint64_t t_end = atomic_load(&g_t_end_ms);
	uint64_t next_sample = th_now_ms();
	uint64_t next_progress = th_now_ms() + O.progress_s * 1000u;

	while (th_now_ms() < t_end && !g_signalled && !atomic_load(&g_abort)) {
		if (th_now_ms() >= next_sample) {
			next_sample += O.sample_ms;
			if (!child_alive(g_daemon_pid, "jakabridged")) {
				out->daemon_alive = false;
				g_daemon_pid = -1;
				atomic_store(&g_abort, 1);
				break;
			}
			if (!child_alive(g_mock_pid, "jaka-mock")) {
				g_mock_pid = -1;
				atomic_store(&g_abort, 1);
				break;
			}
			take_sample();
		}
		if (th_now_ms() >= next_progress) {
			next_progress += O.progress_s * 1000u;
			progress_line();
		}
		th_sleep_ms(50);
	}
	if (g_signalled)
		failf("interrupted by a signal");
}

/* Stops and joins the clients; the counters and the clients' totals. */
static void
clients_stop(struct outcome *out)
{
	struct mbc *cs[MAX_CLIENTS + 2];
	unsigned i, nc;

	atomic_store(&g_stop, 1);
	readers_join();
	mbx_join();
	slow_join();
	inj_join();
	tls_join();
	inj_counters(out->dreg, out->lreg, out->mstats, sizeof(out->mstats));
	if (g_daemon_pid != -1) {
		take_sample();
		if (!child_alive(g_daemon_pid, "jakabridged")) {
			out->daemon_alive = false;
			g_daemon_pid = -1;
		}
	}
	nc = readers_clients(cs);
	cs[nc++] = mbx_client();
	cs[nc++] = inj_client();
	for (i = 0; i < nc; i++) {
		hist_merge(out->all, cs[i]->h);
		out->tot.answered += cs[i]->st.answered;
		out->tot.late += cs[i]->st.late;
		out->tot.unanswered += cs[i]->st.unanswered;
		out->tot.exceptions += cs[i]->st.exceptions;
		out->tot.conn_errors += cs[i]->st.conn_errors;
		out->tot.bad_data += cs[i]->st.bad_data;
	}
	for (i = 0; i < nc; i++)
		mbc_free(cs[i]);
}

/* The daemon: SIGTERM, bounded, exit status 0. Then the mock. */
static void
children_stop(struct outcome *out)
{
	uint64_t t0;
	int status = 0;

	if (g_daemon_pid != -1) {
		t0 = th_now_ms();
		kill(g_daemon_pid, SIGTERM);
		if (th_wait_exit(g_daemon_pid, O.stop_ms, &status) == 0) {
			out->stop_ms = th_now_ms() - t0;
			if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
				out->daemon_exit_ok = true;
			else if (WIFEXITED(status))
				failf("jakabridged exited with status %d on "
				    "SIGTERM", WEXITSTATUS(status));
			else
				failf("jakabridged died of signal %d on SIGTERM",
				    WTERMSIG(status));
		} else {
			failf("jakabridged still runs %u ms after SIGTERM",
			    O.stop_ms);
			kill(g_daemon_pid, SIGKILL);
			th_wait_exit(g_daemon_pid, 5000, &status);
		}
	}
	if (g_mock_pid != -1)
		th_stop(g_mock_pid, 3000);
}

/* The requests and latency lines. */
static unsigned long long
requests_report(const struct outcome *out)
{
	const struct cstats *t = &out->tot;
	uint64_t slow, bad;
	unsigned long long answered;

	slow_answered(&slow, &bad);
	answered = t->answered + slow + bad;
	printf("requests:  %llu answered (normal %llu, slow %llu, "
	    "malformed %llu); daemon counted %u requests, %u "
	    "exceptions\n", answered, (unsigned long long)t->answered,
	    (unsigned long long)slow, (unsigned long long)bad,
	    (unsigned)out->dreg[0] << 16 | out->dreg[1],
	    (unsigned)out->dreg[2] << 16 | out->dreg[3]);
	printf("latency:   p50 %.2f ms, p99 %.2f ms, p99.9 %.2f ms, max "
	    "%.2f ms (bound %u ms); late %llu, unanswered %llu, "
	    "exceptions %llu, bad responses %llu, connection errors "
	    "%llu\n", (double)hist_quantile(out->all, 0.5) / 1000.0,
	    (double)hist_quantile(out->all, 0.99) / 1000.0,
	    (double)hist_quantile(out->all, 0.999) / 1000.0,
	    (double)out->all->max_us / 1000.0, O.latency_ms,
	    (unsigned long long)t->late, (unsigned long long)t->unanswered,
	    (unsigned long long)t->exceptions,
	    (unsigned long long)t->bad_data,
	    (unsigned long long)t->conn_errors);
	return answered;
}

/* Every figure, in the order soak/README.md describes them. */
static void
figures(const struct outcome *out)
{
	unsigned long long answered;
	uint64_t dout_checked, dout_bad;

	printf("\n==== jakabridge soak: %.1f s of faults, seed %lu ====\n",
	    (double)(th_now_ms() - out->t_run0) / 1000.0, O.seed);
	answered = requests_report(out);
	mbx_dout(&dout_checked, &dout_bad);
	readers_report(dout_checked, dout_bad);
	mbx_report();
	inj_report(out->mstats);
	logs_report();
	slow_report(out->lreg, O.seconds >= 15 && out->daemon_alive &&
	    !atomic_load(&g_abort));
	tls_report();
	resources_report();
	printf("daemon:    %s at the end; SIGTERM: %s in %llu ms "
	    "(bound %u ms)\n", out->daemon_alive ? "alive" : "NOT alive",
	    out->daemon_exit_ok ? "exit 0" : "NOT a clean exit",
	    (unsigned long long)out->stop_ms, O.stop_ms);
	if (answered < O.min_requests)
		failf("only %llu requests answered, %lu wanted", answered,
		    O.min_requests);
	if (!out->daemon_alive)
		failf("the daemon did not survive the run");
	if (!mbx_submitted_any())
		failf("no mailbox command was submitted");
	if (inj_injected() == 0)
		failf("no fault was injected");
}

/* PASS or FAIL, the failures, and the work directory kept or removed. */
static bool
verdict(void)
{
	const char *files[] = {"daemon.log", "mock.log", "ports",
	    "jakabridge.json", "mailbox.csv", "faults.csv"};
	bool pass = atomic_load(&n_fail) == 0;
	char path[300];
	unsigned i;

	if (!pass) {
		printf("failures:  %u\n", atomic_load(&n_fail));
		for (i = 0; i < n_fail_msgs; i++)
			printf("  %s\n", fail_msgs[i]);
		snprintf(path, sizeof(path), "%s/daemon.log", g_workdir);
		fflush(stdout);
		fprintf(stderr, "soak: last lines of %s:\n", path);
		print_tail(path, 30);
	}
	printf("RESULT: %s\n", pass ? "PASS" : "FAIL");
	if (!pass || O.keep) {
		printf("soak: logs and config kept in %s\n", g_workdir);
		return pass;
	}
	for (i = 0; i < sizeof(files) / sizeof(files[0]); i++) {
		snprintf(path, sizeof(path), "%s/%s", g_workdir, files[i]);
		unlink(path);
	}
	rmdir(g_workdir);
	return pass;
}

/* What a failed start leaves: the logs' last lines, no child behind. */
static int
start_failed(void)
{
	char path[300];
	int status;

	snprintf(path, sizeof(path), "%s/daemon.log", g_workdir);
	print_tail(path, 30);
	snprintf(path, sizeof(path), "%s/mock.log", g_workdir);
	print_tail(path, 10);
	if (g_daemon_pid > 0) {
		kill(g_daemon_pid, SIGKILL);
		th_wait_exit(g_daemon_pid, 3000, &status);
	}
	if (g_mock_pid > 0) {
		kill(g_mock_pid, SIGKILL);
		th_wait_exit(g_mock_pid, 3000, &status);
	}
	fprintf(stderr, "soak: could not start; work dir %s\n", g_workdir);
	return 2;
}

int
main(int argc, char **argv)
{
	static struct outcome out = {.daemon_alive = true};
	struct sigaction sa;
	char path[300];
	bool pass;

	parse_args(argc, argv);
	t_start_us = th_now_us();
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);
	if (soak_addrs_check() == -1 ||
	    (out.all = calloc(1, sizeof(*out.all))) == NULL ||
	    workdir_make() == -1)
		return 2;
	if (children_start() == -1 || clients_start(&out) == -1)
		return start_failed();
	watch(&out);
	clients_stop(&out);
	children_stop(&out);
	if (O.valgrind_log != NULL)
		check_valgrind_log(O.valgrind_log);
	snprintf(path, sizeof(path), "%s/daemon.log", g_workdir);
	check_daemon_log(path);
	figures(&out);
	pass = verdict();
	free(out.all);
	resources_free();
	return pass ? 0 : 1;
}
