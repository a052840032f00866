/*
 * mock_feed.c: the port-10000 frame, rendered from the state in the
 * controller's wire form, with the fields switched on in optionalInfoConfig
 * and a "len" that counts the whole frame; and the get_data reply, the same
 * state in the key set and order a controller answers get_data with.
 *
 * Each firmware profile writes the keys in the order its capture shows:
 * the document profile that of feed-frame-full-len8979, the 1.5 profile
 * that of feed-frame-v1.5-len3208 (docs/MOCK.md).
 */
#include <stdlib.h>
#include <string.h>

#include "json_wire.h"
#include "mock_int.h"

/* Whether an optionalInfoConfig key is switched on. */
static bool
mf_on(const struct mock *m, const char *key)
{
	int i = mock_opt_index(key);

	return i < 0 || m->st.opt[i] != 0;
}

/* Starts `"key": ` after a separator. */
static void
mf_key(struct sbuf *b, const char *key)
{
	sbuf_add(b, ", ", 2);
	json_wire_string(b, key);
	sbuf_add(b, ": ", 2);
}

static void
mf_floats(struct sbuf *b, const double *v, size_t n)
{
	size_t i;

	sbuf_add(b, "[", 1);
	for (i = 0; i < n; i++) {
		if (i > 0)
			sbuf_add(b, ", ", 2);
		json_wire_float(b, v[i]);
	}
	sbuf_add(b, "]", 1);
}

static void
mf_bits(struct sbuf *b, const uint8_t *v, size_t n)
{
	size_t i;

	sbuf_add(b, "[", 1);
	for (i = 0; i < n; i++) {
		if (i > 0)
			sbuf_add(b, ", ", 2);
		sbuf_add(b, v[i] ? "1" : "0", 1);
	}
	sbuf_add(b, "]", 1);
}

static void
mf_float_field(struct sbuf *b, const struct mock *m, const char *key,
    const double *v, size_t n)
{
	if (!mf_on(m, key))
		return;
	mf_key(b, key);
	mf_floats(b, v, n);
}

static void
mf_bit_field(struct sbuf *b, const struct mock *m, const char *key,
    const uint8_t *v, size_t n)
{
	if (!mf_on(m, key))
		return;
	mf_key(b, key);
	mf_bits(b, v, n);
}

static void
mf_int_field(struct sbuf *b, const struct mock *m, const char *key, long v)
{
	if (!mf_on(m, key))
		return;
	mf_key(b, key);
	sbuf_printf(b, "%ld", v);
}

static void
mf_bool_field(struct sbuf *b, const struct mock *m, const char *key, bool v)
{
	if (!mf_on(m, key))
		return;
	mf_key(b, key);
	sbuf_adds(b, v ? "true" : "false");
}

/* extio, with its parts (num, setup, pinmap, mode, status) as switched. */
static void
mf_extio(struct sbuf *b, const struct mock *m)
{
	const struct mock_state *st = &m->st;
	const char *sep = "";

	if (!mf_on(m, "extio"))
		return;
	mf_key(b, "extio");
	sbuf_add(b, "{", 1);
	if (mf_on(m, "status")) {
		sbuf_adds(b, "\"status\": [");
		mf_bits(b, st->ext_din, sizeof(st->ext_din));
		sbuf_add(b, ", ", 2);
		mf_bits(b, st->ext_dout, sizeof(st->ext_dout));
		sbuf_add(b, ", ", 2);
		mf_floats(b, st->ext_ain, 8);
		sbuf_add(b, ", ", 2);
		mf_floats(b, st->ext_aout, 8);
		sbuf_add(b, "]", 1);
		sep = ", ";
	}
	if (mf_on(m, "setup")) {
		sbuf_printf(b, "%s\"setup\": [[1, \"MOCKIO\", [\"192.168.1.5\", "
		    "502, 1], [[0, 16], [0, 16], [0, 8], [0, 8]], "
		    "\"ext_mock0001\"]]", sep);
		sep = ", ";
	}
	if (mf_on(m, "num")) {
		sbuf_printf(b, "%s\"num\": 1", sep);
		sep = ", ";
	}
	if (mf_on(m, "pinmap")) {
		sbuf_printf(b, "%s\"pinmap\": [[0, 0, 0, 0]]", sep);
		sep = ", ";
	}
	if (mf_on(m, "mode"))
		sbuf_printf(b, "%s\"mode\": 0", sep);
	sbuf_add(b, "}", 1);
}

