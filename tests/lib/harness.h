/*
 * harness.h: the helper library of the tests, the soak and the benchmarks
 * (tests/lib/, built as $(BUILD)/libjbharness.a). It knows no test
 * framework: the CMocka tests wrap it with assert-style helpers in
 * tests/util*.c, soak/ and bench/ call it directly. Everything is
 * loopback (127.0.0.0/8) and every wait is bounded by its caller.
 *
 *   th_time.c    monotonic time, sleeps, a bounded wait for a condition
 *   th_net.c     loopback connect (from a source address), free ports,
 *                whole reads and writes
 *   th_proc.c    child processes (spawn, wait, stop), /proc figures,
 *                whole files
 *   th_modbus.c  libmodbus clients, 32-bit values over two registers,
 *                register lookup by row name
 *   th_child.c   jaka-mock and jakabridged as children (ports file,
 *                readiness), the mock's control port
 */
#ifndef JB_TEST_HARNESS_H
#define JB_TEST_HARNESS_H

#include <sys/types.h>

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* th_time.c */
/* CLOCK_MONOTONIC (the same clock in every process). */
uint64_t th_now_ns(void);
uint64_t th_now_us(void);
uint64_t th_now_ms(void);
/* Sleeps ms milliseconds, resumed after a signal. */
void th_sleep_ms(unsigned ms);
/* Polls cond(arg) every 5 ms until true or timeout_ms passed; returns
   its last value (checked at least once, and once after the bound). */
bool th_wait(bool (*cond)(void *), void *arg, unsigned timeout_ms);

/* th_net.c */
/* One blocking connect to 127.0.0.1:port, TCP_NODELAY; -1 on failure. */
int th_connect(uint16_t port);
/* A connection to 127.0.0.1:port from address src (NULL: any) within
   timeout_ms, blocking once connected, TCP_NODELAY; -1 on failure. */
int th_connect_from(const char *src, uint16_t port, int timeout_ms);
/* Retries th_connect every 10 ms for up to wait_ms (a server starting). */
int th_connect_wait(uint16_t port, int wait_ms);
/* A listening socket on 127.0.0.1 (*port 0 picks one); *port gets it. */
int th_listen(uint16_t *port);
/* A port of 127.0.0.1 free a moment ago (bound and released), or 0. */
uint16_t th_free_port(void);
/* Sends all of buf (no SIGPIPE); 0 or -1. */
int th_send_all(int fd, const void *buf, size_t len);
/* Reads or writes exactly n bytes; 0, or -1 on error or EOF. */
int th_read_full(int fd, void *buf, size_t n);
int th_write_full(int fd, const void *buf, size_t n);
/* Waits for fd to be readable: 1 readable, 0 timeout, -1 error. */
int th_readable(int fd, int timeout_ms);

/* th_proc.c */
struct th_spawn {
	const char *out;	/* stdout (and stderr when err is NULL) */
	const char *err;
	bool append;		/* else truncated */
	const char *const *env;	/* "NAME=value" sets, "NAME" unsets */
	bool die_with_parent;	/* SIGTERM when the parent exits */
};
/* Starts argv (PATH looked up when argv[0] has no '/'), stdin /dev/null;
   the pid, or -1. */
pid_t th_spawn(char *const argv[], const struct th_spawn *o);
/* Waits up to ms for pid to exit: 0 with its wait status, -1. */
int th_wait_exit(pid_t pid, unsigned ms, int *status);
/* SIGTERM, up to ms for the exit, then SIGKILL; the wait status, or -1
   when it had to be killed. */
int th_stop(pid_t pid, unsigned ms);
/* A "VmXXX:" line of /proc/PID/status in kB (VmRSS, VmHWM); -1 if none. */
long th_proc_vm_kb(pid_t pid, const char *key);
/* Open descriptors of a process; -1 when it is gone. */
long th_proc_fds(pid_t pid);
/* A whole file, malloc'd and NUL-terminated; NULL if it cannot be read. */
char *th_read_file(const char *path);

/* th_modbus.c */
struct _modbus;
/* A libmodbus client of 127.0.0.1:port, tmo_ms response timeout, not
   connected yet; NULL on failure. */
struct _modbus *th_modbus_new(uint16_t port, unsigned tmo_ms);
/* The same, connected; NULL when it cannot connect. */
struct _modbus *th_modbus_connect(uint16_t port, unsigned tmo_ms);
/* Retries th_modbus_connect (2 s timeouts) for up to wait_ms. */
struct _modbus *th_modbus_wait(uint16_t port, unsigned wait_ms);
/* A client on a socket connected from source address src (127/8). */
struct _modbus *th_modbus_from(const char *src, uint16_t port,
    unsigned tmo_ms);
/* Closes and frees a client; NULL does nothing. */
void th_modbus_free(struct _modbus *ctx);
/* Two registers as uint32, int32, float32 (ABCD: high word first). */
uint32_t th_u32(const uint16_t *r);
int32_t th_i32(const uint16_t *r);
double th_f32(const uint16_t *r);
/* v into two registers (ABCD). */
void th_put_f32(uint16_t *r, double v);
void th_put_i32(uint16_t *r, int32_t v);
/* len ASCII characters, two a register, high byte first; registers used. */
int th_put_str(uint16_t *r, const char *s, size_t len);
/* The address of the register map's row called name; -1 when no row, or
   more than one, has that name. */
int th_addr(const char *name);

/* th_child.c */
/* The ports a jaka-mock started with --ports-file wrote. */
struct th_mock_ports {
	uint16_t cmd, feed, ctl;
};
/* Reads a ports file ("cmd feed ctl"); 0 when it holds three ports. */
int th_read_ports(const char *path, struct th_mock_ports *p);
/* Waits up to ms for pid's ports file; -1 when pid exits first or the
   bound passes. */
int th_wait_ports(pid_t pid, const char *path, unsigned ms,
    struct th_mock_ports *p);
/* Starts mock on free ports (command, feed, control) with a feed period,
   its ports file and log at the given paths; args (NULL-terminated, or
   NULL) are added. The pid with *p filled, or -1 (and the child
   stopped). */
pid_t th_mock_start(const char *mock, const char *const args[],
    unsigned feed_period_ms, const char *ports_file, const char *log,
    struct th_mock_ports *p);
/* Waits up to ms until the daemon pid answers on Modbus port mb_port with
   both robot links up and the feed fresh; -1 when it exits first (*gone
   set) or the bound passes. */
int th_wait_bridge_ready(pid_t pid, uint16_t mb_port, unsigned ms,
    bool *gone);

/* The mock's control port: one line a command, one line an answer. */
struct th_ctl {
	uint16_t port;
	int fd;
	char buf[8192];
	size_t len;
};
/* Connects to the control port; 0 or -1. */
int th_ctl_open(struct th_ctl *c, uint16_t port);
void th_ctl_close(struct th_ctl *c);
/* Sends cmd; its answer line without the newline to out. Reconnects once;
   -1 when no answer came within 3 s. */
int th_ctl_cmd(struct th_ctl *c, const char *cmd, char *out, size_t outlen);
/* The mock's state as "state" reports it. */
struct th_mock_state {
	int powered, enabled, moving, pstop, estop;
	double joint[6];
};
int th_ctl_state(struct th_ctl *c, struct th_mock_state *s);

#endif
