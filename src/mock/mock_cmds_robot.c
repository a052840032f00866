/*
 * mock_cmds_robot.c: the mock's handlers of the port 10000 (feed) settings,
 * the basic robot operations (power, enable, version, installation angle,
 * vibration suppression), the tool and user frames and robot parameters,
 * and the position and speed queries.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mock_cmds.h"

/* --- port 10000 settings ------------------------------------------------ */

static int
set_period(struct mock *m, cJSON *reply, double v)
{
	if (v < 1.0 || v > 60000.0) {
		mc_fail(reply, ERR_PARAM,
		    "%s: port10000_delay_ms must be 1..60000", mc_rname(reply));
		return -1;
	}
	m->st.feed_period_ms = (unsigned)floor(v + 0.5);
	mock_feed_schedule(m);
	return 0;
}

HANDLER(get_port10000_delay_ms)
{
	cJSON_AddNumberToObject(reply, "port10000_delay_ms",
	    m->st.feed_period_ms);
}

HANDLER(set_port10000_delay_ms)
{
	double v;

	if (mc_req_num(req, reply, "port10000_delay_ms", REQ, -BIG, BIG,
	    &v) == -1)
		return;
	set_period(m, reply, v);
}

/*
 * The optionalInfoConfig entry section/key: PORTCONFIG's delay (-2), or
 * an index into st.opt; -1 with an error reply when there is none.
 */
static int
opt_entry(const struct mock *m, const cJSON *req, cJSON *reply)
{
	const char *sec, *key;
	enum feed_section fs;
	int i;

	if ((sec = mc_req_str(req, reply, "section", NULL, 0)) == NULL ||
	    (key = mc_req_str(req, reply, "key", NULL, 0)) == NULL)
		return -1;
	if (strcmp(sec, "PORTCONFIG") == 0) {
		if (strcmp(key, "port10000_delay_ms") == 0)
			return -2;
		mc_fail(reply, ERR_STATE, "%s: no key %s in section %s",
		    mc_rname(reply), key, sec);
		return -1;
	}
	if (strcmp(sec, "ATTROPTIONALDATA") == 0)
		fs = FS_ATTR;
	else if (strcmp(sec, "STATOPTIONALDATA") == 0)
		fs = FS_STAT;
	else {
		mc_fail(reply, ERR_STATE, "%s: no section %s",
		    mc_rname(reply), sec);
		return -1;
	}
	i = mock_opt_index(key);
	if (i < 0 || (size_t)i >= sizeof(m->st.opt) ||
	    feed_opt_keys[i].section != fs) {
		mc_fail(reply, ERR_STATE, "%s: no key %s in section %s",
		    mc_rname(reply), key, sec);
		return -1;
	}
	return i;
}

HANDLER(getOptionalInfoConfig)
{
	int i = opt_entry(m, req, reply);

	if (i == -2)
		cJSON_AddNumberToObject(reply, "value", m->st.feed_period_ms);
	else if (i >= 0)
		cJSON_AddNumberToObject(reply, "value", m->st.opt[i]);
}

HANDLER(setOptionalInfoConfig)
{
	int i = opt_entry(m, req, reply);
	double v;

	if (i == -1 ||
	    mc_req_num(req, reply, "value", REQ, -BIG, BIG, &v) == -1)
		return;
	if (i == -2) {
		set_period(m, reply, v);
		return;
	}
	if (v != 0.0 && v != 1.0) {
		mc_fail(reply, ERR_PARAM, "%s: value must be 0 or 1",
		    mc_rname(reply));
		return;
	}
	m->st.opt[i] = v != 0.0;
}

/* --- basic robot operations -------------------------------------------- */

