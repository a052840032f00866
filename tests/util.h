/* util.h: helpers shared by the CMocka tests (loopback only, bounded). */
#ifndef JB_TEST_UTIL_H
#define JB_TEST_UTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdbool.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>

/* Doubles within eps (cmocka 1.1.5 compares floats only as float). */
#define assert_near(a, b, eps)                                                 \
	do {                                                                   \
		double a_ = (a), b_ = (b);                                     \
		if (!(fabs(a_ - b_) <= (eps)))                                 \
			fail_msg("%s = %.17g, expected %.17g", #a, a_, b_);    \
	} while (0)

struct event_base;
struct mock;
struct mock_opts;

/* Reads a whole file from tests/fixtures (or a path); aborts on failure. */
char *tu_fixture(const char *name, size_t *len);

/* Blocking TCP client to 127.0.0.1:port; -1 on failure. */
int tu_connect(uint16_t port, int timeout_ms);
/* Sends all of buf; 0 or -1. */
int tu_send_all(int fd, const void *buf, size_t len);
/*
 * Sends one JSON request and returns the next complete JSON object the
 * peer sends (malloc'd, NUL-terminated), or NULL after timeout_ms.
 */
char *tu_request(int fd, const char *json, int timeout_ms);
/* Closes a client and forgets its partial frames. */
void tu_close(int fd);
/* Reads the next complete JSON object, or NULL after timeout_ms. */
char *tu_read_frame(int fd, int timeout_ms);

/*
 * An event loop in a background thread. Tests start libevent objects (the
 * mock, the bridge) in it with tl_call, and talk to them from the test
 * thread over loopback sockets with blocking clients.
 */
struct tloop;
struct tloop *tl_start(void);
struct event_base *tl_base(struct tloop *tl);
/* Runs fn(arg) in the loop thread and waits for it to return. */
void tl_call(struct tloop *tl, void (*fn)(void *), void *arg);
void tl_stop(struct tloop *tl);

/* A mock controller running in its own loop thread. */
struct tmock {
	struct tloop *tl;
	struct mock *m;
	uint16_t cmd_port, feed_port;
};
struct tmock *tm_start(const struct mock_opts *o);
void tm_stop(struct tmock *tm);
/* Runs fn(mock, arg) in the mock's thread. */
void tm_call(struct tmock *tm, void (*fn)(struct mock *, void *), void *arg);

/*
 * Runs base in this thread until cond(arg) holds or timeout_ms passed;
 * returns cond's last value. For tests that keep everything in one loop.
 */
bool tu_loop_until(struct event_base *base, bool (*cond)(void *), void *arg,
    unsigned timeout_ms);
/* Runs base for ms milliseconds. */
void tu_loop_for(struct event_base *base, unsigned ms);

/*
 * The mock controller and a bridge in one loop thread, on free loopback
 * ports; tests talk to the bridge with a real libmodbus client.
 */
struct config;
struct bridge;
struct _modbus;
struct tbridge {
	struct tloop *tl;
	struct mock *m;
	struct bridge *b;
	uint16_t modbus_port, cmd_port, feed_port;
};
/* Default config, feed 20 ms, fast backoff; edit may change it. */
struct tbridge *tb_start(void (*edit)(struct config *c, void *arg),
    void *arg);
void tb_stop(struct tbridge *tb);
/* Runs fn in the loop thread (mock faults, bridge state). */
void tb_call(struct tbridge *tb, void (*fn)(struct tbridge *, void *),
    void *arg);
/* Waits for both links up, a fresh feed and the feed readback. */
bool tb_wait_ready(struct tbridge *tb, unsigned timeout_ms);
/* A libmodbus TCP client connected to the bridge (2 s timeouts). */
struct _modbus *tb_client(struct tbridge *tb);

/* Sleeps for ms milliseconds. */
void tu_sleep_ms(unsigned ms);
/* Polls cond(arg) every 5 ms until true or timeout; returns its result. */
bool tu_wait(bool (*cond)(void *), void *arg, unsigned timeout_ms);
uint64_t tu_now_ms(void);

#endif
