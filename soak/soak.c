/*
 * soak.c: the fault soak of jakabridge, end to end.
 *
 * Starts jaka-mock (with its control port) and jakabridged as child
 * processes on free loopback ports, then for --seconds runs at once:
 *
 *   - N normal Modbus clients (libmodbus) reading status blocks with
 *     FC 1/2/3/4 of various sizes and toggling their own cabinet DO coils
 *     (FC 5/15), checking that the read-back follows while the robot is
 *     healthy;
 *   - one mailbox client submitting commands (get_joint_pos,
 *     get_rapid_rate, joint_move back and forth, set_digital_output,
 *     power_on/enable_robot, action coils, stop during a motion) and
 *     checking that every seq ends exactly once;
 *   - one slow client (byte by byte, stalls mid-frame, pipelines);
 *   - one malformed client (garbage, broken MBAP headers, bad PDUs,
 *     reconnects);
 *   - a slowloris share: connections from other loopback addresses that
 *     send a request a byte at a time and never finish it, reconnecting
 *     when closed, more from one host than modbus.max_clients_per_host;
 *     none of the above may notice;
 *   - a fault injector on the mock's control port that applies a random
 *     fault every 1-3 s, clears it, and measures how long the bridge's
 *     status registers take to show the mock's true state again;
 *   - a sampler of the daemon's VmRSS and open descriptors;
 *   - a TLS share (--tls-clients, 2): Modbus/TCP Security clients with
 *     certificates made by scripts/mbaps-pki, polling over TLS from
 *     127.0.0.5 and handshaking anew every 100 requests; every request
 *     must be answered within --latency-ms, SIGHUP faults included (the
 *     daemon re-reads its certificates then).
 *
 * It prints the figures and PASS or FAIL; the exit status is 0 on PASS,
 * 1 on FAIL, 2 when it could not start. See soak/README.md.
 */
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <modbus.h>
#include <openssl/err.h>
#include <openssl/ssl.h>

#include "bridge.h"
#include "regmap.h"

/* Input registers and discrete inputs the soak reads by address. */
enum {
	IR_MAP_VERSION = 0,
	IR_HEARTBEAT = 6,
	IR_CMD_LINK = 7,
	IR_FEED_LINK = 8,
	IR_FEED_FRESH = 9,
	IR_CLIENTS = 56,
	IR_MB_REQUESTS = 66,	/* map 2 (map 1: 65) */
	IR_EVICTIONS = 80,
	IR_FRAME_TIMEOUTS = 82,
	IR_HOST_REFUSALS = 84,
	IR_JOINTS = 200,
	DI_POWERED = 303,
	DI_PSTOP = 308,
	CO_POWER_ON = 300,
	CO_ENABLE = 302,
	CO_STOP_PROGRAM = 307,
	CO_CLEAR_ERROR = 308,
};

/* Mailbox command codes (docs/commands.md). */
enum {
	C_POWER_ON = 201,
	C_ENABLE = 203,
	C_JOINT_MOVE = 302,
	C_GET_JOINT_POS = 414,
	C_GET_RAPID_RATE = 419,
	C_SET_DOUT = 701,
};

#define MAX_CLIENTS	16	/* normal clients: 8 DO coils each */
#define DO_PER_CLIENT	8
#define MBX_DOUT_BASE	180	/* coils the mailbox's set_digital_output uses */
#define MBX_DOUT_N	8

/* ---- options ------------------------------------------------------------ */

static struct opts {
	unsigned seconds;
	const char *daemon;
	const char *mock;
	const char *wrapper;
	const char *valgrind_log;
	const char *workdir;
	bool keep;
	unsigned clients;
	unsigned feed_period_ms;
	unsigned latency_ms;	/* a normal request answered later is late */
	unsigned recover_ms;	/* bound of a recovery after a fault cleared */
	unsigned readback_ms;	/* bound of a DO read-back while healthy */
	unsigned stop_ms;	/* bound of the daemon's exit after SIGTERM */
	unsigned ready_ms;	/* bound of the start */
	unsigned pace_ms;	/* pause between two requests of a client */
	unsigned gap_min_ms, gap_max_ms;	/* healthy time between faults */
	unsigned hold_min_ms, hold_max_ms;	/* how long a fault stays */
	unsigned sample_ms;
	unsigned progress_s;
	unsigned long min_requests;
	unsigned rss_tol_kb;
	unsigned fd_tol;
	unsigned command_timeout_ms;
	unsigned queue_length;
	unsigned motion_timeout_ms;
	const char *faults;	/* comma list of fault kinds, NULL all */
	const char *without;	/* comma list of fault kinds to leave out */
	const char *log_level;
	unsigned long seed;
	int verbose;
	unsigned tls_clients;	/* the TLS share */
	const char *pki_helper;
} O = {
	.seconds = 60,
	.clients = 4,
	.feed_period_ms = 40,
	.latency_ms = 1000,
	.recover_ms = 3000,
	.readback_ms = 1000,
	.stop_ms = 5000,
	.ready_ms = 10000,
	.pace_ms = 3,
	.gap_min_ms = 300,
	.gap_max_ms = 1500,
	.hold_min_ms = 500,
	.hold_max_ms = 2000,
	.sample_ms = 2000,
	.progress_s = 10,
	.rss_tol_kb = 2048,
	.fd_tol = 4,
	.command_timeout_ms = 2000,
	.queue_length = 8,
	.motion_timeout_ms = 15000,
	.log_level = "info",
	.tls_clients = 2,
	.pki_helper = "scripts/mbaps-pki",
};

/* ---- time, randomness, failures ----------------------------------------- */

static uint64_t t_start_us;

static uint64_t
mono_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

static uint64_t
mono_ms(void)
{
	return mono_us() / 1000u;
}

static double
t_rel(void)
{
	return (double)(mono_us() - t_start_us) / 1e6;
}

static void
sleep_ms(unsigned ms)
{
	struct timespec ts = {(time_t)(ms / 1000),
	    (long)(ms % 1000) * 1000000L};

	while (nanosleep(&ts, &ts) == -1 && errno == EINTR)
		;
}

struct rng {
	uint64_t s;
};

static void
rng_seed(struct rng *r, uint64_t seed)
{
	r->s = seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
	if (r->s == 0)
		r->s = 1;
}

static uint32_t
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
static unsigned
rng_range(struct rng *r, unsigned lo, unsigned hi)
{
	if (hi <= lo)
		return lo;
	return lo + rng_next(r) % (hi - lo + 1u);
}

static atomic_int g_stop;	/* the run is over (or aborted) */
static atomic_ullong g_t_end_ms;	/* when the run is to end */
static atomic_ullong g_hup_ms;		/* when the last SIGHUP was sent */
static atomic_int g_abort;	/* stop at once: a child died */
static atomic_int g_healthy;	/* no fault active, recovery confirmed */
static atomic_uint g_epoch;	/* bumped whenever a fault is applied */
static volatile sig_atomic_t g_signalled;

#define MAX_FAIL_MSGS 60
static pthread_mutex_t fail_mu = PTHREAD_MUTEX_INITIALIZER;
static char fail_msgs[MAX_FAIL_MSGS][300];
static unsigned n_fail_msgs;
static atomic_uint n_fail;

static void failf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void note(int level, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Records an assertion that failed; the run goes on, the verdict is FAIL. */
static void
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

static void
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

static bool
running(void)
{
	return !atomic_load(&g_stop) && !atomic_load(&g_abort);
}

/* ---- latency histogram ---------------------------------------------------- */

#define H_FINE	 10000	/* 10 us buckets below 100 ms */
#define H_COARSE 9900	/* 1 ms buckets from 100 ms to 10 s */
#define H_N	 (H_FINE + H_COARSE + 1)

struct hist {
	uint64_t n, max_us, sum_us;
	uint64_t b[H_N];
};

static void
hist_add(struct hist *h, uint64_t us)
{
	size_t i;

	if (us < 100000u)
		i = (size_t)(us / 10u);
	else if (us < 10000000u)
		i = H_FINE + (size_t)((us - 100000u) / 1000u);
	else
		i = H_N - 1;
	h->b[i]++;
	h->n++;
	h->sum_us += us;
	if (us > h->max_us)
		h->max_us = us;
}

static void
hist_merge(struct hist *dst, const struct hist *src)
{
	size_t i;

	for (i = 0; i < H_N; i++)
		dst->b[i] += src->b[i];
	dst->n += src->n;
	dst->sum_us += src->sum_us;
	if (src->max_us > dst->max_us)
		dst->max_us = src->max_us;
}

/* The upper edge of the bucket holding quantile q, in microseconds. */
static uint64_t
hist_quantile(const struct hist *h, double q)
{
	uint64_t want, seen = 0;
	size_t i;

	if (h->n == 0)
		return 0;
	want = (uint64_t)ceil(q * (double)h->n);
	if (want == 0)
		want = 1;
	for (i = 0; i < H_N; i++) {
		seen += h->b[i];
		if (seen >= want)
			break;
	}
	if (i < H_FINE)
		return (uint64_t)(i + 1) * 10u;
	if (i < H_N - 1)
		return 100000u + (uint64_t)(i - H_FINE + 1) * 1000u;
	return h->max_us;
}

/* ---- normal Modbus clients (libmodbus) ------------------------------------ */

static uint16_t g_mb_port, g_cmd_port, g_feed_port, g_ctl_port;
static pid_t g_daemon_pid = -1, g_mock_pid = -1;

/* Totals the progress line shows (the per-client figures are exact). */
static atomic_ullong g_answered, g_late, g_unanswered;

struct cstats {
	uint64_t answered, late, unanswered, exceptions, conn_errors,
	    bad_data, reconnects;
};

struct mbc {
	modbus_t *ctx;
	char name[24];
	bool up;
	struct hist *h;
	struct cstats st;
	uint64_t last_fail_ms;
};

static int
mbc_init(struct mbc *c, const char *name)
{
	memset(c, 0, sizeof(*c));
	snprintf(c->name, sizeof(c->name), "%s", name);
	c->h = calloc(1, sizeof(*c->h));
	c->ctx = modbus_new_tcp("127.0.0.1", g_mb_port);
	if (c->h == NULL || c->ctx == NULL)
		return -1;
	/* Far above the latency bound: late and unanswered are told apart. */
	modbus_set_response_timeout(c->ctx, 5, 0);
	return 0;
}

static void
mbc_free(struct mbc *c)
{
	if (c->ctx != NULL) {
		modbus_close(c->ctx);
		modbus_free(c->ctx);
		c->ctx = NULL;
	}
	free(c->h);
	c->h = NULL;
}

/* Connects when not connected; false while the server does not accept. */
static bool
mbc_ensure(struct mbc *c)
{
	if (c->up)
		return true;
	if (modbus_connect(c->ctx) == -1) {
		/* The bridge must always take a well-behaved client. */
		c->st.conn_errors++;
		if (running() && mono_ms() - c->last_fail_ms > 1000) {
			c->last_fail_ms = mono_ms();
			failf("%s: cannot connect: %s", c->name,
			    modbus_strerror(errno));
		}
		return false;
	}
	c->up = true;
	return true;
}

static void
mbc_drop(struct mbc *c)
{
	modbus_close(c->ctx);
	c->up = false;
	c->st.reconnects++;
}

/*
 * Accounts for one request: rc is libmodbus's return, t0 when it was sent.
 * Returns 0 when answered with data, -1 otherwise.
 */
static int
mbc_account(struct mbc *c, int rc, uint64_t t0, const char *what, int addr,
    int n)
{
	uint64_t dt = mono_us() - t0;
	int err = errno;

	if (rc >= 0 || (err > MODBUS_ENOBASE && err < EMBXGTAR + 1)) {
		c->st.answered++;
		atomic_fetch_add_explicit(&g_answered, 1, memory_order_relaxed);
		hist_add(c->h, dt);
		if (dt > (uint64_t)O.latency_ms * 1000u) {
			c->st.late++;
			atomic_fetch_add(&g_late, 1);
			failf("%s: %s %d+%d answered after %.1f ms (bound %u)",
			    c->name, what, addr, n, (double)dt / 1000.0,
			    O.latency_ms);
		}
		if (rc >= 0)
			return 0;
		c->st.exceptions++;
		failf("%s: %s %d+%d: unexpected exception: %s", c->name, what,
		    addr, n, modbus_strerror(err));
		return -1;
	}
	if (err == ETIMEDOUT) {
		c->st.unanswered++;
		atomic_fetch_add(&g_unanswered, 1);
		failf("%s: %s %d+%d: no answer within 5 s", c->name, what, addr,
		    n);
	} else if (err == EMBBADDATA || err == EMBBADEXC || err == EMBMDATA ||
	    err == EMBBADSLAVE || err == EMBBADCRC) {
		c->st.bad_data++;
		failf("%s: %s %d+%d: bad response: %s", c->name, what, addr, n,
		    modbus_strerror(err));
	} else {
		c->st.conn_errors++;
		failf("%s: %s %d+%d: connection error: %s", c->name, what, addr,
		    n, modbus_strerror(err));
	}
	mbc_drop(c);
	return -1;
}

enum mb_op { OP_RC, OP_RDI, OP_RHR, OP_RIR };

static int
mbc_read(struct mbc *c, enum mb_op op, int addr, int n, void *dst)
{
	static const char *const names[] = {"FC1", "FC2", "FC3", "FC4"};
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	switch (op) {
	case OP_RC:
		rc = modbus_read_bits(c->ctx, addr, n, dst);
		break;
	case OP_RDI:
		rc = modbus_read_input_bits(c->ctx, addr, n, dst);
		break;
	case OP_RHR:
		rc = modbus_read_registers(c->ctx, addr, n, dst);
		break;
	default:
		rc = modbus_read_input_registers(c->ctx, addr, n, dst);
		break;
	}
	if (rc >= 0 && rc != n) {
		errno = EMBBADDATA;
		rc = -1;
	}
	return mbc_account(c, rc, t0, names[op], addr, n);
}

static int
mbc_write_bit(struct mbc *c, int addr, int v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	rc = modbus_write_bit(c->ctx, addr, v);
	return mbc_account(c, rc, t0, "FC5", addr, 1);
}

static int
mbc_write_bits(struct mbc *c, int addr, int n, const uint8_t *v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	rc = modbus_write_bits(c->ctx, addr, n, v);
	return mbc_account(c, rc, t0, "FC15", addr, n);
}

/* An action coil acts on a 0 -> 1 edge of what the PLC writes. */
static int
mbc_coil_edge(struct mbc *c, int addr)
{
	if (mbc_write_bit(c, addr, 0) == -1)
		return -1;
	return mbc_write_bit(c, addr, 1);
}

static int
mbc_write_reg(struct mbc *c, int addr, int v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	rc = modbus_write_register(c->ctx, addr, (uint16_t)v);
	return mbc_account(c, rc, t0, "FC6", addr, 1);
}

static int
mbc_mask_write(struct mbc *c, int addr, uint16_t and, uint16_t or)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	rc = modbus_mask_write_register(c->ctx, addr, and, or);
	return mbc_account(c, rc, t0, "FC22", addr, 1);
}

static int
mbc_write_and_read(struct mbc *c, int waddr, uint16_t v, int raddr, int n,
    uint16_t *dst)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	rc = modbus_write_and_read_registers(c->ctx, waddr, 1, &v, raddr, n,
	    dst);
	if (rc >= 0 && rc != n) {
		errno = EMBBADDATA;
		rc = -1;
	}
	return mbc_account(c, rc, t0, "FC23", raddr, n);
}

static int
mbc_report_id(struct mbc *c, uint8_t *dst, int cap)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	rc = modbus_report_slave_id(c->ctx, cap, dst);
	return mbc_account(c, rc, t0, "FC17", 0, 0);
}

static int
mbc_write_regs(struct mbc *c, int addr, int n, const uint16_t *v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = mono_us();
	rc = modbus_write_registers(c->ctx, addr, n, v);
	return mbc_account(c, rc, t0, "FC16", addr, n);
}

/* ---- raw TCP and the mock's control port ---------------------------------- */

/* A connection to 127.0.0.1:port from src (NULL: any), or -1. */
static int
tcp_connect_from(const char *src, uint16_t port, int timeout_ms)
{
	struct sockaddr_in sin;
	struct pollfd pfd;
	int fd, err = 0, one = 1;
	socklen_t elen = sizeof(err);

	fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
	if (fd == -1)
		return -1;
	if (src != NULL) {
		memset(&sin, 0, sizeof(sin));
		sin.sin_family = AF_INET;
		inet_pton(AF_INET, src, &sin.sin_addr);
		if (bind(fd, (struct sockaddr *)&sin, sizeof(sin)) == -1) {
			close(fd);
			return -1;
		}
	}
	memset(&sin, 0, sizeof(sin));
	sin.sin_family = AF_INET;
	sin.sin_port = htons(port);
	sin.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	if (connect(fd, (struct sockaddr *)&sin, sizeof(sin)) == -1) {
		if (errno != EINPROGRESS) {
			close(fd);
			return -1;
		}
		pfd.fd = fd;
		pfd.events = POLLOUT;
		if (poll(&pfd, 1, timeout_ms) != 1 ||
		    getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &elen) == -1 ||
		    err != 0) {
			close(fd);
			return -1;
		}
	}
	fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
	setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
	return fd;
}

