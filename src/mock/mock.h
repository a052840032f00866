/*
 * mock.h: the mock JAKA controller, as a library. It serves a command port
 * (10001) and a feed port (10000) on one libevent base, keeps a state model
 * of the robot, and injects faults on request. build/jaka-mock wraps it;
 * the tests run it in process.
 */
#ifndef JB_MOCK_H
#define JB_MOCK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct event_base;
struct mock;

/*
 * Firmware profiles: which controller the mock speaks like (docs/MOCK.md
 * says which fact comes from which capture or document section).
 */
enum mock_firmware {
	MOCK_FW_DOC,	/* the protocol document (controller V3, 1.7.x) */
	MOCK_FW_1_5,	/* 1.5.14_13_X64, as feed-frame-v1.5-len3208 shows */
	MOCK_FW__COUNT
};
/* "doc" or "1.5"; parse takes those and "1.7", "default". -1: unknown. */
const char *mock_firmware_name(enum mock_firmware fw);
int mock_firmware_parse(const char *s, enum mock_firmware *out);

struct mock_opts {
	const char *host;	/* listen address, default 127.0.0.1 */
	uint16_t command_port;	/* 0 picks a free port */
	uint16_t feed_port;	/* 0 picks a free port */
	unsigned feed_period_ms; /* initial port10000_delay_ms, default 100 */
	unsigned tick_ms;	/* motion simulation step, default 8 */
	enum mock_firmware firmware; /* default MOCK_FW_DOC */
};

struct mock *mock_new(struct event_base *base, const struct mock_opts *o);
void mock_free(struct mock *m);
uint16_t mock_command_port(const struct mock *m);
uint16_t mock_feed_port(const struct mock *m);

/*
 * Fault injection. Each stays in force until changed; see mock_faults for
 * the current set. Flags of jaka-mock set the same.
 */
struct mock_faults {
	unsigned reply_delay_ms; /* delay every reply by this much */
	int withhold;		/* replies to withhold: -1 all, N the next N */
	size_t split_chunk;	/* write frames in chunks of this many bytes */
	unsigned split_gap_ms;	/* pause between chunks (default 1 ms) */
	unsigned stick;		/* feed: send N frames in one write */
	bool garbage;		/* feed and replies: garbage between frames */
	bool no_cmdname;	/* replies without cmdName */
	bool int_errorcode;	/* errorCode as an integer, not a string */
	bool feed_stopped;	/* send no feed frames */
	bool bad_len;		/* feed: "len" that does not match */
	bool refuse_commands;	/* close command clients on accept */
	int dup_reply;		/* replies sent twice: -1 all, N the next N */
	int unsolicited;	/* replies preceded by one not asked for
				   (get_version): -1 all, N the next N */
	int misname;		/* reply cmdName: 1 leading blank, 2 a sibling
				   command's (same section), 3 another
				   section's command */
};

const struct mock_faults *mock_get_faults(const struct mock *m);
void mock_set_faults(struct mock *m, const struct mock_faults *f);
void mock_drop_command(struct mock *m);	/* close the command client */
void mock_drop_feed(struct mock *m);	/* close every feed client */
void mock_inject_protective_stop(struct mock *m);
void mock_set_estop(struct mock *m, bool pressed);
void mock_set_din(struct mock *m, unsigned index, bool on);
void mock_set_firmware(struct mock *m, enum mock_firmware fw);
enum mock_firmware mock_get_firmware(const struct mock *m);

/* Observation, for tests. */
struct mock_stats {
	uint64_t commands;	/* command messages received */
	uint64_t replies;	/* replies sent */
	uint64_t feed_frames;	/* feed frames sent (per client) */
	uint64_t command_clients; /* command connections accepted */
	uint64_t replaced;	/* command clients replaced by a newer one */
	uint64_t bad_requests;	/* messages that were not a JSON object */
	uint64_t tolerated;	/* requests taken despite an odd key */
};
const struct mock_stats *mock_get_stats(const struct mock *m);
/* Told the cmdName of every command received, in order (tests keep the
   whole record with it). */
typedef void mock_command_hook_fn(const char *cmdname, void *arg);
void mock_set_command_hook(struct mock *m, mock_command_hook_fn *fn,
    void *arg);
/* The cmdName of the n-th last command received (0 = last), or NULL. */
const char *mock_last_command(const struct mock *m, unsigned n);
/* The raw text of the last command received, or "". */
const char *mock_last_request(const struct mock *m);
/* What the mock last tolerated ("servo_p: catPosition for cartPosition",
   "moveL: unknown key foo"), or "". */
const char *mock_last_tolerated(const struct mock *m);
/* A copy of the joints, powered/enabled state etc. for assertions. */
struct mock_view {
	bool powered, enabled, moving, protective_stop, estop;
	double joint[6];
	int32_t motion_line;
	int interp_state;
	unsigned feed_period_ms;
	double rapidrate;
};
void mock_get_view(const struct mock *m, struct mock_view *v);
/* Whether a feed field key ("din", "extio", "num" ...) is switched on. */
bool mock_opt_enabled(const struct mock *m, const char *key);
uint8_t mock_dout(const struct mock *m, unsigned type, unsigned index);
double mock_aout(const struct mock *m, unsigned type, unsigned index);

#endif
