/*
 * soak_int.h: what the files of the soak share. Each client kind keeps
 * its state in its own file (readers.c, mailbox.c, slow.c, faults.c,
 * tls.c) and shows soak.c only setup, start, join and report functions;
 * what they all use is here: the options, the run's flags and failures,
 * the accounting Modbus client, the children's ports. Time, sockets,
 * child processes and the mock's control port are tests/lib/harness.h.
 */
#ifndef JB_SOAK_INT_H
#define JB_SOAK_INT_H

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
#include "harness.h"

/* Registers and bits the soak reads by address; each is checked against
   its register map row at the start (soak_addrs_check). */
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


/*
 * The slowloris share (slow.c) opens LORIS_N connections, more than
 * modbus.max_clients_per_host (LORIS_CAP) from one host; the daemon's
 * configuration (children.c) sets that cap and the frame timeout.
 */
#define LORIS_CAP	24
#define LORIS_N		30
#define LORIS_FRAME_MS	5000	/* modbus.frame_timeout_ms of the soak */

/* options.c */
struct opts {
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
};
extern struct opts O;
void parse_args(int argc, char **argv);

/* run.c */
struct rng {
	uint64_t s;
};
void rng_seed(struct rng *r, uint64_t seed);
uint32_t rng_next(struct rng *r);
/* Uniform in lo..hi, both included. */
unsigned rng_range(struct rng *r, unsigned lo, unsigned hi);

extern uint64_t t_start_us;
extern atomic_int g_stop;	/* the run is over (or aborted) */
extern atomic_ullong g_t_end_ms;	/* when the run is to end */
extern atomic_ullong g_hup_ms;	/* when the last SIGHUP was sent */
extern atomic_int g_abort;	/* stop at once: a child died */
extern atomic_int g_healthy;	/* no fault active, recovery confirmed */
extern atomic_uint g_epoch;	/* bumped whenever a fault is applied */
extern volatile sig_atomic_t g_signalled;

#define MAX_FAIL_MSGS 60
extern char fail_msgs[MAX_FAIL_MSGS][300];
extern unsigned n_fail_msgs;
extern atomic_uint n_fail;

/* Seconds since the start. */
double t_rel(void);
/* Records an assertion that failed; the run goes on, the verdict is FAIL. */
void failf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* A message on stderr when -v was given level times. */
void note(int level, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* Neither the end of the run nor an abort yet. */
bool running(void);
/* The read-back window was clean: healthy then and now, no fault between. */
bool window_clean(bool healthy_then, unsigned epoch_then);

/* hist.c */
#define H_FINE	 10000	/* 10 us buckets below 100 ms */
#define H_COARSE 9900	/* 1 ms buckets from 100 ms to 10 s */
#define H_N	 (H_FINE + H_COARSE + 1)

struct hist {
	uint64_t n, max_us, sum_us;
	uint64_t b[H_N];
};
void hist_add(struct hist *h, uint64_t us);
void hist_merge(struct hist *dst, const struct hist *src);
/* The upper edge of the bucket holding quantile q, in microseconds. */
uint64_t hist_quantile(const struct hist *h, double q);

/* mbc.c */
/* Totals the progress line shows (the per-client figures are exact). */
extern atomic_ullong g_answered, g_late, g_unanswered;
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
enum mb_op { OP_RC, OP_RDI, OP_RHR, OP_RIR };
int mbc_init(struct mbc *c, const char *name);
void mbc_free(struct mbc *c);
/* Connects when not connected; false while the server does not accept. */
bool mbc_ensure(struct mbc *c);
/* Each request below: 0 when answered with data, -1 otherwise. */
int mbc_read(struct mbc *c, enum mb_op op, int addr, int n, void *dst);
int mbc_write_bit(struct mbc *c, int addr, int v);
int mbc_write_bits(struct mbc *c, int addr, int n, const uint8_t *v);
/* An action coil acts on a 0 -> 1 edge of what the PLC writes. */
int mbc_coil_edge(struct mbc *c, int addr);
int mbc_write_reg(struct mbc *c, int addr, int v);
int mbc_write_regs(struct mbc *c, int addr, int n, const uint16_t *v);
int mbc_mask_write(struct mbc *c, int addr, uint16_t and, uint16_t or);
int mbc_write_and_read(struct mbc *c, int waddr, uint16_t v, int raddr,
    int n, uint16_t *dst);
int mbc_report_id(struct mbc *c, uint8_t *dst, int cap);
/* The client, the mock's control port and a CSV in the work directory. */
int client_open(struct mbc *c, const char *name, struct th_ctl *ctl,
    const char *csv_name, FILE **csv, const char *header);

/* children.c */
extern char g_workdir[256];
extern uint16_t g_mb_port, g_cmd_port, g_feed_port, g_ctl_port;
extern pid_t g_daemon_pid, g_mock_pid;
/* The mock on free ports; its ports in g_*_port. */
int start_mock(void);
/* The daemon's configuration (and the TLS share's certificates), then
   the daemon, under --daemon-wrapper if given. */
int start_daemon(void);
/* Until the bridge has both links up and a fresh feed, --ready-ms. */
int wait_ready(void);
/* A control command that must answer "ok"; a failure otherwise. */
int ctl_ok(struct th_ctl *c, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
bool joints_equal(const double *a, const double *b, double eps,
    double *maxd);
/* Six float32 joints (ABCD) as doubles. */
void regs_to_joints(const uint16_t *regs, double *j);
/* -1 when an address above is not where the register map has its row. */
int soak_addrs_check(void);

/* readers.c */
int readers_setup(void);
void readers_start(void);
void readers_join(void);
unsigned readers_clients(struct mbc **cs);
void readers_report(uint64_t mbx_checked, uint64_t mbx_bad);

/* mailbox.c */
/* How long a command may take to end, motion or not. */
unsigned mbx_bound_ms(bool motion);
int mbx_setup(void);
void mbx_power_enable(void);
void mbx_start(void);
void mbx_join(void);
struct mbc *mbx_client(void);
void mbx_progress(char *buf, size_t len);
void mbx_dout(uint64_t *checked, uint64_t *bad);
void mbx_report(void);
bool mbx_submitted_any(void);

/* slow.c */
void slow_start(void);
void slow_join(void);
void slow_answered(uint64_t *slow, uint64_t *bad);
void slow_report(const uint16_t lreg[6], bool check);

/* faults.c */
/* Enables the kinds of list (NULL: all), then disables those of without;
   exits when none is left. */
void parse_faults(const char *list, const char *without);
void faults_usage(FILE *f);
int inj_setup(void);
void inj_start(void);
void inj_join(void);
struct mbc *inj_client(void);
unsigned long long inj_injected(void);
void inj_counters(uint16_t dreg[4], uint16_t lreg[6], char *mstats,
    size_t len);
void inj_report(const char *mstats);

/* tls.c */
extern uint16_t g_tls_port;
/* The CA, the bridge's certificate and an operator's, in the workdir. */
int tls_make_pki(void);
int tls_start(void);
void tls_join(void);
void tls_report(void);

/* resources.c */
void take_sample(void);
/* Whether a child still runs; a failure when it does not. */
bool child_alive(pid_t pid, const char *name);
void resources_last(long *rss_kb, long *fds);
void resources_report(void);
void resources_free(void);

/* logs.c */
void print_tail(const char *path, int lines);
void check_daemon_log(const char *path);
/* Parses valgrind's summary; false when it shows errors or leaks. */
bool check_valgrind_log(const char *path);
void logs_report(void);

#endif
