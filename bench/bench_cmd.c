/*
 * bench_cmd.c: mailbox command latency, PLC write to robot and to done.
 *
 * A PLC client (libmodbus) submits a non-motion command with one FC 16
 * writing cmd.code (holding 0) and cmd.seq (holding 1), then polls
 * input 7000..7002 (state, ack_seq, done_seq) in one read, back to back,
 * until state is 3 (done) with done_seq = seq.
 *
 *  robot: the write's start to the first byte of the command's JSON at
 *         the robot. A proxy thread in this process sits between the
 *         daemon "proxied" and its mock (the daemon's robot.command_port
 *         is the proxy's port); it timestamps every read from the daemon
 *         before forwarding it, then splits the bytes into objects
 *         (jsplit) and notes each one's cmdName. Same clock as the PLC.
 *  done:  the write's start to the poll that shows done, on the daemon
 *         "direct" that talks to its mock without the proxy (the proxy's
 *         two extra hops would count in it otherwise); also measured on
 *         "proxied", so the proxy's cost shows.
 *
 * The baseline is the round trip of 12 bytes through bench/echo (a
 * blocking echo in another process). Each repetition runs the echo, the
 * direct and the proxied series in turn; a figure is the median over the
 * repetitions of that series' p50, p99 or max, and its ratio is to the
 * same quantile of the echo round trip.
 *
 *   bench_cmd --echo-port E --direct PORT --proxied PORT
 *       --proxy-port P --mock-port M [--commands N] [--repeat R]
 *       [--code 419 --name get_rapid_rate]
 */
#include <sys/socket.h>

#include <netinet/in.h>
#include <netinet/tcp.h>

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <modbus.h>

#include "bench.h"
#include "jsplit.h"

#define MAX_REPEAT 32

/* ---- the proxy ---- */

struct rec {
	uint64_t t;		/* first byte seen */
	char cmd[40];
};

struct recs {
	pthread_mutex_t mu;
	struct rec *v;
	size_t n, cap;
};

struct proxy {
	int lfd;
	uint16_t mock_port;
	struct recs to_robot, to_daemon;	/* commands, replies */
	volatile int stop;
	uint64_t connects;
};

struct dir {
	struct jsplit js;
	struct recs *out;
	uint64_t pending;	/* when the object in progress began */
	uint64_t chunk_t;
};

static void
recs_add(struct recs *r, uint64_t t, const char *frame, size_t len)
{
	cJSON *o = cJSON_ParseWithLength(frame, len);
	const cJSON *n = cJSON_GetObjectItemCaseSensitive(o, "cmdName");

	pthread_mutex_lock(&r->mu);
	if (r->n == r->cap) {
		r->cap = r->cap > 0 ? 2 * r->cap : 4096;
		r->v = realloc(r->v, r->cap * sizeof(r->v[0]));
		if (r->v == NULL)
			abort();
	}
	r->v[r->n].t = t;
	snprintf(r->v[r->n].cmd, sizeof(r->v[r->n].cmd), "%s",
	    cJSON_IsString(n) ? n->valuestring : "?");
	r->n++;
	pthread_mutex_unlock(&r->mu);
	cJSON_Delete(o);
}

static bool
dir_frame(const char *frame, size_t len, void *arg)
{
	struct dir *d = arg;

	recs_add(d->out, d->pending, frame, len);
	d->pending = d->chunk_t;	/* a next object begins in this chunk */
	return true;
}

/* Forwards one read from -> to; 0, or -1 when either end closed. */
static int
proxy_pass(int from, int to, struct dir *d)
{
	char buf[16384];
	ssize_t n = read(from, buf, sizeof(buf));
	uint64_t t = th_now_ns();

	if (n == -1 && errno == EINTR)
		return 0;
	if (n <= 0)
		return -1;
	/* forward first: timestamping must not delay the bytes */
	if (th_write_full(to, buf, (size_t)n) == -1)
		return -1;
	d->chunk_t = t;
	if (d->js.mode == JSPLIT_IDLE)
		d->pending = t;
	jsplit_feed(&d->js, buf, (size_t)n, dir_frame, d);
	return 0;
}

