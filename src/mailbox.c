/*
 * mailbox.c: the command mailbox and the raw passthrough.
 *
 * The PLC writes a code and parameters, then a new seq. The bridge takes
 * it (ack_seq), runs it (busy, then moving for motions) and ends it (done
 * or error, done_seq). A new seq while one runs is rejected, not queued.
 * A motion is done when the feed says it finished, not when the
 * controller acknowledged it.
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

void
mailbox_init(struct bridge *b, struct mailbox *m, bool raw)
{
	memset(m, 0, sizeof(*m));
	m->b = b;
	m->raw = raw;
	m->ir = raw ? IR_RAW : IR_CMD;
	m->hr_seq = raw ? HR_RAW_SEQ : HR_CMD_SEQ;
	m->reply_len_addr = raw ? IR_RAW_REPLY_LEN : IR_CMD_REPLY_LEN;
	m->reply_trunc_addr = raw ? IR_RAW_REPLY_TRUNC : IR_CMD_REPLY_TRUNC;
	m->reply_addr = raw ? IR_RAW_REPLY : IR_CMD_REPLY;
}

static const char *
mbx_name(const struct mailbox *m)
{
	return m->raw ? "raw" : "mailbox";
}

/* Writes state, error and busy to the status block. */
static void
mbx_publish(struct bridge *b, struct mailbox *m, enum mbx_state st,
    enum err_source src, int32_t err)
{
	struct regmap *rm = b->rm;

	m->state = st;
	m->running = st == MBX_BUSY || st == MBX_MOVING;
	regmap_put_u16(rm, MT_INPUT, (uint16_t)(m->ir + MB_STATE), (uint16_t)st);
	regmap_put_u16(rm, MT_INPUT, (uint16_t)(m->ir + MB_ERROR_SOURCE),
	    (uint16_t)src);
	regmap_put_u32(rm, MT_INPUT, (uint16_t)(m->ir + MB_ERROR),
	    (uint32_t)err);
	regmap_put_u16(rm, MT_INPUT, (uint16_t)(m->ir + MB_BUSY), m->running);
	if (!m->raw)
		regmap_put_u16(rm, MT_DISCRETE, DI_CMD_BUSY, m->running);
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
	regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_DONE_SEQ), m->seq);
	regmap_put_u32(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_ELAPSED),
	    (uint32_t)(now_ms() - m->submit_ms));
	mbx_publish(b, m, st, src, err);
	if (st == MBX_ERROR)
		log_info("%s: seq %u (%s) ended in error %d (%s)", mbx_name(m),
		    m->seq, m->cmd != NULL ? m->cmd->name : "raw", err,
		    src == ES_BRIDGE ? bridge_err_name(err) : "robot");
}

/*
 * Refuses a seq without running anything. The status registers describe
 * the seq ack_seq names, so they show the rejection; a command still
 * running goes on and reports its end through done_seq, state and error
 * when it ends.
 */
static void
mbx_reject(struct bridge *b, struct mailbox *m, uint16_t seq, int err,
    const char *why)
{
	log_info("%s: seq %u rejected: %s", mbx_name(m), seq, why);
	regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_ACK_SEQ), seq);
	regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_STATE),
	    MBX_REJECTED);
	regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_ERROR_SOURCE),
	    ES_BRIDGE);
	regmap_put_u32(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_ERROR),
	    (uint32_t)err);
	if (!m->running)
		m->state = MBX_REJECTED;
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
		cmd_codec_results(m->cmd, res->reply, regs, CMD_RESULT_REGS, &o);
		for (i = 0; i < CMD_RESULT_REGS; i++)
			regmap_put_u16(b->rm, MT_INPUT,
			    (uint16_t)(IR_CMD_RESULT + i), regs[i]);
	}
	if (m->abort && m->wait_motion) {
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, m->abort_code);
		return;
	}
	if (m->wait_motion) {
		m->ack_ms = now_ms();
		m->saw_moving = false;
		m->frames_since_ack = 0;
		mbx_publish(b, m, MBX_MOVING, ES_NONE, 0);
		return;
	}
	mbx_finish(b, m, MBX_DONE, ES_NONE, 0);
}

