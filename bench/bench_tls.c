/*
 * bench_tls.c: Modbus/TCP Security against plain Modbus TCP, on the same
 * daemon (both listeners), with the same client loop on both transports:
 * the ratio is what TLS costs, nothing else.
 *
 * Throughput: for every client count, each of C threads (connected, the
 * handshake done) does N FC 3 reads of 125 registers back to back; req/s
 * = C*N / time from the common start to the last thread's end; the
 * daemon's CPU per request from /proc (bn_proc_cpu_ns). Every repetition
 * runs plain then TLS (alternating the order); medians; ratio = TLS /
 * plain.
 *
 * Handshake cost: H connections one after another, each connect, TLS
 * handshake (ECDSA P-256 certificates of scripts/mbaps-pki, TLS 1.3), one
 * FC 3 request and close; the wall time and the daemon's CPU per
 * connection, ratio = / the same with a plain connection.
 *
 *   bench_tls --plain PORT --tls PORT --pid PID --pki DIR
 *       [--clients 1,4,16] [--requests N] [--repeat R] [--handshakes H]
 */
#include <sys/socket.h>

#include <netinet/in.h>
#include <netinet/tcp.h>

#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <openssl/err.h>
#include <openssl/ssl.h>

#include "bench.h"

#define MAX_CLIENTS 64
#define MAX_REPEAT  64

static SSL_CTX *ctx;

/* One connection of either transport. */
struct conn {
	int fd;
	SSL *ssl;	/* NULL: plain */
};