/* monitor_data: cabinet values, then 11 values for each joint. */
static void
mf_monitor(struct sbuf *b, const struct mock *m)
{
	const struct mock_state *st = &m->st;
	double cur, j[11];
	size_t i;

	if (!mf_on(m, "monitor_data"))
		return;
	mf_key(b, "monitor_data");
	sbuf_printf(b, "[12338, 12593, ");
	json_wire_float(b, st->powered ? 41.0 : 30.0);
	sbuf_add(b, ", ", 2);
	json_wire_float(b, st->enabled ? 26.0 : 0.0);
	sbuf_add(b, ", ", 2);
	json_wire_float(b, st->enabled ? 1.072 : 0.0);
	sbuf_adds(b, ", [");
	for (i = 0; i < 6; i++) {
		cur = st->enabled ? (st->moving ? 1.5 : 0.25) * (double)(i + 1)
				  : 0.0;
		j[0] = cur;			/* current, A */
		j[1] = st->powered ? 48.0 : 0.0; /* voltage, V */
		j[2] = 35.0 + (double)i;	/* temperature, C */
		j[3] = cur * 48.0;		/* power, W */
		j[4] = 0.1;			/* current fluctuation */
		j[5] = 6000.0 + 100.0 * (double)i; /* laps */
		j[6] = 2888860.0;		/* total running time, s */
		j[7] = 2.5;			/* cycles since start */
		j[8] = 110602.0;		/* running time since start, s */
		j[9] = cur * 5.0;		/* joint torque, Nm */
		j[10] = st->joint[i] / 100.0;
		if (i > 0)
			sbuf_add(b, ", ", 2);
		mf_floats(b, j, 11);
	}
	if (m->fw == MOCK_FW_1_5) {
		sbuf_adds(b, "]]");	/* 6 entries: none after the joints */
		return;
	}
	sbuf_adds(b, "], 0, 0, 0, ");
	json_wire_float(b, 23.39);
	sbuf_add(b, "]", 1);
}

static void
mf_torqsensor(struct sbuf *b, const struct mock *m)
{
	static const double zero[6];

	if (!mf_on(m, "torqsensor"))
		return;
	mf_key(b, "torqsensor");
	sbuf_adds(b, "[[0, [\"192.168.2.100\", 8080], [0.449, [0.0, 0.0, "
		     "20.0]]], [0, 0, ");
	mf_floats(b, zero, 6);
	sbuf_add(b, ", ", 2);
	mf_floats(b, zero, 6);
	if (m->fw != MOCK_FW_1_5) {	/* 1.5: force and raw reading only */
		sbuf_add(b, ", ", 2);
		mf_floats(b, zero, 6);
	}
	sbuf_adds(b, "]]");
}

static int
mf_task_state(const struct mock_state *st)
{
	return st->enabled ? 4 : (st->powered ? 2 : 1);
}

static int
mf_task_mode(const struct mock_state *st)
{
	return st->drag_mode ? 4 : (st->auto_manual ? 2 : 1);
}

static void
mf_errcode(struct sbuf *b, const struct mock *m)
{
	if (mf_on(m, "errcode")) {
		mf_key(b, "errcode");
		sbuf_printf(b, "\"0x%x\"", m->st.errcode);
	}
	if (mf_on(m, "errmsg")) {
		mf_key(b, "errmsg");
		json_wire_string(b, m->st.errmsg);
	}
}

static void
mf_homed(struct sbuf *b, const struct mock *m)
{
	if (mf_on(m, "homed")) {
		mf_key(b, "homed");
		sbuf_adds(b, "[1, 1, 1, 1, 1, 1, 0, 0, 0]");
	}
}

static void
mf_float_value(struct sbuf *b, const struct mock *m, const char *key,
    double v)
{
	if (mf_on(m, key)) {
		mf_key(b, key);
		json_wire_float(b, v);
	}
}

