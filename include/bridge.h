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
	BE_STALE_BOOT_ID = 10016,	/* the block's boot id is not bridge.boot_id */
	BE_TRACKING_LOST = 10017,	/* the feed went stale while moving */
	BE_STATE_UNKNOWN = 10018,	/* no fresh feed: the robot's state is not known */
	BE_ROBOT_STOPPED = 10019,	/* emergency or protective stop active */
	BE_PLC_LOST = 10020,		/* the connection that started a jog closed */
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
	uint16_t hr_boot;		/* HR_CMD_BOOT_ID or HR_RAW_BOOT_ID */
	uint16_t last_seq;		/* the seq register as last seen */
	uint16_t seq;			/* seq of the running or last command */
	enum mbx_state state;
	bool running;
	bool motion;			/* the running command can move the arm */
	bool jog_continuous;		/* a jog without an end target */
	uint64_t client;		/* the Modbus connection that sent it */
	bool abort;			/* stop requested before the ack */
	bool wait_stop;			/* ends once the stop was answered */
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

/* programs.c: speed override and programs by number (desired state). */
struct programs {
	bool ovr_known;			/* a value was written */
	bool ovr_inflight;
	uint16_t ovr_want, ovr_sent;	/* percent */
	bool coil[2];			/* load, start: as last written */
	bool coil_seen[2];		/* written since the bridge started */
	bool busy;			/* a load or start in flight */
	uint16_t loading;		/* number of the last load */
	struct log_ratelimit rl;
};

/* devid.c: the robot's identity from get_version. */
struct devid {
	char name[33], version[33], serial[33];
};

struct feedctl {
	int key;			/* readback position, -1 when idle */
	bool period_set;		/* robot.feed_period_ms sent this link */
};

/* What the motion gate (motion.c) remembers between frames. */
struct motion {
	bool tracking_lost;		/* latched until a fresh frame at rest */
	bool robot_stopped;		/* estop or protective stop, last frame */
	bool moving;			/* the last fresh frame showed motion */
	bool stop_in_flight;		/* a tracking-loss stop awaits its reply */
	bool jog_active;		/* a continuous jog may be running */
	uint64_t jog_client;		/* the connection that started it */
	uint64_t jog_ms;		/* when it was acknowledged */
};

/* An action coil: the level the PLC last wrote, and its command. */
enum action_level {
	AL_UNKNOWN,			/* no write since the bridge started */
	AL_LOW,
	AL_HIGH,
};
struct action_state {
	enum action_level level;
	unsigned in_flight;		/* commands sent, not yet answered */
	bool warned;			/* logged "held at 1 since start" */
};

/* One robot output as the PLC wants it (outputs.c). */
struct output_state {
	bool known;			/* the PLC wrote it since start */
	bool busy;			/* a command for it is in flight */
	bool again;			/* changed while busy: send once done */
	double want;			/* 0/1 for digital outputs */
	double sent;
};
#define OUT_TYPES	8		/* IO types 0..7 */
#define OUT_MAX		256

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
	struct mb_tls *tls;		/* modbus.tls; NULL: off */
	struct log_ratelimit rl_ident;	/* "command X for client Y" */
	struct event *tick_ev;
	uint64_t start_ms;
	int32_t next_line_id;

	uint32_t boot_id;		/* bridge.boot_id: new at every start */
	struct mailbox mbx, raw;
	struct action_state act[N_ACTIONS];
	bool fault_reset_high;		/* fault-reset coil as last written */
	struct output_state dout[OUT_TYPES][OUT_MAX];
	struct output_state aout[OUT_TYPES][OUT_MAX];
	/* 1 + the highest output of each type the PLC wrote ([0] analog, [1]
	   digital): outputs.c checks no further on every feed frame. */
	uint16_t out_hi[2][OUT_TYPES];
	struct feedctl fc;
	struct safety sf;
	struct motion mo;
	struct programs pg;
	struct devid dv;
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
/* The Modbus/TCP Security (TLS) port; 0 when modbus.tls is off. */
uint16_t bridge_tls_port(const struct bridge *b);
/* One line for systemd's STATUS=. */
void bridge_status_line(struct bridge *b, char *buf, size_t len);
/*
 * Submits a command object built by a module; result to done. Commands
 * whose table row says they can move the robot get RC_MOTION, so the
 * motion gate is asked when they are written.
 */
uint64_t bridge_submit(struct bridge *b, struct cJSON *req, unsigned flags,
    robot_cmd_done_fn *done, void *arg);
/* Sends a stop (stop_program, pause_program...) ahead of everything
   queued; done (may be NULL) gets its result. */
void bridge_send_stop(struct bridge *b, const char *cmdname, const char *why,
    robot_cmd_done_fn *done, void *arg);
/* The status source changed state or freshness (bridge.c, status_poll.c). */
void bridge_status_changed(struct bridge *b);
/* The Modbus connection whose request is being handled (0: none). */
uint64_t bridge_current_client(const struct bridge *b);
int32_t bridge_next_line_id(struct bridge *b);
void bridge_notify(struct bridge *b);
/* A status snapshot (feed frame or get_data reply) into the registers. */
void bridge_apply_status(struct bridge *b, const struct feed_snapshot *s);

