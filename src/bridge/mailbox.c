/*
 * mailbox.c: the command mailbox and the raw passthrough.
 *
 * The PLC writes a code and parameters (or raw text), the boot id it read
 * from bridge.boot_id, then a new seq. A seq whose block carries another
 * boot id was written for an earlier run of the bridge and is rejected:
 * a PLC that keeps writing its last block across a restart submits
 * nothing. A taken seq runs (busy, then moving for motions) and ends
 * (done or error). A new seq while one runs is rejected, not queued.
 *
 * Two sets of status registers keep outcomes apart: state/error describe
 * the seq the PLC wrote last (ack_seq) until it writes another, and the
 * run_* registers the command that runs or ran last. So a seq rejected
 * while a motion runs stays visible after that motion ends.
 *
 * A motion is done when the feed says it finished, not when the
 * controller acknowledged it, for the raw passthrough as for the typed.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "bridge.h"
#include "cmd_codec.h"
#include "log.h"
#include "status_poll.h"

/* Without motion_line in the feed, an acknowledged motion that never
   showed as moving counts as finished after this long in position. */
#define MOTION_SETTLE_MS 1000

/* jog_mode values (protocol: jog). */
#define JOG_STOP	0
#define JOG_CONTINUOUS	1
#define JOG_STEP	2
#define JOG_ABSOLUTE	3

void
mailbox_init(struct bridge *b, struct mailbox *m, bool raw)
{
	memset(m, 0, sizeof(*m));
	m->b = b;
	m->raw = raw;
	m->ir = raw ? IR_RAW : IR_CMD;
	m->hr_seq = raw ? HR_RAW_SEQ : HR_CMD_SEQ;
	m->hr_boot = raw ? HR_RAW_BOOT_ID : HR_CMD_BOOT_ID;
	m->reply_len_addr = raw ? IR_RAW_REPLY_LEN : IR_CMD_REPLY_LEN;
	m->reply_trunc_addr = raw ? IR_RAW_REPLY_TRUNC : IR_CMD_REPLY_TRUNC;
	m->reply_addr = raw ? IR_RAW_REPLY : IR_CMD_REPLY;
}

static const char *
mbx_name(const struct mailbox *m)
{
	return m->raw ? "raw" : "mailbox";
}

static void
mbx_put(struct bridge *b, struct mailbox *m, uint16_t off, uint16_t v)
{
	regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(m->ir + off), v);
}

/* The outcome registers: what became of the seq the PLC wrote last. */
static void
mbx_outcome(struct bridge *b, struct mailbox *m, uint16_t seq,
    enum mbx_state st, enum err_source src, int32_t err)
{
	mbx_put(b, m, MB_ACK_SEQ, seq);
	mbx_put(b, m, MB_STATE, (uint16_t)st);
	mbx_put(b, m, MB_ERROR_SOURCE, (uint16_t)src);
	regmap_put_u32(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_ERROR),
	    (uint32_t)err);
}

/*
 * The run registers: the state of the command that runs. Its outcome is
 * also the outcome of ack_seq while the PLC wrote no seq since.
 */
static void
mbx_publish(struct bridge *b, struct mailbox *m, enum mbx_state st,
    enum err_source src, int32_t err)
{
	m->state = st;
	m->running = st == MBX_BUSY || st == MBX_MOVING;
	mbx_put(b, m, MB_RUN_SEQ, m->seq);
	mbx_put(b, m, MB_RUN_STATE, (uint16_t)st);
	mbx_put(b, m, MB_RUN_ERROR_SOURCE, (uint16_t)src);
	regmap_put_u32(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_RUN_ERROR),
	    (uint32_t)err);
	mbx_put(b, m, MB_RUN_CODE, m->cmd != NULL ? m->cmd->code : 0);
	mbx_put(b, m, MB_BUSY, m->running);
	if (!m->raw)
		regmap_put_u16(b->rm, MT_DISCRETE, DI_CMD_BUSY, m->running);
	if (m->last_seq == m->seq)
		mbx_outcome(b, m, m->seq, st, src, err);
}