/* From task_state to point_key: the run both profiles' frames share. */
static void
mf_robot_state(struct sbuf *b, const struct mock *m)
{
	const struct mock_state *st = &m->st;
	static const uint8_t zero_bits[16];
	size_t i;

	mf_int_field(b, m, "task_state", mf_task_state(st));
	mf_homed(b, m);
	mf_int_field(b, m, "task_mode", mf_task_mode(st));
	mf_int_field(b, m, "interp_state", st->interp_state);
	mf_bool_field(b, m, "enabled", st->enabled);
	mf_bool_field(b, m, "paused", st->interp_state == JAKA_INTERP_PAUSED);
	mf_float_value(b, m, "rapidrate", st->rapidrate);
	mf_int_field(b, m, "current_tool_id", st->tool_id);
	mf_int_field(b, m, "current_user_id", st->user_id);
	mf_int_field(b, m, "on_soft_limit", 0);
	mf_int_field(b, m, "emergency_stop", st->estop);
	mf_bit_field(b, m, "drag_near_limit", zero_bits, 6);
	if (mf_on(m, "funcdi")) {
		mf_key(b, "funcdi");
		sbuf_add(b, "[", 1);
		for (i = 0; i < 15; i++)
			sbuf_adds(b, i > 0 ? ", [-1, -1]" : "[-1, -1]");
		sbuf_add(b, "]", 1);
	}
	mf_int_field(b, m, "powered_on", st->powered);
	mf_bool_field(b, m, "inpos", !st->moving);
	mf_int_field(b, m, "motion_mode", 1);
	mf_float_value(b, m, "curr_tcp_trans_vel", st->tcp_speed);
	mf_int_field(b, m, "protective_stop", st->protective_stop);
	mf_int_field(b, m, "point_key", 0);
}

/* The fieldbus arrays: Modbus slave, PROFINET device, EtherNet/IP. */
static void
mf_fieldbus(struct sbuf *b, const struct mock *m)
{
	const struct mock_state *st = &m->st;

	mf_bit_field(b, m, "mb_slave_din", st->mb_din, MOCK_FIELDBUS_DIO);
	mf_bit_field(b, m, "mb_slave_dout", st->mb_dout, MOCK_FIELDBUS_DIO);
	mf_float_field(b, m, "mb_slave_ain", st->mb_ain, MOCK_FIELDBUS_AIO);
	mf_float_field(b, m, "mb_slave_aout", st->mb_aout, MOCK_FIELDBUS_AIO);
	mf_bit_field(b, m, "pn_dev_din", st->pn_din, 64);
	mf_bit_field(b, m, "pn_dev_dout", st->pn_dout, 64);
	mf_float_field(b, m, "pn_dev_ain", st->pn_ain, 64);
	mf_float_field(b, m, "pn_dev_aout", st->pn_aout, 64);
	mf_bit_field(b, m, "eip_adpt_din", st->eip_din, 64);
	mf_bit_field(b, m, "eip_adpt_dout", st->eip_dout, 64);
	mf_float_field(b, m, "eip_adpt_ain", st->eip_ain, 48);
	mf_float_field(b, m, "eip_adpt_aout", st->eip_aout, 48);
}

/* The document profile: the keys of feed-frame-full-len8979, in order. */
static void
mf_body_doc(struct sbuf *b, const struct mock *m)
{
	const struct mock_state *st = &m->st;
	double pose[6], cmd_pose[6], v[6] = {0};
	static const uint8_t zero_bits[16];
	size_t i;

	mock_tcp_pose(m, st->joint, pose);
	mock_tcp_pose(m, st->joint_cmd, cmd_pose);

	mf_bool_field(b, m, "drag_status", st->drag_mode);
	mf_extio(b, m);
	mf_errcode(b, m);
	mf_monitor(b, m);
	mf_torqsensor(b, m);
	mf_key(b, "instVel");
	if (st->moving)
		for (i = 0; i < 6; i++)
			v[i] = st->queue_len > 0 ? st->queue[0].speed
						 : st->jog_vel[i];
	mf_floats(b, v, 6);
	mf_float_field(b, m, "joint_actual_position", st->joint, 6);
	mf_float_field(b, m, "joint_position", st->joint_cmd, 6);
	mf_float_field(b, m, "actual_position", pose, 6);
	mf_float_field(b, m, "position", cmd_pose, 6);
	mf_bit_field(b, m, "din", st->din, MOCK_DIO);
	mf_bit_field(b, m, "dout", st->dout, MOCK_DIO);
	mf_float_field(b, m, "ain", st->ain, MOCK_AIO);
	mf_float_field(b, m, "aout", st->aout, MOCK_AIO);
	mf_bit_field(b, m, "tio_key", zero_bits, 3);
	mf_bit_field(b, m, "tio_din", st->tio_din, MOCK_TIO);
	mf_bit_field(b, m, "tio_dout", st->tio_dout, MOCK_TIO);
	mf_float_field(b, m, "tio_ain", st->tio_ain, 2);
	mf_bit_field(b, m, "relay_io", zero_bits, 2);
	mf_fieldbus(b, m);
	mf_robot_state(b, m);
	mf_int_field(b, m, "motion_line", st->motion_line);
	mf_int_field(b, m, "err_add_line", 0);
	mf_key(b, "tio_rs_signals");
	sbuf_add(b, "[", 1);
	for (i = 0; i < 8; i++)
		sbuf_adds(b, i > 0 ? ", [\"\", 0, 0, 0, 0, 0.0]"
				   : "[\"\", 0, 0, 0, 0, 0.0]");
	sbuf_add(b, "]", 1);
	mf_key(b, "netState");
	sbuf_adds(b, "1");
}

