/*
 * mock_state.c: the robot the mock pretends to be. Power and enable, a
 * queue of motions run one after another at the commanded speed, jogging,
 * programs, IO and stops. Time advances in mock_state_tick().
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mock_int.h"

/* Where the mock's arm starts: a plausible upright pose, in degrees. */
static const double mock_home[6] = {0.0, 90.0, 90.0, 0.0, 90.0, 0.0};

/* A stop injected by a test or a collision: the feed errcode it shows. */
#define MOCK_ERR_COLLISION 0x10f0005u
#define MOCK_ERR_ESTOP	   0x1f0002u

void
mock_state_init(struct mock_state *st, unsigned feed_period_ms)
{
	size_t i;

	memset(st, 0, sizeof(*st));
	memcpy(st->joint, mock_home, sizeof(st->joint));
	memcpy(st->joint_cmd, mock_home, sizeof(st->joint_cmd));
	st->rapidrate = 1.0;
	st->clsn_level = 3;
	st->feed_period_ms = feed_period_ms;
	st->tio_ain[0] = 466.0;
	st->tio_ain[1] = 469.0;
	for (i = 0; i < MOCK_TOOLS; i++)
		snprintf(st->tool_names[i], MOCK_NAME_MAX, "tool%zu", i);
	for (i = 0; i < MOCK_USERS; i++)
		snprintf(st->user_names[i], MOCK_NAME_MAX, "user%zu", i);
	for (i = 0; i < feed_opt_keys_len && i < sizeof(st->opt); i++)
		st->opt[i] = 1;
	st->settings = cJSON_CreateObject();
}

void
mock_state_free(struct mock_state *st)
{
	cJSON_Delete(st->settings);
	st->settings = NULL;
}

/*
 * The mock's kinematics: a linear stand-in (x = 2*j1 + 300 mm, ...,
 * rz = j6 deg). It is not a real arm, but forward and inverse agree
 * exactly, so Cartesian moves land where they were sent.
 */
void
mock_kine_forward(const double j[6], double p[6])
{
	p[0] = 2.0 * j[0] + 300.0;
	p[1] = 2.0 * j[1];
	p[2] = 2.0 * j[2] + 200.0;
	p[3] = j[3];
	p[4] = j[4];
	p[5] = j[5];
}

void
mock_kine_inverse(const double p[6], double j[6])
{
	j[0] = (p[0] - 300.0) / 2.0;
	j[1] = p[1] / 2.0;
	j[2] = (p[2] - 200.0) / 2.0;
	j[3] = p[3];
	j[4] = p[4];
	j[5] = p[5];
}

/* Tool pose in the current user frame: flange pose + tool - user. */
void
mock_tcp_pose(const struct mock *m, const double joint[6], double pose[6])
{
	const struct mock_state *st = &m->st;
	int t = st->tool_id, u = st->user_id;
	size_t i;

	mock_kine_forward(joint, pose);
	for (i = 0; i < 6; i++) {
		if (t > 0 && t < MOCK_TOOLS)
			pose[i] += st->tool_offsets[t][i];
		if (u > 0 && u < MOCK_USERS)
			pose[i] -= st->user_offsets[u][i];
	}
}

/* Joints that put the tool at pose in the current frames. */
static void
mock_pose_to_joint(const struct mock *m, const double pose[6], double j[6])
{
	const struct mock_state *st = &m->st;
	int t = st->tool_id, u = st->user_id;
	double flange[6];
	size_t i;

	for (i = 0; i < 6; i++) {
		flange[i] = pose[i];
		if (t > 0 && t < MOCK_TOOLS)
			flange[i] -= st->tool_offsets[t][i];
		if (u > 0 && u < MOCK_USERS)
			flange[i] += st->user_offsets[u][i];
	}
	mock_kine_inverse(flange, j);
}

void
mock_stop_motion(struct mock *m)
{
	struct mock_state *st = &m->st;

	st->queue_len = 0;
	memset(st->jog_vel, 0, sizeof(st->jog_vel));
	st->moving = false;
	st->tcp_speed = 0.0;
}

int
mock_power(struct mock *m, bool on, const char **msg)
{
	struct mock_state *st = &m->st;

	if (on && st->estop) {
		*msg = "cannot power on while the emergency stop is pressed";
		return -1;
	}
	st->powered = on;
	if (!on) {
		st->enabled = false;
		st->servo_mode = false;
		st->drag_mode = false;
		mock_stop_motion(m);
		mock_program_stop(m);
	}
	return 0;
}

int
mock_enable(struct mock *m, bool on, const char **msg)
{
	struct mock_state *st = &m->st;

	if (on && !st->powered) {
		*msg = "call enable_robot failed: robot is not powered on";
		return -1;
	}
	if (on && st->estop) {
		*msg = "call enable_robot failed: emergency stop";
		return -1;
	}
	st->enabled = on;
	if (!on) {
		st->servo_mode = false;
		mock_stop_motion(m);
		mock_program_stop(m);
	}
	return 0;
}