/*
 * Puts a reply's text into the reply block (truncated when too long),
 * writing only the registers the new text or the old one used.
 */
static void
mbx_reply_text(struct bridge *b, struct mailbox *m, const char *raw,
    size_t len)
{
	size_t cap = 2 * REPLY_TEXT_REGS;
	bool trunc = len > cap;
	uint16_t regs;

	if (raw == NULL)
		len = 0;
	if (trunc)
		len = cap;
	regs = (uint16_t)((len + 1) / 2);
	regmap_put_str(b->rm, MT_INPUT, m->reply_addr,
	    regs > m->reply_regs ? regs : m->reply_regs, raw != NULL ? raw : "",
	    len);
	m->reply_regs = regs;
	regmap_put_u16(b->rm, MT_INPUT, m->reply_len_addr, (uint16_t)len);
	regmap_put_u16(b->rm, MT_INPUT, m->reply_trunc_addr, trunc);
}

/* Ends the running command: done, or error with a source and code. */
static void
mbx_finish(struct bridge *b, struct mailbox *m, enum mbx_state st,
    enum err_source src, int32_t err)
{
	mbx_put(b, m, MB_DONE_SEQ, m->seq);
	regmap_put_u32(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_ELAPSED),
	    (uint32_t)(now_ms() - m->submit_ms));
	m->abort = m->wait_stop = false;
	mbx_publish(b, m, st, src, err);
	if (st == MBX_ERROR)
		log_info("%s: seq %u (%s) ended in error %d (%s)", mbx_name(m),
		    m->seq, m->cmd != NULL ? m->cmd->name : "?", err,
		    src == ES_BRIDGE ? bridge_err_name(err) : "robot");
}

/*
 * Refuses a seq without running anything. The outcome registers show the
 * rejection; a command still running goes on and reports its end in the
 * run registers only.
 */
static void
mbx_reject(struct bridge *b, struct mailbox *m, uint16_t seq, int err,
    const char *why)
{
	log_info("%s: seq %u rejected: %s", mbx_name(m), seq, why);
	mbx_outcome(b, m, seq, MBX_REJECTED, ES_BRIDGE, err);
}

/* The command's result arrived from the robot. */
static void
mbx_result(const struct cmd_result *res, void *arg)
{
	struct mailbox *m = arg;
	struct bridge *b = m->b;
	struct codec_opts o;
	uint16_t regs[CMD_RESULT_REGS];
	size_t i;

	if (res->id != m->id || !m->running)
		return;	/* an older command's late result */
	mbx_reply_text(b, m, res->raw, res->raw_len);
	if (res->status == CMDS_ROBOT_ERROR) {
		mbx_finish(b, m, MBX_ERROR, ES_ROBOT, res->error_code);
		return;
	}
	if (res->status == CMDS_REFUSED) {
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, res->error_code);
		return;
	}
	if (res->status != CMDS_OK) {
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE,
		    bridge_err_of_status(res->status));
		return;
	}
	if (!m->raw && m->cmd != NULL && res->reply != NULL) {
		o.wo = regmap_word_order(b->rm);
		o.milli = regmap_get_u16(b->rm, MT_HOLDING,
		    HR_CMD_NUM_FORMAT) == 1;
		o.line_id = 0;
		if (cmd_codec_results(m->cmd, res->reply, regs, CMD_RESULT_REGS,
		    &o) != 0) {
			/* A result that is no number of its type: not done. */
			mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, BE_BAD_REPLY);
			return;
		}
		for (i = 0; i < CMD_RESULT_REGS; i++)
			regmap_put_u16(b->rm, MT_INPUT,
			    (uint16_t)(IR_CMD_RESULT + i), regs[i]);
	}
	if (m->abort && m->wait_stop) {
		/* Stopped while in flight: it ends when the stop is
		   answered. */
		m->ack_ms = now_ms();
		mbx_publish(b, m, MBX_MOVING, ES_NONE, 0);
		return;
	}
	if (m->abort) {
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, m->abort_code);
		return;
	}
	if (m->jog_continuous)
		motion_jog_started(b, m->client);
	if (m->wait_motion) {
		m->ack_ms = now_ms();
		m->saw_moving = false;
		m->frames_since_ack = 0;
		mbx_publish(b, m, MBX_MOVING, ES_NONE, 0);
		return;
	}
	mbx_finish(b, m, MBX_DONE, ES_NONE, 0);
}

