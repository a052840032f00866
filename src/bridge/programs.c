/*
 * programs.c: the integrator's registers that robot fieldbus interfaces
 * have (UR, FANUC UOP, ABB system I/O): a speed override in percent, and
 * programs selected by number.
 *
 * Both are written as desired state, so that a PLC may write its whole
 * output image every cycle: the speed override sends rapid_rate only when
 * the value written differs from the last one written, or for the first
 * write from what the feed shows (one in flight at a time; changes
 * meanwhile are coalesced into the latest), and the load
 * and start coils act on a 0 -> 1 change of the value written only (a 1
 * before any 0 since the bridge started does nothing). The
 * coils read back what the PLC wrote; the outcome of the last load or
 * start shows in program.state and program.error, the loaded number in
 * program.loaded.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "bridge_int.h"
#include "status_poll.h"
#include "feed.h"
#include "log.h"

enum { PG_LOAD, PG_START };

void
programs_init(struct bridge *b)
{
	memset(&b->pg, 0, sizeof(b->pg));
}

/* Shows the outcome of the last load or start (enum mbx_state codes). */
static void
programs_publish(struct bridge *b, enum mbx_state st, int32_t err)
{
	regmap_put_u16(b->rm, MT_INPUT, IR_PROGRAM_STATE, (uint16_t)st);
	regmap_put_u32(b->rm, MT_INPUT, IR_PROGRAM_ERROR, (uint32_t)err);
}

/* The error a command's result maps to: 0, errorCode or a bridge error. */
static int32_t
programs_err(const struct cmd_result *res)
{
	if (res->status == CMDS_ROBOT_ERROR)
		return res->error_code;
	if (res->status != CMDS_OK)
		return bridge_err_of_status(res->status);
	return 0;
}

static void programs_send_override(struct bridge *b);

static void
programs_override_done(const struct cmd_result *res, void *arg)
{
	struct bridge *b = arg;
	int32_t err = programs_err(res);

	b->pg.ovr_inflight = false;
	if (err != 0)
		log_limited(&b->pg.rl, LOG_LVL_WARN, "speed override: "
		    "rapid_rate failed: %s (%d)", res->error_msg, err);
	if (b->pg.ovr_sent != b->pg.ovr_want)
		programs_send_override(b);	/* the latest value written */
}

static void
programs_send_override(struct bridge *b)
{
	cJSON *req = cmdq_request("rapid_rate");

	if (req == NULL)
		return;
	cJSON_AddNumberToObject(req, "rate_value", b->pg.ovr_want / 100.0);
	b->pg.ovr_sent = b->pg.ovr_want;
	b->pg.ovr_inflight = true;
	log_info("speed override: %u %%", b->pg.ovr_want);
	cmdq_submit(&b->q, req, 0, programs_override_done, b);
}

/* The feed's rapidrate in percent, or -1 while it is not known. */
static int
programs_feed_percent(const struct bridge *b)
{
	const struct feed_snapshot *s = status_poll_snapshot(b->sp);

	if (s == NULL || !regmap_field_valid(b->rm, FF_RAPIDRATE))
		return -1;
	return (int)lround(s->rapidrate * 100.0);
}

void
programs_override_written(struct bridge *b)
{
	uint16_t v = regmap_get_u16(b->rm, MT_HOLDING, HR_SPEED_OVERRIDE);

	if (b->pg.ovr_known && v == b->pg.ovr_want)
		return;		/* the same desired value: nothing to send */
	if (!b->pg.ovr_known && !b->pg.ovr_inflight &&
	    programs_feed_percent(b) == v) {
		/* The first write asks for what the robot has already. */
		b->pg.ovr_known = true;
		b->pg.ovr_want = b->pg.ovr_sent = v;
		return;
	}
	b->pg.ovr_known = true;
	b->pg.ovr_want = v;
	if (!b->pg.ovr_inflight)
		programs_send_override(b);
}

unsigned
programs_number_ok(const struct bridge *b, uint16_t v)
{
	/* 0 selects nothing; others must be in commands.programs. */
	return v == 0 || config_program(&b->cfg, v) != NULL ? 0 : 3;
}

static void
programs_load_done(const struct cmd_result *res, void *arg)
{
	struct bridge *b = arg;
	int32_t err = programs_err(res);

	b->pg.busy = false;
	if (err != 0) {
		log_warnx("program %u: load_program failed: %s (%d)",
		    b->pg.loading, res->error_msg, err);
		regmap_put_u16(b->rm, MT_INPUT, IR_PROGRAM_LOADED, 0);
		programs_publish(b, MBX_ERROR, err);
		return;
	}
	regmap_put_u16(b->rm, MT_INPUT, IR_PROGRAM_LOADED, b->pg.loading);
	programs_publish(b, MBX_DONE, 0);
}