/* Whether the robot may start a motion now; sets msg when not. */
static int
mock_can_move(const struct mock *m, const char **msg)
{
	const struct mock_state *st = &m->st;

	if (!st->enabled) {
		*msg = "robot is not enabled";
		return -1;
	}
	if (st->estop) {
		*msg = "emergency stop is pressed";
		return -1;
	}
	if (st->protective_stop) {
		*msg = "robot is in protective stop";
		return -1;
	}
	return 0;
}

int
mock_move_joint(struct mock *m, const double target[6], double speed,
    int32_t line_id, const char **msg)
{
	struct mock_state *st = &m->st;
	struct mock_motion *mo;
	size_t i;

	if (mock_can_move(m, msg) == -1)
		return -1;
	if (!(speed > 0.0) || !isfinite(speed)) {
		*msg = "speed must be positive";
		return -1;
	}
	for (i = 0; i < 6; i++)
		if (!isfinite(target[i]) || fabs(target[i]) > 720.0) {
			*msg = "target out of range";
			return -1;
		}
	if (st->queue_len >= MOCK_MOTION_QUEUE) {
		*msg = "motion queue is full";
		return -1;
	}
	mo = &st->queue[st->queue_len++];
	memcpy(mo->target, target, sizeof(mo->target));
	mo->speed = speed;
	mo->line_id = line_id;
	return 0;
}

int
mock_move_pose(struct mock *m, const double pose[6], double speed,
    int32_t line_id, const char **msg)
{
	double j[6];

	mock_pose_to_joint(m, pose, j);
	return mock_move_joint(m, j, speed, line_id, msg);
}

int
mock_jog(struct mock *m, int mode, int coord, int axis, double vel,
    double pos, const char **msg)
{
	struct mock_state *st = &m->st;
	double j[6], p[6];
	size_t i;

	if (axis < 0 || axis > 5) {
		*msg = "jnum must be 0..5";
		return -1;
	}
	if (coord < 0 || coord > 2) {
		*msg = "coord_map must be 0..2";
		return -1;
	}
	if (mode == 0) {
		st->jog_vel[axis] = 0.0;
		return 0;
	}
	if (mock_can_move(m, msg) == -1)
		return -1;
	switch (mode) {
	case 1:
		st->jog_vel[axis] = vel;
		st->jog_coord = coord;
		return 0;
	case 2:
	case 3:
		/* Plan from where the last queued motion ends. */
		if (st->queue_len > 0)
			memcpy(j, st->queue[st->queue_len - 1].target,
			    sizeof(j));
		else
			memcpy(j, st->joint_cmd, sizeof(j));
		if (coord == 1)
			j[axis] = mode == 2 ? j[axis] + pos : pos;
		else {
			mock_tcp_pose(m, j, p);
			p[axis] = mode == 2 ? p[axis] + pos : pos;
			mock_pose_to_joint(m, p, j);
		}
		for (i = 0; i < 6; i++)
			if (fabs(j[i]) > 720.0) {
				*msg = "jog target out of range";
				return -1;
			}
		return mock_move_joint(m, j, fabs(vel) > 0 ? fabs(vel) : 10.0,
		    0, msg);
	default:
		*msg = "jog_mode must be 0..3";
		return -1;
	}
}

/* Advances the running motion by dt seconds. */
static void
mock_tick_motion(struct mock *m, double dt)
{
	struct mock_state *st = &m->st;
	struct mock_motion *mo = &st->queue[0];
	double dist = 0.0, step, d;
	size_t i;

	st->motion_line = mo->line_id;
	for (i = 0; i < 6; i++) {
		d = fabs(mo->target[i] - st->joint_cmd[i]);
		if (d > dist)
			dist = d;
	}
	step = mo->speed * st->rapidrate * dt;
	if (dist <= step || dist < 1e-9) {
		memcpy(st->joint_cmd, mo->target, sizeof(st->joint_cmd));
		memmove(&st->queue[0], &st->queue[1],
		    (st->queue_len - 1) * sizeof(st->queue[0]));
		st->queue_len--;
		return;
	}
	/* All joints arrive together: scale each by the longest path. */
	for (i = 0; i < 6; i++)
		st->joint_cmd[i] += (mo->target[i] - st->joint_cmd[i]) * step /
		    dist;
}

