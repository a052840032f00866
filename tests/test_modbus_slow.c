/*
 * test_modbus_slow.c: slow and hostile Modbus clients (mb_server.c) against
 * a real bridge and the real mock, over loopback: the frame timeout, idle
 * meaning "no whole request", the per-host cap (sources 127.0.0.2 and
 * 127.0.0.3: loopback answers the whole 127/8), the eviction order of a
 * full table, and slowloris from many hosts and from one, with a good
 * client that must get in and be answered within a bound all along.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>

#include <sys/socket.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>

#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <modbus.h>

#include "bridge.h"
#include "bridge_int.h"	/* white box: the server and poll stats */
#include "regmap.h"
#include "config.h"
#include "log.h"
#include "mb_server.h"
#include "util.h"

/* A good client must connect and be answered within this, under attack. */
#define GOOD_BOUND_MS 500

/* Rows this file reads, looked up in the register map by name. */
/* Any row: the read only shows that the client is served. */
#define IR_ANY		  mbt_addr("bridge.map_version")
#define IR_EVICTIONS	  mbt_addr("bridge.evictions")
#define IR_FRAME_TIMEOUTS mbt_addr("bridge.frame_timeouts")
#define IR_HOST_REFUSALS  mbt_addr("bridge.host_cap_refusals")

/* The first bytes of a read-input request (input 0, bridge.map_version),
   sent one at a time. */
static const uint8_t slow_req[] = {0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x01,
    0x04, 0x00, 0x00, 0x00, 0x01};

