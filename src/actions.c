/*
 * actions.c: what writing a coil or an output register sends.
 *
 * Action coils run one command each: the coil reads 1 until the
 * controller answered, then 0, with the result in action.error and
 * action.failed. Output coils and registers send set_digital_output or
 * set_analog_output for each value that differs from what the feed
 * reports, and then read what the feed reports again.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "bridge.h"
#include "log.h"
#include "status_poll.h"

struct action_ctx {
	struct bridge *b;
	unsigned i;		/* action index, or io type for outputs */
	unsigned index;		/* 0-based output index */
};

static void
action_publish(struct bridge *b, unsigned i, bool pending, bool failed,
    int32_t err)
{
	b->action_pending[i] = pending;
	regmap_put_u16(b->rm, MT_COIL, (uint16_t)(CO_ACTION + i), pending);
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
	int32_t err = 0;

	if (res->status == CMDS_ROBOT_ERROR)
		err = res->error_code;
	else if (res->status != CMDS_OK)
		err = bridge_err_of_status(res->status);
	if (err != 0)
		log_warnx("action %s failed: %s (%d)", res->cmdname,
		    res->error_msg, err);
	action_publish(b, ac->i, false, err != 0, err);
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
	int check;

	if (c == NULL)
		return;
	if (config_denied(&b->cfg, c->name)) {
		action_publish(b, i, false, true, BE_DENIED);
		return;
	}
	if ((c->flags & CMD_MOTION) && (check = safety_motion_check(b)) != 0) {
		log_info("action %s refused: %s", c->name,
		    bridge_err_name(check));
		action_publish(b, i, false, true, check);
		return;
	}
	ac = calloc(1, sizeof(*ac));
	if (ac == NULL) {
		action_publish(b, i, false, true, BE_QUEUE_FULL);
		return;
	}
	ac->b = b;
	ac->i = i;
	if (c->flags & CMD_URGENT)
		flags |= RC_URGENT;
	/* Stopping ends a motion the mailbox waits for; it will not end as
	   commanded. (Pausing only holds a program; it does not end one.) */
	if (strcmp(c->name, "stop_program") == 0)
		mailbox_abort(b, BE_STOPPED, c->name);
	action_publish(b, i, true, false, 0);
	log_info("action %s", c->name);
	req = cJSON_CreateObject();
	cJSON_AddStringToObject(req, "cmdName", c->name);
	bridge_submit(b, req, flags, action_done, ac);
}

void
actions_written(struct bridge *b, const struct reg_def *d, uint16_t addr,
    uint16_t n)
{
	unsigned i = (unsigned)(d->addr - CO_ACTION);
	(void)addr;
	(void)n;

	if (i >= N_ACTIONS)
		return;
	if (b->action_pending[i]) {
		/* Still running: the coil keeps reading 1. */
		regmap_put_u16(b->rm, MT_COIL, d->addr, 1);
		return;
	}
	if (regmap_get_u16(b->rm, MT_COIL, d->addr) == 0)
		return;
	action_run(b, d, i);
}

static void
stop_done(const struct cmd_result *res, void *arg)
{
	(void)arg;
	if (res->status != CMDS_OK)
		log_warnx("%s failed: %s", res->cmdname, res->error_msg);
}

void
actions_stop_robot(struct bridge *b, const char *cmdname, const char *why)
{
	cJSON *req = cJSON_CreateObject();

	log_warnx("sending %s: %s", cmdname, why);
	cJSON_AddStringToObject(req, "cmdName", cmdname);
	bridge_submit(b, req, RC_URGENT, stop_done, NULL);
}

static void
output_done(const struct cmd_result *res, void *arg)
{
	struct action_ctx *ac = arg;
	struct bridge *b = ac->b;

	if (ac->i < 7 && ac->index < 256)
		b->dout_pending[ac->i][ac->index] = 0;
	if (res->status != CMDS_OK)
		log_limited(&b->rl_out, LOG_LVL_WARN, "%s type %u index %u "
		    "failed: %s", res->cmdname, ac->i, ac->index + 1,
		    res->error_msg);
	free(ac);
}

/* Sends one output command; index is 0-based, the protocol's 1-based. */
static void
output_send(struct bridge *b, const char *cmdname, unsigned type,
    unsigned index, double value, bool digital)
{
	struct action_ctx *ac = calloc(1, sizeof(*ac));
	cJSON *req = cJSON_CreateObject();

	if (ac == NULL || req == NULL) {
		free(ac);
		cJSON_Delete(req);
		return;
	}
	ac->b = b;
	ac->i = type;
	ac->index = index;
	cJSON_AddStringToObject(req, "cmdName", cmdname);
	cJSON_AddNumberToObject(req, "type", type);
	cJSON_AddNumberToObject(req, "index", index + 1);
	if (digital)
		cJSON_AddNumberToObject(req, "value", value != 0.0);
	else
		cJSON_AddNumberToObject(req, "value", value);
	bridge_submit(b, req, 0, output_done, ac);
}

void
outputs_dout_written(struct bridge *b, const struct reg_def *d, uint16_t addr,
    uint16_t n)
{
	const struct feed_snapshot *s = status_poll_snapshot(b->sp);
	bool known = s != NULL && regmap_field_valid(b->rm, d->field);
	const uint8_t *now = known ? (const uint8_t *)s + d->off : NULL;
	unsigned a, type = (unsigned)d->arg;
	uint8_t want;

	for (a = addr; a < (unsigned)addr + n; a++) {
		unsigned i = a - d->addr;

		if (a < d->addr || i >= d->count)
			continue;
		want = regmap_get_u16(b->rm, MT_COIL, (uint16_t)a) ? 2 : 1;
		if (type < 7 && i < 256 && b->dout_pending[type][i] == want)
			continue;	/* already on its way */
		if (known && i < s->n[d->field] && now[i] + 1 == want &&
		    (type >= 7 || b->dout_pending[type][i] == 0))
			continue;	/* already so */
		if (type < 7 && i < 256)
			b->dout_pending[type][i] = want;
		output_send(b, d->cmd, type, i, want == 2, true);
	}
	regmap_restore_row(b->rm, d, s);
}

void
outputs_aout_written(struct bridge *b, const struct reg_def *d, uint16_t addr,
    uint16_t n)
{
	const struct feed_snapshot *s = status_poll_snapshot(b->sp);
	bool known = s != NULL && regmap_field_valid(b->rm, d->field);
	const double *now = known ? (const double *)(const void *)((const
	    char *)s + d->off) : NULL;
	unsigned a, i;
	double v;

	for (a = addr; a < (unsigned)addr + n; a++) {
		if (a < d->addr || (a - d->addr) % 2 != 0)
			continue;
		i = (a - d->addr) / 2;
		if (i >= d->count)
			continue;
		if (d->type == RT_F32)
			v = regmap_get_f32(b->rm, MT_HOLDING, (uint16_t)a);
		else
			v = (int32_t)regmap_get_u32(b->rm, MT_HOLDING,
			    (uint16_t)a) / (double)d->scale;
		if (known && i < s->n[d->field] && fabs(now[i] - v) < 1e-6)
			continue;
		output_send(b, d->cmd, (unsigned)d->arg, i, v, false);
	}
	regmap_restore_row(b->rm, d, s);
}
