/*
 * motion.c: the motion gate, and the one place that stops motion.
 *
 * Every command that can move the robot (the table's CMD_MOTION: typed
 * mailbox, raw passthrough, action coils, jog, servo) carries RC_MOTION,
 * and robot_cmd asks motion_check() at the moment it writes it to the
 * controller, not only when the PLC submitted it: a queue can hold a
 * motion for as long as the command before it takes. A stop condition
 * (arm dropped, heartbeat fault, stop coil, emergency or protective stop
 * in the feed, motion tracking lost, the PLC that started a continuous
 * jog gone) goes through motion_stop(): the stop first, then every queued
 * motion removed, each ending exactly once with its error.
 */
#include <string.h>

#include <cjson/cJSON.h>

#include "bridge.h"
#include "log.h"
#include "status_poll.h"

/* A continuous jog counts as over once the feed shows the arm at rest
   this long after the jog was acknowledged. */
#define JOG_SETTLE_MS 500

/* The robot_cmd gate: asked as a motion command is written. */
static int32_t
motion_gate_cb(const char *cmdname, void *arg)
{
	return motion_check(arg, cmdname);
}

void
motion_init(struct bridge *b)
{
	memset(&b->mo, 0, sizeof(b->mo));
	robot_cmd_set_gate(b->rc, motion_gate_cb, b);
}

/* Whether a snapshot shows an emergency or protective stop. */
static bool
motion_snapshot_stopped(const struct feed_snapshot *s)
{
	return (feed_has(s, FF_PROTECTIVE_STOP) && s->protective_stop) ||
	    (feed_has(s, FF_EMERGENCY_STOP) && s->emergency_stop);
}

/* Whether a snapshot shows the arm at rest (in position, no program
   running); false when it cannot tell. */
static bool
motion_snapshot_at_rest(const struct feed_snapshot *s)
{
	if (!feed_has(s, FF_INPOS) || !s->inpos)
		return false;
	return !(feed_has(s, FF_INTERP_STATE) && s->interp_state == 3);
}

int32_t
motion_check(struct bridge *b, const char *cmdname)
{
	const struct feed_snapshot *s = status_poll_snapshot(b->sp);
	int check;

	if (b->stopping)
		return BE_CANCELLED;
	if (config_denied(&b->cfg, cmdname))
		return BE_DENIED;
	if ((check = safety_motion_check(b)) != 0)
		return check;
	if (!status_poll_fresh(b->sp) || s == NULL)
		return BE_STATE_UNKNOWN;
	if (b->mo.tracking_lost)
		return BE_TRACKING_LOST;
	if (motion_snapshot_stopped(s))
		return BE_ROBOT_STOPPED;
	return 0;
}

bool
motion_active(struct bridge *b)
{
	if (mailbox_motion_running(b) || actions_motion_running(b) ||
	    b->mo.jog_active)
		return true;
	if (!status_poll_fresh(b->sp))
		return true;	/* not known: in doubt, it moves */
	return b->mo.moving;
}

void
motion_stop(struct bridge *b, int32_t code, const char *why,
    const char *stopcmd)
{
	size_t n;

	if (stopcmd != NULL)
		bridge_send_stop(b, stopcmd, why, NULL, NULL);
	n = robot_cmd_cancel(b->rc, RC_MOTION, code, why);
	if (n > 0)
		log_warnx("motion: %zu queued motion command%s removed: %s", n,
		    n == 1 ? "" : "s", why);
	mailbox_abort(b, code, why, false);
	b->mo.jog_active = false;
}

void
motion_on_feed(struct bridge *b, const struct feed_snapshot *s)
{
	bool stopped = motion_snapshot_stopped(s);
	bool at_rest = motion_snapshot_at_rest(s);

	b->mo.moving = !at_rest;
	if (stopped && !b->mo.robot_stopped) {
		b->mo.robot_stopped = true;
		log_warnx("motion: the feed shows an %s stop",
		    feed_has(s, FF_EMERGENCY_STOP) && s->emergency_stop ?
		    "emergency" : "protective");
		motion_stop(b, BE_STOPPED, "emergency or protective stop",
		    "stop_program");
	} else if (!stopped)
		b->mo.robot_stopped = false;
	if (b->mo.tracking_lost && at_rest && !b->mo.stop_in_flight &&
	    status_poll_fresh(b->sp)) {
		b->mo.tracking_lost = false;
		log_notice("motion: the feed is fresh and shows the arm at "
		    "rest: motion may be commanded again");
	}
	if (b->mo.jog_active && at_rest &&
	    now_ms() - b->mo.jog_ms >= JOG_SETTLE_MS)
		b->mo.jog_active = false;
}

/* The stop sent for a lost feed was answered (or failed): the motions
   it was sent for end now. */
static void
motion_loss_stop_done(const struct cmd_result *res, void *arg)
{
	struct bridge *b = arg;

	b->mo.stop_in_flight = false;
	if (res->status != CMDS_OK)
		log_warnx("motion: the stop for the lost feed %s: %s",
		    cmd_status_name(res->status), res->error_msg);
	mailbox_stop_answered(b);
}

void
motion_feed_lost(struct bridge *b, int32_t code, const char *why)
{
	bool active;
	size_t n;

	if (b->mo.tracking_lost)
		return;
	active = mailbox_motion_running(b) || actions_motion_running(b) ||
	    b->mo.jog_active || b->mo.moving;
	if (!active)
		return;	/* nothing of ours moved; the gate refuses new
			   motion until the feed is fresh */
	b->mo.tracking_lost = true;
	n = robot_cmd_cancel(b->rc, RC_MOTION, code, why);
	if (b->cfg.safety.on_feed_loss == FL_WAIT) {
		log_warnx("motion: %s while moving; safety.on_feed_loss is "
		    "\"wait\": no stop sent, new motion refused until the feed "
		    "shows the arm at rest", why);
		mailbox_abort(b, code, why, false);
		return;
	}
	log_warnx("motion: %s while moving: stopping the robot (%zu queued "
	    "motion command%s removed)", why, n, n == 1 ? "" : "s");
	b->mo.stop_in_flight = true;
	mailbox_abort(b, code, why, true);
	b->mo.jog_active = false;
	bridge_send_stop(b, "stop_program", why, motion_loss_stop_done, b);
}

void
motion_jog_started(struct bridge *b, uint64_t client)
{
	b->mo.jog_active = true;
	b->mo.jog_client = client;
	b->mo.jog_ms = now_ms();
}

void
motion_client_closed(struct bridge *b, uint64_t client)
{
	/* A jog it started that runs, or that is still on its way. */
	if (!(b->mo.jog_active && b->mo.jog_client == client) &&
	    !mailbox_jog_of(b, client))
		return;
	motion_stop(b, BE_PLC_LOST, "the Modbus connection that started a "
	    "continuous jog closed", "stop_program");
}