/* Whether the block's boot id is this run's bridge.boot_id (compared as
   registers, so the word order does not matter). */
static bool
mbx_boot_ok(struct bridge *b, struct mailbox *m)
{
	return regmap_get_u16(b->rm, MT_HOLDING, m->hr_boot) ==
	    regmap_get_u16(b->rm, MT_INPUT, IR_BOOT_ID) &&
	    regmap_get_u16(b->rm, MT_HOLDING, (uint16_t)(m->hr_boot + 1)) ==
	    regmap_get_u16(b->rm, MT_INPUT, IR_BOOT_ID + 1);
}

/* Builds the raw request: the checked object. NULL with err if bad. */
static cJSON *
mbx_raw_request(struct bridge *b, struct mailbox *m, char *err, size_t len)
{
	char text[2 * RAW_TEXT_REGS + 1];
	const cJSON *v;
	uint16_t n;
	cJSON *req;

	n = regmap_get_u16(b->rm, MT_HOLDING, HR_RAW_LEN);
	if (n > 2 * RAW_TEXT_REGS)
		n = 2 * RAW_TEXT_REGS;
	regmap_get_str(b->rm, MT_HOLDING, HR_RAW_TEXT, RAW_TEXT_REGS, text,
	    sizeof(text));
	/* regmap_get_str stops at a NUL: a shorter text holds one. */
	if (strlen(text) < n) {
		snprintf(err, len, "raw.text holds a NUL byte before raw.len");
		return NULL;
	}
	req = raw_check(text, n, &m->cmd, err, len);
	if (req == NULL)
		return NULL;
	v = cJSON_GetObjectItemCaseSensitive(req, "executing_line_id");
	if (cJSON_IsNumber(v) && v->valuedouble >= 1 &&
	    v->valuedouble <= INT32_MAX)
		m->line_id = (int32_t)v->valuedouble;
	v = cJSON_GetObjectItemCaseSensitive(req, "jog_mode");
	if ((m->cmd->flags & CMD_JOG) && cJSON_IsNumber(v)) {
		m->wait_motion = v->valueint == JOG_STEP ||
		    v->valueint == JOG_ABSOLUTE;
		m->jog_continuous = v->valueint == JOG_CONTINUOUS;
	} else
		m->wait_motion = (m->cmd->flags & CMD_WAIT_MOTION) != 0;
	return req;
}

/* Builds the typed request from the parameter block. */
static cJSON *
mbx_typed_request(struct bridge *b, struct mailbox *m, uint16_t code,
    char *err, size_t len)
{
	uint16_t params[CMD_PARAM_REGS];
	struct codec_opts o;
	int32_t jog_mode;
	cJSON *req;
	size_t i;

	m->cmd = cmd_by_code(code);
	if (m->cmd == NULL) {
		snprintf(err, len, "unknown command code %u", code);
		return NULL;
	}
	for (i = 0; i < CMD_PARAM_REGS; i++)
		params[i] = regmap_get_u16(b->rm, MT_HOLDING,
		    (uint16_t)(HR_CMD_PARAMS + i));
	o.wo = regmap_word_order(b->rm);
	o.milli = regmap_get_u16(b->rm, MT_HOLDING, HR_CMD_NUM_FORMAT) == 1;
	o.line_id = bridge_next_line_id(b);
	req = cmd_codec_request(m->cmd, params, CMD_PARAM_REGS, &o,
	    &m->line_id, err, len);
	if (req == NULL)
		return NULL;
	/* A jog waits only for a step or an absolute move; a continuous
	   one runs until stopped, and needs its PLC. */
	jog_mode = (m->cmd->flags & CMD_JOG) ? cmd_codec_param_i32(m->cmd,
	    "jog_mode", params, CMD_PARAM_REGS, &o) : -1;
	m->wait_motion = (m->cmd->flags & CMD_WAIT_MOTION) ||
	    jog_mode == JOG_STEP || jog_mode == JOG_ABSOLUTE;
	m->jog_continuous = jog_mode == JOG_CONTINUOUS;
	return req;
}