static int
tcp_connect(uint16_t port, int timeout_ms)
{
	return tcp_connect_from(NULL, port, timeout_ms);
}

static int
send_all(int fd, const void *buf, size_t len)
{
	const uint8_t *p = buf;
	ssize_t w;

	while (len > 0) {
		w = send(fd, p, len, MSG_NOSIGNAL);
		if (w == -1 && errno == EINTR)
			continue;
		if (w <= 0)
			return -1;
		p += w;
		len -= (size_t)w;
	}
	return 0;
}

/* Waits for fd to be readable; 1 readable, 0 timeout, -1 error. */
static int
wait_readable(int fd, int timeout_ms)
{
	struct pollfd pfd = {fd, POLLIN, 0};
	int r;

	do
		r = poll(&pfd, 1, timeout_ms);
	while (r == -1 && errno == EINTR);
	return r;
}

struct ctl {
	int fd;
	char buf[8192];
	size_t len;
};

static int
ctl_open(struct ctl *c)
{
	c->len = 0;
	c->fd = tcp_connect(g_ctl_port, 2000);
	return c->fd == -1 ? -1 : 0;
}

static void
ctl_close(struct ctl *c)
{
	if (c->fd != -1)
		close(c->fd);
	c->fd = -1;
}

/* Sends one command line; its answer line (without newline) to out. */
static int
ctl_cmd(struct ctl *c, const char *cmd, char *out, size_t outlen)
{
	uint64_t deadline = mono_ms() + 3000;
	char line[256], *nl;
	ssize_t r;
	size_t n;
	int attempt;

	for (attempt = 0; attempt < 2; attempt++) {
		if (c->fd == -1 && ctl_open(c) == -1)
			continue;
		snprintf(line, sizeof(line), "%s\n", cmd);
		if (send_all(c->fd, line, strlen(line)) == -1) {
			ctl_close(c);
			continue;
		}
		for (;;) {
			nl = memchr(c->buf, '\n', c->len);
			if (nl != NULL) {
				n = (size_t)(nl - c->buf);
				if (out != NULL && outlen > 0) {
					size_t k = n < outlen - 1 ? n : outlen - 1;

					memcpy(out, c->buf, k);
					out[k] = '\0';
				}
				memmove(c->buf, nl + 1, c->len - n - 1);
				c->len -= n + 1;
				return 0;
			}
			if (c->len == sizeof(c->buf) || mono_ms() > deadline ||
			    wait_readable(c->fd, 500) < 0)
				break;
			r = recv(c->fd, c->buf + c->len, sizeof(c->buf) - c->len,
			    MSG_DONTWAIT);
			if (r == 0)
				break;
			if (r > 0)
				c->len += (size_t)r;
		}
		ctl_close(c);
	}
	return -1;
}