/* Continuous jog: moves every axis with a jog velocity by dt. */
static void
mock_tick_jog(struct mock *m, double dt)
{
	struct mock_state *st = &m->st;
	double p[6];
	bool any = false;
	size_t i;

	for (i = 0; i < 6; i++)
		if (st->jog_vel[i] != 0.0)
			any = true;
	if (!any)
		return;
	if (st->jog_coord == 1) {
		for (i = 0; i < 6; i++)
			st->joint_cmd[i] += st->jog_vel[i] * st->rapidrate * dt;
	} else {
		mock_tcp_pose(m, st->joint_cmd, p);
		for (i = 0; i < 6; i++)
			p[i] += st->jog_vel[i] * st->rapidrate * dt;
		mock_pose_to_joint(m, p, st->joint_cmd);
	}
	for (i = 0; i < 6; i++) {
		/* The mock's soft limit: stop jogging at +-360 degrees. */
		if (st->joint_cmd[i] > 360.0 || st->joint_cmd[i] < -360.0) {
			st->joint_cmd[i] = st->joint_cmd[i] > 0 ? 360.0 : -360.0;
			memset(st->jog_vel, 0, sizeof(st->jog_vel));
		}
	}
}

void
mock_state_tick(struct mock *m, double dt)
{
	struct mock_state *st = &m->st;
	double before[6], after[6], d2 = 0.0;
	size_t i;

	mock_tcp_pose(m, st->joint, before);
	if (st->estop || st->protective_stop || !st->enabled)
		mock_stop_motion(m);
	else if (st->interp_state == JAKA_INTERP_PAUSED)
		; /* paused: motion holds where it is */
	else if (st->queue_len > 0)
		mock_tick_motion(m, dt);
	else
		mock_tick_jog(m, dt);
	st->moving = st->queue_len > 0;
	for (i = 0; i < 6; i++)
		if (st->jog_vel[i] != 0.0)
			st->moving = true;
	/* The servo follows its command exactly in the mock. */
	memcpy(st->joint, st->joint_cmd, sizeof(st->joint));
	mock_tcp_pose(m, st->joint, after);
	for (i = 0; i < 3; i++)
		d2 += (after[i] - before[i]) * (after[i] - before[i]);
	st->tcp_speed = dt > 0 ? sqrt(d2) / dt : 0.0;

	/* A running program advances one line every 50 ms. */
	if (st->interp_state == JAKA_INTERP_RUNNING) {
		st->program_clock += dt;
		while (st->program_clock >= 0.05) {
			st->program_clock -= 0.05;
			st->current_line++;
		}
	}
}

int
mock_program_load(struct mock *m, const char *name, const char **msg)
{
	struct mock_state *st = &m->st;

	if (name == NULL || name[0] == '\0') {
		*msg = "programName is empty";
		return -1;
	}
	if (st->interp_state == JAKA_INTERP_RUNNING || st->interp_state == JAKA_INTERP_PAUSED) {
		*msg = "a program is running";
		return -1;
	}
	snprintf(st->program, sizeof(st->program), "%s", name);
	st->current_line = 0;
	return 0;
}

int
mock_program_play(struct mock *m, const char **msg)
{
	struct mock_state *st = &m->st;

	if (st->program[0] == '\0') {
		*msg = "no program loaded";
		return -1;
	}
	if (mock_can_move(m, msg) == -1)
		return -1;
	st->interp_state = JAKA_INTERP_RUNNING;
	st->current_line = 1;
	st->program_clock = 0.0;
	return 0;
}

int
mock_program_pause(struct mock *m, const char **msg)
{
	struct mock_state *st = &m->st;

	if (st->interp_state != JAKA_INTERP_RUNNING) {
		*msg = "no program is running";
		return -1;
	}
	st->interp_state = JAKA_INTERP_PAUSED;
	return 0;
}

int
mock_program_resume(struct mock *m, const char **msg)
{
	struct mock_state *st = &m->st;

	if (st->interp_state != JAKA_INTERP_PAUSED) {
		*msg = "no program is paused";
		return -1;
	}
	if (mock_can_move(m, msg) == -1)
		return -1;
	st->interp_state = JAKA_INTERP_RUNNING;
	return 0;
}

void
mock_program_stop(struct mock *m)
{
	m->st.interp_state = JAKA_INTERP_IDLE;
	mock_stop_motion(m);
}

void
mock_clear_error(struct mock *m)
{
	struct mock_state *st = &m->st;

	st->protective_stop = false;
	if (!st->estop) {
		st->errcode = 0;
		st->errmsg[0] = '\0';
	}
}

void
mock_inject_protective_stop(struct mock *m)
{
	struct mock_state *st = &m->st;

	st->protective_stop = true;
	st->errcode = MOCK_ERR_COLLISION;
	snprintf(st->errmsg, sizeof(st->errmsg), "collision detected");
	mock_stop_motion(m);
	if (st->interp_state == JAKA_INTERP_RUNNING)
		st->interp_state = JAKA_INTERP_PAUSED;
}