/* Starts the command of a new seq, or says why it cannot run. */
static void
mbx_start(struct bridge *b, struct mailbox *m, uint16_t seq)
{
	uint16_t params[CMD_PARAM_REGS], code = 0;
	struct codec_opts o;
	char err[160], text[2 * RAW_TEXT_REGS + 1];
	const cJSON *name;
	cJSON *req;
	unsigned flags = 0;
	int32_t jog_mode;
	size_t i, n;
	int check;

	if (!m->raw) {
		/* cmd.ack_code names the command of the seq just taken. */
		code = regmap_get_u16(b->rm, MT_HOLDING, HR_CMD_CODE);
		regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_CODE), code);
	}
	if (m->running) {
		mbx_reject(b, m, seq, BE_BUSY, "a command is still running");
		return;
	}
	m->seq = seq;
	m->abort = false;
	m->cmd = NULL;
	m->line_id = 0;
	m->wait_motion = false;
	if (m->raw) {
		n = regmap_get_u16(b->rm, MT_HOLDING, HR_RAW_LEN);
		regmap_get_str(b->rm, MT_HOLDING, HR_RAW_TEXT, RAW_TEXT_REGS,
		    text, sizeof(text));
		if (n < strlen(text))
			text[n] = '\0';
		req = cJSON_Parse(text);
		name = cJSON_GetObjectItemCaseSensitive(req, "cmdName");
		if (!cJSON_IsObject(req) || !cJSON_IsString(name)) {
			cJSON_Delete(req);
			mbx_reject(b, m, seq, BE_BAD_JSON, "raw.text is not a "
			    "JSON object with a cmdName");
			return;
		}
		m->cmd = cmd_by_name(name->valuestring);
		snprintf(err, sizeof(err), "%s", name->valuestring);
	} else {
		m->cmd = cmd_by_code(code);
		if (m->cmd == NULL) {
			snprintf(err, sizeof(err), "unknown command code %u",
			    code);
			mbx_reject(b, m, seq, BE_UNKNOWN_CODE, err);
			return;
		}
		for (i = 0; i < CMD_PARAM_REGS; i++)
			params[i] = regmap_get_u16(b->rm, MT_HOLDING,
			    (uint16_t)(HR_CMD_PARAMS + i));
		o.wo = regmap_word_order(b->rm);
		o.milli = regmap_get_u16(b->rm, MT_HOLDING,
		    HR_CMD_NUM_FORMAT) == 1;
		o.line_id = bridge_next_line_id(b);
		req = cmd_codec_request(m->cmd, params, CMD_PARAM_REGS, &o,
		    &m->line_id, err, sizeof(err));
		if (req == NULL) {
			mbx_reject(b, m, seq, BE_BAD_PARAMS, err);
			return;
		}
		snprintf(err, sizeof(err), "%s", m->cmd->name);
		/* A jog waits only for a step (2) or an absolute move (3). */
		jog_mode = (m->cmd->flags & CMD_JOG) ? cmd_codec_param_i32(
		    m->cmd, "jog_mode", params, CMD_PARAM_REGS, &o) : 0;
		m->wait_motion = (m->cmd->flags & CMD_WAIT_MOTION) ||
		    jog_mode == 2 || jog_mode == 3;
	}
	if (config_denied(&b->cfg, err)) {
		cJSON_Delete(req);
		mbx_reject(b, m, seq, BE_DENIED, "denied by commands.deny");
		return;
	}
	if (m->cmd != NULL && (m->cmd->flags & CMD_MOTION) &&
	    (check = safety_motion_check(b)) != 0) {
		cJSON_Delete(req);
		mbx_reject(b, m, seq, check, bridge_err_name(check));
		return;
	}
	regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(m->ir + MB_ACK_SEQ), seq);
	for (i = 0; i < CMD_RESULT_REGS && !m->raw; i++)
		regmap_put_u16(b->rm, MT_INPUT, (uint16_t)(IR_CMD_RESULT + i), 0);
	mbx_reply_text(b, m, NULL, 0);
	m->submit_ms = now_ms();
	mbx_publish(b, m, MBX_BUSY, ES_NONE, 0);
	log_debug("%s: seq %u: %s", mbx_name(m), seq, err);
	if (m->cmd != NULL && (m->cmd->flags & CMD_URGENT))
		flags |= RC_URGENT;
	if (m->cmd != NULL && (m->cmd->flags & CMD_NO_REPLY))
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

	if (m->state != MBX_MOVING)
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
}

/* The feed link went down: a motion can no longer be followed. */
void
mailbox_feed_lost(struct bridge *b)
{
	struct mailbox *m = &b->mbx;

	if (m->state == MBX_MOVING) {
		log_warnx("mailbox: seq %u (%s): the feed link is down, the "
		    "motion cannot be followed", m->seq, m->cmd->name);
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, BE_LINK_DOWN);
	}
}

void
mailbox_tick(struct bridge *b)
{
	struct mailbox *m = &b->mbx;
	unsigned limit = b->cfg.commands.motion_timeout_ms;

	if (m->state != MBX_MOVING)
		return;
	if (!status_poll_live(b->sp)) {	/* feed, or get_data polls */
		mailbox_feed_lost(b);
		return;
	}
	if (limit > 0 && now_ms() - m->ack_ms > limit) {
		log_warnx("mailbox: %s (seq %u) still moving after %u ms: "
		    "stopping the robot", m->cmd->name, m->seq, limit);
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, BE_MOTION_TIMEOUT);
		actions_stop_robot(b, "stop_program", "motion timeout");
	}
}

void
mailbox_abort(struct bridge *b, int code, const char *why)
{
	struct mailbox *m = &b->mbx;

	if (m->state == MBX_MOVING) {
		log_info("mailbox: seq %u (%s) stopped: %s", m->seq,
		    m->cmd->name, why);
		mbx_finish(b, m, MBX_ERROR, ES_BRIDGE, code);
	} else if (m->state == MBX_BUSY && m->wait_motion && !m->abort) {
		m->abort = true;	/* the ack will end it */
		m->abort_code = code;
	}
}

bool
mailbox_motion_running(const struct bridge *b)
{
	return b->mbx.running && b->mbx.cmd != NULL &&
	    (b->mbx.cmd->flags & CMD_MOTION);
}