/* mailbox.c */
void mailbox_init(struct bridge *b, struct mailbox *m, bool raw);
void mailbox_seq_written(struct bridge *b, struct mailbox *m);
void mailbox_on_feed(struct bridge *b, const struct feed_snapshot *s);
void mailbox_tick(struct bridge *b);
/*
 * Ends the motion commands of both mailboxes with a bridge error (stop,
 * watchdog). With wait_stop, a motion ends only when
 * mailbox_stop_answered() says the stop sent for it was answered.
 */
void mailbox_abort(struct bridge *b, int code, const char *why,
    bool wait_stop);
void mailbox_stop_answered(struct bridge *b);
/* Whether either mailbox runs a command that can move the robot. */
bool mailbox_motion_running(const struct bridge *b);
/* Whether a continuous jog from this Modbus connection is on its way. */
bool mailbox_jog_of(const struct bridge *b, uint64_t client);

/* actions.c: action coils */
void actions_written(struct bridge *b, const struct reg_def *d, uint16_t addr,
    uint16_t n);
bool actions_motion_running(const struct bridge *b);

/* outputs.c: digital and analog outputs, written as desired state */
void outputs_dout_written(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
void outputs_aout_written(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
/* 0, or the Modbus exception for a write to outputs the robot lacks. */
unsigned outputs_write_check(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
/* A frame: the pending bits (does the robot show what the PLC wants?). */
void outputs_on_feed(struct bridge *b, const struct feed_snapshot *s);

/* motion.c: the motion gate, and the one place that stops motion */
void motion_init(struct bridge *b);
/*
 * 0 when a command that can move the robot may go to the controller now,
 * else the bridge error that says why not. Asked at submit and again when
 * the command is written to the link.
 */
int32_t motion_check(struct bridge *b, const char *cmdname);
/* Whether something of ours may be moving the robot, or its state is not
   known (then a stop condition stops it, in doubt). */
bool motion_active(struct bridge *b);
/*
 * A stop condition: sends stopcmd (if not NULL) ahead of everything,
 * removes every queued command that could move the robot and ends the
 * mailboxes' motions, each exactly once with code.
 */
void motion_stop(struct bridge *b, int32_t code, const char *why,
    const char *stopcmd);
void motion_on_feed(struct bridge *b, const struct feed_snapshot *s);
/* The feed link dropped or went stale (safety.on_feed_loss decides). */
void motion_feed_lost(struct bridge *b, int32_t code, const char *why);
/* A command of the mailbox was acknowledged: a continuous jog runs. */
void motion_jog_started(struct bridge *b, uint64_t client);
/* A Modbus connection closed: a continuous jog it started stops. */
void motion_client_closed(struct bridge *b, uint64_t client);

/* feedctl.c */
void feedctl_init(struct bridge *b);
void feedctl_link_up(struct bridge *b);
void feedctl_set_period(struct bridge *b, unsigned ms);
void feedctl_period_written(struct bridge *b);
void feedctl_field_written(struct bridge *b, uint16_t addr, uint16_t n);
/* 0, or exception 03 when a period would make the feed look stale. */
unsigned feedctl_period_ok(const struct bridge *b, uint16_t ms);

/* programs.c */
void programs_init(struct bridge *b);
void programs_override_written(struct bridge *b);
void programs_coil_written(struct bridge *b, const struct reg_def *d);
/* 0, or exception 03 for a number not in commands.programs. */
unsigned programs_number_ok(const struct bridge *b, uint16_t v);
void programs_link_down(struct bridge *b);

/* devid.c */
void devid_link_up(struct bridge *b);
/* The text of device identification object id, or NULL (mb_engine). */
const char *devid_object(void *arg, uint8_t id);

/* safety.c */
void safety_init(struct bridge *b);
void safety_heartbeat_written(struct bridge *b);
void safety_arm_written(struct bridge *b);
void safety_reset_written(struct bridge *b);
void safety_tick(struct bridge *b);
/* 0 when the arming rules allow motion, else BE_WATCHDOG or
   BE_NOT_ARMED (a query: motion_check() asks it). */
int safety_motion_check(const struct bridge *b);

/* raw_check.c: the raw passthrough's strict parse */
/*
 * Parses n bytes of raw.text: exactly one JSON object (white space around
 * it only), no duplicate key at any depth, exactly one cmdName, a string
 * that names a command of the table exactly. Returns the object (the
 * caller forwards it re-serialised) with *cmd set, or NULL with err.
 */
struct cJSON *raw_check(const char *text, size_t n,
    const struct cmd_def **cmd, char *err, size_t errlen);

/* boot_id.c */
/* A random non-zero id, different from `last`. */
uint32_t boot_id_new(uint32_t last);
/* Takes a new id, and keeps it in $STATE_DIRECTORY (systemd) when set
   so that the next start can pick a different one. */
uint32_t boot_id_take(void);

#endif