/*
 * The 1.5 profile: the keys of feed-frame-v1.5-len3208, in order. No
 * extio, instVel, joint_position, position, tio_key, relay_io, fieldbus
 * arrays, motion_line, err_add_line nor tio_rs_signals; din/dout of 135,
 * ain/aout of 64.
 */
static void
mf_body_v15(struct sbuf *b, const struct mock *m)
{
	const struct mock_state *st = &m->st;
	double pose[6];

	mock_tcp_pose(m, st->joint, pose);
	mf_bool_field(b, m, "drag_status", st->drag_mode);
	mf_errcode(b, m);
	mf_monitor(b, m);
	mf_torqsensor(b, m);
	mf_float_field(b, m, "joint_actual_position", st->joint, 6);
	mf_float_field(b, m, "actual_position", pose, 6);
	mf_bit_field(b, m, "din", st->din, MOCK_V15_DIO);
	mf_bit_field(b, m, "dout", st->dout, MOCK_V15_DIO);
	mf_float_field(b, m, "ain", st->ain, MOCK_V15_AIO);
	mf_float_field(b, m, "aout", st->aout, MOCK_V15_AIO);
	mf_bit_field(b, m, "tio_din", st->tio_din, MOCK_TIO);
	mf_bit_field(b, m, "tio_dout", st->tio_dout, MOCK_TIO);
	mf_float_field(b, m, "tio_ain", st->tio_ain, 2);
	mf_robot_state(b, m);
	mf_key(b, "netState");
	sbuf_adds(b, "1");
}

/*
 * The get_data reply: the keys of get_data-reply-len6838, in order. Not
 * switched by optionalInfoConfig (the capture has fields a feed has off
 * by default, and none of the monitor data); the 1.5 profile writes its
 * own IO sizes.
 */
