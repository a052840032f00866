/*
 * actions.c: the action coils, one command each.
 *
 * A PLC writes its whole output image every cycle, so a coil's value is
 * a level, not an event: the command runs on a 0 -> 1 change of the value
 * the PLC writes, and writing 1 again does nothing. The coil reads back
 * what the PLC wrote; action.busy, action.done, action.failed and
 * action.error tell how its last command went. A coil found at 1 in the
 * first write after the bridge started is not an edge (the PLC may have
 * held it across a restart): it must go to 0 first. Only the stop runs
 * on that first 1 as well, since stopping is never the wrong thing.
 */
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "bridge.h"
#include "log.h"
#include "status_poll.h"

struct action_ctx {
	struct bridge *b;
	unsigned i;		/* action index */
};

/* The status bits and error of action i. */
static void
action_publish(struct bridge *b, unsigned i, bool busy, bool done,
    bool failed, int32_t err)
{
	regmap_put_u16(b->rm, MT_DISCRETE, (uint16_t)(DI_ACTION_BUSY + i), busy);
	regmap_put_u16(b->rm, MT_DISCRETE, (uint16_t)(DI_ACTION_DONE + i), done);
	regmap_put_u16(b->rm, MT_DISCRETE, (uint16_t)(DI_ACTION_FAILED + i),
	    failed);
	regmap_put_u32(b->rm, MT_INPUT, (uint16_t)(IR_ACTION_ERROR + 2 * i),
	    (uint32_t)err);
}

static void
action_done(const struct cmd_result *res, void *arg)
{
	struct action_ctx *ac = arg;
	struct bridge *b = ac->b;
	struct action_state *as = &b->act[ac->i];
	int32_t err = 0;

	if (res->status == CMDS_ROBOT_ERROR || res->status == CMDS_REFUSED)
		err = res->error_code;
	else if (res->status != CMDS_OK)
		err = bridge_err_of_status(res->status);
	if (err != 0)
		log_warnx("action %s failed: %s (%d)", res->cmdname,
		    res->error_msg, err);
	if (as->in_flight > 0)
		as->in_flight--;
	action_publish(b, ac->i, as->in_flight > 0, err == 0, err != 0, err);
	free(ac);
}

/* Runs the command of action coil i. */
static void
action_run(struct bridge *b, const struct reg_def *d, unsigned i)
{
	const struct cmd_def *c = cmd_by_name(d->cmd);
	struct action_ctx *ac;
	unsigned flags = 0;
	cJSON *req;
	int32_t check;

	if (c == NULL)
		return;
	if (config_denied(&b->cfg, c->name)) {
		action_publish(b, i, b->act[i].in_flight > 0, false, true,
		    BE_DENIED);
		return;
	}
	if ((c->flags & CMD_MOTION) && (check = motion_check(b, c->name))) {
		log_info("action %s refused: %s", c->name,
		    bridge_err_name(check));
		action_publish(b, i, b->act[i].in_flight > 0, false, true,
		    check);
		return;
	}
	ac = calloc(1, sizeof(*ac));
	req = cJSON_CreateObject();
	if (ac == NULL || req == NULL ||
	    cJSON_AddStringToObject(req, "cmdName", c->name) == NULL) {
		free(ac);
		cJSON_Delete(req);
		action_publish(b, i, b->act[i].in_flight > 0, false, true,
		    BE_QUEUE_FULL);
		return;
	}
	ac->b = b;
	ac->i = i;
	if (c->flags & CMD_URGENT)
		flags |= RC_URGENT;
	b->act[i].in_flight++;
	action_publish(b, i, true, false, false, 0);
	log_info("action %s", c->name);
	bridge_submit(b, req, flags, action_done, ac);
	/* A stop ends every motion that is queued or running. */
	if (c->flags & CMD_STOP)
		motion_stop(b, BE_STOPPED, c->name, NULL);
}

void
actions_written(struct bridge *b, const struct reg_def *d, uint16_t addr,
    uint16_t n)
{
	unsigned i = (unsigned)(d->addr - CO_ACTION);
	const struct cmd_def *c = cmd_by_name(d->cmd);
	struct action_state *as;
	enum action_level was;
	bool high;

	(void)addr;
	(void)n;
	if (i >= N_ACTIONS)
		return;
	as = &b->act[i];
	high = regmap_get_u16(b->rm, MT_COIL, d->addr) != 0;
	was = as->level;
	as->level = high ? AL_HIGH : AL_LOW;
	if (!high || was == AL_HIGH)
		return;
	if (was == AL_UNKNOWN && !(c != NULL && (c->flags & CMD_STOP))) {
		if (!as->warned)
			log_notice("action %s: the first write since the bridge "
			    "started holds it at 1; write 0, then 1, to run it",
			    d->name);
		as->warned = true;
		return;
	}
	action_run(b, d, i);
}

bool
actions_motion_running(const struct bridge *b)
{
	const struct cmd_def *c;
	const struct reg_def *d;
	unsigned i;

	for (i = 0; i < N_ACTIONS; i++) {
		if (b->act[i].in_flight == 0)
			continue;
		d = regmap_at(MT_COIL, (uint16_t)(CO_ACTION + i));
		c = d != NULL ? cmd_by_name(d->cmd) : NULL;
		if (c != NULL && (c->flags & CMD_MOTION))
			return true;
	}
	return false;
}