/* An evicted libmodbus client: its next request fails. */
#define EXPECT_MB_EXC_RESET(ctx)                                               \
	do {                                                                   \
		uint16_t v_;                                                   \
		if (modbus_read_input_registers((ctx), IR_ANY, 1,    \
		    &v_) != -1)                                                \
			fail_msg("%s is still served after its eviction",      \
			    #ctx);                                             \
	} while (0)

/* ---------------------------------------------------------------------- */
/* Sockets */


/* Whether the peer closed fd: EOF or reset pending (data is discarded). */
static bool
peer_closed(int fd)
{
	struct pollfd pfd = {fd, POLLIN, 0};
	uint8_t junk[256];
	ssize_t r;

	while (poll(&pfd, 1, 0) > 0) {
		r = recv(fd, junk, sizeof(junk), MSG_DONTWAIT);
		if (r == 0 || (r == -1 && errno != EAGAIN && errno != EINTR))
			return true;
		if (r == -1)
			return false;
	}
	return false;
}

/* Waits until the peer closes fd; false after timeout_ms. */
static bool
wait_closed(int fd, unsigned timeout_ms)
{
	uint64_t end = tu_now_ms() + timeout_ms;

	while (tu_now_ms() < end) {
		struct pollfd pfd = {fd, POLLIN, 0};

		if (poll(&pfd, 1, 10) > 0 && peer_closed(fd))
			return true;
	}
	return false;
}

/* ---------------------------------------------------------------------- */
/* Bridge */

static void
srv_stats_cb(struct tbridge *tb, void *arg)
{
	*(struct mb_server_stats *)arg = *mb_server_stats(tb->b->srv);
}

static struct mb_server_stats
srv_stats(struct tbridge *tb)
{
	struct mb_server_stats st;

	tb_call(tb, srv_stats_cb, &st);
	return st;
}

static void
srv_clients_cb(struct tbridge *tb, void *arg)
{
	*(unsigned *)arg = mb_server_clients(tb->b->srv);
}

static unsigned
srv_clients(struct tbridge *tb)
{
	unsigned n;

	tb_call(tb, srv_clients_cb, &n);
	return n;
}

/* Waits until the server counts n clients. */
static bool
wait_clients(struct tbridge *tb, unsigned n, unsigned timeout_ms)
{
	uint64_t end = tu_now_ms() + timeout_ms;

	while (srv_clients(tb) != n) {
		if (tu_now_ms() >= end)
			return false;
		tu_sleep_ms(5);
	}
	return true;
}

struct limits {
	unsigned max_clients, per_host, idle_s, frame_ms;
};

static void
edit_limits(struct config *c, void *arg)
{
	const struct limits *l = arg;

	c->modbus.max_clients = l->max_clients;
	c->modbus.max_clients_per_host = l->per_host;
	c->modbus.idle_timeout_s = l->idle_s;
	c->modbus.frame_timeout_ms = l->frame_ms;
}

static struct tbridge *
start_bridge(unsigned max_clients, unsigned per_host, unsigned idle_s,
    unsigned frame_ms)
{
	struct limits l = {max_clients, per_host, idle_s, frame_ms};
	struct tbridge *tb = tb_start(edit_limits, &l);

	assert_true(tb_wait_ready(tb, 5000));
	return tb;
}

/* A fresh client from 127.0.0.1 connects and reads input 0 (map version
   1) within GOOD_BOUND_MS; returns how long it took. */
static uint64_t
good_client_round(struct tbridge *tb)
{
	uint64_t t0 = tu_now_ms(), t;
	modbus_t *mb = mbt_client_from("127.0.0.1", tb->modbus_port);
	uint16_t v = 0;
	int rc;

	if (mb == NULL)
		fail_msg("good client: connect failed: %s", strerror(errno));
	rc = modbus_read_input_registers(mb, IR_ANY, 1, &v);
	t = tu_now_ms() - t0;
	mbt_client_free(mb);
	if (rc != 1 || v != REGMAP_VERSION)
		fail_msg("good client not answered (%s) after %llu ms",
		    rc == 1 ? "wrong value" : modbus_strerror(errno),
		    (unsigned long long)t);
	if (t > GOOD_BOUND_MS)
		fail_msg("good client answered after %llu ms (bound %d ms)",
		    (unsigned long long)t, GOOD_BOUND_MS);
	return t;
}

/* ---------------------------------------------------------------------- */
/* Frame timeout, and idle as "no whole request" */

/*
 * A request must be whole within modbus.frame_timeout_ms of its first
 * byte, however often bytes trickle in; a request split in two with a
 * pause inside the bound is served.
 */
static void
test_frame_timeout(void **state)
{
	struct tbridge *tb = start_bridge(16, 8, 60, 400);
	uint8_t rsp[64];
	uint64_t t0, t;
	size_t i;
	int fd, trickle;
	modbus_t *mb;

	(void)state;
	/* Three bytes, then nothing. */
	fd = mbt_connect_from("127.0.0.1", tb->modbus_port);
	assert_true(fd >= 0);
	assert_int_equal(tu_send_all(fd, slow_req, 3), 0);
	t0 = tu_now_ms();
	assert_true(wait_closed(fd, 2000));
	t = tu_now_ms() - t0;
	print_message("timing: partial request closed after %llu ms\n",
	    (unsigned long long)t);
	/* Measured 455..459 ms in 3 runs (two test programs at once on 2
	   cores): 340 ms of margin above. */
	if (t < 350 || t > 800)
		fail_msg("partial request closed after %llu ms, frame timeout "
		    "400 ms", (unsigned long long)t);
	close(fd);
	assert_int_equal(srv_stats(tb).closed_frame_timeout, 1);

	/* A byte every 100 ms does not keep it open. */
	trickle = mbt_connect_from("127.0.0.1", tb->modbus_port);
	assert_true(trickle >= 0);
	t0 = tu_now_ms();
	for (i = 0; i < sizeof(slow_req) - 1 && !peer_closed(trickle); i++) {
		(void)send(trickle, slow_req + i, 1, MSG_NOSIGNAL);
		tu_sleep_ms(100);
	}
	t = tu_now_ms() - t0;
	assert_true(wait_closed(trickle, 1000));
	t = tu_now_ms() - t0;
	print_message("timing: trickling client closed after %llu ms\n",
	    (unsigned long long)t);
	/* Measured 501 ms in 3 runs (two test programs at once). */
	if (t < 350 || t > 800)
		fail_msg("trickling client closed after %llu ms, frame timeout "
		    "400 ms", (unsigned long long)t);
	close(trickle);
	assert_int_equal(srv_stats(tb).closed_frame_timeout, 2);

	/* Split with a 200 ms pause: whole in time, answered. */
	fd = mbt_connect_from("127.0.0.1", tb->modbus_port);
	assert_true(fd >= 0);
	assert_int_equal(tu_send_all(fd, slow_req, 5), 0);
	tu_sleep_ms(200);
	assert_int_equal(tu_send_all(fd, slow_req + 5, sizeof(slow_req) - 5),
	    0);
	{
		struct pollfd pfd = {fd, POLLIN, 0};
		ssize_t n;

		assert_true(poll(&pfd, 1, 2000) == 1);
		n = recv(fd, rsp, sizeof(rsp), 0);
		assert_int_equal(n, 11);	/* 7 + fc, count, one register */
		assert_int_equal(rsp[7], 0x04);
	}
	close(fd);
	assert_int_equal(srv_stats(tb).closed_frame_timeout, 2);

	/* bridge.frame_timeouts counts them. */
	mb = mbt_client_from("127.0.0.1", tb->modbus_port);
	assert_non_null(mb);
	assert_int_equal(mbt_read_ir_u32(mb, IR_FRAME_TIMEOUTS), 2);
	mbt_client_free(mb);
	tb_stop(tb);
}

/*
 * Idle is "no whole request", not "no byte": with a long frame timeout, a
 * byte every 300 ms no longer holds a connection past idle_timeout_s.
 */
static void
test_idle_counts_requests(void **state)
{
	struct tbridge *tb = start_bridge(16, 8, 1, 60000);
	uint64_t t0, t = 0;
	size_t i = 0;
	int fd;

	(void)state;
	fd = mbt_connect_from("127.0.0.1", tb->modbus_port);
	assert_true(fd >= 0);
	t0 = tu_now_ms();
	while (tu_now_ms() - t0 < 3000) {
		if (peer_closed(fd)) {
			t = tu_now_ms() - t0;
			break;
		}
		(void)send(fd, slow_req + i++ % (sizeof(slow_req) - 1), 1,
		    MSG_NOSIGNAL);
		tu_sleep_ms(300);
	}
	close(fd);
	if (t == 0)
		fail_msg("a client sending a byte every 300 ms was held 3 s with "
		    "idle_timeout_s 1");
	print_message("timing: idle trickler closed after %llu ms\n",
	    (unsigned long long)t);
	/* Measured 1200..1202 ms in 3 runs (two test programs at once):
	   700 ms of margin above. */
	if (t < 900 || t > 1900)
		fail_msg("trickling client closed after %llu ms, idle timeout "
		    "1 s", (unsigned long long)t);
	assert_int_equal(srv_stats(tb).closed_idle, 1);
	assert_int_equal(srv_stats(tb).closed_frame_timeout, 0);
	tb_stop(tb);
}

/* ---------------------------------------------------------------------- */
/* Per-host cap and eviction order */

/* Per host 2: a third from 127.0.0.2 is refused, 127.0.0.3 is not. */
static void
test_per_host_cap(void **state)
{
	struct tbridge *tb = start_bridge(16, 2, 60, 3000);
	modbus_t *a1, *a2, *b1, *a4;
	uint16_t v;
	uint64_t t0;
	int a3;

	(void)state;
	a1 = mbt_client_from("127.0.0.2", tb->modbus_port);
	a2 = mbt_client_from("127.0.0.2", tb->modbus_port);
	assert_non_null(a1);
	assert_non_null(a2);
	assert_int_equal(modbus_read_input_registers(a1, IR_ANY, 1, &v), 1);
	assert_int_equal(modbus_read_input_registers(a2, IR_ANY, 1, &v), 1);
	a3 = mbt_connect_from("127.0.0.2", tb->modbus_port);
	assert_true(a3 >= 0);
	t0 = tu_now_ms();
	assert_int_equal(tu_send_all(a3, slow_req, sizeof(slow_req)), 0);
	assert_true(wait_closed(a3, 1000));
	assert_true(tu_now_ms() - t0 < 500);
	close(a3);
	assert_int_equal(srv_stats(tb).refused_host, 1);
	assert_int_equal(srv_stats(tb).evicted, 0);
	/* Another host is not affected, and neither are the two. */
	b1 = mbt_client_from("127.0.0.3", tb->modbus_port);
	assert_non_null(b1);
	assert_int_equal(modbus_read_input_registers(b1, IR_ANY, 1, &v), 1);
	assert_int_equal(modbus_read_input_registers(a1, IR_ANY, 1, &v), 1);
	assert_int_equal(modbus_read_input_registers(a2, IR_ANY, 1, &v), 1);
	/* bridge.host_cap_refusals. */
	assert_int_equal(mbt_read_ir_u32(b1, IR_HOST_REFUSALS), 1);
	/* One of 127.0.0.2 leaves: the host may connect again. */
	mbt_client_free(a1);
	assert_true(wait_clients(tb, 2, 1000));
	a4 = mbt_client_from("127.0.0.2", tb->modbus_port);
	assert_non_null(a4);
	assert_int_equal(modbus_read_input_registers(a4, IR_ANY, 1, &v), 1);
	assert_int_equal(srv_stats(tb).refused_host, 1);
	mbt_client_free(a2);
	mbt_client_free(a4);
	mbt_client_free(b1);
	tb_stop(tb);
}

/*
 * Full table (3): a connection that never completed a request goes first
 * even when it is the newest; then the one whose last request is oldest.
 */
static void
test_eviction_order(void **state)
{
	struct tbridge *tb = start_bridge(3, 8, 60, 3000);
	modbus_t *a, *b, *d, *e, *g;
	uint16_t v;
	int silent;

	(void)state;
	a = mbt_client_from("127.0.0.2", tb->modbus_port);
	b = mbt_client_from("127.0.0.3", tb->modbus_port);
	assert_non_null(a);
	assert_non_null(b);
	assert_int_equal(modbus_read_input_registers(a, IR_ANY, 1, &v), 1);
	tu_sleep_ms(20);	/* deliberately: a later last request */
	assert_int_equal(modbus_read_input_registers(b, IR_ANY, 1, &v), 1);
	silent = mbt_connect_from("127.0.0.4", tb->modbus_port);
	assert_true(silent >= 0);
	assert_true(wait_clients(tb, 3, 1000));

	/* d: the silent one (newest, but never asked) makes room. */
	d = mbt_client_from("127.0.0.5", tb->modbus_port);
	assert_non_null(d);
	assert_int_equal(modbus_read_input_registers(d, IR_ANY, 1, &v), 1);
	assert_true(wait_closed(silent, 1000));
	close(silent);
	assert_int_equal(srv_stats(tb).evicted, 1);
	assert_int_equal(modbus_read_input_registers(a, IR_ANY, 1, &v), 1);
	tu_sleep_ms(20);	/* deliberately: a later last request */
	assert_int_equal(modbus_read_input_registers(d, IR_ANY, 1, &v), 1);

	/* e: b asked longest ago (a and d asked since). */
	e = mbt_client_from("127.0.0.6", tb->modbus_port);
	assert_non_null(e);
	assert_int_equal(modbus_read_input_registers(e, IR_ANY, 1, &v), 1);
	assert_int_equal(srv_stats(tb).evicted, 2);
	EXPECT_MB_EXC_RESET(b);
	tu_sleep_ms(20);	/* deliberately: a later last request */
	assert_int_equal(modbus_read_input_registers(a, IR_ANY, 1, &v), 1);
	tu_sleep_ms(20);	/* deliberately: a later last request */
	assert_int_equal(modbus_read_input_registers(d, IR_ANY, 1, &v), 1);

	/* g: now e's request is the oldest (a and d asked after it). */
	g = mbt_client_from("127.0.0.7", tb->modbus_port);
	assert_non_null(g);
	assert_int_equal(modbus_read_input_registers(g, IR_ANY, 1, &v), 1);
	EXPECT_MB_EXC_RESET(e);
	assert_int_equal(modbus_read_input_registers(a, IR_ANY, 1, &v), 1);
	assert_int_equal(modbus_read_input_registers(d, IR_ANY, 1, &v), 1);
	assert_int_equal(srv_stats(tb).evicted, 3);
	assert_int_equal(mbt_read_ir_u32(a, IR_EVICTIONS), 3);
	mbt_client_free(a);
	mbt_client_free(b);
	mbt_client_free(d);
	mbt_client_free(e);
	mbt_client_free(g);
	tb_stop(tb);
}

/* ---------------------------------------------------------------------- */
/* Slowloris */

struct attacker {
	char src[16];
	int fd;
	size_t sent;		/* bytes of slow_req sent on this fd */
	uint64_t next_ms;	/* next byte due */
	unsigned connects;
};

/* One step of each attacker: reconnect when closed, a byte when due. */
static void
attack_step(struct attacker *at, size_t n, uint16_t port, unsigned gap_ms)
{
	uint64_t now = tu_now_ms();
	size_t i;

	for (i = 0; i < n; i++) {
		struct attacker *a = &at[i];

		if (a->fd >= 0 && peer_closed(a->fd)) {
			close(a->fd);
			a->fd = -1;
		}
		if (a->fd < 0) {
			a->fd = mbt_connect_from(a->src, port);
			a->sent = 0;
			a->next_ms = now;
			a->connects++;
			if (a->fd < 0)
				continue;
		}
		if (now >= a->next_ms) {
			/* Never the last byte: the request is never whole. */
			(void)send(a->fd, slow_req + a->sent %
			    (sizeof(slow_req) - 1), 1, MSG_NOSIGNAL);
			a->sent++;
			a->next_ms = now + gap_ms;
		}
	}
}

static void
attack_stop(struct attacker *at, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++)
		if (at[i].fd >= 0)
			close(at[i].fd);
}