static void *
proxy_thread(void *arg)
{
	struct proxy *p = arg;
	struct dir up = {0}, down = {0};
	int dfd = -1, mfd = -1, one = 1;

	jsplit_init(&up.js, 0);
	jsplit_init(&down.js, 0);
	up.out = &p->to_robot;
	down.out = &p->to_daemon;
	while (!p->stop) {
		struct pollfd pf[3] = {{p->lfd, POLLIN, 0}, {dfd, POLLIN, 0},
		    {mfd, POLLIN, 0}};
		int fail = 0;

		if (poll(pf, 3, 100) <= 0)
			continue;
		if (pf[0].revents & POLLIN) {
			int nfd = accept(p->lfd, NULL, NULL);

			if (nfd != -1) {
				/* a reconnect replaces the old pair */
				if (dfd != -1)
					close(dfd);
				if (mfd != -1)
					close(mfd);
				dfd = nfd;
				setsockopt(dfd, IPPROTO_TCP, TCP_NODELAY, &one,
				    sizeof(one));
				mfd = th_connect(p->mock_port);
				jsplit_reset(&up.js);
				jsplit_reset(&down.js);
				p->connects++;
				if (mfd == -1) {
					close(dfd);
					dfd = -1;
				}
			}
			continue;
		}
		if (pf[1].revents & (POLLIN | POLLHUP | POLLERR))
			fail |= proxy_pass(dfd, mfd, &up);
		if (!fail && (pf[2].revents & (POLLIN | POLLHUP | POLLERR)))
			fail |= proxy_pass(mfd, dfd, &down);
		if (fail) {
			close(dfd);
			close(mfd);
			dfd = mfd = -1;
		}
	}
	if (dfd != -1)
		close(dfd);
	if (mfd != -1)
		close(mfd);
	jsplit_free(&up.js);
	jsplit_free(&down.js);
	return NULL;
}

/*
 * The time of the next record named cmd, at or after *cursor and not
 * before t_min; 0 when none came within 200 ms. The proxy records an
 * object after forwarding it, so the PLC can be ahead of it: wait.
 */
static uint64_t
recs_next(struct recs *r, size_t *cursor, const char *cmd, uint64_t t_min)
{
	uint64_t end = th_now_ns() + 200000000u, t = 0;

	for (;;) {
		pthread_mutex_lock(&r->mu);
		while (*cursor < r->n) {
			const struct rec *e = &r->v[(*cursor)++];

			if (e->t >= t_min && strcmp(e->cmd, cmd) == 0) {
				t = e->t;
				break;
			}
		}
		pthread_mutex_unlock(&r->mu);
		if (t != 0 || th_now_ns() > end)
			return t;
		sched_yield();
	}
}

static size_t
recs_count(struct recs *r)
{
	size_t n;

	pthread_mutex_lock(&r->mu);
	n = r->n;
	pthread_mutex_unlock(&r->mu);
	return n;
}

/* ---- the PLC ---- */

struct series {
	double *robot, *done, *write, *reply_done;
	size_t n;
};

/* Waits until the daemon's command link is up and its queue empty. */
static modbus_t *
plc_ready(const char *name, unsigned port)
{
	uint64_t end = th_now_ns() + 20000000000ull;
	modbus_t *ctx = th_modbus_wait((uint16_t)port, 15000);
	uint16_t r[1];
	int quiet = 0;

	if (ctx == NULL) {
		fprintf(stderr, "bench_cmd: %s: no Modbus server on %u\n", name,
		    port);
		exit(1);
	}
	while (th_now_ns() < end) {
		uint16_t link = 0, queue = 1;

		if (modbus_read_input_registers(ctx, 7, 1, r) == 1)
			link = r[0];
		if (modbus_read_input_registers(ctx, 57, 1, r) == 1)
			queue = r[0];
		/* up, and nothing queued three times 20 ms apart */
		quiet = link == 2 && queue == 0 ? quiet + 1 : 0;
		if (quiet >= 3)
			return ctx;
		th_sleep_ms(20);
	}
	fprintf(stderr, "bench_cmd: %s: command link never came up\n", name);
	exit(1);
}

/*
 * Runs n commands on ctx; fills s. With p, also matches each command to
 * the proxy's records. Returns the number of failed commands.
 */
static unsigned
plc_series(modbus_t *ctx, unsigned n, uint16_t code, const char *cmdname,
    struct proxy *p, size_t *cur_robot, size_t *cur_reply, struct series *s)
{
	uint16_t seq, regs[6], boot[2], st[3];
	unsigned i, failed = 0;
	uint64_t t0, tw, td, tr, tp;