void
mock_set_estop(struct mock *m, bool pressed)
{
	struct mock_state *st = &m->st;

	st->estop = pressed;
	if (pressed) {
		st->errcode = MOCK_ERR_ESTOP;
		snprintf(st->errmsg, sizeof(st->errmsg),
		    "emergency stop pressed");
		mock_power(m, false, &(const char *){NULL});
	}
}

void
mock_set_din(struct mock *m, unsigned index, bool on)
{
	if (index < MOCK_DIO)
		m->st.din[index] = on ? 1 : 0;
}

/* The array behind an IO type, with its length; NULL when none. */
static uint8_t *
mock_dio(struct mock_state *st, int type, bool output, size_t *n)
{
	switch (type) {
	case JAKA_IO_CABINET:
		*n = MOCK_DIO;
		return output ? st->dout : st->din;
	case JAKA_IO_TOOL:
		*n = MOCK_TIO;
		return output ? st->tio_dout : st->tio_din;
	case JAKA_IO_EXTEND:
		*n = sizeof(st->ext_dout);
		return output ? st->ext_dout : st->ext_din;
	case JAKA_IO_MODBUS:
		*n = MOCK_FIELDBUS_DIO;
		return output ? st->mb_dout : st->mb_din;
	case JAKA_IO_PROFINET:
		*n = sizeof(st->pn_dout);
		return output ? st->pn_dout : st->pn_din;
	case JAKA_IO_EIP:
		*n = sizeof(st->eip_dout);
		return output ? st->eip_dout : st->eip_din;
	default:
		*n = 0;
		return NULL;
	}
}

static double *
mock_aio(struct mock_state *st, int type, bool output, size_t *n)
{
	switch (type) {
	case JAKA_IO_CABINET:
		*n = MOCK_AIO;
		return output ? st->aout : st->ain;
	case JAKA_IO_TOOL:
		*n = output ? 0 : 2;
		return output ? NULL : st->tio_ain;
	case JAKA_IO_EXTEND:
		*n = 8;
		return output ? st->ext_aout : st->ext_ain;
	case JAKA_IO_MODBUS:
		*n = MOCK_FIELDBUS_AIO;
		return output ? st->mb_aout : st->mb_ain;
	case JAKA_IO_PROFINET:
		*n = 64;
		return output ? st->pn_aout : st->pn_ain;
	case JAKA_IO_EIP:
		*n = 48;
		return output ? st->eip_aout : st->eip_ain;
	default:
		*n = 0;
		return NULL;
	}
}

/* Resolves type and 1-based index to a slot; sets msg when invalid. */
static int
mock_io_slot(size_t n, const void *arr, int index, const char **msg)
{
	if (arr == NULL || n == 0) {
		*msg = "IO type out of range";
		return -1;
	}
	if (index < 1 || (size_t)index > n) {
		*msg = "IO index out of range";
		return -1;
	}
	return 0;
}

int
mock_set_dout(struct mock *m, int type, int index, int value, const char **msg)
{
	size_t n;
	uint8_t *a = mock_dio(&m->st, type, true, &n);

	if (mock_io_slot(n, a, index, msg) == -1)
		return -1;
	a[index - 1] = value != 0;
	return 0;
}

int
mock_get_dout(const struct mock *m, int type, int index, int *value,
    const char **msg)
{
	size_t n;
	uint8_t *a = mock_dio((struct mock_state *)(uintptr_t)&m->st, type,
	    true, &n);

	if (mock_io_slot(n, a, index, msg) == -1)
		return -1;
	*value = a[index - 1];
	return 0;
}

int
mock_get_din(const struct mock *m, int type, int index, int *value,
    const char **msg)
{
	size_t n;
	uint8_t *a = mock_dio((struct mock_state *)(uintptr_t)&m->st, type,
	    false, &n);

	if (mock_io_slot(n, a, index, msg) == -1)
		return -1;
	*value = a[index - 1];
	return 0;
}

int
mock_set_aout(struct mock *m, int type, int index, double value,
    const char **msg)
{
	size_t n;
	double *a = mock_aio(&m->st, type, true, &n);

	if (mock_io_slot(n, a, index, msg) == -1)
		return -1;
	if (!isfinite(value)) {
		*msg = "value is not a number";
		return -1;
	}
	a[index - 1] = value;
	return 0;
}

int
mock_get_aout(const struct mock *m, int type, int index, double *value,
    const char **msg)
{
	size_t n;
	double *a = mock_aio((struct mock_state *)(uintptr_t)&m->st, type,
	    true, &n);

	if (mock_io_slot(n, a, index, msg) == -1)
		return -1;
	*value = a[index - 1];
	return 0;
}

int
mock_opt_index(const char *key)
{
	size_t i;

	if (key == NULL)
		return -1;
	for (i = 0; i < feed_opt_keys_len; i++)
		if (strcmp(feed_opt_keys[i].key, key) == 0)
			return (int)i;
	return -1;
}
