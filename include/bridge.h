/*
 * bridge.h: the daemon's core, and what its modules share. One struct
 * bridge owns the robot links, the register map, the Modbus server and the
 * state of the mailbox, the action coils, feed control and safety.
 *
 * Data path: robot bytes -> frame (jsplit) -> snapshot (feed_decode) ->
 * registers (regmap); PLC write -> row hook (bridge.c) -> command
 * (mailbox, actions, outputs, feedctl) -> robot; reply -> result registers.
 */
#ifndef JB_BRIDGE_H
#define JB_BRIDGE_H

#include <stdbool.h>
#include <stdint.h>

#include "cmd_table.h"
#include "config.h"
#include "log.h"
#include "regmap.h"
#include "robot_cmd.h"
#include "robot_feed.h"

struct event;
struct event_base;
struct status_poll;
struct evdns_base;
struct mb_engine;
struct mb_server;
struct cmd_result;

/* Mailbox states, as cmd.state / raw.state show them. */
enum mbx_state {
	MBX_IDLE,
	MBX_BUSY,	/* sent, waiting for the reply */
	MBX_MOVING,	/* acknowledged, waiting for the motion to finish */
	MBX_DONE,
	MBX_ERROR,
	MBX_REJECTED,
};

enum err_source {
	ES_NONE,
	ES_ROBOT,	/* the controller's errorCode */
	ES_BRIDGE,	/* one of enum bridge_err */
};

/* Bridge error codes (cmd.error, raw.error, action.error). */
enum bridge_err {
	BE_NONE = 0,
	BE_LINK_DOWN = 10001,
	BE_TIMEOUT = 10002,
	BE_BAD_PARAMS = 10003,
	BE_BUSY = 10004,
	BE_UNKNOWN_CODE = 10005,
	BE_DENIED = 10006,
	BE_WATCHDOG = 10007,
	BE_QUEUE_FULL = 10008,
	BE_NOT_ARMED = 10009,
	BE_STOPPED = 10010,
	BE_MOTION_TIMEOUT = 10011,
	BE_BAD_REPLY = 10012,
	BE_BAD_JSON = 10013,
	BE_CANCELLED = 10014,
	BE_IGNORED = 10015,
};
const char *bridge_err_name(int code);
/* The bridge error that a failed robot command maps to. */
int bridge_err_of_status(enum cmd_status s);

enum safety_state {
	SS_OFF,		/* heartbeat_timeout_ms is 0 */
	SS_WAITING,	/* no heartbeat seen yet */
	SS_OK,
	SS_FAULT,	/* latched until reset */
};

/* The typed mailbox and the raw passthrough share this state. */
struct mailbox {
	struct bridge *b;
	bool raw;
	uint16_t ir;			/* IR_CMD or IR_RAW */
	uint16_t reply_len_addr, reply_trunc_addr, reply_addr;
	uint16_t reply_regs;		/* registers the reply text uses */
	uint16_t hr_seq;		/* HR_CMD_SEQ or HR_RAW_SEQ */
	uint16_t last_seq;		/* the seq register as last seen */
	uint16_t seq;			/* seq of the running or last command */
	enum mbx_state state;
	bool running;
	bool abort;			/* stop requested before the ack */
	int abort_code;
	const struct cmd_def *cmd;	/* NULL for raw */
	uint64_t id;			/* robot_cmd id */
	uint64_t submit_ms, ack_ms;
	int32_t line_id;		/* executing_line_id sent, 0 none */
	bool wait_motion;
	bool saw_moving;
	unsigned frames_since_ack;
};

struct safety {
	enum safety_state state;
	uint16_t last_hb;
	uint64_t last_hb_ms;
	bool hb_seen;
	bool arm;			/* the arm coil */
};

struct feedctl {
	int key;			/* readback position, -1 when idle */
	bool period_set;		/* robot.feed_period_ms sent this link */
};

struct bridge {
	struct event_base *base;
	struct evdns_base *dns;
	struct config cfg;
	struct robot_cmd *rc;
	struct robot_feed *rf;
	struct status_poll *sp;		/* status from get_data (status_poll.c) */
	struct regmap *rm;
	struct mb_engine *eng;
	struct mb_server *srv;
	struct event *tick_ev;
	uint64_t start_ms;
	int32_t next_line_id;

	struct mailbox mbx, raw;
	bool action_pending[N_ACTIONS];
	uint8_t dout_pending[7][256];	/* by IO type: 0 none, 1 off, 2 on */
	struct feedctl fc;
	struct safety sf;
	struct bridge_status st;

	bool stopping;
	uint64_t stop_deadline_ms;
	void (*stopped)(void *arg);
	void *stopped_arg;
	void (*changed)(void *arg);	/* link or safety state changed */
	void *changed_arg;
	struct log_ratelimit rl_out;
};

/* bridge.c */
struct bridge *bridge_new(struct event_base *base, const struct config *cfg);
void bridge_free(struct bridge *b);
int bridge_start(struct bridge *b);
/* Applies a new configuration; names what needs a restart in the log. */
void bridge_reload(struct bridge *b, const struct config *cfg);
/* Stops accepting, lets commands in flight end (bounded), then calls
   done. */
void bridge_shutdown(struct bridge *b, unsigned bound_ms,
    void (*done)(void *arg), void *arg);
void bridge_set_changed_cb(struct bridge *b, void (*fn)(void *), void *arg);
uint16_t bridge_modbus_port(const struct bridge *b);
/* One line for systemd's STATUS=. */
void bridge_status_line(struct bridge *b, char *buf, size_t len);
/* Submits a command object built by a module; result to done. */
uint64_t bridge_submit(struct bridge *b, struct cJSON *req, unsigned flags,
    robot_cmd_done_fn *done, void *arg);
int32_t bridge_next_line_id(struct bridge *b);
void bridge_notify(struct bridge *b);
/* A status snapshot (feed frame or get_data reply) into the registers. */
void bridge_apply_status(struct bridge *b, const struct feed_snapshot *s);

/* mailbox.c */
void mailbox_init(struct bridge *b, struct mailbox *m, bool raw);
void mailbox_seq_written(struct bridge *b, struct mailbox *m);
void mailbox_on_feed(struct bridge *b, const struct feed_snapshot *s);
void mailbox_tick(struct bridge *b);
void mailbox_feed_lost(struct bridge *b);
/* Ends a running motion command with a bridge error (stop, watchdog). */
void mailbox_abort(struct bridge *b, int code, const char *why);
bool mailbox_motion_running(const struct bridge *b);

/* actions.c: action coils, digital and analog output writes */
void actions_written(struct bridge *b, const struct reg_def *d, uint16_t addr,
    uint16_t n);
void outputs_dout_written(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
void outputs_aout_written(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
/* Sends stop_program at once (stop coil, heartbeat loss, disarm). */
void actions_stop_robot(struct bridge *b, const char *cmdname,
    const char *why);

/* feedctl.c */
void feedctl_init(struct bridge *b);
void feedctl_link_up(struct bridge *b);
void feedctl_set_period(struct bridge *b, unsigned ms);
void feedctl_period_written(struct bridge *b);
void feedctl_field_written(struct bridge *b, uint16_t addr, uint16_t n);

/* safety.c */
void safety_init(struct bridge *b);
void safety_heartbeat_written(struct bridge *b);
void safety_arm_written(struct bridge *b);
void safety_reset_written(struct bridge *b);
void safety_tick(struct bridge *b);
/* 0 when motion may start, else BE_WATCHDOG or BE_NOT_ARMED. */
int safety_motion_check(const struct bridge *b);

#endif