/*
 * The attack, harder: 40 connections from 8 hosts (5 each, the cap
 * is 4; the table holds 16, idle 3 s) each sending one byte every 300 ms
 * and reconnecting at once when closed. A good client connects, asks and leaves every 100 ms
 * for 4 s, and a persistent one polls: every request is answered within
 * GOOD_BOUND_MS.
 */
static void
test_slowloris_many_hosts(void **state)
{
	struct tbridge *tb = start_bridge(16, 4, 3, 1000);
	struct attacker at[40];
	struct mb_server_stats st;
	modbus_t *plc;
	uint64_t t0, worst = 0, t;
	unsigned rounds = 0;
	uint16_t v;
	size_t i;

	(void)state;
	memset(at, 0, sizeof(at));
	for (i = 0; i < 40; i++) {
		snprintf(at[i].src, sizeof(at[i].src), "127.0.0.%zu", 2 + i / 5);
		at[i].fd = -1;
	}
	/* A PLC asks as soon as it is connected. */
	plc = mbt_client_from("127.0.0.1", tb->modbus_port);
	assert_non_null(plc);
	assert_int_equal(modbus_read_input_registers(plc, IR_ANY, 1, &v), 1);
	t0 = tu_now_ms();
	while (tu_now_ms() - t0 < 500) {
		attack_step(at, 40, tb->modbus_port, 300);
		tu_sleep_ms(10);
	}
	while (tu_now_ms() - t0 < 4500) {
		attack_step(at, 40, tb->modbus_port, 300);
		t = good_client_round(tb);
		if (t > worst)
			worst = t;
		rounds++;
		t = tu_now_ms();
		if (modbus_read_input_registers(plc, IR_ANY, 1, &v) != 1)
			fail_msg("the polling PLC lost its connection: %s",
			    modbus_strerror(errno));
		if (tu_now_ms() - t > GOOD_BOUND_MS)
			fail_msg("the polling PLC waited %llu ms",
			    (unsigned long long)(tu_now_ms() - t));
		attack_step(at, 40, tb->modbus_port, 300);
		tu_sleep_ms(100);
	}
	st = srv_stats(tb);
	print_message("slowloris: %u good rounds, worst %llu ms; evicted %llu, "
	    "frame timeouts %llu, host refusals %llu\n", rounds,
	    (unsigned long long)worst, (unsigned long long)st.evicted,
	    (unsigned long long)st.closed_frame_timeout,
	    (unsigned long long)st.refused_host);
	assert_true(rounds >= 20);
	/* The attack did reach the limits it is meant to reach (the
	   attackers evict each other faster than their frames time out). */
	assert_true(st.evicted > 0);
	assert_true(st.refused_host > 0);
	assert_int_equal(st.refused_full, 0);
	assert_true(srv_clients(tb) <= 16);
	attack_stop(at, 40);
	mbt_client_free(plc);
	tb_stop(tb);
}