static int ctl_ok(struct ctl *c, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* A command that must answer "ok". */
static int
ctl_ok(struct ctl *c, const char *fmt, ...)
{
	char cmd[200], ans[200];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(cmd, sizeof(cmd), fmt, ap);
	va_end(ap);
	if (ctl_cmd(c, cmd, ans, sizeof(ans)) == -1) {
		failf("mock control: \"%s\": no answer", cmd);
		return -1;
	}
	if (strcmp(ans, "ok") != 0) {
		failf("mock control: \"%s\": %s", cmd, ans);
		return -1;
	}
	return 0;
}

struct mstate {
	int powered, enabled, moving, pstop, estop;
	double joint[6];
};

static int
json_int(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

	return cJSON_IsNumber(v) ? v->valueint : -1;
}

static int
ctl_state(struct ctl *c, struct mstate *s)
{
	char ans[1024];
	cJSON *o, *j;
	int i;

	if (ctl_cmd(c, "state", ans, sizeof(ans)) == -1)
		return -1;
	o = cJSON_Parse(ans);
	j = cJSON_GetObjectItemCaseSensitive(o, "joint");
	if (!cJSON_IsArray(j) || cJSON_GetArraySize(j) != 6) {
		cJSON_Delete(o);
		return -1;
	}
	s->powered = json_int(o, "powered");
	s->enabled = json_int(o, "enabled");
	s->moving = json_int(o, "moving");
	s->pstop = json_int(o, "protective_stop");
	s->estop = json_int(o, "estop");
	for (i = 0; i < 6; i++)
		s->joint[i] = cJSON_GetArrayItem(j, i)->valuedouble;
	cJSON_Delete(o);
	return 0;
}

static bool
joints_equal(const double *a, const double *b, double eps, double *maxd)
{
	double d, m = 0.0;
	int i;

	for (i = 0; i < 6; i++) {
		d = fabs(a[i] - b[i]);
		if (d > m)
			m = d;
	}
	if (maxd != NULL)
		*maxd = m;
	return m <= eps;
}

/*
 * float32 over two registers, ABCD (the soak's config sets that order).
 * Not libmodbus's modbus_set_float_abcd: in 3.1.6 it swaps the bytes.
 */
static float
get_f32(const uint16_t *r)
{
	uint32_t u = (uint32_t)r[0] << 16 | r[1];
	float f;

	memcpy(&f, &u, sizeof(f));
	return f;
}

static void
put_f32(uint16_t *dst, double v)
{
	float f = (float)v;
	uint32_t u;

	memcpy(&u, &f, sizeof(u));
	dst[0] = (uint16_t)(u >> 16);
	dst[1] = (uint16_t)u;
}

static void
regs_to_joints(const uint16_t *regs, double *j)
{
	int i;

	for (i = 0; i < 6; i++)
		j[i] = (double)get_f32(&regs[2 * i]);
}

/* ---- normal clients: status reads and DO coils ----------------------------- */

struct reader {
	pthread_t th;
	unsigned idx;
	struct mbc c;
	struct rng r;
	/* DO toggles */
	uint64_t toggles, checked, readback_ok, readback_late, unchecked;
	uint64_t readback_max_us;
	uint64_t bad_values;
};

/* One toggle waiting for its read-back. */
struct pending_do {
	bool active;
	int coil;
	uint8_t value;
	uint64_t t_us;
	unsigned epoch;
	bool clean;		/* healthy at the write */
};

/* The read-back window was clean: healthy then and now, no fault between. */
static bool
window_clean(bool healthy_then, unsigned epoch_then)
{
	return healthy_then && atomic_load(&g_healthy) &&
	    atomic_load(&g_epoch) == epoch_then;
}

static void
reader_check_do(struct reader *rd, struct pending_do *p)
{
	uint8_t bits[DO_PER_CLIENT];
	int base = (int)rd->idx * DO_PER_CLIENT;
	uint64_t dt;

	if (!p->active || mbc_read(&rd->c, OP_RC, base, DO_PER_CLIENT,
	    bits) == -1)
		return;
	dt = mono_us() - p->t_us;
	if (bits[p->coil - base] == p->value) {
		p->active = false;
		if (window_clean(p->clean, p->epoch)) {
			rd->checked++;
			rd->readback_ok++;
			if (dt > rd->readback_max_us)
				rd->readback_max_us = dt;
		} else
			rd->unchecked++;
		return;
	}
	if (dt <= (uint64_t)O.readback_ms * 1000u)
		return;
	p->active = false;
	if (window_clean(p->clean, p->epoch)) {
		rd->checked++;
		rd->readback_late++;
		failf("%s: coil %d written %u %.0f ms ago, still reads %u "
		    "(robot healthy)", rd->c.name, p->coil, p->value,
		    (double)dt / 1000.0, bits[p->coil - base]);
	} else
		rd->unchecked++;
}

static void
reader_toggle(struct reader *rd, struct pending_do *p)
{
	uint8_t bits[DO_PER_CLIENT];
	int base = (int)rd->idx * DO_PER_CLIENT, j, rc;
	bool clean = atomic_load(&g_healthy) != 0;
	unsigned epoch = atomic_load(&g_epoch);

	if (mbc_read(&rd->c, OP_RC, base, DO_PER_CLIENT, bits) == -1)
		return;
	j = (int)rng_range(&rd->r, 0, DO_PER_CLIENT - 1);
	bits[j] = !bits[j];
	if (rng_next(&rd->r) % 2 == 0)
		rc = mbc_write_bit(&rd->c, base + j, bits[j]);
	else
		rc = mbc_write_bits(&rd->c, base, DO_PER_CLIENT, bits);
	if (rc == -1)
		return;
	rd->toggles++;
	p->active = true;
	p->coil = base + j;
	p->value = bits[j];
	p->t_us = mono_us();
	p->epoch = epoch;
	p->clean = clean;
}

static void *
reader_main(void *arg)
{
	struct reader *rd = arg;
	struct pending_do pd = {0};
	uint16_t regs[125];
	uint8_t bits[2000];
	uint64_t next_toggle = mono_ms() + rng_range(&rd->r, 200, 1000);
	int addr, n;

	while (running()) {
		if (!mbc_ensure(&rd->c)) {
			sleep_ms(50);
			continue;
		}
		switch (rng_next(&rd->r) % 10) {
		case 0:	/* the bridge's status block */
			if (mbc_read(&rd->c, OP_RIR, 0, 70, regs) == 0 &&
			    (regs[IR_MAP_VERSION] != REGMAP_VERSION ||
			    regs[IR_CMD_LINK] > 3 ||
			    regs[IR_FEED_LINK] > 3 || regs[IR_FEED_FRESH] > 1)) {
				rd->bad_values++;
				failf("%s: status block reads map %u version "
				    "%u links %u/%u fresh %u", rd->c.name,
				    regs[0], regs[1], regs[IR_CMD_LINK],
				    regs[IR_FEED_LINK], regs[IR_FEED_FRESH]);
			}
			break;
		case 1:	/* joints and their milli mirror */
			mbc_read(&rd->c, OP_RIR, IR_JOINTS, 12, regs);
			break;
		case 2:	/* the mailbox status, read only */
			mbc_read(&rd->c, OP_RIR, IR_CMD, 10, regs);
			break;
		case 3:
			n = (int)rng_range(&rd->r, 1, 125);
			addr = (int)rng_range(&rd->r, 0, 12000u - (unsigned)n);
			mbc_read(&rd->c, OP_RIR, addr, n, regs);
			break;
		case 4:
			n = (int)rng_range(&rd->r, 1, 125);
			addr = (int)rng_range(&rd->r, 0, 4200u - (unsigned)n);
			mbc_read(&rd->c, OP_RHR, addr, n, regs);
			break;
		case 5:
			n = (int)rng_range(&rd->r, 1, 1200);
			addr = (int)rng_range(&rd->r, 0, 1200u - (unsigned)n);
			mbc_read(&rd->c, OP_RDI, addr, n, bits);
			break;
		case 6:
			n = (int)rng_range(&rd->r, 1, 1000);
			addr = (int)rng_range(&rd->r, 0, 1000u - (unsigned)n);
			mbc_read(&rd->c, OP_RC, addr, n, bits);
			break;
		case 7:	/* a whole block of the reply text */
			mbc_read(&rd->c, OP_RIR, IR_CMD_REPLY, 125, regs);
			break;
		case 8:
			mbc_read(&rd->c, OP_RDI, 300, 15, bits);
			break;
		default:
			/* Writes that change nothing (safety.heartbeat, off),
			   FC 23, FC 22, FC 17, and the robot status block. */
			switch (rng_next(&rd->r) % 5) {
			case 0:
				mbc_write_reg(&rd->c, HR_HEARTBEAT,
				    (int)(rng_next(&rd->r) & 0xffff));
				break;
			case 1:
				mbc_write_and_read(&rd->c, HR_HEARTBEAT,
				    (uint16_t)rng_next(&rd->r), 4000, 67, regs);
				break;
			case 2:
				mbc_mask_write(&rd->c, HR_HEARTBEAT,
				    (uint16_t)rng_next(&rd->r),
				    (uint16_t)rng_next(&rd->r));
				break;
			case 3:
				memset(bits, 0, 64);
				if (mbc_report_id(&rd->c, bits, 64) == 0 &&
				    memmem(bits, 64, "jakabridge", 10) == NULL) {
					rd->bad_values++;
					failf("%s: FC 17 does not name "
					    "jakabridge", rd->c.name);
				}
				break;
			default:
				mbc_read(&rd->c, OP_RIR, 100, 30, regs);
				break;
			}
			break;
		}
		if (pd.active)
			reader_check_do(rd, &pd);
		else if (mono_ms() >= next_toggle) {
			reader_toggle(rd, &pd);
			next_toggle = mono_ms() + rng_range(&rd->r, 300, 1000);
		}
		if (O.pace_ms > 0)
			sleep_ms(rng_range(&rd->r, O.pace_ms / 2, O.pace_ms * 3 / 2));
	}
	return NULL;
}

/* ---- the mailbox client ---------------------------------------------------- */

enum end_kind { END_DONE, END_ERROR, END_REJECTED, END_LOST, END_UNSENT };

struct mbx_block {
	uint16_t state, ack, done, src, code, busy;
	int32_t err;
	uint32_t elapsed;
};

struct cmdstat {
	const char *name;	/* what the figures call it */
	const char *cmdname;	/* the cmdName its reply carries */
	uint64_t submitted, done, error, rejected, lost;
	uint64_t max_end_us;
};

enum { K_JPOS, K_RATE, K_MOVE, K_MOVE_STOP, K_DOUT, K_POWER, K_ENABLE,
    K__N };

static struct mbx {
	pthread_t th;
	struct mbc c;
	struct ctl ctl;
	struct rng r;
	uint16_t seq;
	bool have_end;		/* the last seq that ended (done/error) */
	uint16_t end_seq;
	uint32_t end_elapsed;
	uint16_t end_state;
	bool pose_b;
	struct cmdstat k[K__N];
	uint64_t submitted, done, error, rejected, lost, duplicate, anomalies;
	uint64_t unexpected_errors;	/* errors in a clean window */
	uint64_t err_by_code[32];	/* bridge errors 10001.. */
	uint64_t robot_errors;
	uint64_t results_checked, results_bad, names_checked, names_bad;
	uint64_t motion_checked, motion_bad;
	uint64_t actions, actions_ok, actions_failed, actions_stuck,
	    actions_unexpected;
	uint64_t dout_checked, dout_bad;
	atomic_ullong a_submitted, a_ended, a_lost, a_dup;
	FILE *csv;		/* every seq: when, what, how it ended */
} M;

static const double pose_a[6] = {0.0, 90.0, 90.0, 0.0, 90.0, 0.0};
static const double pose_b[6] = {5.0, 87.0, 93.0, 2.0, 88.0, -4.0};

static int
mbx_read_block(struct mbx_block *b)
{
	uint16_t r[10];

	if (mbc_read(&M.c, OP_RIR, IR_CMD, 10, r) == -1)
		return -1;
	b->state = r[MBO_STATE];
	b->ack = r[MBO_ACK_SEQ];
	b->done = r[MBO_DONE_SEQ];
	b->src = r[MBO_ERROR_SOURCE];
	b->err = (int32_t)((uint32_t)r[MBO_ERROR] << 16 | r[MBO_ERROR + 1]);
	b->code = r[MBO_CODE];
	b->busy = r[MBO_BUSY];
	b->elapsed = (uint32_t)r[MBO_ELAPSED] << 16 | r[MBO_ELAPSED + 1];
	return 0;
}

static uint16_t
next_seq(uint16_t s)
{
	s++;
	return s == 0 ? 1 : s;
}

/* Bound on one command's end: the queue ahead of it, each one's timeout. */
static unsigned
mbx_bound_ms(bool motion)
{
	unsigned b = (O.queue_length + 2u) * O.command_timeout_ms + 3000u;

	return motion ? b + O.motion_timeout_ms : b;
}

/* The bridge's error codes (include/bridge.h), for the figures. */
static const char *
err_name(int code)
{
	static const char *const names[] = {"link down", "timeout",
	    "bad parameters", "busy", "unknown code", "denied",
	    "heartbeat watchdog", "queue full", "not armed", "motion stopped",
	    "motion timeout", "bad reply", "bad JSON", "cancelled",
	    "motion ignored", "stale boot id", "tracking lost",
	    "state unknown", "robot stopped", "PLC lost"};

	if (code >= BE_LINK_DOWN && code <= BE_PLC_LOST)
		return names[code - BE_LINK_DOWN];
	return "?";
}

static void
mbx_count_error(const struct mbx_block *b)
{
	if (b->src == ES_ROBOT)
		M.robot_errors++;
	else if (b->err >= BE_LINK_DOWN && b->err < BE_LINK_DOWN + 31)
		M.err_by_code[b->err - BE_LINK_DOWN + 1]++;
	else
		M.err_by_code[0]++;
}

/* Reads the reply text block (its first 240 characters) into text. */
static unsigned
mbx_reply_text(char *text, size_t cap)
{
	uint16_t r[125];
	unsigned len, n, i;

	text[0] = '\0';
	if (mbc_read(&M.c, OP_RIR, IR_CMD_REPLY_LEN, 2, r) == -1)
		return 0;
	len = r[0] > 240 ? 240 : r[0];
	if (len == 0 || cap < 242)
		return 0;
	n = (len + 1) / 2;
	if (mbc_read(&M.c, OP_RIR, IR_CMD_REPLY, (int)n, r) == -1)
		return 0;
	for (i = 0; i < n; i++) {
		text[2 * i] = (char)(r[i] >> 8);
		text[2 * i + 1] = (char)(r[i] & 0xff);
	}
	text[len] = '\0';
	return len;
}

/* Checks the reply text names the command it was matched to. */
static void
mbx_check_reply_name(const char *name)
{
	char text[256];
	const cJSON *cn;
	cJSON *o;

	if (mbx_reply_text(text, sizeof(text)) == 0)
		return;
	o = cJSON_Parse(text);
	cn = cJSON_GetObjectItemCaseSensitive(o, "cmdName");
	if (cJSON_IsString(cn)) {
		M.names_checked++;
		if (strcmp(cn->valuestring, name) != 0) {
			M.names_bad++;
			failf("mailbox: seq %u (%s) ended with the reply of %s: "
			    "%.120s", M.seq, name, cn->valuestring, text);
		}
	}
	cJSON_Delete(o);
}

/*
 * Submits code with params under the next seq and waits for its end.
 * stop_when_moving: write the stop_program coil once it is moving.
 */
static enum end_kind
mbx_run(int kind, uint16_t code, const uint16_t *params, int np,
    bool motion, bool stop_when_moving, struct mbx_block *out)
{
	struct cmdstat *ks = &M.k[kind];
	uint16_t regs[10 + 120];
	struct mbx_block b;
	uint64_t t0, deadline;
	bool clean = atomic_load(&g_healthy) != 0, stopped = false;
	unsigned epoch = atomic_load(&g_epoch);
	uint16_t seq = next_seq(M.seq);
	enum end_kind ek = END_LOST;

	memset(regs, 0, sizeof(regs));
	/* The boot id of the bridge as it runs now (a restart makes it
	   new; a block with the old one is rejected). */
	if (mbc_read(&M.c, OP_RIR, IR_BOOT_ID, 2, &regs[HR_CMD_BOOT_ID]) == -1)
		return END_UNSENT;
	regs[HR_CMD_CODE] = code;
	regs[HR_CMD_SEQ] = seq;
	regs[HR_CMD_NUM_FORMAT] = 0;
	if (np > 0)
		memcpy(&regs[HR_CMD_PARAMS], params, (size_t)np * 2u);
	if (mbc_write_regs(&M.c, 0, HR_CMD_PARAMS + np, regs) == -1) {
		/* Unknown whether the bridge took it: resynchronise. */
		if (mbx_read_block(&b) == 0 && b.ack == seq) {
			M.seq = seq;
			failf("mailbox: seq %u taken but its write unanswered",
			    seq);
		}
		return END_UNSENT;
	}
	M.seq = seq;
	M.submitted++;
	ks->submitted++;
	atomic_fetch_add(&M.a_submitted, 1);
	t0 = mono_us();
	deadline = mono_ms() + mbx_bound_ms(motion);
	while (mono_ms() < deadline && !atomic_load(&g_abort)) {
		if (mbx_read_block(&b) == -1) {
			sleep_ms(20);
			continue;
		}
		if (b.ack != seq) {
			M.anomalies++;
			failf("mailbox: seq %u written, ack_seq reads %u", seq,
			    b.ack);
			sleep_ms(10);
			continue;
		}
		if (b.done != seq && M.have_end && b.done != M.end_seq) {
			M.anomalies++;
			failf("mailbox: waiting for seq %u, done_seq reads %u "
			    "(last ended %u)", seq, b.done, M.end_seq);
		}
		if (M.have_end && b.done == M.end_seq && b.done != seq &&
		    b.elapsed != M.end_elapsed) {
			M.duplicate++;
			atomic_fetch_add(&M.a_dup, 1);
			failf("mailbox: seq %u ended again while seq %u runs "
			    "(elapsed %u, was %u)", M.end_seq, seq, b.elapsed,
			    M.end_elapsed);
			M.end_elapsed = b.elapsed;
		}
		if (b.state == MBX_REJECTED) {
			ek = END_REJECTED;
			break;
		}
		if (b.state == MBX_DONE || b.state == MBX_ERROR) {
			if (b.done == seq) {
				ek = b.state == MBX_DONE ? END_DONE : END_ERROR;
				break;
			}
			M.anomalies++;
			failf("mailbox: seq %u: state %u but done_seq %u", seq,
			    b.state, b.done);
		} else if (b.state == MBX_IDLE) {
			M.anomalies++;
			failf("mailbox: seq %u: state idle after ack", seq);
		} else if (b.state == MBX_MOVING && stop_when_moving &&
		    !stopped) {
			stopped = true;
			mbc_coil_edge(&M.c, CO_STOP_PROGRAM);
		}
		sleep_ms(O.pace_ms > 5 ? O.pace_ms : 5);
	}
	*out = b;
	if (M.csv != NULL)
		fprintf(M.csv, "%.3f,%u,%s,%s,%u,%u,%d,%.1f\n", t_rel(), seq,
		    ks->name, ek == END_DONE ? "done" : ek == END_ERROR ?
		    "error" : ek == END_REJECTED ? "rejected" : "LOST",
		    b.state, b.src, b.err, (double)(mono_us() - t0) / 1000.0);
	if (ek == END_LOST) {
		M.lost++;
		ks->lost++;
		atomic_fetch_add(&M.a_lost, 1);
		failf("mailbox: seq %u (%s) did not end within %u ms (state "
		    "%u ack %u done %u)", seq, ks->name, mbx_bound_ms(motion),
		    b.state, b.ack, b.done);
		return ek;
	}
	atomic_fetch_add(&M.a_ended, 1);
	if (mono_us() - t0 > ks->max_end_us)
		ks->max_end_us = mono_us() - t0;
	switch (ek) {
	case END_DONE:
		M.done++;
		ks->done++;
		break;
	case END_ERROR:
		M.error++;
		ks->error++;
		mbx_count_error(&b);
		/* An error with no fault around it is the bridge's doing. */
		if (window_clean(clean, epoch) && !stop_when_moving) {
			char text[256];

			M.unexpected_errors++;
			mbx_reply_text(text, sizeof(text));
			failf("mailbox: seq %u (%s) ended in error %d (source "
			    "%u) with no fault injected; reply %.160s", seq,
			    ks->name, b.err, b.src, text);
		}
		break;
	case END_REJECTED:
		M.rejected++;
		ks->rejected++;
		if (window_clean(clean, epoch)) {
			M.unexpected_errors++;
			failf("mailbox: seq %u (%s) rejected (%d) with no fault "
			    "injected", seq, ks->name, b.err);
		}
		break;
	default:
		break;
	}
	if (ek == END_DONE || ek == END_ERROR) {
		M.have_end = true;
		M.end_seq = seq;
		M.end_elapsed = b.elapsed;
		M.end_state = b.state;
		/* Ends once: a moment later the block must read the same. */
		sleep_ms(20);
		if (mbx_read_block(&b) == 0 && (b.done != seq ||
		    b.state != M.end_state || b.elapsed != M.end_elapsed ||
		    b.ack != seq)) {
			M.duplicate++;
			atomic_fetch_add(&M.a_dup, 1);
			failf("mailbox: seq %u ended as state %u, 20 ms later "
			    "state %u done_seq %u elapsed %u (was %u)", seq,
			    M.end_state, b.state, b.done, b.elapsed,
			    M.end_elapsed);
			M.end_elapsed = b.elapsed;
		}
		if (ek == END_DONE || b.src == ES_ROBOT)
			mbx_check_reply_name(ks->cmdname);
	}
	return ek;
}

/* Runs action coil 300 + idx (a 0 -> 1 edge) and waits until its
   action.busy bit reads 0 again. */
static void
mbx_action(unsigned idx)
{
	bool clean = atomic_load(&g_healthy) != 0;
	unsigned epoch = atomic_load(&g_epoch);
	uint64_t deadline;
	uint16_t err[2];
	uint8_t bit = 1, failed = 0;

	if (mbc_coil_edge(&M.c, (int)(CO_ACTION + idx)) == -1)
		return;
	M.actions++;
	deadline = mono_ms() + mbx_bound_ms(false);
	while (mono_ms() < deadline && !atomic_load(&g_abort)) {
		if (mbc_read(&M.c, OP_RDI, (int)(DI_ACTION_BUSY + idx), 1,
		    &bit) == 0 && bit == 0)
			break;
		sleep_ms(10);
	}
	mbc_write_bit(&M.c, (int)(CO_ACTION + idx), 0);
	if (bit != 0) {
		M.actions_stuck++;
		failf("mailbox: action %u still busy after %u ms",
		    CO_ACTION + idx, mbx_bound_ms(false));
		return;
	}
	if (mbc_read(&M.c, OP_RDI, (int)(DI_ACTION_FAILED + idx), 1,
	    &failed) == -1 || mbc_read(&M.c, OP_RIR,
	    (int)(IR_ACTION_ERROR + 2 * idx), 2, err) == -1)
		return;
	if (!failed) {
		M.actions_ok++;
		return;
	}
	M.actions_failed++;
	if (window_clean(clean, epoch)) {
		M.actions_unexpected++;
		failf("mailbox: action coil %u failed with %d, no fault "
		    "injected", CO_ACTION + idx, (int)((uint32_t)err[0] << 16 |
		    err[1]));
	}
}

static void
mbx_joint_move(bool stop)
{
	const double *t = M.pose_b ? pose_b : pose_a;
	uint16_t p[26], regs[12];
	struct mbx_block b;
	double j[6], d;
	int i;

	memset(p, 0, sizeof(p));
	/* Map 2 layout (commands.md): relFlag, a pad, then the floats on
	   even addresses. */
	p[0] = 0;	/* relFlag: absolute */
	for (i = 0; i < 6; i++)
		put_f32(&p[2 + 2 * i], t[i]);
	put_f32(&p[14], 30.0);	/* speed, deg/s */
	put_f32(&p[16], 200.0);	/* accel */
	/* tol 0, executing_line_id 0 (the bridge assigns), no end_cond */
	if (mbx_run(stop ? K_MOVE_STOP : K_MOVE, C_JOINT_MOVE, p, 26, true,
	    stop, &b) != END_DONE)
		return;
	M.pose_b = !M.pose_b;
	if (stop)
		return;
	/* Done means the feed showed the motion finished: at the target. */
	if (mbc_read(&M.c, OP_RIR, IR_JOINTS, 12, regs) == -1)
		return;
	regs_to_joints(regs, j);
	M.motion_checked++;
	if (!joints_equal(j, t, 1e-3, &d)) {
		M.motion_bad++;
		failf("mailbox: joint_move seq %u done, joints %.4f %.4f %.4f "
		    "%.4f %.4f %.4f are %.4f from the target", M.seq, j[0],
		    j[1], j[2], j[3], j[4], j[5], d);
	}
}

static void
mbx_get_joint_pos(void)
{
	struct mstate s1, s2;
	struct mbx_block b;
	uint16_t regs[12];
	double j[6], d;
	bool still;

	still = ctl_state(&M.ctl, &s1) == 0 && !s1.moving;
	if (mbx_run(K_JPOS, C_GET_JOINT_POS, NULL, 0, false, false, &b) !=
	    END_DONE)
		return;
	if (mbc_read(&M.c, OP_RIR, IR_CMD_RESULT, 12, regs) == -1)
		return;
	if (!still || ctl_state(&M.ctl, &s2) == -1 || s2.moving ||
	    !joints_equal(s1.joint, s2.joint, 1e-9, NULL))
		return;	/* it may have moved meanwhile: nothing to compare */
	regs_to_joints(regs, j);
	M.results_checked++;
	if (!joints_equal(j, s1.joint, 1e-3, &d)) {
		M.results_bad++;
		failf("mailbox: get_joint_pos seq %u returned %.4f %.4f %.4f "
		    "%.4f %.4f %.4f, the mock is %.4f away", M.seq, j[0], j[1],
		    j[2], j[3], j[4], j[5], d);
	}
}

static void
mbx_get_rapid_rate(void)
{
	struct mbx_block b;
	uint16_t regs[2];
	double v;

	if (mbx_run(K_RATE, C_GET_RAPID_RATE, NULL, 0, false, false, &b) !=
	    END_DONE)
		return;
	if (mbc_read(&M.c, OP_RIR, IR_CMD_RESULT, 2, regs) == -1)
		return;
	v = (double)get_f32(regs);
	M.results_checked++;
	if (fabs(v - 1.0) > 1e-6) {
		M.results_bad++;
		failf("mailbox: get_rapid_rate seq %u returned %g, not 1",
		    M.seq, v);
	}
}

static void
mbx_set_dout(void)
{
	unsigned index = rng_range(&M.r, MBX_DOUT_BASE + 1,
	    MBX_DOUT_BASE + MBX_DOUT_N);	/* 1-based */
	/* type, index, value, a pad, submod (i32, even): map 2 */
	uint16_t p[6] = {0, (uint16_t)index, 0, 0, 0, 0};
	bool clean = atomic_load(&g_healthy) != 0;
	unsigned epoch = atomic_load(&g_epoch);
	struct mbx_block b;
	uint64_t deadline;
	uint8_t bit = 2;

	if (mbc_read(&M.c, OP_RC, (int)index - 1, 1, &bit) == -1)
		return;
	p[2] = !bit;
	if (mbx_run(K_DOUT, C_SET_DOUT, p, 6, false, false, &b) != END_DONE ||
	    !window_clean(clean, epoch))
		return;
	deadline = mono_ms() + O.readback_ms;
	while (mono_ms() < deadline) {
		if (mbc_read(&M.c, OP_RC, (int)index - 1, 1, &bit) == 0 &&
		    bit == p[2])
			break;
		sleep_ms(10);
	}
	if (!window_clean(clean, epoch))
		return;
	M.dout_checked++;
	if (bit != p[2]) {
		M.dout_bad++;
		failf("mailbox: set_digital_output %u -> %u done, coil %u "
		    "reads %u after %u ms", index, p[2], index - 1, bit,
		    O.readback_ms);
	}
}

/* Powers and enables the robot when the mock says it is not. */
static void
mbx_ensure_enabled(void)
{
	struct mstate s;
	struct mbx_block b;

	if (ctl_state(&M.ctl, &s) == -1)
		return;
	if (!s.powered) {
		if (rng_next(&M.r) % 2)
			mbx_action(CO_POWER_ON - CO_ACTION);
		else
			mbx_run(K_POWER, C_POWER_ON, NULL, 0, false, false, &b);
	}
	if (!s.enabled) {
		if (rng_next(&M.r) % 2)
			mbx_action(CO_ENABLE - CO_ACTION);
		else
			mbx_run(K_ENABLE, C_ENABLE, NULL, 0, false, false, &b);
	}
}

static void *
mbx_main(void *arg)
{
	struct mbx_block b;
	unsigned w;

	(void)arg;
	while (running()) {
		if (!mbc_ensure(&M.c)) {
			sleep_ms(50);
			continue;
		}
		w = rng_range(&M.r, 0, 99);
		if (w < 30)
			mbx_get_joint_pos();
		else if (w < 45)
			mbx_get_rapid_rate();
		else if (w < 70) {
			mbx_ensure_enabled();
			mbx_joint_move(false);
		} else if (w < 74) {
			mbx_ensure_enabled();
			mbx_joint_move(true);
		} else if (w < 88)
			mbx_set_dout();
		else if (w < 91)
			mbx_run(K_POWER, C_POWER_ON, NULL, 0, false, false, &b);
		else if (w < 94)
			mbx_run(K_ENABLE, C_ENABLE, NULL, 0, false, false, &b);
		else if (w < 97)
			mbx_action(CO_POWER_ON - CO_ACTION);
		else
			mbx_action(CO_ENABLE - CO_ACTION);
		if (O.pace_ms > 0)
			sleep_ms(rng_range(&M.r, O.pace_ms, O.pace_ms * 4));
	}
	return NULL;
}

/* ---- raw Modbus frames (slow and malformed clients) ------------------------ */

static size_t
adu_read_req(uint8_t *b, uint16_t tid, uint8_t unit, uint8_t fc,
    uint16_t addr, uint16_t qty)
{
	b[0] = (uint8_t)(tid >> 8);
	b[1] = (uint8_t)tid;
	b[2] = 0;
	b[3] = 0;
	b[4] = 0;
	b[5] = 6;
	b[6] = unit;
	b[7] = fc;
	b[8] = (uint8_t)(addr >> 8);
	b[9] = (uint8_t)addr;
	b[10] = (uint8_t)(qty >> 8);
	b[11] = (uint8_t)qty;
	return 12;
}

/*
 * Reads one MBAP frame, byte by byte when slow (a pause of gap_ms
 * between bytes). Returns its length, 0 on EOF, -1 on timeout or error.
 */
static int
adu_read(int fd, uint8_t *b, size_t cap, int timeout_ms, bool slow,
    unsigned gap_ms)
{
	uint64_t deadline = mono_ms() + (uint64_t)timeout_ms;
	size_t have = 0, need = 7;
	ssize_t r;
	int left;

	while (have < need) {
		if (mono_ms() >= deadline)
			return -1;
		left = (int)(deadline - mono_ms());
		if (wait_readable(fd, left) <= 0)
			return -1;
		r = recv(fd, b + have, slow ? 1 : need - have, 0);
		if (r == 0)
			return 0;
		if (r < 0) {
			if (errno == EINTR)
				continue;
			return errno == ECONNRESET ? 0 : -1;
		}
		have += (size_t)r;
		if (have == 7) {
			need = 6u + ((size_t)b[4] << 8 | b[5]);
			if (need > cap || need < 8)
				return -1;
		}
		if (slow && gap_ms > 0)
			sleep_ms(gap_ms);
	}
	return (int)have;
}

/* Whether the peer closes the connection within timeout_ms. */
static bool
peer_closes(int fd, int timeout_ms)
{
	uint64_t deadline = mono_ms() + (uint64_t)timeout_ms;
	uint8_t buf[512];
	ssize_t r;

	while (mono_ms() < deadline) {
		if (wait_readable(fd, (int)(deadline - mono_ms())) <= 0)
			return false;
		r = recv(fd, buf, sizeof(buf), 0);
		if (r == 0 || (r < 0 && errno == ECONNRESET))
			return true;
		if (r < 0 && errno != EINTR)
			return true;
	}
	return false;
}

struct rawstats {
	uint64_t answered, bad, late, connections, max_us, idle_closed;
	uint64_t idle_after_hup;	/* closed late: a reload restarted it */
	uint64_t closed_ok, not_closed, exceptions_ok, truncated, garbage;
	uint64_t refused;
};

/* Checks a response to an FC 4 read of qty registers. */
static bool
adu_ok_read(const uint8_t *b, int len, uint16_t tid, uint16_t qty)
{
	return len == 9 + 2 * qty && b[0] == (uint8_t)(tid >> 8) &&
	    b[1] == (uint8_t)tid && b[2] == 0 && b[3] == 0 && b[7] == 4 &&
	    b[8] == 2 * qty;
}

/* ---- the slow client ----------------------------------------------------- */

static struct slow {
	pthread_t th;
	struct rng r;
	struct rawstats st;
} S;

static void
slow_account(uint64_t t0, bool ok, const char *what)
{
	uint64_t dt = mono_us() - t0;

	if (!ok) {
		S.st.bad++;
		failf("slow client: %s: no valid response", what);
		return;
	}
	S.st.answered++;
	if (dt > S.st.max_us)
		S.st.max_us = dt;
	if (dt > (uint64_t)O.latency_ms * 1000u) {
		S.st.late++;
		failf("slow client: %s: first response byte after %.1f ms",
		    what, (double)dt / 1000.0);
	}
}

static void *
slow_main(void *arg)
{
	uint8_t req[12 * 20], rsp[300];
	uint16_t tid = 1;
	uint64_t t0;
	int fd = -1, len, i, k, mode;
	size_t n;

	(void)arg;
	while (running()) {
		if (fd == -1) {
			fd = tcp_connect(g_mb_port, 2000);
			if (fd == -1) {
				sleep_ms(100);
				continue;
			}
			S.st.connections++;
		}
		mode = (int)(rng_next(&S.r) % 3);
		if (rng_next(&S.r) % 40 == 0 &&
		    mono_ms() + 20000 < atomic_load(&g_t_end_ms)) {
			/* Stall mid-frame past modbus.frame_timeout_ms (5 s)
			   and idle_timeout_s (10): the bridge must drop us,
			   nobody else may notice. */
			uint64_t t_stall = mono_ms(), due;
			bool closed = false;

			n = adu_read_req(req, ++tid, 1, 4, 0, 10);
			if (send_all(fd, req, 5) == -1)
				goto reconnect;
			/* A reload restarts every client's idle clock (see
			   README): the bound counts from the last SIGHUP. */
			for (;;) {
				due = atomic_load(&g_hup_ms) > t_stall ?
				    atomic_load(&g_hup_ms) : t_stall;
				due += 10000 + 4000;
				if (mono_ms() >= due)
					break;
				if (peer_closes(fd, 500)) {
					closed = true;
					break;
				}
			}
			if (closed) {
				S.st.idle_closed++;
				if (mono_ms() - t_stall > 14000)
					S.st.idle_after_hup++;
			} else if (running()) {
				S.st.bad++;
				failf("slow client: stalled mid-frame for %.1f s, "
				    "not closed (idle timeout 10 s)",
				    (double)(mono_ms() - t_stall) / 1000.0);
			}
			goto reconnect;
		}
		if (mode == 0) {	/* byte by byte both ways */
			n = adu_read_req(req, ++tid, 1, 4, 0, 10);
			for (i = 0; i < (int)n && running(); i++) {
				if (send_all(fd, req + i, 1) == -1)
					break;
				sleep_ms(rng_range(&S.r, 5, 60));
			}
			if (i < (int)n)
				goto reconnect;
			t0 = mono_us();
			k = wait_readable(fd, 5000);
			slow_account(t0, k == 1, "byte by byte");
			len = adu_read(fd, rsp, sizeof(rsp), 5000, true, 2);
			if (!adu_ok_read(rsp, len, tid, 10)) {
				S.st.bad++;
				failf("slow client: byte-by-byte response bad "
				    "(%d bytes)", len);
				goto reconnect;
			}
		} else if (mode == 1) {	/* stall mid-frame */
			n = adu_read_req(req, ++tid, 1, 4, 7000, 10);
			k = (int)rng_range(&S.r, 1, 11);
			if (send_all(fd, req, (size_t)k) == -1)
				goto reconnect;
			sleep_ms(rng_range(&S.r, 500, 3000));
			if (send_all(fd, req + k, n - (size_t)k) == -1)
				goto reconnect;
			t0 = mono_us();
			len = adu_read(fd, rsp, sizeof(rsp), 5000, false, 0);
			slow_account(t0, adu_ok_read(rsp, len, tid, 10),
			    "stalled mid-frame");
			if (!adu_ok_read(rsp, len, tid, 10))
				goto reconnect;
		} else {	/* pipeline 20 requests, read them later */
			uint16_t first = (uint16_t)(tid + 1);

			for (i = 0; i < 20; i++)
				adu_read_req(req + 12 * i, ++tid, 1, 4,
				    (uint16_t)(i * 50), 100);
			if (send_all(fd, req, sizeof(req)) == -1)
				goto reconnect;
			sleep_ms(rng_range(&S.r, 200, 2000));
			for (i = 0; i < 20; i++) {
				t0 = mono_us();
				len = adu_read(fd, rsp, sizeof(rsp), 5000, false,
				    0);
				if (!adu_ok_read(rsp, len,
				    (uint16_t)(first + i), 100)) {
					S.st.bad++;
					failf("slow client: pipelined response "
					    "%d bad (%d bytes)", i, len);
					goto reconnect;
				}
				slow_account(t0, true, "pipelined");
			}
		}
		sleep_ms(rng_range(&S.r, 50, 300));
		continue;
reconnect:
		close(fd);
		fd = -1;
	}
	if (fd != -1)
		close(fd);
	return NULL;
}

/* ---- the slowloris share ---------------------------------------------------- */

/*
 * LORIS_HOSTS[i] opens LORIS_CONNS[i] connections. The first tries more
 * than modbus.max_clients_per_host (LORIS_CAP), so that the cap refuses
 * some; together they stay below max_clients with the good clients, so
 * that a good client is never evicted (eviction has its own tests).
 */
#define LORIS_CAP	24
#define LORIS_N		30
static const char *const loris_hosts[] = {"127.0.0.2", "127.0.0.3"};
static const unsigned loris_conns[] = {LORIS_CAP + 4, LORIS_N - LORIS_CAP - 4};
#define LORIS_GAP_MS	400	/* one byte this often */
#define LORIS_FRAME_MS	5000	/* modbus.frame_timeout_ms of the soak */

static struct loris {
	pthread_t th;
	struct rng r;
	uint64_t connects, closed, bytes;
} L;

static void *
loris_main(void *arg)
{
	/* The issue's attack: a header announcing 254 bytes, then a byte
	   at a time (the frame would take 100 s at this pace). */
	static const uint8_t hdr[7] = {0, 1, 0, 0, 0, 0xfe, 1};
	static const uint8_t zero;
	struct {
		int fd;
		const char *src;
		unsigned sent;
		uint64_t next_ms;
	} c[LORIS_N];
	size_t i, h, k = 0;
	uint64_t now;

	(void)arg;
	for (h = 0; h < sizeof(loris_conns) / sizeof(loris_conns[0]); h++)
		for (i = 0; i < loris_conns[h]; i++, k++) {
			c[k].fd = -1;
			c[k].src = loris_hosts[h];
			/* Staggered, so that the daemon's descriptor count
			   does not swing with the frame timeouts. */
			c[k].next_ms = mono_ms() + rng_range(&L.r, 0,
			    LORIS_FRAME_MS);
		}
	while (running()) {
		now = mono_ms();
		for (k = 0; k < LORIS_N; k++) {
			if (c[k].fd != -1 && wait_readable(c[k].fd, 0) == 1) {
				uint8_t junk[64];

				if (recv(c[k].fd, junk, sizeof(junk),
				    MSG_DONTWAIT) <= 0) {
					/* Closed: refused by the cap, or
					   the frame timeout. */
					L.closed++;
					close(c[k].fd);
					c[k].fd = -1;
					c[k].next_ms = now + rng_range(&L.r, 50,
					    300);
				}
			}
			if (now < c[k].next_ms)
				continue;
			if (c[k].fd == -1) {
				c[k].fd = tcp_connect_from(c[k].src, g_mb_port,
				    1000);
				c[k].sent = 0;
				if (c[k].fd == -1) {
					c[k].next_ms = now + 200;
					continue;
				}
				L.connects++;
			}
			if (send(c[k].fd, c[k].sent < sizeof(hdr) ?
			    hdr + c[k].sent : &zero, 1, MSG_NOSIGNAL) == 1) {
				c[k].sent++;
				L.bytes++;
			}
			c[k].next_ms = now + LORIS_GAP_MS;
		}
		sleep_ms(20);
	}
	for (k = 0; k < LORIS_N; k++)
		if (c[k].fd != -1)
			close(c[k].fd);
	return NULL;
}

/* ---- the malformed client -------------------------------------------------- */

static struct bad {
	pthread_t th;
	struct rng r;
	struct rawstats st;
} B;

/* Sends a well-formed FC 4 request on fd and checks its answer. */
static bool
bad_still_serves(int fd, uint16_t tid)
{
	uint8_t req[12], rsp[64];
	int len;

	adu_read_req(req, tid, 1, 4, 0, 4);
	if (send_all(fd, req, 12) == -1)
		return false;
	len = adu_read(fd, rsp, sizeof(rsp), (int)O.latency_ms, false, 0);
	if (!adu_ok_read(rsp, len, tid, 4))
		return false;
	B.st.answered++;
	return true;
}

/* Sends req and expects exception exc to function fc. */
static void
bad_expect_exception(int fd, const uint8_t *req, size_t n, uint8_t fc,
    uint8_t exc, const char *what)
{
	uint8_t rsp[64];
	uint64_t t0 = mono_us();
	int len;

	if (send_all(fd, req, n) == -1) {
		B.st.bad++;
		failf("malformed client: %s: send failed", what);
		return;
	}
	len = adu_read(fd, rsp, sizeof(rsp), (int)O.latency_ms, false, 0);
	if (len == 9 && rsp[0] == req[0] && rsp[1] == req[1] &&
	    rsp[7] == (fc | 0x80) && rsp[8] == exc) {
		B.st.exceptions_ok++;
		B.st.answered++;
		if (mono_us() - t0 > B.st.max_us)
			B.st.max_us = mono_us() - t0;
		if (!bad_still_serves(fd, (uint16_t)((req[0] << 8 | req[1]) +
		    1))) {
			B.st.bad++;
			failf("malformed client: %s: no answer to a good "
			    "request after the exception", what);
		}
		return;
	}
	B.st.bad++;
	failf("malformed client: %s: expected exception %u to FC %u, got "
	    "%d bytes (fc %u code %u)", what, exc, fc, len, len > 7 ? rsp[7] : 0,
	    len > 8 ? rsp[8] : 0);
}

static void
bad_expect_close(int fd, const char *what)
{
	if (peer_closes(fd, 2000))
		B.st.closed_ok++;
	else {
		B.st.not_closed++;
		failf("malformed client: %s: connection not closed", what);
	}
}

static void *
bad_main(void *arg)
{
	uint8_t buf[600];
	uint16_t tid;
	size_t n, i;
	int fd, kind;

	(void)arg;
	while (running()) {
		fd = tcp_connect(g_mb_port, 2000);
		if (fd == -1) {
			B.st.refused++;
			sleep_ms(100);
			continue;
		}
		B.st.connections++;
		tid = (uint16_t)rng_next(&B.r);
		kind = (int)(rng_next(&B.r) % 10);
		switch (kind) {
		case 0:	/* random bytes */
			n = rng_range(&B.r, 20, sizeof(buf));
			for (i = 0; i < n; i++)
				buf[i] = (uint8_t)rng_next(&B.r);
			buf[2] = (uint8_t)(buf[2] | 1);	/* not protocol 0 */
			send_all(fd, buf, n);
			B.st.garbage++;
			bad_expect_close(fd, "random bytes");
			break;
		case 1:	/* protocol identifier not 0 */
			adu_read_req(buf, tid, 1, 4, 0, 10);
			buf[2] = 0x12;
			buf[3] = 0x34;
			send_all(fd, buf, 12);
			bad_expect_close(fd, "protocol id 0x1234");
			break;
		case 2:	/* MBAP length out of range */
			adu_read_req(buf, tid, 1, 4, 0, 10);
			n = rng_range(&B.r, 0, 3);
			buf[4] = n == 0 ? 0 : n == 1 ? 0 : n == 2 ? 0x01 : 0xff;
			buf[5] = n == 0 ? 0 : n == 1 ? 1 : n == 2 ? 0x00 : 0xff;
			send_all(fd, buf, 12);
			bad_expect_close(fd, "MBAP length out of range");
			break;
		case 3:	/* a frame cut short, then gone */
			adu_read_req(buf, tid, 1, 4, 0, 10);
			buf[5] = 200;
			send_all(fd, buf, rng_range(&B.r, 1, 12));
			B.st.truncated++;
			break;
		case 4:	/* unknown function */
			adu_read_req(buf, tid, 1, 0x2B, 0, 0);
			buf[5] = 2;
			bad_expect_exception(fd, buf, 8, 0x2B, 1,
			    "unknown function 0x2B");
			break;
		case 5:	/* quantity 0 */
			adu_read_req(buf, tid, 1, 3, 0, 0);
			bad_expect_exception(fd, buf, 12, 3, 3, "FC 3 qty 0");
			break;
		case 6:	/* quantity above the limit */
			adu_read_req(buf, tid, 1, 4, 0, 126);
			bad_expect_exception(fd, buf, 12, 4, 3, "FC 4 qty 126");
			break;
		case 7:	/* past the end of the table */
			adu_read_req(buf, tid, 1, 4, 11995, 10);
			bad_expect_exception(fd, buf, 12, 4, 2,
			    "FC 4 past the table");
			break;
		case 8:	/* a write to a read-only row */
			adu_read_req(buf, tid, 1, 6, 0, 0);
			buf[7] = 6;
			buf[8] = 0x10;	/* holding 4096 lies in a hole */
			buf[9] = 0x00;
			bad_expect_exception(fd, buf, 12, 6, 2,
			    "FC 6 to a hole");
			break;
		default: /* connect and leave */
			break;
		}
		close(fd);
		sleep_ms(rng_range(&B.r, 10, 100));
	}
	return NULL;
}

/* ---- the fault injector ---------------------------------------------------- */

enum fault {
	F_DROP_CMD,
	F_DROP_FEED,
	F_DELAY,
	F_WITHHOLD,
	F_SPLIT,
	F_STICK,
	F_GARBAGE,
	F_FEED_STOP,
	F_NO_CMDNAME,
	F_INT_ERRCODE,
	F_BAD_LEN,
	F_PSTOP,
	F_TAKE_PORT,
	F_REFUSE,
	F_WITHHOLD_STOP,
	F_SIGHUP,
	F__N
};

static const char *const fault_names[F__N] = {
	"drop_command", "drop_feed", "reply_delay", "withhold", "split_chunk",
	"stick", "garbage", "feed_stopped", "no_cmdname", "int_errorcode",
	"bad_len", "protective_stop", "take_port", "refuse_commands",
	"withhold_stop", "sighup",
};

struct fstat {
	uint64_t injected, recovered, failed;
	uint64_t max_recover_ms, sum_recover_ms;
};

static struct inj {
	pthread_t th;
	struct mbc c;
	struct ctl ctl;
	struct rng r;
	bool enabled[F__N];
	struct fstat f[F__N];
	uint64_t injected, recoveries, recover_fail, max_recover_ms;
	int max_recover_kind;
	uint64_t takeovers, clear_retries;
	uint64_t forced;	/* recoveries forced by reconnecting */
	uint64_t relapses;	/* out of step again after settling */
	uint64_t stops_behind;	/* stop coil written behind a lost reply */
	bool final_ok;
	unsigned final_ms;
	FILE *csv;		/* every fault: when, which, recovery */
} I;

/*
 * Whether the bridge shows the mock's true state: links up, feed fresh,
 * power, enable and protective stop as the mock has them, and the joints
 * equal while the robot is still. why says what is still off.
 */
static bool
recovered_now(char *why, size_t len)
{
	struct mstate s1, s2;
	uint16_t ir[3], jr[12];
	uint8_t di[6];
	double j[6], d;

	if (mbc_read(&I.c, OP_RIR, IR_CMD_LINK, 3, ir) == -1) {
		snprintf(why, len, "status not readable");
		return false;
	}
	if (ir[0] != LINK_UP || ir[1] != LINK_UP || ir[2] != 1) {
		snprintf(why, len, "cmd_link %u feed_link %u feed_fresh %u",
		    ir[0], ir[1], ir[2]);
		return false;
	}
	if (ctl_state(&I.ctl, &s1) == -1) {
		snprintf(why, len, "mock state not readable");
		return false;
	}
	if (mbc_read(&I.c, OP_RDI, DI_POWERED, 6, di) == -1 ||
	    mbc_read(&I.c, OP_RIR, IR_JOINTS, 12, jr) == -1 ||
	    ctl_state(&I.ctl, &s2) == -1) {
		snprintf(why, len, "status not readable");
		return false;
	}
	if (s1.moving || s2.moving ||
	    !joints_equal(s1.joint, s2.joint, 1e-9, NULL)) {
		snprintf(why, len, "robot moving");
		return false;
	}
	if (di[0] != (s2.powered > 0) || di[1] != (s2.enabled > 0) ||
	    di[5] != (s2.pstop > 0)) {
		snprintf(why, len, "powered %u/%d enabled %u/%d pstop %u/%d "
		    "(bridge/mock)", di[0], s2.powered, di[1], s2.enabled,
		    di[5], s2.pstop);
		return false;
	}
	regs_to_joints(jr, j);
	if (!joints_equal(j, s2.joint, 1e-3, &d)) {
		snprintf(why, len, "joints %.4f from the mock's (j1 %.4f/%.4f)",
		    d, j[0], s2.joint[0]);
		return false;
	}
	return true;
}

/* Waits for a recovery; its time in ms, or -1 after bound_ms. */
static long
wait_recovered(unsigned bound_ms, char *why, size_t len)
{
	uint64_t t0 = mono_ms();

	snprintf(why, len, "not checked");
	while (!atomic_load(&g_abort)) {
		if (recovered_now(why, len))
			return (long)(mono_ms() - t0);
		if (mono_ms() - t0 > bound_ms)
			return -1;
		sleep_ms(20);
	}
	return -1;
}

/* Clears a protective stop with the clear_error coil. */
static void
inj_clear_pstop(void)
{
	uint64_t deadline;
	uint8_t bit = 1, failed = 0;
	int attempt;

	for (attempt = 0; attempt < 3; attempt++) {
		if (attempt > 0)
			I.clear_retries++;
		if (mbc_coil_edge(&I.c, CO_CLEAR_ERROR) == -1)
			continue;
		deadline = mono_ms() + mbx_bound_ms(false);
		while (mono_ms() < deadline) {
			if (mbc_read(&I.c, OP_RDI, DI_ACTION_BUSY +
			    (CO_CLEAR_ERROR - CO_ACTION), 1, &bit) == 0 &&
			    bit == 0)
				break;
			sleep_ms(10);
		}
		mbc_write_bit(&I.c, CO_CLEAR_ERROR, 0);
		if (bit != 0) {
			failf("injector: clear_error coil still 1 after %u ms",
			    mbx_bound_ms(false));
			continue;
		}
		if (mbc_read(&I.c, OP_RDI, DI_ACTION_FAILED + 8, 1,
		    &failed) == 0 && !failed)
			return;
		note(1, "clear_error failed, again");
		sleep_ms(200);
	}
	failf("injector: clear_error did not clear the protective stop");
}

static void inj_hold(unsigned ms);

/* The mock's count of commands received minus replies sent, or -1. */
static long
inj_unanswered(void)
{
	char ans[400];
	cJSON *o;
	const cJSON *c, *r;
	long v = -1;

	if (ctl_cmd(&I.ctl, "stats", ans, sizeof(ans)) == -1)
		return -1;
	o = cJSON_Parse(ans);
	c = cJSON_GetObjectItemCaseSensitive(o, "commands");
	r = cJSON_GetObjectItemCaseSensitive(o, "replies");
	if (cJSON_IsNumber(c) && cJSON_IsNumber(r))
		v = (long)(c->valuedouble - r->valuedouble);
	cJSON_Delete(o);
	return v;
}

/*
 * A reply goes missing, and while its command waits for it the PLC
 * presses stop (an urgent command, sent at once behind the one in
 * flight). Whatever the bridge does, no command may end with another
 * one's reply: the mailbox client checks the cmdName of each reply.
 */
static void
inj_withhold_stop(unsigned hold)
{
	uint64_t end = mono_ms() + hold;
	long base = inj_unanswered();

	ctl_ok(&I.ctl, "set withhold 1");
	/* Wait until a reply was withheld (a command now hangs). */
	while (mono_ms() < end && running() && base >= 0 &&
	    inj_unanswered() <= base)
		sleep_ms(5);
	if (inj_unanswered() > base) {
		I.stops_behind++;
		mbc_coil_edge(&I.c, CO_STOP_PROGRAM);
	}
	inj_hold((unsigned)(end > mono_ms() ? end - mono_ms() : 0));
	ctl_ok(&I.ctl, "set withhold 0");
}

/* Another client takes port 10001 for a while, again when kicked out. */
static void
inj_take_port(unsigned hold_ms)
{
	static const char req[] = "{\"cmdName\":\"get_robot_state\"}";
	uint64_t end = mono_ms() + hold_ms, next = 0;
	uint8_t buf[4096];
	int fd = -1;
	ssize_t r;

	while (mono_ms() < end && running()) {
		if (fd == -1 && mono_ms() >= next) {
			fd = tcp_connect(g_cmd_port, 1000);
			next = mono_ms() + 300;
			if (fd != -1) {
				I.takeovers++;
				send_all(fd, req, sizeof(req) - 1);
			}
		}
		if (fd != -1 && wait_readable(fd, 50) == 1) {
			r = recv(fd, buf, sizeof(buf), 0);
			if (r <= 0) {	/* the bridge took the port back */
				close(fd);
				fd = -1;
			}
		} else
			sleep_ms(50);
	}
	if (fd != -1)
		close(fd);
}

static void
inj_hold(unsigned ms)
{
	uint64_t end = mono_ms() + ms;

	while (mono_ms() < end && running())
		sleep_ms(20);
}

/*
 * Applies fault f, holds it, clears it. Returns how much longer than
 * --recover-ms its recovery may take; *settle is how long its effects
 * can linger after the recovery (replies already delayed, a withheld
 * reply's timeout still to come), before the window counts as healthy.
 */
static unsigned
inj_apply(enum fault f, unsigned hold, unsigned *settle)
{
	unsigned extra = 0, v;

	*settle = 0;

	switch (f) {
	case F_DROP_CMD:
		ctl_ok(&I.ctl, "drop command");
		break;
	case F_DROP_FEED:
		ctl_ok(&I.ctl, "drop feed");
		break;
	case F_DELAY:
		v = rng_range(&I.r, 50, 1500);
		note(2, "reply delay %u ms", v);
		ctl_ok(&I.ctl, "set reply_delay_ms %u", v);
		inj_hold(hold);
		ctl_ok(&I.ctl, "set reply_delay_ms 0");
		*settle = v + 100;
		break;
	case F_WITHHOLD:
		ctl_ok(&I.ctl, "set withhold 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set withhold 0");
		/* A reply withheld just now is noticed only at its timeout. */
		extra = O.command_timeout_ms;
		*settle = O.command_timeout_ms + 200;
		break;
	case F_SPLIT:
		v = rng_range(&I.r, 1, 64);
		note(2, "split chunk %u", v);
		ctl_ok(&I.ctl, "set split_chunk %u", v);
		inj_hold(hold);
		ctl_ok(&I.ctl, "set split_chunk 0");
		break;
	case F_STICK:
		ctl_ok(&I.ctl, "set stick %u", rng_range(&I.r, 2, 5));
		inj_hold(hold);
		ctl_ok(&I.ctl, "set stick 0");
		break;
	case F_GARBAGE:
		ctl_ok(&I.ctl, "set garbage 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set garbage 0");
		break;
	case F_FEED_STOP:
		ctl_ok(&I.ctl, "set feed_stopped 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set feed_stopped 0");
		break;
	case F_NO_CMDNAME:
		ctl_ok(&I.ctl, "set no_cmdname 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set no_cmdname 0");
		break;
	case F_INT_ERRCODE:
		ctl_ok(&I.ctl, "set int_errorcode 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set int_errorcode 0");
		break;
	case F_BAD_LEN:
		ctl_ok(&I.ctl, "set bad_len 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set bad_len 0");
		break;
	case F_PSTOP:
		ctl_ok(&I.ctl, "pstop");
		inj_hold(hold);
		inj_clear_pstop();
		break;
	case F_TAKE_PORT:
		inj_take_port(hold);
		break;
	case F_WITHHOLD_STOP:
		inj_withhold_stop(hold);
		extra = O.command_timeout_ms;
		*settle = O.command_timeout_ms + 200;
		break;
	case F_SIGHUP:
		/* Reload the same configuration under load. */
		atomic_store(&g_hup_ms, mono_ms());
		kill(g_daemon_pid, SIGHUP);
		inj_hold(hold / 4);
		break;
	case F_REFUSE:
		ctl_ok(&I.ctl, "set refuse_commands 1");
		ctl_ok(&I.ctl, "drop command");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set refuse_commands 0");
		break;
	case F__N:
		break;
	}
	return extra;
}

/*
 * The next fault: from a bag holding each enabled kind once, in random
 * order, refilled when empty, so that every kind comes up every round.
 */
static enum fault
inj_pick(void)
{
	static enum fault bag[F__N];
	static unsigned left;
	unsigned i, j;
	enum fault t;

	if (left == 0) {
		for (i = 0; i < F__N; i++)
			if (I.enabled[i])
				bag[left++] = (enum fault)i;
		for (i = left - 1; i > 0; i--) {
			j = rng_next(&I.r) % (i + 1);
			t = bag[i];
			bag[i] = bag[j];
			bag[j] = t;
		}
	}
	return bag[--left];
}

static void *
inj_main(void *arg)
{
	char why[200];
	unsigned hold, extra, settle;
	enum fault f;
	long ms, ms2;

	(void)arg;
	while (running()) {
		inj_hold(rng_range(&I.r, O.gap_min_ms, O.gap_max_ms));
		if (!running())
			break;
		f = inj_pick();
		hold = rng_range(&I.r, O.hold_min_ms, O.hold_max_ms);
		atomic_store(&g_healthy, 0);
		atomic_fetch_add(&g_epoch, 1);
		I.injected++;
		I.f[f].injected++;
		note(1, "fault %s (hold %u ms)", fault_names[f], hold);
		extra = inj_apply(f, hold, &settle);
		ms = wait_recovered(O.recover_ms + extra, why, sizeof(why));
		if (I.csv != NULL)
			fprintf(I.csv, "%.3f,%s,%u,%ld,%s\n", t_rel(),
			    fault_names[f], hold, ms, ms >= 0 ? "in step" : why);
		if (ms >= 0 && settle > 0) {
			/* What lingers must also leave the bridge in step. */
			inj_hold(settle);
			ms2 = wait_recovered(O.recover_ms, why, sizeof(why));
			if (ms2 < 0) {
				I.relapses++;
				failf("injector: in step after %s, then not "
				    "again within %u ms of settling: %s",
				    fault_names[f], O.recover_ms, why);
				ms2 = wait_recovered(30000, why, sizeof(why));
			}
		}
		if (ms < 0) {
			I.recover_fail++;
			I.f[f].failed++;
			failf("injector: no recovery within %u ms after %s "
			    "cleared: %s", O.recover_ms + extra, fault_names[f],
			    why);
			/*
			 * Give it another bound; then force both links to
			 * reconnect (a fresh connection is what an operator
			 * would try), so that the rest of the run still
			 * tests something. Counted apart: still a FAIL.
			 */
			ms = wait_recovered(O.recover_ms, why, sizeof(why));
			if (ms < 0) {
				I.forced++;
				ctl_ok(&I.ctl, "drop feed");
				ctl_ok(&I.ctl, "drop command");
				ms = wait_recovered(30000, why, sizeof(why));
				fprintf(stderr, "soak: [%8.3f] after %s: forced "
				    "both links to reconnect: %s (%ld ms)\n",
				    t_rel(), fault_names[f], ms >= 0 ?
				    "recovered" : why, ms);
			} else
				fprintf(stderr, "soak: [%8.3f] after %s: "
				    "recovered late, %ld ms past the bound\n",
				    t_rel(), fault_names[f], ms);
		} else {
			I.recoveries++;
			I.f[f].recovered++;
			I.f[f].sum_recover_ms += (uint64_t)ms;
			if ((uint64_t)ms > I.f[f].max_recover_ms)
				I.f[f].max_recover_ms = (uint64_t)ms;
			if ((uint64_t)ms > I.max_recover_ms) {
				I.max_recover_ms = (uint64_t)ms;
				I.max_recover_kind = (int)f;
			}
			note(1, "recovered from %s in %ld ms", fault_names[f],
			    ms);
		}
		atomic_store(&g_healthy, 1);
	}
	/* Whatever is left on: off, then the bridge must be in step. */
	ctl_ok(&I.ctl, "reset");
	ms = wait_recovered(O.recover_ms + O.command_timeout_ms, why,
	    sizeof(why));
	I.final_ok = ms >= 0;
	I.final_ms = ms >= 0 ? (unsigned)ms : 0;
	if (!I.final_ok)
		failf("injector: final state not recovered: %s", why);
	return NULL;
}

/* ---- the daemon and the mock as children ---------------------------------- */

static char g_workdir[256];

static pid_t
spawn(char *const argv[], const char *logpath)
{
	pid_t pid = fork();
	int fd;

	if (pid != 0)
		return pid;
	prctl(PR_SET_PDEATHSIG, SIGTERM);
	signal(SIGPIPE, SIG_DFL);
	fd = open(logpath, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND, 0644);
	if (fd != -1) {
		dup2(fd, 1);
		dup2(fd, 2);
		close(fd);
	}
	fd = open("/dev/null", O_RDONLY);
	if (fd != -1) {
		dup2(fd, 0);
		close(fd);
	}
	execvp(argv[0], argv);
	fprintf(stderr, "soak: exec %s: %s\n", argv[0], strerror(errno));
	_exit(127);
}

/* Waits up to ms for pid to exit; its wait status, or -1. */
static int
wait_exit(pid_t pid, unsigned ms, int *status)
{
	uint64_t end = mono_ms() + ms;
	pid_t r;

	for (;;) {
		r = waitpid(pid, status, WNOHANG);
		if (r == pid)
			return 0;
		if (r == -1 && errno != EINTR)
			return -1;
		if (mono_ms() >= end)
			return -1;
		sleep_ms(10);
	}
}

static uint16_t
free_port(void)
{
	struct sockaddr_in sin;
	socklen_t slen = sizeof(sin);
	uint16_t port = 0;
	int fd = socket(AF_INET, SOCK_STREAM, 0);

	if (fd == -1)
		return 0;
	memset(&sin, 0, sizeof(sin));
	sin.sin_family = AF_INET;
	sin.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	if (bind(fd, (struct sockaddr *)&sin, sizeof(sin)) == 0 &&
	    getsockname(fd, (struct sockaddr *)&sin, &slen) == 0)
		port = ntohs(sin.sin_port);
	close(fd);
	return port;
}

static int
start_mock(void)
{
	char period[16], ports[300], log[300];
	char *argv[16];
	uint64_t end;
	unsigned c, f, k;
	FILE *pf;
	int n = 0;

	snprintf(period, sizeof(period), "%u", O.feed_period_ms);
	snprintf(ports, sizeof(ports), "%s/ports", g_workdir);
	snprintf(log, sizeof(log), "%s/mock.log", g_workdir);
	argv[n++] = (char *)(uintptr_t)O.mock;
	argv[n++] = (char *)(uintptr_t)"--command-port";
	argv[n++] = (char *)(uintptr_t)"0";
	argv[n++] = (char *)(uintptr_t)"--feed-port";
	argv[n++] = (char *)(uintptr_t)"0";
	argv[n++] = (char *)(uintptr_t)"--control-port";
	argv[n++] = (char *)(uintptr_t)"0";
	argv[n++] = (char *)(uintptr_t)"--ports-file";
	argv[n++] = ports;
	argv[n++] = (char *)(uintptr_t)"--feed-period";
	argv[n++] = period;
	argv[n] = NULL;
	unlink(ports);	/* a reused work dir has the last run's */
	g_mock_pid = spawn(argv, log);
	if (g_mock_pid == -1)
		return -1;
	end = mono_ms() + 5000;
	while (mono_ms() < end) {
		pf = fopen(ports, "r");
		if (pf != NULL) {
			n = fscanf(pf, "%u %u %u", &c, &f, &k);
			fclose(pf);
			if (n == 3 && c > 0 && f > 0 && k > 0) {
				g_cmd_port = (uint16_t)c;
				g_feed_port = (uint16_t)f;
				g_ctl_port = (uint16_t)k;
				return 0;
			}
		}
		if (waitpid(g_mock_pid, NULL, WNOHANG) == g_mock_pid) {
			g_mock_pid = -1;
			break;
		}
		sleep_ms(20);
	}
	fprintf(stderr, "soak: jaka-mock did not write %s (log %s)\n", ports,
	    log);
	return -1;
}

/* ---- the TLS share ------------------------------------------------------ */

static uint16_t g_tls_port;

static struct tls_share {
	pthread_t th[8];
	SSL_CTX *ctx;
	atomic_ullong requests, answered, failed, handshakes, hs_failed;
	atomic_ullong max_us;
	pthread_mutex_t mu;
	struct hist h;
} T = {.mu = PTHREAD_MUTEX_INITIALIZER};

/* The CA, the bridge's certificate and an operator's, in the workdir. */
static int
tls_make_pki(void)
{
	char cmd[1024];

	snprintf(cmd, sizeof(cmd), "%s ca '%s/pki' >/dev/null && %s server "
	    "'%s/pki' 127.0.0.1 >/dev/null && %s client '%s/pki' soak "
	    "operator >/dev/null", O.pki_helper, g_workdir, O.pki_helper,
	    g_workdir, O.pki_helper, g_workdir);
	if (system(cmd) != 0) {
		fprintf(stderr, "soak: %s failed (--tls-clients 0 runs "
		    "without the TLS share)\n", O.pki_helper);
		return -1;
	}
	return 0;
}

static SSL *
tls_open(int *fdp)
{
	struct timeval tv = {3, 0};
	SSL *ssl;
	int fd = tcp_connect_from("127.0.0.5", g_tls_port, 2000);

	atomic_fetch_add(&T.handshakes, 1);
	if (fd == -1) {
		atomic_fetch_add(&T.hs_failed, 1);
		return NULL;
	}
	setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
	setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
	ssl = SSL_new(T.ctx);
	if (ssl == NULL || SSL_set_fd(ssl, fd) != 1 || SSL_connect(ssl) != 1) {
		ERR_clear_error();
		SSL_free(ssl);
		close(fd);
		atomic_fetch_add(&T.hs_failed, 1);
		return NULL;
	}
	*fdp = fd;
	return ssl;
}

/* One FC 4 read of 2 registers at 76 (bridge.boot_id) over TLS. */
static bool
tls_request(SSL *ssl, uint16_t tid)
{
	uint8_t req[12] = {(uint8_t)(tid >> 8), (uint8_t)tid, 0, 0, 0, 6, 1, 4,
	    0, 76, 0, 2}, rsp[13];
	int got = 0, r;

	if (SSL_write(ssl, req, sizeof(req)) != (int)sizeof(req))
		return false;
	while (got < (int)sizeof(rsp)) {
		r = SSL_read(ssl, rsp + got, (int)sizeof(rsp) - got);
		if (r <= 0)
			return false;
		got += r;
	}
	return rsp[0] == req[0] && rsp[1] == req[1] && rsp[7] == 4 &&
	    rsp[8] == 4;
}

static void *
tls_main(void *arg)
{
	uintptr_t me = (uintptr_t)arg;
	SSL *ssl = NULL;
	int fd = -1;
	uint16_t tid = (uint16_t)(me << 12);
	unsigned n = 0;

	while (running()) {
		uint64_t t0, us;

		if (ssl == NULL && (ssl = tls_open(&fd)) == NULL) {
			if (running())
				failf("tls %lu: handshake with the bridge "
				    "failed", (unsigned long)me);
			sleep_ms(200);
			continue;
		}
		t0 = mono_us();
		atomic_fetch_add(&T.requests, 1);
		if (!tls_request(ssl, ++tid)) {
			ERR_clear_error();
			if (running()) {
				atomic_fetch_add(&T.failed, 1);
				failf("tls %lu: request %u not answered",
				    (unsigned long)me, n);
			}
			SSL_free(ssl);
			close(fd);
			ssl = NULL;
			continue;
		}
		us = mono_us() - t0;
		atomic_fetch_add(&T.answered, 1);
		pthread_mutex_lock(&T.mu);
		hist_add(&T.h, us);
		pthread_mutex_unlock(&T.mu);
		if (us > atomic_load(&T.max_us))
			atomic_store(&T.max_us, us);
		if (us > (uint64_t)O.latency_ms * 1000u)
			failf("tls %lu: answered after %llu ms", (unsigned long)me,
			    (unsigned long long)(us / 1000));
		if (++n % 100 == 0) {	/* handshake churn */
			SSL_shutdown(ssl);
			SSL_free(ssl);
			close(fd);
			ssl = NULL;
		}
		sleep_ms(O.pace_ms * 3);
	}
	if (ssl != NULL) {
		SSL_free(ssl);
		close(fd);
	}
	return NULL;
}

static int
tls_start(void)
{
	char path[600];
	uintptr_t i;

	if (O.tls_clients == 0)
		return 0;
	T.ctx = SSL_CTX_new(TLS_client_method());
	if (T.ctx == NULL)
		return -1;
	snprintf(path, sizeof(path), "%s/pki/ca.crt", g_workdir);
	if (SSL_CTX_load_verify_locations(T.ctx, path, NULL) != 1)
		return -1;
	SSL_CTX_set_verify(T.ctx, SSL_VERIFY_PEER, NULL);
	snprintf(path, sizeof(path), "%s/pki/soak.crt", g_workdir);
	if (SSL_CTX_use_certificate_file(T.ctx, path, SSL_FILETYPE_PEM) != 1)
		return -1;
	snprintf(path, sizeof(path), "%s/pki/soak.key", g_workdir);
	if (SSL_CTX_use_PrivateKey_file(T.ctx, path, SSL_FILETYPE_PEM) != 1)
		return -1;
	for (i = 0; i < O.tls_clients; i++)
		pthread_create(&T.th[i], NULL, tls_main, (void *)i);
	return 0;
}

static void
tls_join(void)
{
	unsigned i;

	for (i = 0; i < O.tls_clients; i++)
		pthread_join(T.th[i], NULL);
	SSL_CTX_free(T.ctx);
}

static void
tls_report(void)
{
	if (O.tls_clients == 0)
		return;
	printf("tls:       %u clients, %llu requests, %llu answered, %llu "
	    "failed; %llu handshakes (%llu failed); p50 %.2f ms, p99 %.2f ms, "
	    "max %.2f ms\n", O.tls_clients,
	    (unsigned long long)atomic_load(&T.requests),
	    (unsigned long long)atomic_load(&T.answered),
	    (unsigned long long)atomic_load(&T.failed),
	    (unsigned long long)atomic_load(&T.handshakes),
	    (unsigned long long)atomic_load(&T.hs_failed),
	    (double)hist_quantile(&T.h, 0.5) / 1000.0,
	    (double)hist_quantile(&T.h, 0.99) / 1000.0,
	    (double)atomic_load(&T.max_us) / 1000.0);
	if (atomic_load(&T.answered) == 0)
		failf("tls: no request answered");
}

static int
write_config(const char *path)
{
	FILE *f = fopen(path, "w");
	char tls_block[1536] = "";

	if (f == NULL)
		return -1;
	if (O.tls_clients > 0)
		snprintf(tls_block, sizeof(tls_block), ",\n"
		    "    \"tls\": {\"port\": %u, \"cert\": \"%s/pki/server.crt\", "
		    "\"key\": \"%s/pki/server.key\", \"ca\": \"%s/pki/ca.crt\", "
		    "\"crl\": \"%s/pki/ca.crl\"}", g_tls_port, g_workdir,
		    g_workdir, g_workdir, g_workdir);
	fprintf(f,
	    "{\n"
	    "  \"robot\": {\n"
	    "    \"host\": \"127.0.0.1\",\n"
	    "    \"command_port\": %u,\n"
	    "    \"feed_port\": %u,\n"
	    "    \"connect_timeout_ms\": 1000,\n"
	    "    \"command_timeout_ms\": %u,\n"
	    "    \"backoff_min_ms\": 100,\n"
	    "    \"backoff_max_ms\": 1000,\n"
	    "    \"feed_period_ms\": %u,\n"
	    "    \"feed_stale_ms\": %u,\n"
	    "    \"max_frame_bytes\": 65536,\n"
	    "    \"queue_length\": %u\n"
	    "  },\n"
	    "  \"modbus\": {\n"
	    "    \"listen\": \"127.0.0.1\",\n"
	    "    \"port\": %u,\n"
	    "    \"unit_ids\": \"any\",\n"
	    "    \"max_clients\": 64,\n"
	    "    \"max_clients_per_host\": %u,\n"
	    "    \"idle_timeout_s\": 10,\n"
	    "    \"frame_timeout_ms\": %u,\n"
	    "    \"allow\": [],\n"
	    "    \"read_only\": [],\n"
	    "    \"float_word_order\": \"ABCD\"%s\n"
	    "  },\n"
	    "  \"commands\": {\n"
	    "    \"deny\": [\"shutdown\"],\n"
	    "    \"motion_timeout_ms\": %u\n"
	    "  },\n"
	    "  \"safety\": {\n"
	    "    \"heartbeat_timeout_ms\": 0,\n"
	    "    \"heartbeat_action\": \"stop_program\",\n"
	    "    \"require_arm\": false\n"
	    "  },\n"
	    "  \"log\": {\n"
	    "    \"level\": \"%s\"\n"
	    "  }\n"
	    "}\n", g_cmd_port, g_feed_port, O.command_timeout_ms,
	    O.feed_period_ms, O.feed_period_ms * 10u < 500u ? 500u :
	    O.feed_period_ms * 10u, O.queue_length, g_mb_port,
	    LORIS_CAP, LORIS_FRAME_MS, tls_block, O.motion_timeout_ms,
	    O.log_level);
	return fclose(f) == 0 ? 0 : -1;
}

static int
start_daemon(void)
{
	char cfg[300], log[300], *wrap = NULL, *tok, *save = NULL;
	char *argv[64];
	int n = 0;

	snprintf(cfg, sizeof(cfg), "%s/jakabridge.json", g_workdir);
	snprintf(log, sizeof(log), "%s/daemon.log", g_workdir);
	g_mb_port = free_port();
	if (O.tls_clients > 0 && (tls_make_pki() == -1 ||
	    (g_tls_port = free_port()) == 0))
		return -1;
	if (g_mb_port == 0 || write_config(cfg) == -1) {
		fprintf(stderr, "soak: cannot write %s\n", cfg);
		return -1;
	}
	if (O.wrapper != NULL && O.wrapper[0] != '\0') {
		wrap = strdup(O.wrapper);
		for (tok = strtok_r(wrap, " \t", &save); tok != NULL && n < 58;
		    tok = strtok_r(NULL, " \t", &save))
			argv[n++] = tok;
	}
	argv[n++] = (char *)(uintptr_t)O.daemon;
	argv[n++] = (char *)(uintptr_t)"-c";
	argv[n++] = cfg;
	argv[n] = NULL;
	g_daemon_pid = spawn(argv, log);
	free(wrap);
	return g_daemon_pid == -1 ? -1 : 0;
}

/* Waits until the bridge answers and has both links up and a fresh feed. */
static int
wait_ready(void)
{
	uint64_t end = mono_ms() + O.ready_ms;
	modbus_t *ctx = modbus_new_tcp("127.0.0.1", g_mb_port);
	uint16_t r[3];
	int ok = -1;

	if (ctx == NULL)
		return -1;
	while (mono_ms() < end) {
		if (waitpid(g_daemon_pid, NULL, WNOHANG) == g_daemon_pid) {
			g_daemon_pid = -1;
			fprintf(stderr, "soak: jakabridged exited at start\n");
			break;
		}
		if (modbus_connect(ctx) == 0) {
			if (modbus_read_input_registers(ctx, IR_CMD_LINK, 3,
			    r) == 3 && r[0] == LINK_UP && r[1] == LINK_UP &&
			    r[2] == 1) {
				ok = 0;
				modbus_close(ctx);
				break;
			}
			modbus_close(ctx);
		}
		sleep_ms(100);
	}
	modbus_free(ctx);
	return ok;
}

/* ---- the daemon's resources ----------------------------------------------- */

struct sample {
	uint64_t t_ms;
	long rss_kb;
	long fds;
};

static struct sample *samples;
static size_t n_samples, cap_samples;

static long
proc_rss_kb(pid_t pid)
{
	char path[64], line[256];
	long kb = -1;
	FILE *f;

	snprintf(path, sizeof(path), "/proc/%d/status", (int)pid);
	f = fopen(path, "r");
	if (f == NULL)
		return -1;
	while (fgets(line, sizeof(line), f) != NULL)
		if (strncmp(line, "VmRSS:", 6) == 0) {
			kb = strtol(line + 6, NULL, 10);
			break;
		}
	fclose(f);
	return kb;
}

static long
proc_fds(pid_t pid)
{
	char path[64];
	struct dirent *de;
	long n = 0;
	DIR *d;

	snprintf(path, sizeof(path), "/proc/%d/fd", (int)pid);
	d = opendir(path);
	if (d == NULL)
		return -1;
	while ((de = readdir(d)) != NULL)
		if (de->d_name[0] != '.')
			n++;
	closedir(d);
	return n;
}

static void
take_sample(void)
{
	struct sample s;

	s.t_ms = mono_ms() - t_start_us / 1000u;
	s.rss_kb = proc_rss_kb(g_daemon_pid);
	s.fds = proc_fds(g_daemon_pid);
	if (s.rss_kb < 0 || s.fds < 0)
		return;
	if (n_samples == cap_samples) {
		size_t nc = cap_samples ? cap_samples * 2 : 64;
		struct sample *ns = realloc(samples, nc * sizeof(*ns));

		if (ns == NULL)
			return;
		samples = ns;
		cap_samples = nc;
	}
	samples[n_samples++] = s;
}

/* Whether a child still runs; reports it when it does not. */
static bool
child_alive(pid_t pid, const char *name)
{
	int status;
	pid_t r = waitpid(pid, &status, WNOHANG);

	if (r == 0)
		return true;
	if (r == pid) {
		if (WIFSIGNALED(status))
			failf("%s died of signal %d", name, WTERMSIG(status));
		else
			failf("%s exited with status %d", name,
			    WEXITSTATUS(status));
	} else
		failf("%s: waitpid: %s", name, strerror(errno));
	return false;
}

/* ---- the end ------------------------------------------------------------------ */

static void
print_tail(const char *path, int lines)
{
	char cmd[400];

	snprintf(cmd, sizeof(cmd), "tail -n %d '%s' | sed 's/^/    /' >&2",
	    lines, path);
	if (system(cmd) == -1)
		fprintf(stderr, "soak: cannot show %s\n", path);
}

/* Adds the "(N similar messages suppressed)" of a rate-limited line. */
static unsigned long
log_count(const char *line)
{
	const char *p = strstr(line, " similar messages suppressed");
	const char *q;

	if (p == NULL)
		return 1;
	for (q = p; q > line && q[-1] >= '0' && q[-1] <= '9'; q--)
		;
	return 1 + strtoul(q, NULL, 10);
}

static struct logscan {
	unsigned long mismatched, unmatched, stale, cmd_lost, feed_lost,
	    timeouts, bad_json, warnings;
} LS;

/*
 * The daemon's log is evidence too: a reply it matched to a command
 * that the reply does not name, or a reply with no command waiting, is
 * a command that ended with another one's result, whichever client
 * sent it (the mailbox client sees only its own).
 */
static void
check_daemon_log(const char *path)
{
	char line[1024];
	FILE *f = fopen(path, "r");

	if (f == NULL)
		return;
	while (fgets(line, sizeof(line), f) != NULL) {
		if (strstr(line, " warning: ") != NULL)
			LS.warnings++;
		if (strstr(line, ", taken for ") != NULL)
			LS.mismatched += log_count(line);
		else if (strstr(line, "reply with no command in flight") != NULL
		    || strstr(line, "dropped a reply naming") != NULL ||
		    strstr(line, "dropped a second reply") != NULL)
			LS.unmatched += log_count(line);
		else if (strstr(line, "robot feed: stale (no frame") != NULL)
			LS.stale++;
		else if (strstr(line, "got no reply within") != NULL &&
		    strstr(line, "link to") == NULL)
			LS.timeouts++;
		else if (strstr(line, "robot command link to") != NULL &&
		    strstr(line, " lost: ") != NULL)
			LS.cmd_lost++;
		else if (strstr(line, "robot feed link to") != NULL &&
		    strstr(line, " lost: ") != NULL)
			LS.feed_lost++;
		else if (strstr(line, "not a JSON object") != NULL)
			LS.bad_json += log_count(line);
	}
	fclose(f);
	if (LS.mismatched > 0)
		failf("daemon log: %lu replies taken for a command they do "
		    "not name (grep 'taken for' %s)",
		    LS.mismatched, path);
	if (LS.unmatched > 0)
		failf("daemon log: %lu replies dropped (none in flight, "
		    "naming a command not sent, or a second reply)",
		    LS.unmatched);
}

/* Parses valgrind's summary; false when it shows errors or leaks. */
static bool
check_valgrind_log(const char *path)
{
	char line[512];
	long errors = -1, def = -1, ind = -1;
	bool freed = false;
	const char *p;
	FILE *f = fopen(path, "r");

	if (f == NULL) {
		failf("valgrind log %s: %s", path, strerror(errno));
		return false;
	}
	while (fgets(line, sizeof(line), f) != NULL) {
		if ((p = strstr(line, "ERROR SUMMARY:")) != NULL)
			errors = strtol(p + 14, NULL, 10);
		else if ((p = strstr(line, "definitely lost:")) != NULL)
			def = strtol(p + 16, NULL, 10);
		else if ((p = strstr(line, "indirectly lost:")) != NULL)
			ind = strtol(p + 16, NULL, 10);
		else if (strstr(line, "All heap blocks were freed") != NULL)
			freed = true;
	}
	fclose(f);
	if (freed) {
		def = def < 0 ? 0 : def;
		ind = ind < 0 ? 0 : ind;
	}
	printf("valgrind: %ld errors, definitely lost %ld bytes, indirectly "
	    "lost %ld bytes%s (%s)\n", errors, def, ind,
	    freed ? ", all heap blocks freed" : "", path);
	if (errors != 0 || def != 0 || ind != 0) {
		failf("valgrind reports %ld errors, %ld bytes definitely and "
		    "%ld indirectly lost (see %s)", errors, def, ind, path);
		return false;
	}
	return true;
}

static void
on_signal(int sig)
{
	(void)sig;
	g_signalled = 1;
}

static void
usage(FILE *f)
{
	int i;

	fprintf(f,
	    "usage: soak [options]\n"
	    "  --seconds N          run time (env SOAK_SECONDS, default 60)\n"
	    "  --daemon PATH        jakabridged (env JAKABRIDGED, default "
	    "$BUILD/jakabridged)\n"
	    "  --mock PATH          jaka-mock (env JAKA_MOCK, default "
	    "$BUILD/jaka-mock)\n"
	    "  --daemon-wrapper CMD run the daemon under CMD, split at blanks "
	    "(e.g. valgrind ...)\n"
	    "  --valgrind-log FILE  after the run, fail unless FILE shows no "
	    "errors and no leaks\n"
	    "  --clients N          normal clients, 4..16 (4)\n"
	    "  --feed-period MS     mock feed period, 20..50 (40)\n"
	    "  --latency-ms MS      a normal request answered later is late "
	    "(1000)\n"
	    "  --recover-ms MS      bound of a recovery after a fault (3000)\n"
	    "  --readback-ms MS     bound of a DO read-back (1000)\n"
	    "  --stop-ms MS         bound of the daemon's exit on SIGTERM "
	    "(5000)\n"
	    "  --ready-ms MS        bound of the start (10000)\n"
	    "  --pace-ms MS         pause between a client's requests (3)\n"
	    "  --gap-ms MIN,MAX     healthy time between faults (300,1500)\n"
	    "  --hold-ms MIN,MAX    how long a fault stays (500,2000)\n"
	    "  --faults LIST        fault kinds to use, comma-separated "
	    "(all)\n"
	    "  --without LIST       fault kinds to leave out\n"
	    "  --min-requests N     fail unless this many requests were "
	    "answered\n"
	    "  --rss-tol-kb N       allowed RSS growth, second half (2048)\n"
	    "  --fd-tol N           allowed fd growth, second half (4)\n"
	    "  --sample-ms MS       resource sample period (2000)\n"
	    "  --log-level LEVEL    the daemon's log.level (info)\n"
	    "  --seed N             random seed (time)\n"
	    "  --workdir DIR        keep config and logs there\n"
	    "  --keep               keep the work directory after a PASS\n"
	    "  --tls-clients N      Modbus/TCP Security clients, 0..8 (2)\n"
	    "  --pki-helper PATH    scripts/mbaps-pki, for their certificates\n"
	    "  -v                   narrate faults (-vv: more)\n"
	    "fault kinds:");
	for (i = 0; i < F__N; i++)
		fprintf(f, "%s%s", i % 6 == 0 ? "\n  " : " ", fault_names[i]);
	fprintf(f, "\n");
}

static void
parse_pair(const char *s, unsigned *a, unsigned *b)
{
	char *end;

	*a = (unsigned)strtoul(s, &end, 10);
	*b = *end == ',' ? (unsigned)strtoul(end + 1, NULL, 10) : *a;
	if (*b < *a)
		*b = *a;
}

/* Sets (on) or clears each fault kind of a comma list. */
static void
fault_list(const char *list, bool on)
{
	char *dup, *tok, *save = NULL;
	int i;

	dup = strdup(list);
	for (tok = strtok_r(dup, ",", &save); tok != NULL;
	    tok = strtok_r(NULL, ",", &save)) {
		for (i = 0; i < F__N; i++)
			if (strcmp(tok, fault_names[i]) == 0) {
				I.enabled[i] = on;
				break;
			}
		if (i == F__N) {
			fprintf(stderr, "soak: unknown fault %s; known:", tok);
			for (i = 0; i < F__N; i++)
				fprintf(stderr, " %s", fault_names[i]);
			fprintf(stderr, "\n");
			exit(2);
		}
	}
	free(dup);
}

static void
parse_faults(const char *list, const char *without)
{
	int i;
	bool any = false;

	for (i = 0; i < F__N; i++)
		I.enabled[i] = list == NULL;
	if (list != NULL)
		fault_list(list, true);
	if (without != NULL)
		fault_list(without, false);
	for (i = 0; i < F__N; i++)
		any = any || I.enabled[i];
	if (!any) {
		fprintf(stderr, "soak: no fault kind left to inject\n");
		exit(2);
	}
}

static void
parse_args(int argc, char **argv)
{
	static const struct option lo[] = {
		{"seconds", required_argument, NULL, 's'},
		{"daemon", required_argument, NULL, 'd'},
		{"mock", required_argument, NULL, 'm'},
		{"daemon-wrapper", required_argument, NULL, 'W'},
		{"valgrind-log", required_argument, NULL, 'G'},
		{"clients", required_argument, NULL, 'n'},
		{"feed-period", required_argument, NULL, 'p'},
		{"latency-ms", required_argument, NULL, 'l'},
		{"recover-ms", required_argument, NULL, 'r'},
		{"readback-ms", required_argument, NULL, 'b'},
		{"stop-ms", required_argument, NULL, 'S'},
		{"ready-ms", required_argument, NULL, 'R'},
		{"pace-ms", required_argument, NULL, 'P'},
		{"gap-ms", required_argument, NULL, 'g'},
		{"hold-ms", required_argument, NULL, 'H'},
		{"faults", required_argument, NULL, 'F'},
		{"without", required_argument, NULL, 'X'},
		{"min-requests", required_argument, NULL, 'q'},
		{"rss-tol-kb", required_argument, NULL, 'M'},
		{"fd-tol", required_argument, NULL, 'D'},
		{"sample-ms", required_argument, NULL, 'a'},
		{"log-level", required_argument, NULL, 'L'},
		{"seed", required_argument, NULL, 'e'},
		{"workdir", required_argument, NULL, 'w'},
		{"keep", no_argument, NULL, 'k'},
		{"tls-clients", required_argument, NULL, 'T'},
		{"pki-helper", required_argument, NULL, 'K'},
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0},
	};
	static char dpath[512], mpath[512];
	const char *build = getenv("BUILD"), *e;
	int ch;

	if (build == NULL || build[0] == '\0')
		build = "build";
	snprintf(dpath, sizeof(dpath), "%s/jakabridged", build);
	snprintf(mpath, sizeof(mpath), "%s/jaka-mock", build);
	O.daemon = (e = getenv("JAKABRIDGED")) != NULL && *e ? e : dpath;
	O.mock = (e = getenv("JAKA_MOCK")) != NULL && *e ? e : mpath;
	if ((e = getenv("SOAK_SECONDS")) != NULL && *e)
		O.seconds = (unsigned)strtoul(e, NULL, 10);
	if ((e = getenv("SOAK_DAEMON_WRAPPER")) != NULL && *e)
		O.wrapper = e;
	O.seed = (unsigned long)time(NULL) ^ (unsigned long)getpid();
	while ((ch = getopt_long(argc, argv, "vh", lo, NULL)) != -1) {
		switch (ch) {
		case 's':
			O.seconds = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'd':
			O.daemon = optarg;
			break;
		case 'm':
			O.mock = optarg;
			break;
		case 'W':
			O.wrapper = optarg;
			break;
		case 'G':
			O.valgrind_log = optarg;
			break;
		case 'n':
			O.clients = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'T':
			O.tls_clients = (unsigned)strtoul(optarg, NULL, 10);
			if (O.tls_clients > 8)
				O.tls_clients = 8;
			break;
		case 'K':
			O.pki_helper = optarg;
			break;
		case 'p':
			O.feed_period_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'l':
			O.latency_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'r':
			O.recover_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'b':
			O.readback_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'S':
			O.stop_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'R':
			O.ready_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'P':
			O.pace_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'g':
			parse_pair(optarg, &O.gap_min_ms, &O.gap_max_ms);
			break;
		case 'H':
			parse_pair(optarg, &O.hold_min_ms, &O.hold_max_ms);
			break;
		case 'F':
			O.faults = optarg;
			break;
		case 'X':
			O.without = optarg;
			break;
		case 'q':
			O.min_requests = strtoul(optarg, NULL, 10);
			break;
		case 'M':
			O.rss_tol_kb = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'D':
			O.fd_tol = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'a':
			O.sample_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'L':
			O.log_level = optarg;
			break;
		case 'e':
			O.seed = strtoul(optarg, NULL, 10);
			break;
		case 'w':
			O.workdir = optarg;
			break;
		case 'k':
			O.keep = true;
			break;
		case 'v':
			O.verbose++;
			break;
		case 'h':
			usage(stdout);
			exit(0);
		default:
			usage(stderr);
			exit(2);
		}
	}
	if (optind != argc || O.seconds == 0 || O.clients < 4 ||
	    O.clients > MAX_CLIENTS || O.feed_period_ms < 8 ||
	    O.sample_ms < 100) {
		usage(stderr);
		exit(2);
	}
	parse_faults(O.faults, O.without);
}

