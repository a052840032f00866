/*
 * safety.c: the PLC heartbeat watchdog and arming.
 *
 * With safety.heartbeat_timeout_ms set, the PLC must keep changing
 * safety.heartbeat. When it stops, the bridge sends the configured action
 * (stop_program by default), latches a fault and refuses motion until the
 * fault-reset coil goes from 0 to 1 while the heartbeat is alive again.
 * With safety.require_arm, motion runs only while the arm coil is 1, and
 * taking it to 0 stops what is moving. Both stops go through motion.c.
 */
#include <string.h>

#include "bridge.h"
#include "log.h"
#include "status_poll.h"

static const char *
safety_action_cmd(enum hb_action a)
{
	switch (a) {
	case HB_STOP_PROGRAM:
		return "stop_program";
	case HB_PAUSE_PROGRAM:
		return "pause_program";
	case HB_DISABLE_ROBOT:
		return "disable_robot";
	case HB_NONE:
		break;
	}
	return NULL;
}

static void
safety_set(struct bridge *b, enum safety_state s)
{
	if (b->sf.state == s)
		return;
	b->sf.state = s;
	bridge_notify(b);
}

void
safety_init(struct bridge *b)
{
	memset(&b->sf, 0, sizeof(b->sf));
	b->sf.state = b->cfg.safety.heartbeat_timeout_ms > 0 ? SS_WAITING :
	    SS_OFF;
}

/* Whether the heartbeat changed within the timeout. */
static bool
safety_hb_alive(const struct bridge *b)
{
	return b->sf.hb_seen &&
	    now_ms() - b->sf.last_hb_ms <= b->cfg.safety.heartbeat_timeout_ms;
}

void
safety_heartbeat_written(struct bridge *b)
{
	uint16_t v = regmap_get_u16(b->rm, MT_HOLDING, HR_HEARTBEAT);

	if (b->sf.hb_seen && v == b->sf.last_hb)
		return;	/* the same value is not a beat */
	b->sf.last_hb = v;
	b->sf.last_hb_ms = now_ms();
	if (!b->sf.hb_seen) {
		b->sf.hb_seen = true;
		if (b->sf.state == SS_WAITING) {
			log_notice("safety: PLC heartbeat seen");
			safety_set(b, SS_OK);
		}
	}
}

void
safety_tick(struct bridge *b)
{
	unsigned tmo = b->cfg.safety.heartbeat_timeout_ms;
	const char *cmd;

	if (tmo == 0) {
		safety_set(b, SS_OFF);
		return;
	}
	if (b->sf.state == SS_OFF)
		safety_set(b, b->sf.hb_seen ? SS_OK : SS_WAITING);
	if (b->sf.state != SS_OK || safety_hb_alive(b))
		return;
	log_warnx("safety: PLC heartbeat lost (no change for %u ms): fault "
	    "latched, motion refused until safety.fault_reset", tmo);
	safety_set(b, SS_FAULT);
	/* The configured command is the stop; every queued motion goes and
	   a continuous jog ends with it. */
	cmd = safety_action_cmd(b->cfg.safety.heartbeat_action);
	motion_stop(b, BE_WATCHDOG, "PLC heartbeat lost", cmd);
}

/* The reset coil acts on a 0 -> 1 change of what the PLC writes, like the
   action coils: a PLC that holds it at 1 does not reset every fault the
   moment it latches. */
void
safety_reset_written(struct bridge *b)
{
	bool high = regmap_get_u16(b->rm, MT_COIL, CO_FAULT_RESET) != 0;
	bool was = b->fault_reset_high;

	b->fault_reset_high = high;
	if (!high || was)
		return;
	if (b->sf.state != SS_FAULT)
		return;
	if (!safety_hb_alive(b)) {
		log_warnx("safety: fault reset refused: the heartbeat is not "
		    "alive");
		return;
	}
	log_notice("safety: heartbeat fault reset");
	safety_set(b, SS_OK);
}

void
safety_arm_written(struct bridge *b)
{
	bool arm = regmap_get_u16(b->rm, MT_COIL, CO_ARM) != 0;
	bool was = b->sf.arm;

	b->sf.arm = arm;
	if (was == arm)
		return;
	bridge_notify(b);
	if (arm || !b->cfg.safety.require_arm)
		return;
	/* The stop goes out unless nothing of ours can be moving and the
	   feed shows the arm at rest. */
	if (motion_active(b))
		motion_stop(b, BE_NOT_ARMED, "arm coil dropped",
		    "stop_program");
	else
		motion_stop(b, BE_NOT_ARMED, "arm coil dropped", NULL);
}

int
safety_motion_check(const struct bridge *b)
{
	if (b->cfg.safety.heartbeat_timeout_ms > 0 &&
	    (b->sf.state != SS_OK || !safety_hb_alive(b)))
		return BE_WATCHDOG;
	if (b->cfg.safety.require_arm && !b->sf.arm)
		return BE_NOT_ARMED;
	return 0;
}