	/* A submission carries bridge.boot_id (input 76..77), copied as the
	   bridge shows it into cmd.boot_id (holding 4..5), or it is
	   rejected. */
	if (modbus_read_registers(ctx, 1, 1, regs) != 1 ||
	    modbus_read_input_registers(ctx, 76, 2, boot) != 2) {
		fprintf(stderr, "bench_cmd: cannot read cmd.seq or "
		    "bridge.boot_id: %s\n", modbus_strerror(errno));
		exit(1);
	}
	seq = regs[0];
	regs[2] = regs[3] = 0;	/* float32 format, reserved */
	regs[4] = boot[0];
	regs[5] = boot[1];
	if (p != NULL) {
		/* skip what came before this series */
		*cur_robot = recs_count(&p->to_robot);
		*cur_reply = recs_count(&p->to_daemon);
	}
	s->n = 0;
	for (i = 0; i < n; i++) {
		uint64_t end;
		bool done = false;

		seq = (uint16_t)(seq + 1);
		regs[0] = code;
		regs[1] = seq;
		t0 = th_now_ns();
		if (modbus_write_registers(ctx, 0, 6, regs) != 6) {
			fprintf(stderr, "bench_cmd: seq %u: write failed: %s\n",
			    seq, modbus_strerror(errno));
			failed++;
			continue;
		}
		tw = th_now_ns();
		end = tw + 3000000000ull;
		td = tw;
		st[0] = st[1] = st[2] = 0;
		while (td < end) {
			if (modbus_read_input_registers(ctx, 7000, 3, st) != 3)
				break;
			td = th_now_ns();
			if (st[2] == seq && st[0] >= 3) {
				done = st[0] == 3;
				break;
			}
		}
		if (!done) {
			fprintf(stderr, "bench_cmd: seq %u: state %u ack %u done "
			    "%u\n", seq, st[0], st[1], st[2]);
			failed++;
			continue;
		}
		s->write[s->n] = (double)(tw - t0) / 1e3;
		s->done[s->n] = (double)(td - t0) / 1e3;
		if (p != NULL) {
			tr = recs_next(&p->to_robot, cur_robot, cmdname, t0);
			tp = tr != 0 ? recs_next(&p->to_daemon, cur_reply,
			    cmdname, tr) : 0;
			if (tr == 0 || tp == 0) {
				fprintf(stderr, "bench_cmd: seq %u: not seen by "
				    "the proxy\n", seq);
				failed++;
				continue;
			}
			s->robot[s->n] = (double)(tr - t0) / 1e3;
			s->reply_done[s->n] = tp < td ?
			    (double)(td - tp) / 1e3 : 0.0;
		}
		s->n++;
	}
	return failed;
}

static void
echo_series(unsigned port, unsigned n, double *rtt)
{
	int fd = th_connect((uint16_t)port);
	char buf[12] = "0123456789a";
	unsigned i;

	if (fd == -1) {
		fprintf(stderr, "bench_cmd: no echo server on %u\n", port);
		exit(1);
	}
	for (i = 0; i < n; i++) {
		uint64_t t0 = th_now_ns();

		if (th_write_full(fd, buf, sizeof(buf)) == -1 ||
		    th_read_full(fd, buf, sizeof(buf)) == -1) {
			fprintf(stderr, "bench_cmd: echo failed\n");
			exit(1);
		}
		rtt[i] = (double)(th_now_ns() - t0) / 1e3;
	}
	close(fd);
}

struct q3 {
	double p50[MAX_REPEAT], p99[MAX_REPEAT], max[MAX_REPEAT];
};

static void
q3_add(struct q3 *q, unsigned r, double *v, size_t n)
{
	q->p50[r] = bn_quantile(v, n, 0.50);
	q->p99[r] = bn_quantile(v, n, 0.99);
	q->max[r] = bn_quantile(v, n, 1.0);
}

static void
q3_print(const char *name, struct q3 *q, struct q3 *base, unsigned repeat)
{
	char buf[96];
	double e50 = bn_median(base->p50, repeat),
	    e99 = bn_median(base->p99, repeat),
	    emax = bn_median(base->max, repeat);

	snprintf(buf, sizeof(buf), "%s_p50", name);
	bn_figure(buf, bn_median(q->p50, repeat), "us",
	    bn_median(q->p50, repeat) / e50);
	snprintf(buf, sizeof(buf), "%s_p99", name);
	bn_figure(buf, bn_median(q->p99, repeat), "us",
	    bn_median(q->p99, repeat) / e99);
	snprintf(buf, sizeof(buf), "%s_max", name);
	bn_figure(buf, bn_median(q->max, repeat), "us",
	    bn_median(q->max, repeat) / emax);
}

static void
usage(void)
{
	fprintf(stderr, "usage: bench_cmd --echo-port E --direct PORT "
	    "--proxied PORT --proxy-port P --mock-port M\n"
	    "           [--commands N] [--repeat R] [--code 419] "
	    "[--name get_rapid_rate]\n");
	exit(64);
}