/* Starts the command of a new seq, or says why it cannot run. */
static void
mbx_start(struct bridge *b, struct mailbox *m, uint16_t seq)
{
	const struct cmd_def *prev = m->cmd;
	uint16_t code = 0;
	char err[160];
	unsigned flags = 0;
	cJSON *req;
	int32_t check;

	if (!m->raw)
		code = regmap_get_u16(b->rm, MT_HOLDING, HR_CMD_CODE);
	mbx_put(b, m, MB_CODE, code);
	if (!mbx_boot_ok(b, m)) {
		mbx_reject(b, m, seq, BE_STALE_BOOT_ID, "the block's boot id is "
		    "not bridge.boot_id (written for an earlier run of the "
		    "bridge?)");
		return;
	}
	if (m->running) {
		mbx_reject(b, m, seq, BE_BUSY, "a command is still running");
		return;
	}
	m->line_id = 0;
	m->wait_motion = m->jog_continuous = false;
	req = m->raw ? mbx_raw_request(b, m, err, sizeof(err)) :
	    mbx_typed_request(b, m, code, err, sizeof(err));
	if (m->raw && m->cmd != NULL)
		mbx_put(b, m, MB_CODE, m->cmd->code);
	if (req == NULL) {
		m->cmd = prev;	/* the run registers still name the last run */
		mbx_reject(b, m, seq, m->raw ? BE_BAD_JSON :
		    cmd_by_code(code) == NULL ? BE_UNKNOWN_CODE : BE_BAD_PARAMS,
		    err);
		return;
	}
	if (config_denied(&b->cfg, m->cmd->name)) {
		cJSON_Delete(req);
		m->cmd = prev;
		mbx_reject(b, m, seq, BE_DENIED, "denied by commands.deny");
		return;
	}
	if ((m->cmd->flags & CMD_MOTION) &&
	    (check = motion_check(b, m->cmd->name)) != 0) {
		cJSON_Delete(req);
		m->cmd = prev;
		mbx_reject(b, m, seq, check, bridge_err_name(check));
		return;
	}
	m->seq = seq;
	m->abort = m->wait_stop = false;
	m->motion = (m->cmd->flags & CMD_MOTION) != 0;
	m->client = bridge_current_client(b);
	for (size_t i = 0; i < CMD_RESULT_REGS && !m->raw; i++)
		regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(IR_CMD_RESULT + i), 0);
	mbx_reply_text(b, m, NULL, 0);
	m->submit_ms = now_ms();
	mbx_publish(b, m, MBX_BUSY, ES_NONE, 0);
	log_debug("%s: seq %u: %s", mbx_name(m), seq, m->cmd->name);
	if (m->cmd->flags & CMD_URGENT)
		flags |= RC_URGENT;
	if (m->cmd->flags & CMD_NO_REPLY)
		flags |= RC_NO_REPLY;
	m->id = bridge_submit(b, req, flags, mbx_result, m);
}

void
mailbox_seq_written(struct bridge *b, struct mailbox *m)
{
	uint16_t seq = regmap_get_u16(b->rm, MT_HOLDING, m->hr_seq);

	if (seq == m->last_seq)
		return;	/* the same seq again does nothing */
	m->last_seq = seq;
	mbx_start(b, m, seq);
}