static int
conn_open(struct conn *c, uint16_t port, bool tls)
{
	int one = 1;

	c->ssl = NULL;
	if ((c->fd = th_connect(port)) == -1)
		return -1;
	setsockopt(c->fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
	if (!tls)
		return 0;
	c->ssl = SSL_new(ctx);
	if (c->ssl == NULL || SSL_set_fd(c->ssl, c->fd) != 1 ||
	    SSL_connect(c->ssl) != 1) {
		ERR_print_errors_fp(stderr);
		SSL_free(c->ssl);
		close(c->fd);
		return -1;
	}
	return 0;
}

static void
conn_close(struct conn *c)
{
	if (c->ssl != NULL) {
		SSL_shutdown(c->ssl);
		SSL_free(c->ssl);
	}
	close(c->fd);
}

static int
conn_write(struct conn *c, const void *b, size_t n)
{
	if (c->ssl == NULL)
		return th_write_full(c->fd, b, n);
	return SSL_write(c->ssl, b, (int)n) == (int)n ? 0 : -1;
}

static int
conn_read(struct conn *c, void *b, size_t n)
{
	size_t got = 0;
	int r;

	if (c->ssl == NULL)
		return th_read_full(c->fd, b, n);
	while (got < n) {
		if ((r = SSL_read(c->ssl, (char *)b + got, (int)(n - got))) <= 0)
			return -1;
		got += (size_t)r;
	}
	return 0;
}

/* FC 3, 125 registers at 10: the throughput case of bench_modbus. */
static int
conn_request(struct conn *c, uint16_t tid)
{
	uint8_t req[12] = {(uint8_t)(tid >> 8), (uint8_t)tid, 0, 0, 0, 6, 1, 3,
	    0, 10, 0, 125}, rsp[9 + 250];

	if (conn_write(c, req, sizeof(req)) == -1 ||
	    conn_read(c, rsp, sizeof(rsp)) == -1)
		return -1;
	return rsp[0] == req[0] && rsp[1] == req[1] && rsp[7] == 3 ? 0 : -1;
}

struct worker {
	pthread_t th;
	struct conn c;
	unsigned requests;
	uint64_t start_ns, end_ns;
	int rc;
};

static void *
worker_main(void *arg)
{
	struct worker *w = arg;
	unsigned i;

	while (th_now_ns() < w->start_ns)
		;	/* the common start, spinning: a sleep is too coarse */
	for (i = 0; i < w->requests; i++)
		if (conn_request(&w->c, (uint16_t)i) == -1) {
			w->rc = -1;
			break;
		}
	w->end_ns = th_now_ns();
	return NULL;
}

/* One run: req/s, or -1; *cpu_us the daemon's CPU per request. */
static double
run_once(uint16_t port, bool tls, pid_t pid, unsigned clients,
    unsigned requests, double *cpu_us)
{
	static struct worker w[MAX_CLIENTS];
	uint64_t start, end = 0, cpu0, cpu1;
	unsigned i;
	bool ok = true;

	for (i = 0; i < clients; i++) {
		memset(&w[i], 0, sizeof(w[i]));
		if (conn_open(&w[i].c, port, tls) == -1)
			return -1;
		w[i].requests = requests;
	}
	start = th_now_ns() + 20000000ull;
	for (i = 0; i < clients; i++) {
		w[i].start_ns = start;
		pthread_create(&w[i].th, NULL, worker_main, &w[i]);
	}
	cpu0 = bn_proc_cpu_ns(pid);
	for (i = 0; i < clients; i++) {
		pthread_join(w[i].th, NULL);
		if (w[i].rc != 0)
			ok = false;
		if (w[i].end_ns > end)
			end = w[i].end_ns;
	}
	cpu1 = bn_proc_cpu_ns(pid);
	for (i = 0; i < clients; i++)
		conn_close(&w[i].c);
	if (!ok)
		return -1;
	*cpu_us = (double)(cpu1 - cpu0) / 1e3 / ((double)clients * requests);
	return (double)clients * requests / ((double)(end - start) / 1e9);
}

/* H connections one after another: wall ms and daemon CPU us each. */
static int
connections(uint16_t port, bool tls, pid_t pid, unsigned h, double *wall_ms,
    double *cpu_us)
{
	uint64_t t0 = th_now_ns(), c0 = bn_proc_cpu_ns(pid);
	struct conn c;
	unsigned i;

	for (i = 0; i < h; i++) {
		if (conn_open(&c, port, tls) == -1)
			return -1;
		if (conn_request(&c, (uint16_t)i) == -1) {
			conn_close(&c);
			return -1;
		}
		conn_close(&c);
	}
	*wall_ms = (double)(th_now_ns() - t0) / 1e6 / h;
	*cpu_us = (double)(bn_proc_cpu_ns(pid) - c0) / 1e3 / h;
	return 0;
}

static void
usage(void)
{
	fprintf(stderr, "usage: bench_tls --plain PORT --tls PORT --pid PID "
	    "--pki DIR [--clients LIST] [--requests N] [--repeat R] "
	    "[--handshakes H]\n");
	exit(2);
}

int
main(int argc, char **argv)
{
	unsigned counts[8] = {1, 4, 16}, n_counts = 3, requests = 2000;
	unsigned repeat = 5, handshakes = 200, ci, r;
	uint16_t plain = 0, tls = 0;
	const char *pki = NULL;
	pid_t pid = 0;
	char path[600], name[64];
	int i;

	for (i = 1; i + 1 < argc; i += 2) {
		if (strcmp(argv[i], "--plain") == 0)
			plain = (uint16_t)atoi(argv[i + 1]);
		else if (strcmp(argv[i], "--tls") == 0)
			tls = (uint16_t)atoi(argv[i + 1]);
		else if (strcmp(argv[i], "--pid") == 0)
			pid = (pid_t)atoi(argv[i + 1]);
		else if (strcmp(argv[i], "--pki") == 0)
			pki = argv[i + 1];
		else if (strcmp(argv[i], "--clients") == 0)
			n_counts = (unsigned)bn_parse_list(argv[i + 1], counts, 8);
		else if (strcmp(argv[i], "--requests") == 0)
			requests = (unsigned)atoi(argv[i + 1]);
		else if (strcmp(argv[i], "--repeat") == 0)
			repeat = (unsigned)atoi(argv[i + 1]);
		else if (strcmp(argv[i], "--handshakes") == 0)
			handshakes = (unsigned)atoi(argv[i + 1]);
		else
			usage();
	}
	if (i != argc || plain == 0 || tls == 0 || pid == 0 || pki == NULL ||
	    repeat == 0 || repeat > MAX_REPEAT || handshakes == 0)
		usage();
	ctx = SSL_CTX_new(TLS_client_method());
	snprintf(path, sizeof(path), "%s/ca.crt", pki);
	if (ctx == NULL || SSL_CTX_load_verify_locations(ctx, path, NULL) != 1)
		usage();
	SSL_CTX_set_verify(ctx, SSL_VERIFY_PEER, NULL);
	snprintf(path, sizeof(path), "%s/bench.crt", pki);
	if (SSL_CTX_use_certificate_file(ctx, path, SSL_FILETYPE_PEM) != 1)
		usage();
	snprintf(path, sizeof(path), "%s/bench.key", pki);
	if (SSL_CTX_use_PrivateKey_file(ctx, path, SSL_FILETYPE_PEM) != 1)
		usage();
	for (ci = 0; ci < n_counts; ci++) {
		double rps[2][MAX_REPEAT], cpu[2][MAX_REPEAT], m[2], c[2];
		unsigned n = counts[ci] > MAX_CLIENTS ? MAX_CLIENTS : counts[ci];

		for (r = 0; r < repeat; r++) {
			int first = (int)(r % 2), k;

			for (k = 0; k < 2; k++) {
				int t = k == 0 ? first : 1 - first;

				rps[t][r] = run_once(t == 1 ? tls : plain, t == 1,
				    pid, n, requests, &cpu[t][r]);
				if (rps[t][r] < 0) {
					fprintf(stderr, "bench_tls: a %s run "
					    "failed\n", t ? "TLS" : "plain");
					return 1;
				}
			}
		}
		for (r = 0; r < 2; r++) {
			m[r] = bn_median(rps[r], repeat);
			c[r] = bn_median(cpu[r], repeat);
		}
		snprintf(name, sizeof(name), "plain_fc3x125_c%u", n);
		bn_figure(name, m[0], "req/s", 1);
		snprintf(name, sizeof(name), "tls_fc3x125_c%u", n);
		bn_figure(name, m[1], "req/s", m[1] / m[0]);
		snprintf(name, sizeof(name), "plain_fc3x125_c%u_cpu", n);
		bn_figure(name, c[0], "us/req", 1);
		snprintf(name, sizeof(name), "tls_fc3x125_c%u_cpu", n);
		bn_figure(name, c[1], "us/req", c[1] / c[0]);
	}
	{
		double pw[MAX_REPEAT], pc[MAX_REPEAT], tw[MAX_REPEAT];
		double tc[MAX_REPEAT], mpw, mpc, mtw, mtc;

		for (r = 0; r < repeat; r++)
			if (connections(plain, false, pid, handshakes, &pw[r],
			    &pc[r]) == -1 || connections(tls, true, pid,
			    handshakes, &tw[r], &tc[r]) == -1) {
				fprintf(stderr, "bench_tls: a connection "
				    "failed\n");
				return 1;
			}
		mpw = bn_median(pw, repeat);
		mpc = bn_median(pc, repeat);
		mtw = bn_median(tw, repeat);
		mtc = bn_median(tc, repeat);
		bn_figure("plain_connection", mpw, "ms", 1);
		bn_figure("tls_connection", mtw, "ms", mtw / mpw);
		bn_figure("plain_connection_cpu", mpc, "us", 1);
		bn_figure("tls_handshake_cpu", mtc, "us", mtc / mpc);
	}
	SSL_CTX_free(ctx);
	return 0;
}