static void
programs_start_done(const struct cmd_result *res, void *arg)
{
	struct bridge *b = arg;
	int32_t err = programs_err(res);

	b->pg.busy = false;
	if (err != 0)
		log_warnx("program %u: play_program failed: %s (%d)",
		    b->pg.loading, res->error_msg, err);
	programs_publish(b, err != 0 ? MBX_ERROR : MBX_DONE, err);
}

/* The load coil went 0 -> 1: load_program with the selected number. */
static void
programs_load(struct bridge *b)
{
	uint16_t n = regmap_get_u16(b->rm, MT_HOLDING, HR_PROGRAM_NUMBER);
	const char *name = config_program(&b->cfg, n);
	cJSON *req;

	if (b->pg.busy) {
		programs_publish(b, MBX_REJECTED, BE_BUSY);
		return;
	}
	if (name == NULL) {
		log_warnx("program.load: number %u is not in commands.programs",
		    n);
		programs_publish(b, MBX_REJECTED, BE_BAD_PARAMS);
		return;
	}
	if (config_denied(&b->cfg, "load_program")) {
		programs_publish(b, MBX_REJECTED, BE_DENIED);
		return;
	}
	req = cmdq_request("load_program");
	if (req == NULL)
		return;
	cJSON_AddStringToObject(req, "programName", name);
	b->pg.busy = true;
	b->pg.loading = n;
	/* Until the controller confirms, no number is loaded. */
	regmap_put_u16(b->rm, MT_INPUT, IR_PROGRAM_LOADED, 0);
	programs_publish(b, MBX_BUSY, 0);
	log_info("program %u: load_program %s", n, name);
	cmdq_submit(&b->q, req, 0, programs_load_done, b);
}

/*
 * The start coil went 0 -> 1: play_program, when the number selected is
 * the one loaded (a start never runs some other program) and motion is
 * allowed.
 */
static void
programs_start(struct bridge *b)
{
	uint16_t n = regmap_get_u16(b->rm, MT_HOLDING, HR_PROGRAM_NUMBER);
	uint16_t loaded = regmap_get_u16(b->rm, MT_INPUT, IR_PROGRAM_LOADED);
	cJSON *req;
	int check;

	if (b->pg.busy) {
		programs_publish(b, MBX_REJECTED, BE_BUSY);
		return;
	}
	if (n == 0 || n != loaded) {
		log_warnx("program.start: program %u is not the one loaded "
		    "(%u)", n, loaded);
		programs_publish(b, MBX_REJECTED, BE_BAD_PARAMS);
		return;
	}
	if (config_denied(&b->cfg, "play_program")) {
		programs_publish(b, MBX_REJECTED, BE_DENIED);
		return;
	}
	/* The motion gate, here and again when it is written (RC_MOTION). */
	if ((check = motion_check(&b->mo, "play_program")) != 0) {
		log_info("program.start refused: %s", bridge_err_name(check));
		programs_publish(b, MBX_REJECTED, check);
		return;
	}
	req = cmdq_request("play_program");
	if (req == NULL)
		return;
	b->pg.busy = true;
	programs_publish(b, MBX_BUSY, 0);
	log_info("program %u: play_program", n);
	cmdq_submit(&b->q, req, 0, programs_start_done, b);
}

/*
 * A write to program.load or program.start acts when it changes the value
 * written from 0 to 1. The first write after the bridge started only sets
 * the baseline when it is 1: a PLC that holds start at 1 across a bridge
 * restart must not start the program again (write 0, then 1).
 */
void
programs_coil_written(struct bridge *b, const struct reg_def *d)
{
	unsigned i = d->arg == PG_START ? 1 : 0;
	bool v = regmap_get_u16(b->rm, MT_COIL, d->addr) != 0;
	bool was = b->pg.coil[i], seen = b->pg.coil_seen[i];

	b->pg.coil[i] = v;
	b->pg.coil_seen[i] = true;
	if (v && !seen)
		log_notice("%s: 1 as the first write since the bridge started "
		    "does nothing; write 0, then 1", d->name);
	if (!v || was || !seen)
		return;		/* only a 0 -> 1 change acts */
	if (i == 0)
		programs_load(b);
	else
		programs_start(b);
}

void
programs_link_down(struct bridge *b)
{
	/* A new connection may be a restarted controller: load again, and
	   send the override again at the next write of it. */
	regmap_put_u16(b->rm, MT_INPUT, IR_PROGRAM_LOADED, 0);
	b->pg.ovr_known = false;
}