/* Whether the motion of the running command has finished. */
static void
mbx_track(struct bridge *b, struct mailbox *m, const struct feed_snapshot *s)
{
	bool inpos;

	if (m->state != MBX_MOVING || m->wait_stop)
		return;
	m->frames_since_ack++;
	if ((feed_has(s, FF_PROTECTIVE_STOP) && s->protective_stop) ||
	    (feed_has(s, FF_EMERGENCY_STOP) && s->emergency_stop)) {
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, BE_STOPPED);
		return;
	}
	if (feed_has(s, FF_ENABLED) && !s->enabled) {
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, BE_STOPPED);
		return;
	}
	if (!feed_has(s, FF_INPOS))
		return;	/* cannot tell; the motion timeout still runs */
	inpos = s->inpos != 0;
	if (!inpos)
		m->saw_moving = true;
	if (m->line_id != 0 && feed_has(s, FF_ERR_ADD_LINE) &&
	    s->err_add_line == m->line_id) {
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, BE_IGNORED);
		return;
	}
	if (m->line_id != 0 && feed_has(s, FF_MOTION_LINE)) {
		/* Line ids are unique: this line ran and is in position. */
		if (s->motion_line == m->line_id && inpos)
			mbx_finish(b, m, MBX_DONE, ES_NONE, 0);
		return;
	}
	if (inpos && (m->saw_moving ||
	    (m->frames_since_ack >= 3 &&
	    now_ms() - m->ack_ms >= MOTION_SETTLE_MS)))
		mbx_finish(b, m, MBX_DONE, ES_NONE, 0);
}

void
mailbox_on_feed(struct bridge *b, const struct feed_snapshot *s)
{
	mbx_track(b, &b->mbx, s);
	mbx_track(b, &b->raw, s);
}

/* The motion timeout of one mailbox. */
static void
mbx_tick(struct bridge *b, struct mailbox *m)
{
	unsigned limit = b->cfg.commands.motion_timeout_ms;

	if (m->state != MBX_MOVING || m->wait_stop || limit == 0 ||
	    now_ms() - m->ack_ms <= limit)
		return;
	log_warnx("%s: %s (seq %u) still moving after %u ms: stopping the "
	    "robot", mbx_name(m), m->cmd->name, m->seq, limit);
	mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, BE_MOTION_TIMEOUT);
	motion_stop(b, BE_MOTION_TIMEOUT, "motion timeout", "stop_program");
}

void
mailbox_tick(struct bridge *b)
{
	mbx_tick(b, &b->mbx);
	mbx_tick(b, &b->raw);
}

/* Ends (or marks for ending) one mailbox's motion. */
static void
mbx_abort(struct bridge *b, struct mailbox *m, int code, const char *why,
    bool wait_stop)
{
	if (!m->running || !m->motion)
		return;
	if (m->state == MBX_MOVING && !wait_stop) {
		log_info("%s: seq %u (%s) stopped: %s", mbx_name(m), m->seq,
		    m->cmd->name, why);
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, code);
		return;
	}
	/* In flight (the ack ends it), or waiting for the stop's answer. */
	m->abort = true;
	m->abort_code = code;
	m->wait_stop = wait_stop;
}

void
mailbox_abort(struct bridge *b, int code, const char *why, bool wait_stop)
{
	mbx_abort(b, &b->mbx, code, why, wait_stop);
	mbx_abort(b, &b->raw, code, why, wait_stop);
}

/* The stop a motion waited for was answered: it ends now, or at its own
   acknowledgement if that has not come yet. */
static void
mbx_stop_answered(struct bridge *b, struct mailbox *m)
{
	if (!m->wait_stop)
		return;
	m->wait_stop = false;
	if (m->state == MBX_MOVING)
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, m->abort_code);
}

void
mailbox_stop_answered(struct bridge *b)
{
	mbx_stop_answered(b, &b->mbx);
	mbx_stop_answered(b, &b->raw);
}

bool
mailbox_motion_running(const struct bridge *b)
{
	return (b->mbx.running && b->mbx.motion) ||
	    (b->raw.running && b->raw.motion);
}

bool
mailbox_jog_of(const struct bridge *b, uint64_t client)
{
	return (b->mbx.running && b->mbx.jog_continuous &&
	    b->mbx.client == client) || (b->raw.running &&
	    b->raw.jog_continuous && b->raw.client == client);
}