static void
mf_body_get_data(struct sbuf *b, const struct mock *m)
{
	const struct mock_state *st = &m->st;
	static const uint8_t zero_bits[16];
	bool v15 = m->fw == MOCK_FW_1_5;
	size_t dio = v15 ? MOCK_V15_DIO : MOCK_DIO;
	size_t aio = v15 ? MOCK_V15_AIO : MOCK_AIO;
	double pose[6];

	mock_tcp_pose(m, st->joint, pose);
	mf_key(b, "joint_actual_position");
	mf_floats(b, st->joint, 6);
	mf_key(b, "drag_status");
	sbuf_adds(b, st->drag_mode ? "true" : "false");
	mf_key(b, "actual_position");
	mf_floats(b, pose, 6);
	mf_key(b, "din");
	mf_bits(b, st->din, dio);
	mf_key(b, "dout");
	mf_bits(b, st->dout, dio);
	mf_key(b, "ain");
	mf_floats(b, st->ain, aio);
	mf_key(b, "aout");
	mf_floats(b, st->aout, aio);
	mf_key(b, "tio_din");
	mf_bits(b, st->tio_din, MOCK_TIO);
	mf_key(b, "tio_dout");
	mf_bits(b, st->tio_dout, MOCK_TIO);
	mf_key(b, "tio_ain");
	mf_floats(b, st->tio_ain, 2);
	mf_key(b, "relay_io");
	mf_bits(b, zero_bits, 2);
	mf_key(b, "mb_slave_din");
	mf_bits(b, st->mb_din, MOCK_FIELDBUS_DIO);
	mf_key(b, "mb_slave_dout");
	mf_bits(b, st->mb_dout, MOCK_FIELDBUS_DIO);
	mf_key(b, "mb_slave_ain");
	mf_floats(b, st->mb_ain, MOCK_FIELDBUS_AIO);
	mf_key(b, "mb_slave_aout");
	mf_floats(b, st->mb_aout, MOCK_FIELDBUS_AIO);
	mf_key(b, "pn_dev_din");
	mf_bits(b, st->pn_din, 64);
	mf_key(b, "pn_dev_dout");
	mf_bits(b, st->pn_dout, 64);
	mf_key(b, "pn_dev_ain");
	mf_floats(b, st->pn_ain, 64);
	mf_key(b, "pn_dev_aout");
	mf_floats(b, st->pn_aout, 64);
	mf_key(b, "eip_adpt_din");
	mf_bits(b, st->eip_din, 64);
	mf_key(b, "eip_adpt_dout");
	mf_bits(b, st->eip_dout, 64);
	mf_key(b, "eip_adpt_ain");
	mf_floats(b, st->eip_ain, 48);
	mf_key(b, "eip_adpt_aout");
	mf_floats(b, st->eip_aout, 48);
	sbuf_printf(b, ", \"task_state\": %d", mf_task_state(st));
	sbuf_adds(b, ", \"homed\": [1, 1, 1, 1, 1, 1, 0, 0, 0]");
	sbuf_printf(b, ", \"task_mode\": %d, \"interp_state\": %d",
	    mf_task_mode(st), st->interp_state);
	sbuf_printf(b, ", \"enabled\": %s, \"paused\": %s",
	    st->enabled ? "true" : "false",
	    st->interp_state == JAKA_INTERP_PAUSED ? "true" : "false");
	mf_key(b, "rapidrate");
	json_wire_float(b, st->rapidrate);
	sbuf_printf(b, ", \"current_tool_id\": %d, \"current_user_id\": %d",
	    st->tool_id, st->user_id);
	sbuf_printf(b, ", \"protective_stop\": %d, \"on_soft_limit\": 0, "
	    "\"emergency_stop\": %d", st->protective_stop ? 1 : 0,
	    st->estop ? 1 : 0);
	mf_key(b, "drag_near_limit");
	mf_bits(b, zero_bits, 6);
	sbuf_printf(b, ", \"powered_on\": %d, \"inpos\": %s",
	    st->powered ? 1 : 0, st->moving ? "false" : "true");
	/* The capture's executing_line: the line id of the running motion,
	   as motion_line is in the feed (an inference: the capture has 0). */
	sbuf_printf(b, ", \"executing_line\": %d", (int)st->motion_line);
	mf_key(b, "curr_tcp_trans_vel");
	json_wire_float(b, st->tcp_speed);
	sbuf_adds(b, ", \"cmdName\": \"get_data\", \"errorCode\": \"0\", "
	    "\"errorMsg\": \"\"");
}

static unsigned
mf_digits(size_t v)
{
	unsigned d = 1;

	while (v >= 10) {
		v /= 10;
		d++;
	}
	return d;
}

/* Wraps a body in `{"len": N` ... `}` with N the whole length. */
static char *
mf_frame(struct sbuf *body, bool bad_len, size_t *lenp)
{
	struct sbuf out;
	size_t total = 0;
	unsigned d;

	if (body->oom) {
		sbuf_free(body);
		return NULL;
	}
	/* `{"len": ` (8) + digits + body + `}`: find the fixed point. */
	for (d = 1; d < 10; d++) {
		total = 8 + d + body->len + 1;
		if (mf_digits(total) == d)
			break;
	}
	sbuf_init(&out);
	sbuf_printf(&out, "{\"len\": %zu", bad_len ? total + 7 : total);
	sbuf_add(&out, body->p, body->len);
	sbuf_add(&out, "}", 1);
	sbuf_free(body);
	return sbuf_take(&out, lenp);
}

char *
mock_feed_render(const struct mock *m, size_t *lenp)
{
	struct sbuf body;

	sbuf_init(&body);
	if (m->fw == MOCK_FW_1_5)
		mf_body_v15(&body, m);
	else
		mf_body_doc(&body, m);
	return mf_frame(&body, m->faults.bad_len, lenp);
}

char *
mock_get_data_render(const struct mock *m, size_t *lenp)
{
	struct sbuf body;

	sbuf_init(&body);
	mf_body_get_data(&body, m);
	return mf_frame(&body, false, lenp);
}