int
main(int argc, char **argv)
{
	unsigned echo_port = 0, direct = 0, proxied = 0, n = 2000, repeat = 5;
	unsigned code = 419, r, failed = 0;
	const char *cmdname = "get_rapid_rate";
	struct proxy p;
	struct series sd, sp;
	struct q3 q_echo, q_done, q_pdone, q_robot, q_write, q_rdone;
	size_t cur_robot = 0, cur_reply = 0;
	modbus_t *cd, *cp;
	pthread_t th;
	uint16_t proxy_port = 0;
	double *rtt;
	int i;

	memset(&p, 0, sizeof(p));
	for (i = 1; i + 1 < argc; i += 2) {
		const char *a = argv[i], *v = argv[i + 1];

		if (strcmp(a, "--echo-port") == 0)
			echo_port = (unsigned)atoi(v);
		else if (strcmp(a, "--direct") == 0)
			direct = (unsigned)atoi(v);
		else if (strcmp(a, "--proxied") == 0)
			proxied = (unsigned)atoi(v);
		else if (strcmp(a, "--proxy-port") == 0)
			proxy_port = (uint16_t)atoi(v);
		else if (strcmp(a, "--mock-port") == 0)
			p.mock_port = (uint16_t)atoi(v);
		else if (strcmp(a, "--commands") == 0)
			n = (unsigned)atoi(v);
		else if (strcmp(a, "--repeat") == 0)
			repeat = (unsigned)atoi(v);
		else if (strcmp(a, "--code") == 0)
			code = (unsigned)atoi(v);
		else if (strcmp(a, "--name") == 0)
			cmdname = v;
		else
			usage();
	}
	if (i != argc || echo_port == 0 || direct == 0 || proxied == 0 ||
	    proxy_port == 0 || p.mock_port == 0 || n < 1 || repeat < 1 ||
	    repeat > MAX_REPEAT)
		usage();

	pthread_mutex_init(&p.to_robot.mu, NULL);
	pthread_mutex_init(&p.to_daemon.mu, NULL);
	p.lfd = th_listen(&proxy_port);
	if (p.lfd == -1) {
		perror("bench_cmd: proxy listen");
		return 1;
	}
	pthread_create(&th, NULL, proxy_thread, &p);

	cd = plc_ready("direct", direct);
	cp = plc_ready("proxied", proxied);
	rtt = calloc(n, sizeof(double));
	sd.robot = calloc(n, sizeof(double));
	sd.done = calloc(n, sizeof(double));
	sd.write = calloc(n, sizeof(double));
	sd.reply_done = calloc(n, sizeof(double));
	sp.robot = calloc(n, sizeof(double));
	sp.done = calloc(n, sizeof(double));
	sp.write = calloc(n, sizeof(double));
	sp.reply_done = calloc(n, sizeof(double));

	/* warm up both paths */
	failed += plc_series(cd, n / 10 + 1, (uint16_t)code, cmdname, NULL,
	    NULL, NULL, &sd);
	failed += plc_series(cp, n / 10 + 1, (uint16_t)code, cmdname, &p,
	    &cur_robot, &cur_reply, &sp);
	for (r = 0; r < repeat; r++) {
		echo_series(echo_port, n, rtt);
		q3_add(&q_echo, r, rtt, n);
		failed += plc_series(cd, n, (uint16_t)code, cmdname, NULL, NULL,
		    NULL, &sd);
		failed += plc_series(cp, n, (uint16_t)code, cmdname, &p,
		    &cur_robot, &cur_reply, &sp);
		if (sd.n == 0 || sp.n == 0) {
			fprintf(stderr, "bench_cmd: no command completed\n");
			return 1;
		}
		q3_add(&q_done, r, sd.done, sd.n);
		q3_add(&q_write, r, sd.write, sd.n);
		q3_add(&q_pdone, r, sp.done, sp.n);
		q3_add(&q_robot, r, sp.robot, sp.n);
		q3_add(&q_rdone, r, sp.reply_done, sp.n);
	}
	q3_print("echo_rtt", &q_echo, &q_echo, repeat);
	q3_print("cmd_write_ack", &q_write, &q_echo, repeat);
	q3_print("cmd_to_robot", &q_robot, &q_echo, repeat);
	q3_print("cmd_to_done", &q_done, &q_echo, repeat);
	q3_print("cmd_to_done_via_proxy", &q_pdone, &q_echo, repeat);
	q3_print("cmd_reply_to_done", &q_rdone, &q_echo, repeat);
	bn_figure("cmd_failed", failed, "cmds", -1);
	p.stop = 1;
	pthread_join(th, NULL);
	modbus_close(cd);
	modbus_free(cd);
	modbus_close(cp);
	modbus_free(cp);
	if (failed > 0)
		fprintf(stderr, "bench_cmd: %u commands failed or could not be "
		    "matched (left out of the figures)\n", failed);
	return 0;
}