/* One host opening 20 connections holds at most its cap; others get in. */
static void
test_slowloris_one_host(void **state)
{
	struct tbridge *tb = start_bridge(8, 4, 3, 1000);
	struct attacker at[20];
	struct mb_server_stats st;
	uint64_t t0;
	unsigned rounds = 0;
	size_t i;

	(void)state;
	memset(at, 0, sizeof(at));
	for (i = 0; i < 20; i++) {
		snprintf(at[i].src, sizeof(at[i].src), "127.0.0.2");
		at[i].fd = -1;
	}
	t0 = tu_now_ms();
	while (tu_now_ms() - t0 < 3000) {
		attack_step(at, 20, tb->modbus_port, 200);
		if (srv_clients(tb) > 4 + 1)
			fail_msg("one host holds %u connections, cap 4",
			    srv_clients(tb) - 1);
		good_client_round(tb);
		rounds++;
		tu_sleep_ms(50);
	}
	st = srv_stats(tb);
	assert_true(rounds >= 20);
	assert_true(st.refused_host >= 16);
	assert_true(st.closed_frame_timeout >= 4);
	assert_int_equal(st.evicted, 0);	/* the table never filled */
	attack_stop(at, 20);
	tb_stop(tb);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_frame_timeout),
		cmocka_unit_test(test_idle_counts_requests),
		cmocka_unit_test(test_per_host_cap),
		cmocka_unit_test(test_eviction_order),
		cmocka_unit_test(test_slowloris_many_hosts),
		cmocka_unit_test(test_slowloris_one_host),
	};

	log_init("test_modbus_slow", LOG_LVL_WARN);
	return cmocka_run_group_tests(tests, NULL, NULL);
}