HANDLER(power_on)
{
	const char *msg = NULL;

	if (mock_power(m, true, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(power_off)
{
	const char *msg = NULL;

	if (mock_power(m, false, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(enable_robot)
{
	const char *msg = NULL;

	if (mock_enable(m, true, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(disable_robot)
{
	const char *msg = NULL;

	if (mock_enable(m, false, &msg) == -1)
		mc_model_fail(reply, msg);
}

/*
 * The core handles shutdown itself (no reply, every connection closes)
 * and never calls this; it is here so that the table is complete.
 */
HANDLER(shutdown)
{
}

HANDLER(get_robot_state)
{
	const struct mock_state *st = &m->st;

	if (m->fw == MOCK_FW_1_5) {
		/* 1.5.x clients compare with these strings (nkawa/
		   JAKA_Zu5s_MQTT_Control, jkrc.py); the "off" forms are
		   inferred from them. */
		cJSON_AddStringToObject(reply, "enable", st->enabled ?
		    "robot_enabled" : "robot_disabled");
		cJSON_AddStringToObject(reply, "power", st->powered ?
		    "powered_on" : "powered_off");
	} else {
		cJSON_AddBoolToObject(reply, "enable", st->enabled);
		cJSON_AddNumberToObject(reply, "power", st->powered ? 1 : 0);
	}
	cJSON_AddNumberToObject(reply, "errcode", st->errcode);
	cJSON_AddStringToObject(reply, "msg", st->errmsg);
}

HANDLER(get_version)
{
	cJSON_AddStringToObject(reply, "robot_name", "JKROBOT");
	cJSON_AddStringToObject(reply, "version", "1.7.1_40_rc_X64");
	cJSON_AddStringToObject(reply, "robot_id", "Zu20200100");
}

#define INSTALL_DEF "{\"angleX\": 0.0, \"angleZ\": 0.0}"

/* As a quaternion [x, y, z, w] of Rz(angleZ) * Rx(angleX), and Euler. */
HANDLER(get_installation_angle)
{
	double ax, az, q[4], e[3];
	cJSON *a;

	ax = mc_gnum(m, reply, "installation", INSTALL_DEF, "angleX", 0.0);
	az = mc_gnum(m, reply, "installation", INSTALL_DEF, "angleZ", 0.0);
	q[0] = cos(az * M_PI / 360.0) * sin(ax * M_PI / 360.0);
	q[1] = sin(az * M_PI / 360.0) * sin(ax * M_PI / 360.0);
	q[2] = cos(ax * M_PI / 360.0) * sin(az * M_PI / 360.0);
	q[3] = cos(az * M_PI / 360.0) * cos(ax * M_PI / 360.0);
	e[0] = ax;
	e[1] = 0.0;
	e[2] = az;
	if ((a = cJSON_CreateArray()) == NULL) {
		mc_oom(reply);
		return;
	}
	cJSON_AddItemToArray(a, json_wire_float_array(q, 4));
	cJSON_AddItemToArray(a, json_wire_float_array(e, 3));
	mc_put(reply, "installation_angle", a);
}

HANDLER(set_installation_angle)
{
	static const struct field f[] = {
		{"angleX", F_NUM, 0, 0.0, 180.0, false},
		{"angleZ", F_NUM, 0, 0.0, 360.0, false},
	};
	double az;

	if (mc_req_num(req, reply, "angleZ", 0.0, 0.0, 360.0, &az) == -1)
		return;
	if (az >= 360.0) {
		mc_fail(reply, ERR_PARAM, "%s: angleZ must be below 360",
		    mc_rname(reply));
		return;
	}
	mc_store(m, req, reply, "installation", INSTALL_DEF, FIELDS(f));
}

HANDLER(set_auto_manual_mode)
{
	int mode;

	if (mc_req_int(req, reply, "mode", REQ, 0, 1, &mode) == 0)
		m->st.auto_manual = mode;
}

HANDLER(get_auto_manual_mode)
{
	cJSON_AddNumberToObject(reply, "mode", m->st.auto_manual);
}

#define VIB_DEF "{\"mode\": 0, \"on\": 0, \"frequency\": 12.0}"

HANDLER(enable_vibsuppress_override)
{
	static const struct field f[] = {
		{"mode", F_INT, 0, 0, 2, false},
	};

	mc_store(m, req, reply, "vibsuppress", VIB_DEF, FIELDS(f));
}

HANDLER(vib_suppress_on)
{
	static const struct field f[] = {
		{"frequency", F_NUM, 0, 0.1, 405.0, false},
	};
	cJSON *g;

	if (mc_store(m, req, reply, "vibsuppress", VIB_DEF, FIELDS(f)) == 0 &&
	    (g = mc_group(m, reply, "vibsuppress", VIB_DEF)) != NULL)
		mc_put_num(g, "on", 1);
}

HANDLER(vib_suppress_off)
{
	cJSON *g = mc_group(m, reply, "vibsuppress", VIB_DEF);

	if (g != NULL)
		mc_put_num(g, "on", 0);
}

/* --- frames and robot parameters ---------------------------------------- */

HANDLER(get_dh_param)
{
	mc_show(m, reply, "dh_param",
	    "{\"dh_param\": [[0.0, 90.0, 0.0, 0.0, 90.0, -90.0], "
	    "[0.0, 0.0, 897.0, 744.5, 0.0, 0.0], "
	    "[196.5, 0.0, 0.0, -188.35000610351562, 138.5, 120.5], "
	    "[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]}");
}

/* An array of n six-vectors. */
static cJSON *
vec6_list(const double (*v)[6], int n)
{
	cJSON *a = cJSON_CreateArray();
	int i;

	for (i = 0; a != NULL && i < n; i++)
		cJSON_AddItemToArray(a, json_wire_float_array(v[i], 6));
	return a;
}

/* Stores an offset and optional name of frame id (1..15). */
static void
set_frame(cJSON *reply, const cJSON *req, const char *vkey,
    double (*offs)[6], char (*names)[MOCK_NAME_MAX])
{
	double v[6];
	const char *name;
	int id;

	if (mc_req_int(req, reply, "id", REQ, 1, 15, &id) == -1 ||
	    mc_req_vec6(req, reply, vkey, v) == -1 ||
	    (name = mc_req_str(req, reply, "name", "",
	    MOCK_NAME_MAX - 1)) == NULL)
		return;
	memcpy(offs[id], v, sizeof(v));
	if (name[0] != '\0')
		snprintf(names[id], MOCK_NAME_MAX, "%s", name);
}

HANDLER(get_user_offsets)
{
	mc_put(reply, "user_offsets",
	    vec6_list((const double (*)[6])m->st.user_offsets, MOCK_USERS));
}

/* The offset comes as "userffset" (sic, the document's set_user_offsets
   section); "useroffset" is taken too, and logged as tolerated. */
HANDLER(set_user_offsets)
{
	set_frame(reply, req, mc_alias(m, req, reply, "userffset",
	    "useroffset"),
	    m->st.user_offsets, m->st.user_names);
}

HANDLER(get_curr_user_offset)
{
	mc_put_vec(reply, "user_offset", m->st.user_offsets[m->st.user_id], 6);
}

HANDLER(set_user_id)
{
	int id;

	if (mc_req_int(req, reply, "user_frame_id", REQ, 0, MOCK_USERS - 1,
	    &id) == 0)
		m->st.user_id = id;
}

HANDLER(get_curr_user_id)
{
	cJSON_AddNumberToObject(reply, "id", m->st.user_id);
}

HANDLER(set_tool_id)
{
	int id;

	if (mc_req_int(req, reply, "tool_id", REQ, 0, MOCK_TOOLS - 1, &id) == 0)
		m->st.tool_id = id;
}

HANDLER(get_curr_tool_id)
{
	cJSON_AddNumberToObject(reply, "id", m->st.tool_id);
}

HANDLER(set_tool_offsets)
{
	set_frame(reply, req, "tooloffset", m->st.tool_offsets,
	    m->st.tool_names);
}

HANDLER(get_tool_offsets)
{
	mc_put(reply, "tool_offsets",
	    vec6_list((const double (*)[6])m->st.tool_offsets, MOCK_TOOLS));
}

HANDLER(get_curr_tool_offset)
{
	mc_put_vec(reply, "tool_offset", m->st.tool_offsets[m->st.tool_id], 6);
}

HANDLER(set_payload)
{
	double mass, c[3];

	if (mc_req_num(req, reply, "mass", REQ, 0.0, 1000.0, &mass) == -1)
		return;
	if (mc_member(req, "centroid") != NULL) {
		if (mc_req_vec(req, reply, "centroid", 3, c) == -1)
			return;
		memcpy(m->st.payload_centroid, c, sizeof(c));
	}
	m->st.payload_mass = mass;
}

HANDLER(get_payload)
{
	mc_put_vec(reply, "centroid", m->st.payload_centroid, 3);
	mc_put_float(reply, "mass", m->st.payload_mass);
}

/* --- positions ---------------------------------------------------------- */

HANDLER(get_joint_pos)
{
	mc_put_vec(reply, "joint_pos", m->st.joint_cmd, 6);
}

HANDLER(get_actual_joint_pos)
{
	mc_put_vec(reply, "position", m->st.joint, 6);
}

HANDLER(get_tcp_pos)
{
	double p[6];

	mock_tcp_pose(m, m->st.joint_cmd, p);
	mc_put_vec(reply, "tcp_pos", p, 6);
}

HANDLER(get_actual_tcp_pos)
{
	double p[6];

	mock_tcp_pose(m, m->st.joint, p);
	mc_put_vec(reply, "position", p, 6);
}

HANDLER(rapid_rate)
{
	double r;

	if (mc_req_num(req, reply, "rate_value", REQ, 0.0, 1.0, &r) == 0)
		m->st.rapidrate = r;
}

HANDLER(get_rapid_rate)
{
	mc_put_float(reply, "value", m->st.rapidrate);
}

/* The mock's soft limit is +-360 degrees on every joint (see jogging). */
HANDLER(is_on_limit)
{
	cJSON_AddNumberToObject(reply, "on_limit",
	    mc_max_abs(m->st.joint_cmd, 6) >= 360.0 - 1e-9 ? 1 : 0);
}

HANDLER(emergency_stop_status)
{
	cJSON_AddNumberToObject(reply, "emergency_stop", m->st.estop ? 1 : 0);
}

HANDLER(set_motion_planner)
{
	static const struct field f[] = {
		{"type", F_INT, 0, -1, 1, false},
	};

	mc_store(m, req, reply, "motion_planner", "{\"type\": 1}", FIELDS(f));
}