/* The samples' max over [from, to) of the run, in ms since the start. */
static void
sample_max(uint64_t from, uint64_t to, long *rss, long *fds)
{
	size_t i;

	*rss = *fds = -1;
	for (i = 0; i < n_samples; i++) {
		if (samples[i].t_ms < from || samples[i].t_ms >= to)
			continue;
		if (samples[i].rss_kb > *rss)
			*rss = samples[i].rss_kb;
		if (samples[i].fds > *fds)
			*fds = samples[i].fds;
	}
}

int
main(int argc, char **argv)
{
	static struct reader rd[MAX_CLIENTS];
	struct hist *all = calloc(1, sizeof(*all));
	struct cstats tot = {0};
	struct sigaction sa;
	char path[300];
	uint64_t t_run0, t_end, next_sample, next_progress, half;
	unsigned i, k;
	int status = 0;
	bool daemon_alive = true, daemon_exit_ok = false, verdict;
	long rss1, fds1, rss2, fds2, rss_max = 0, fds_max = 0;
	uint64_t stop_ms = 0;
	uint16_t dreg[4] = {0}, lreg[6] = {0};
	char mstats[400] = "";

	parse_args(argc, argv);
	t_start_us = mono_us();
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);
	if (all == NULL)
		return 2;

	if (O.workdir != NULL) {
		snprintf(g_workdir, sizeof(g_workdir), "%s", O.workdir);
		mkdir(g_workdir, 0755);
		O.keep = true;
	} else {
		const char *tmp = getenv("TMPDIR");

		snprintf(g_workdir, sizeof(g_workdir), "%s/jbsoak.XXXXXX",
		    tmp != NULL && *tmp ? tmp : "/tmp");
		if (mkdtemp(g_workdir) == NULL) {
			perror("soak: mkdtemp");
			return 2;
		}
	}
	printf("soak: %u s, seed %lu, %u clients, feed %u ms, work dir %s\n",
	    O.seconds, O.seed, O.clients, O.feed_period_ms, g_workdir);
	printf("soak: daemon %s%s%s\n", O.wrapper ? O.wrapper : "",
	    O.wrapper ? " " : "", O.daemon);
	fflush(stdout);
	if (start_mock() == -1)
		goto startfail;
	if (start_daemon() == -1 || wait_ready() == -1) {
		fprintf(stderr, "soak: the bridge did not come up within %u "
		    "ms\n", O.ready_ms);
		goto startfail;
	}
	printf("soak: mock pid %d (commands %u, feed %u, control %u), daemon "
	    "pid %d (Modbus %u), up after %.1f s\n", (int)g_mock_pid,
	    g_cmd_port, g_feed_port, g_ctl_port, (int)g_daemon_pid,
	    g_mb_port, t_rel());
	fflush(stdout);

	/* The clients and the injector. */
	atomic_store(&g_healthy, 1);
	for (i = 0; i < O.clients; i++) {
		char name[24];

		snprintf(name, sizeof(name), "client%u", i);
		rd[i].idx = i;
		rng_seed(&rd[i].r, O.seed + 100u + i);
		if (mbc_init(&rd[i].c, name) == -1)
			goto startfail;
	}
	if (mbc_init(&M.c, "mailbox") == -1 || mbc_init(&I.c, "injector") == -1)
		goto startfail;
	M.ctl.fd = I.ctl.fd = -1;
	if (ctl_open(&M.ctl) == -1 || ctl_open(&I.ctl) == -1) {
		fprintf(stderr, "soak: cannot reach the mock's control port\n");
		goto startfail;
	}
	snprintf(path, sizeof(path), "%s/mailbox.csv", g_workdir);
	if ((M.csv = fopen(path, "w")) != NULL)
		fprintf(M.csv, "t_s,seq,command,end,state,error_source,error,"
		    "ms\n");
	snprintf(path, sizeof(path), "%s/faults.csv", g_workdir);
	if ((I.csv = fopen(path, "w")) != NULL)
		fprintf(I.csv, "t_s,fault,hold_ms,recovery_ms,state\n");
	rng_seed(&M.r, O.seed + 1);
	rng_seed(&I.r, O.seed + 2);
	rng_seed(&S.r, O.seed + 3);
	rng_seed(&B.r, O.seed + 4);
	rng_seed(&L.r, O.seed + 5);
	M.k[K_JPOS].name = M.k[K_JPOS].cmdname = "get_joint_pos";
	M.k[K_RATE].name = M.k[K_RATE].cmdname = "get_rapid_rate";
	M.k[K_MOVE].name = M.k[K_MOVE].cmdname = "joint_move";
	M.k[K_MOVE_STOP].name = "joint_move+stop";
	M.k[K_MOVE_STOP].cmdname = "joint_move";
	M.k[K_DOUT].name = M.k[K_DOUT].cmdname = "set_digital_output";
	M.k[K_POWER].name = M.k[K_POWER].cmdname = "power_on";
	M.k[K_ENABLE].name = M.k[K_ENABLE].cmdname = "enable_robot";

	/* Power and enable first, so that motions can run. */
	if (mbc_ensure(&M.c)) {
		mbx_action(CO_POWER_ON - CO_ACTION);
		mbx_action(CO_ENABLE - CO_ACTION);
	}
	t_run0 = mono_ms();
	t_end = t_run0 + (uint64_t)O.seconds * 1000u;
	atomic_store(&g_t_end_ms, t_end);
	for (i = 0; i < O.clients; i++)
		pthread_create(&rd[i].th, NULL, reader_main, &rd[i]);
	pthread_create(&M.th, NULL, mbx_main, NULL);
	pthread_create(&S.th, NULL, slow_main, NULL);
	pthread_create(&B.th, NULL, bad_main, NULL);
	pthread_create(&L.th, NULL, loris_main, NULL);
	pthread_create(&I.th, NULL, inj_main, NULL);
	if (tls_start() == -1)
		failf("tls: cannot set up the clients' context");


	next_sample = mono_ms();
	next_progress = mono_ms() + O.progress_s * 1000u;
	while (mono_ms() < t_end && !g_signalled && !atomic_load(&g_abort)) {
		if (mono_ms() >= next_sample) {
			next_sample += O.sample_ms;
			if (!child_alive(g_daemon_pid, "jakabridged")) {
				daemon_alive = false;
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
		if (mono_ms() >= next_progress) {
			next_progress += O.progress_s * 1000u;
			printf("soak: [%5.0f s] requests %llu (late %llu, "
			    "unanswered %llu), mailbox %llu submitted %llu "
			    "ended %llu lost %llu dup, faults %llu, rss %ld KiB, "
			    "fds %ld, failures %u\n", t_rel(),
			    (unsigned long long)atomic_load(&g_answered),
			    (unsigned long long)atomic_load(&g_late),
			    (unsigned long long)atomic_load(&g_unanswered),
			    (unsigned long long)atomic_load(&M.a_submitted),
			    (unsigned long long)atomic_load(&M.a_ended),
			    (unsigned long long)atomic_load(&M.a_lost),
			    (unsigned long long)atomic_load(&M.a_dup),
			    (unsigned long long)I.injected,
			    n_samples ? samples[n_samples - 1].rss_kb : -1L,
			    n_samples ? samples[n_samples - 1].fds : -1L,
			    atomic_load(&n_fail));
			fflush(stdout);
		}
		sleep_ms(50);
	}
	if (g_signalled)
		failf("interrupted by a signal");
	atomic_store(&g_stop, 1);
	for (i = 0; i < O.clients; i++)
		pthread_join(rd[i].th, NULL);
	pthread_join(M.th, NULL);
	pthread_join(S.th, NULL);
	pthread_join(B.th, NULL);
	pthread_join(L.th, NULL);
	pthread_join(I.th, NULL);
	tls_join();

	if (M.csv != NULL)
		fclose(M.csv);
	if (I.csv != NULL)
		fclose(I.csv);
	/* The daemon's own counters, and the mock's. */
	if (g_daemon_pid != -1 && mbc_ensure(&I.c))
		mbc_read(&I.c, OP_RIR, IR_MB_REQUESTS, 4, dreg);
	if (g_daemon_pid != -1 && mbc_ensure(&I.c))
		mbc_read(&I.c, OP_RIR, IR_EVICTIONS, 6, lreg);
	if (g_mock_pid != -1)
		ctl_cmd(&I.ctl, "stats", mstats, sizeof(mstats));
	ctl_close(&M.ctl);
	ctl_close(&I.ctl);
	if (g_daemon_pid != -1) {
		take_sample();
		if (!child_alive(g_daemon_pid, "jakabridged")) {
			daemon_alive = false;
			g_daemon_pid = -1;
		}
	}
	for (i = 0; i < O.clients; i++) {
		hist_merge(all, rd[i].c.h);
	}
	hist_merge(all, M.c.h);
	hist_merge(all, I.c.h);
	{
		struct mbc *cs[MAX_CLIENTS + 2];
		unsigned nc = 0;

		for (i = 0; i < O.clients; i++)
			cs[nc++] = &rd[i].c;
		cs[nc++] = &M.c;
		cs[nc++] = &I.c;
		for (i = 0; i < nc; i++) {
			tot.answered += cs[i]->st.answered;
			tot.late += cs[i]->st.late;
			tot.unanswered += cs[i]->st.unanswered;
			tot.exceptions += cs[i]->st.exceptions;
			tot.conn_errors += cs[i]->st.conn_errors;
			tot.bad_data += cs[i]->st.bad_data;
		}
		for (i = 0; i < nc; i++)
			mbc_free(cs[i]);
	}

	/* Stop the daemon: SIGTERM, bounded, exit status 0. */
	if (g_daemon_pid != -1) {
		uint64_t t0 = mono_ms();

		kill(g_daemon_pid, SIGTERM);
		if (wait_exit(g_daemon_pid, O.stop_ms, &status) == 0) {
			stop_ms = mono_ms() - t0;
			if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
				daemon_exit_ok = true;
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
			wait_exit(g_daemon_pid, 5000, &status);
		}
	}
	if (g_mock_pid != -1) {
		kill(g_mock_pid, SIGTERM);
		if (wait_exit(g_mock_pid, 3000, &status) == -1) {
			kill(g_mock_pid, SIGKILL);
			wait_exit(g_mock_pid, 3000, &status);
		}
	}
	if (O.valgrind_log != NULL)
		check_valgrind_log(O.valgrind_log);
	snprintf(path, sizeof(path), "%s/daemon.log", g_workdir);
	check_daemon_log(path);

	/* ---- figures ---- */
	{
		uint64_t slow_total = S.st.answered, bad_total = B.st.answered;
		unsigned long long answered = tot.answered + slow_total +
		    bad_total;

		printf("\n==== jakabridge soak: %.1f s of faults, seed %lu ====\n",
		    (double)(mono_ms() - t_run0) / 1000.0, O.seed);
		printf("requests:  %llu answered (normal %llu, slow %llu, "
		    "malformed %llu); daemon counted %u requests, %u "
		    "exceptions\n", answered, (unsigned long long)tot.answered,
		    (unsigned long long)slow_total,
		    (unsigned long long)bad_total,
		    (unsigned)dreg[0] << 16 | dreg[1],
		    (unsigned)dreg[2] << 16 | dreg[3]);
		printf("latency:   p50 %.2f ms, p99 %.2f ms, p99.9 %.2f ms, max "
		    "%.2f ms (bound %u ms); late %llu, unanswered %llu, "
		    "exceptions %llu, bad responses %llu, connection errors "
		    "%llu\n", (double)hist_quantile(all, 0.5) / 1000.0,
		    (double)hist_quantile(all, 0.99) / 1000.0,
		    (double)hist_quantile(all, 0.999) / 1000.0,
		    (double)all->max_us / 1000.0, O.latency_ms,
		    (unsigned long long)tot.late,
		    (unsigned long long)tot.unanswered,
		    (unsigned long long)tot.exceptions,
		    (unsigned long long)tot.bad_data,
		    (unsigned long long)tot.conn_errors);
		{
			uint64_t tg = 0, ck = 0, ok = 0, late = 0, un = 0,
			    mx = 0, bv = 0;

			for (i = 0; i < O.clients; i++) {
				tg += rd[i].toggles;
				ck += rd[i].checked;
				ok += rd[i].readback_ok;
				late += rd[i].readback_late;
				un += rd[i].unchecked;
				bv += rd[i].bad_values;
				if (rd[i].readback_max_us > mx)
					mx = rd[i].readback_max_us;
			}
			printf("DO coils:  %llu toggles, %llu checked while "
			    "healthy: %llu followed (max %.1f ms), %llu late; "
			    "%llu during faults unchecked; mailbox DO %llu "
			    "checked, %llu bad; bad status values %llu\n",
			    (unsigned long long)tg, (unsigned long long)ck,
			    (unsigned long long)ok, (double)mx / 1000.0,
			    (unsigned long long)late, (unsigned long long)un,
			    (unsigned long long)M.dout_checked,
			    (unsigned long long)M.dout_bad,
			    (unsigned long long)bv);
		}
		printf("mailbox:   %llu submitted: %llu done, %llu error, %llu "
		    "rejected, %llu lost, %llu duplicate, %llu anomalies; "
		    "%llu errors with no fault\n",
		    (unsigned long long)M.submitted,
		    (unsigned long long)M.done, (unsigned long long)M.error,
		    (unsigned long long)M.rejected,
		    (unsigned long long)M.lost,
		    (unsigned long long)M.duplicate,
		    (unsigned long long)M.anomalies,
		    (unsigned long long)M.unexpected_errors);
		for (k = 0; k < K__N; k++)
			if (M.k[k].submitted > 0)
				printf("           %-20s %5llu: done %llu, error "
				    "%llu, rejected %llu, lost %llu; longest "
				    "%.0f ms\n", M.k[k].name,
				    (unsigned long long)M.k[k].submitted,
				    (unsigned long long)M.k[k].done,
				    (unsigned long long)M.k[k].error,
				    (unsigned long long)M.k[k].rejected,
				    (unsigned long long)M.k[k].lost,
				    (double)M.k[k].max_end_us / 1000.0);
		printf("           errors: robot %llu", (unsigned long long)
		    M.robot_errors);
		for (k = 1; k < 32; k++)
			if (M.err_by_code[k] > 0)
				printf(", %s %llu", err_name((int)(
				    BE_LINK_DOWN + k - 1)),
				    (unsigned long long)M.err_by_code[k]);
		if (M.err_by_code[0] > 0)
			printf(", other %llu",
			    (unsigned long long)M.err_by_code[0]);
		printf("\n           results checked %llu (bad %llu), reply "
		    "names checked %llu (wrong %llu), motions at target %llu "
		    "(off %llu)\n", (unsigned long long)M.results_checked,
		    (unsigned long long)M.results_bad,
		    (unsigned long long)M.names_checked,
		    (unsigned long long)M.names_bad,
		    (unsigned long long)M.motion_checked,
		    (unsigned long long)M.motion_bad);
		printf("actions:   %llu coil actions: %llu ok, %llu failed "
		    "(during faults), %llu stuck, %llu failed with no fault\n",
		    (unsigned long long)M.actions,
		    (unsigned long long)M.actions_ok,
		    (unsigned long long)M.actions_failed,
		    (unsigned long long)M.actions_stuck,
		    (unsigned long long)M.actions_unexpected);
		printf("faults:    %llu injected, %llu recovered within bound, "
		    "%llu not; longest recovery %llu ms (%s); final state %s "
		    "(%u ms)\n", (unsigned long long)I.injected,
		    (unsigned long long)I.recoveries,
		    (unsigned long long)I.recover_fail,
		    (unsigned long long)I.max_recover_ms,
		    I.recoveries ? fault_names[I.max_recover_kind] : "-",
		    I.final_ok ? "in step" : "NOT in step", I.final_ms);
		for (k = 0; k < F__N; k++)
			if (I.f[k].injected > 0)
				printf("           %-16s %4llu: recovered %llu "
				    "(mean %.0f ms, max %llu ms), failed %llu\n",
				    fault_names[k],
				    (unsigned long long)I.f[k].injected,
				    (unsigned long long)I.f[k].recovered,
				    I.f[k].recovered ? (double)I.f[k].
				    sum_recover_ms / (double)I.f[k].recovered :
				    0.0, (unsigned long long)
				    I.f[k].max_recover_ms,
				    (unsigned long long)I.f[k].failed);
		printf("           port takeovers %llu, stops behind a lost "
		    "reply %llu, clear_error retries %llu, relapses %llu, "
		    "recoveries forced by a reconnect %llu; mock: %s\n",
		    (unsigned long long)I.takeovers,
		    (unsigned long long)I.stops_behind,
		    (unsigned long long)I.clear_retries,
		    (unsigned long long)I.relapses,
		    (unsigned long long)I.forced,
		    mstats[0] ? mstats : "-");
		printf("daemon log: %lu warnings; command link lost %lu, feed "
		    "link lost %lu, command timeouts %lu, feed stale %lu, "
		    "skipped non-JSON frames %lu; replies matched to another "
		    "command %lu, replies with none waiting %lu\n",
		    LS.warnings, LS.cmd_lost, LS.feed_lost, LS.timeouts,
		    LS.stale, LS.bad_json, LS.mismatched, LS.unmatched);
		printf("slow:      %llu connections, %llu answered (max first "
		    "byte %.1f ms), %llu bad, %llu late, %llu dropped for "
		    "idling mid-frame (%llu only after a reload restarted the "
		    "idle clock)\n", (unsigned long long)S.st.connections,
		    (unsigned long long)S.st.answered,
		    (double)S.st.max_us / 1000.0,
		    (unsigned long long)S.st.bad,
		    (unsigned long long)S.st.late,
		    (unsigned long long)S.st.idle_closed,
		    (unsigned long long)S.st.idle_after_hup);
		printf("malformed: %llu connections: %llu closed as expected, "
		    "%llu not closed, %llu exceptions as expected, %llu bad, "
		    "%llu garbage, %llu cut short, %llu refused\n",
		    (unsigned long long)B.st.connections,
		    (unsigned long long)B.st.closed_ok,
		    (unsigned long long)B.st.not_closed,
		    (unsigned long long)B.st.exceptions_ok,
		    (unsigned long long)B.st.bad,
		    (unsigned long long)B.st.garbage,
		    (unsigned long long)B.st.truncated,
		    (unsigned long long)B.st.refused);

		{
			unsigned long ev = (unsigned long)lreg[0] << 16 | lreg[1];
			unsigned long ft = (unsigned long)lreg[2] << 16 | lreg[3];
			unsigned long hr = (unsigned long)lreg[4] << 16 | lreg[5];

			printf("slowloris: %llu connections from %zu hosts (%u "
			    "at once, cap %u a host), %llu bytes, %llu closed; "
			    "daemon counted %lu frame timeouts, %lu host cap "
			    "refusals, %lu evictions\n",
			    (unsigned long long)L.connects,
			    sizeof(loris_hosts) / sizeof(loris_hosts[0]),
			    LORIS_N, LORIS_CAP, (unsigned long long)L.bytes,
			    (unsigned long long)L.closed, ft, hr, ev);
			/* The share must have hit both limits, and the table
			   never filled: nobody was evicted. */
			if (O.seconds >= 15 && daemon_alive &&
			    !atomic_load(&g_abort)) {
				if (ft == 0)
					failf("slowloris: no frame timeout in "
					    "%u s", O.seconds);
				if (hr == 0)
					failf("slowloris: no host cap refusal");
				if (ev != 0)
					failf("slowloris: %lu evictions, the "
					    "table should never fill", ev);
			}
		}

		/* Resources: the second half may not outgrow the first. */
		tls_report();
		half = n_samples > 0 ? (samples[0].t_ms +
		    samples[n_samples - 1].t_ms) / 2u : 0;
		if (n_samples > 0) {
			size_t s;

			for (s = 0; s < n_samples; s++) {
				if (samples[s].rss_kb > rss_max)
					rss_max = samples[s].rss_kb;
				if (samples[s].fds > fds_max)
					fds_max = samples[s].fds;
			}
			sample_max(0, half, &rss1, &fds1);
			sample_max(half, UINT64_MAX, &rss2, &fds2);
			printf("memory:    %zu samples; RSS first %ld, last %ld, "
			    "max %ld KiB; first-half max %ld, second-half max "
			    "%ld KiB (tolerance +%u)\n", n_samples,
			    samples[0].rss_kb, samples[n_samples - 1].rss_kb,
			    rss_max, rss1, rss2, O.rss_tol_kb);
			printf("fds:       first %ld, last %ld, max %ld; first-half "
			    "max %ld, second-half max %ld (tolerance +%u)\n",
			    samples[0].fds, samples[n_samples - 1].fds,
			    fds_max, fds1, fds2, O.fd_tol);
			if (rss1 >= 0 && rss2 > rss1 + (long)O.rss_tol_kb)
				failf("daemon RSS grew: first-half max %ld KiB, "
				    "second-half max %ld KiB", rss1, rss2);
			if (fds1 >= 0 && fds2 > fds1 + (long)O.fd_tol)
				failf("daemon fds grew: first-half max %ld, "
				    "second-half max %ld", fds1, fds2);
			if (rss1 < 0 || rss2 < 0)
				failf("too few resource samples to compare");
		} else
			failf("no resource samples of the daemon");
		printf("daemon:    %s at the end; SIGTERM: %s in %llu ms "
		    "(bound %u ms)\n", daemon_alive ? "alive" : "NOT alive",
		    daemon_exit_ok ? "exit 0" : "NOT a clean exit",
		    (unsigned long long)stop_ms, O.stop_ms);
		if (answered < O.min_requests)
			failf("only %llu requests answered, %lu wanted",
			    answered, O.min_requests);
		if (!daemon_alive)
			failf("the daemon did not survive the run");
		if (M.submitted == 0)
			failf("no mailbox command was submitted");
		if (I.injected == 0)
			failf("no fault was injected");
	}
	verdict = atomic_load(&n_fail) == 0;
	if (!verdict) {
		printf("failures:  %u\n", atomic_load(&n_fail));
		for (i = 0; i < n_fail_msgs; i++)
			printf("  %s\n", fail_msgs[i]);
		snprintf(path, sizeof(path), "%s/daemon.log", g_workdir);
		fflush(stdout);
		fprintf(stderr, "soak: last lines of %s:\n", path);
		print_tail(path, 30);
	}
	printf("RESULT: %s\n", verdict ? "PASS" : "FAIL");
	if (!verdict || O.keep)
		printf("soak: logs and config kept in %s\n", g_workdir);
	else {
		const char *files[] = {"daemon.log", "mock.log", "ports",
		    "jakabridge.json", "mailbox.csv", "faults.csv"};

		for (i = 0; i < 6; i++) {
			snprintf(path, sizeof(path), "%s/%s", g_workdir,
			    files[i]);
			unlink(path);
		}
		rmdir(g_workdir);
	}
	free(all);
	free(samples);
	return verdict ? 0 : 1;

startfail:
	snprintf(path, sizeof(path), "%s/daemon.log", g_workdir);
	print_tail(path, 30);
	snprintf(path, sizeof(path), "%s/mock.log", g_workdir);
	print_tail(path, 10);
	if (g_daemon_pid > 0) {
		kill(g_daemon_pid, SIGKILL);
		wait_exit(g_daemon_pid, 3000, &status);
	}
	if (g_mock_pid > 0) {
		kill(g_mock_pid, SIGKILL);
		wait_exit(g_mock_pid, 3000, &status);
	}
	fprintf(stderr, "soak: could not start; work dir %s\n", g_workdir);
	return 2;
}
