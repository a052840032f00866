/*
 * mock_cmds_force.c: the mock's handlers of the force and torque sensor
 * commands: sensor setup and communication, payload identification,
 * soft limits, admittance, constant force and tool drive control, and the
 * compliance settings. Most only store their settings in a group for their
 * get_* twin.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mock_cmds.h"

/* --- force and torque sensors ------------------------------------------- */

HANDLER(get_ft_sensor_basic_info)
{
	mc_show(m, reply, "ft_sensors",
	    "{\"sensors\": [{\"id\": 1, \"sensor_model\": 10, "
	    "\"name\": \"Flange Sensor\", \"active\": 1, \"status\": 1}]}");
}

#define FT_RULES_DEF							\
	"{\"rules\": [{\"rule_id\": 0, \"active\": 1, "			\
	"\"sensor_id\": 1, "						\
	"\"torque_sensor_limit\": [10.0, 10.0, 10.0, 5.0, 5.0, 5.0]}, "	\
	"{\"rule_id\": 1, \"active\": 0, \"sensor_id\": 0, "		\
	"\"torque_sensor_limit\": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}, "	\
	"{\"rule_id\": 2, \"active\": 0, \"sensor_id\": 0, "		\
	"\"torque_sensor_limit\": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}]}"

/* Each rule replaces the members it names of the stored rule rule_id. */
HANDLER(set_ft_sensor_soft_limit_rules)
{
	static const struct field f[] = {
		{"sensor_id", F_INT, 0, 0, 16, true},
		{"active", F_INT, 0, 0, 1, true},
		{"torque_sensor_limit", F_VEC, 6, 0.0, BIG, true},
	};
	const cJSON *rules = mc_member(req, "rules"), *r;
	cJSON *g, *stored, *slot[3] = {NULL}, *v;
	int id;
	size_t i;

	if (!cJSON_IsArray(rules) || cJSON_GetArraySize(rules) == 0) {
		mc_fail(reply, ERR_PARAM, "%s: rules must be a non-empty array",
		    mc_rname(reply));
		return;
	}
	if ((g = mc_group(m, reply, "ft_rules", FT_RULES_DEF)) == NULL)
		return;
	stored = cJSON_GetObjectItemCaseSensitive(g, "rules");
	/* Check them all on copies first, then swap the copies in. */
	cJSON_ArrayForEach(r, rules) {
		if (!cJSON_IsObject(r)) {
			mc_fail(reply, ERR_PARAM,
			    "%s: each rule must be an object", mc_rname(reply));
			goto bad;
		}
		if (mc_req_int(r, reply, "rule_id", REQ, 0, 2, &id) == -1)
			goto bad;
		if (slot[id] == NULL &&
		    (slot[id] = cJSON_Duplicate(cJSON_GetArrayItem(stored, id),
		    1)) == NULL) {
			mc_oom(reply);
			goto bad;
		}
		for (i = 0; i < nitems(f); i++) {
			if (mc_field_value(r, reply, &f[i], &v) == -1)
				goto bad;
			if (v != NULL)
				mc_put(slot[id], f[i].name, v);
		}
	}
	for (id = 0; id < 3; id++)
		if (slot[id] != NULL)
			cJSON_ReplaceItemInArray(stored, id, slot[id]);
	return;
bad:
	for (id = 0; id < 3; id++)
		cJSON_Delete(slot[id]);
}

HANDLER(get_ft_sensor_soft_limit_rules)
{
	mc_show(m, reply, "ft_rules", FT_RULES_DEF);
}

/* Sensor models 1..6, or 10 for the one built into the flange. */
HANDLER(set_torsenosr_brand)
{
	static const struct field f[] = {
		{"sensor_brand", F_INT, 0, 1, 10, false},
	};
	int b;

	if (mc_req_int(req, reply, "sensor_brand", REQ, 1, 10, &b) == -1)
		return;
	if (b > 6 && b != 10) {
		mc_fail(reply, ERR_PARAM, "%s: sensor_brand must be 1..6 or 10",
		    mc_rname(reply));
		return;
	}
	mc_store(m, req, reply, "torsensor_brand", "{\"sensor_brand\": 1}",
	    FIELDS(f));
}

HANDLER(get_torsenosr_brand)
{
	mc_show(m, reply, "torsensor_brand", "{\"sensor_brand\": 1}");
}

#define IDENT_DEF							\
	"{\"identify_status\": 1, \"mass\": 0, \"centroid\": [0, 0, 0]}"

/*
 * Identification finishes at once in the mock: the result is the payload
 * the robot carries (set_payload). Status 0 means a result is ready.
 */
HANDLER(start_torq_sensor_payload_identify)
{
	double j[6];
	cJSON *g;

	if (mc_req_vec6(req, reply, "jointPosition", j) == -1 ||
	    mc_motion_gate(m, reply) == -1 ||
	    (g = mc_group(m, reply, "payload_identify", IDENT_DEF)) == NULL)
		return;
	mc_put_num(g, "identify_status", 0);
	mc_put_float(g, "mass", m->st.payload_mass);
	mc_put_vec(g, "centroid", m->st.payload_centroid, 3);
}

HANDLER(get_torq_sensor_identify_staus)
{
	cJSON_AddNumberToObject(reply, "identify_status",
	    mc_gnum(m, reply, "payload_identify", IDENT_DEF, "identify_status",
	    1.0));
}

HANDLER(get_torq_sensor_payload_identify_result)
{
	cJSON *g = mc_group(m, reply, "payload_identify", IDENT_DEF);

	if (g == NULL)
		return;
	mc_put(reply, "centroid", cJSON_Duplicate(mc_member(g, "centroid"), 1));
	mc_put(reply, "mass", cJSON_Duplicate(mc_member(g, "mass"), 1));
}

#define TOOL_PAYLOAD_DEF						\
	"{\"payload_id\": 0, \"mass\": 0.0, \"payload\": [0.0, 0.0, 0.0]}"

HANDLER(set_tool_payload)
{
	static const struct field f[] = {
		{"payload_id", F_INT, 0, 0, 15, false},
	};
	char name[32];
	int id;

	if (mc_req_int(req, reply, "sensor_id", REQ, 0, 16, &id) == -1)
		return;
	snprintf(name, sizeof(name), "tool_payload.%d", id);
	mc_store(m, req, reply, name, TOOL_PAYLOAD_DEF, FIELDS(f));
}

HANDLER(get_tool_payload)
{
	char name[32];
	int id;

	if (mc_req_int(req, reply, "sensor_id", 1.0, 0, 16, &id) == -1)
		return;
	snprintf(name, sizeof(name), "tool_payload.%d", id);
	mc_show(m, reply, name, TOOL_PAYLOAD_DEF);
}

HANDLER(set_cst_force_ctrl_frame)
{
	static const struct field f[] = {
		{"cstForceFrame", F_INT, 0, 0, 1, false},
	};

	mc_store(m, req, reply, "cst_force_frame", "{\"cstForceFrame\": 1}",
	    FIELDS(f));
}

HANDLER(get_cst_force_ctrl_frame)
{
	mc_show(m, reply, "cst_force_frame", "{\"cstForceFrame\": 1}");
}

#define ADMIT_DEF							\
	"{\"admitConfig\": [[0, 5.0, 0.0, 0.0, 0], "			\
	"[0, 5.0, 0.0, 0.0, 0], [1, 25.0, 0.0, 5.0, 0], "		\
	"[0, 0.20000000298023224, 0.0, 0.0, 0], "			\
	"[0, 0.20000000298023224, 0.0, 0.0, 0], "			\
	"[0, 0.20000000298023224, 0.0, 0.0, 0]]}"

/*
 * Updates one row of a per-axis table (rows of numbers): the members
 * named in keys go to the row's columns; absent ones stay.
 */
static void
set_axis_row(struct mock *m, const cJSON *req, cJSON *reply,
    const char *name, const char *defs, const char *table,
    const char *const *keys, int n)
{
	double v[8], d;
	cJSON *g, *rows, *row, *nrow, *e;
	int axis, i;

	if (mc_req_int(req, reply, "axis", REQ, 0, 5, &axis) == -1 ||
	    (g = mc_group(m, reply, name, defs)) == NULL)
		return;
	rows = cJSON_GetObjectItemCaseSensitive(g, table);
	row = cJSON_GetArrayItem(rows, axis);
	for (i = 0; i < n && i < 8; i++) {
		if (mc_json_num(cJSON_GetArrayItem(row, i), &d) == -1)
			d = 0.0;
		if (mc_req_num(req, reply, keys[i], d, -BIG, BIG, &v[i]) == -1)
			return;
	}
	if (strcmp(keys[0], "opt") == 0 && v[0] != 0.0 && v[0] != 1.0) {
		mc_fail(reply, ERR_PARAM, "%s: opt must be 0 or 1",
		    mc_rname(reply));
		return;
	}
	/* Each column keeps its form: admitConfig rows mix ints and floats. */
	if ((nrow = cJSON_CreateArray()) == NULL) {
		mc_oom(reply);
		return;
	}
	for (i = 0; i < n && i < 8; i++) {
		e = json_wire_is_float(cJSON_GetArrayItem(row, i)) ?
		    json_wire_float_item(v[i]) : cJSON_CreateNumber(v[i]);
		if (e == NULL || !cJSON_AddItemToArray(nrow, e)) {
			cJSON_Delete(e);
			cJSON_Delete(nrow);
			mc_oom(reply);
			return;
		}
	}
	if (!cJSON_ReplaceItemInArray(rows, axis, nrow))
		cJSON_Delete(nrow);
}

HANDLER(set_admit_ctrl_config)
{
	static const char *const keys[] = {
		"opt", "ftUser", "ftReboundFK", "ftConstant", "ftNnormalTrack",
	};

	set_axis_row(m, req, reply, "admit_config", ADMIT_DEF, "admitConfig",
	    keys, (int)nitems(keys));
}

HANDLER(get_admit_ctrl_config)
{
	mc_show(m, reply, "admit_config", ADMIT_DEF);
}

HANDLER(set_torque_sensor_mode)
{
	static const struct field f[] = {
		{"sensor_mode", F_INT, 0, 0, 1, false},
	};

	mc_store(m, req, reply, "torque_sensor_mode", "{\"sensor_mode\": 1}",
	    FIELDS(f));
}

#define TOOL_DRIVE_STAT_DEF "{\"enable_flag\": 0, \"drive_stat\": 0}"

/* Tool drive needs an enabled robot and a sensor that is on. */
HANDLER(enable_tool_drive)
{
	cJSON *g;
	int on;

	if (mc_req_int(req, reply, "enable_flag", REQ, 0, 1, &on) == -1)
		return;
	if (on && (mc_enabled_gate(m, reply) == -1))
		return;
	if (on && mc_gnum(m, reply, "torque_sensor_mode",
	    "{\"sensor_mode\": 1}", "sensor_mode", 1.0) == 0.0) {
		mc_refuse(reply, "torque sensor is off");
		return;
	}
	if ((g = mc_group(m, reply, "tool_drive_stat", TOOL_DRIVE_STAT_DEF)) !=
	    NULL)
		mc_put_num(g, "enable_flag", on);
}

#define COMPLIANT_DEF "{\"compliance_type\": 0, \"sensor_compensation\": 1}"

HANDLER(get_compliant_type)
{
	mc_show(m, reply, "compliant_type", COMPLIANT_DEF);
}

HANDLER(set_compliant_type)
{
	static const struct field f[] = {
		{"sensor_compensation", F_INT, 0, 0, 1, false},
		{"compliance_type", F_INT, 0, 0, 2, false},
	};

	mc_store(m, req, reply, "compliant_type", COMPLIANT_DEF, FIELDS(f));
}

HANDLER(get_torque_sensor_mode)
{
	double d;

	if (mc_req_num(req, reply, "sensor_id", 1.0, 0.0, 16.0, &d) == 0)
		mc_show(m, reply, "torque_sensor_mode", "{\"sensor_mode\": 1}");
}

#define TORQUE_COMM_DEF							\
	"{\"ip_addr\": \"192.168.2.228\", \"type\": 0, \"port\": 49152}"

HANDLER(set_torque_sensor_comm)
{
	static const struct field f[] = {
		{"type", F_INT, 0, 0, 1, false},
		{"ip_addr", F_STR, 45, 0, 0, true},
		{"port", F_INT, 0, 0, 65535, true},
	};

	mc_store(m, req, reply, "torque_sensor_comm", TORQUE_COMM_DEF,
	    FIELDS(f));
}

HANDLER(get_torque_sensor_comm)
{
	mc_show(m, reply, "torque_sensor_comm", TORQUE_COMM_DEF);
}

HANDLER(set_torque_sensor_filter)
{
	static const struct field f[] = {
		{"torqueSensorFilter", F_NUM, 0, 0.0, 10000.0, false},
	};

	mc_store(m, req, reply, "torque_sensor_filter",
	    "{\"torqueSensorFilter\": 1.0}", FIELDS(f));
}

HANDLER(get_torque_sensor_filter)
{
	mc_show(m, reply, "torque_sensor_filter",
	    "{\"torqueSensorFilter\": 1.0}");
}

#define CST_STAT_DEF "{\"cst_force_ctrl_stat\": 0}"

/* Ends constant force and speed compliance (tool drive stays). */
HANDLER(disable_force_control)
{
	cJSON *g;

	if ((g = mc_group(m, reply, "compliant_type", COMPLIANT_DEF)) != NULL)
		mc_put_num(g, "compliance_type", 0);
	if ((g = mc_group(m, reply, "cst_force_stat", CST_STAT_DEF)) != NULL)
		mc_put_num(g, "cst_force_ctrl_stat", 0);
}

HANDLER(set_vel_compliant_ctrl)
{
	static const struct field f[] = {
		{"compliant_ctrl", F_VEC, 5, 0.0, BIG, false},
	};

	mc_store(m, req, reply, "vel_compliant", "{}", FIELDS(f));
}

HANDLER(set_compliance_condition)
{
	static const struct field f[] = {
		{"compliant_condition", F_VEC, 6, -BIG, BIG, false},
	};

	mc_store(m, req, reply, "compliance_condition", "{}", FIELDS(f));
}

#define SOFT_LIMIT_DEF							\
	"{\"torqueSensorSoftLimit\": {\"Fx\": 1.0, \"Fy\": 1.0, "	\
	"\"Fz\": 1.0, \"Mx\": 1.0, \"My\": 1.0, \"Mz\": 1.0}}"

/* Each of Fx .. Mz given replaces the stored limit. */
HANDLER(set_torque_sensor_soft_limit)
{
	static const char *const keys[] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
	const cJSON *lim = mc_member(req, "torqueSensorSoftLimit");
	double v[6];
	cJSON *g, *stored;
	size_t i;

	if (!cJSON_IsObject(lim)) {
		mc_fail(reply, ERR_PARAM, "%s: torqueSensorSoftLimit must be "
		    "an object", mc_rname(reply));
		return;
	}
	if ((g = mc_group(m, reply, "torque_soft_limit",
	    SOFT_LIMIT_DEF)) == NULL)
		return;
	stored = cJSON_GetObjectItemCaseSensitive(g, "torqueSensorSoftLimit");
	for (i = 0; i < 6; i++)
		if (mc_json_num(mc_member(stored, keys[i]), &v[i]) == -1 ||
		    mc_req_num(lim, reply, keys[i], v[i], 0.0, BIG,
		    &v[i]) == -1)
			return;
	for (i = 0; i < 6; i++)
		mc_put_float(stored, keys[i], v[i]);
}

HANDLER(get_torque_sensor_soft_limit)
{
	mc_show(m, reply, "torque_soft_limit", SOFT_LIMIT_DEF);
}

#define REF_POINT_DEF "{\"torque_ref_point\": [0.0, 0.0, 0.0]}"

HANDLER(set_torque_ref_point)
{
	static const struct field f[] = {
		{"torque_ref_point", F_VEC, 3, -BIG, BIG, false},
	};

	mc_store(m, req, reply, "torque_ref_point", REF_POINT_DEF, FIELDS(f));
}

HANDLER(get_torque_ref_point)
{
	mc_show(m, reply, "torque_ref_point", REF_POINT_DEF);
}

#define SENSITIVITY_DEF							\
	"{\"threshold\": [30.5, 1.6250000000000002], "			\
	"\"threshold_percent\": [0.3, 0.3, 0.3, 0.3, 0.3, 0.3]}"

HANDLER(set_end_sensor_sensitivity_threshold)
{
	static const struct field f[] = {
		{"threshold_percent", F_VEC, 6, 0.0, 1.0, false},
	};

	mc_store(m, req, reply, "end_sensitivity", SENSITIVITY_DEF, FIELDS(f));
}

HANDLER(get_end_sensor_sensitivity_threshold)
{
	mc_show(m, reply, "end_sensitivity", SENSITIVITY_DEF);
}

HANDLER(set_fusion_drive_sensitivity_level)
{
	static const struct field f[] = {
		{"sensitivity_level", F_INT, 0, 0, 5, false},
	};

	mc_store(m, req, reply, "fusion_drive", "{\"sensitivity_level\": 0}",
	    FIELDS(f));
}

HANDLER(get_fusion_drive_sensitivity_level)
{
	mc_show(m, reply, "fusion_drive", "{\"sensitivity_level\": 0}");
}

HANDLER(set_motion_limit_warning_range)
{
	static const struct field f[] = {
		{"range_level", F_INT, 0, 1, 5, false},
	};

	mc_store(m, req, reply, "motion_limit_warning", "{\"range_level\": 1}",
	    FIELDS(f));
}

HANDLER(get_motion_limit_warning_range)
{
	mc_show(m, reply, "motion_limit_warning", "{\"range_level\": 1}");
}

HANDLER(get_torque_sensor_data)
{
	double d;

	if (mc_req_num(req, reply, "type", 1.0, 1.0, 3.0, &d) == 0)
		mc_show(m, reply, "torque_sensor_data",
		    "{\"status\": 0, \"errcode\": 0, "
		    "\"data\": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}");
}

/* The mock's sensor reads zero already. */
HANDLER(zero_end_sensor)
{
}

HANDLER(set_force_stop_condition)
{
	static const struct field f[] = {
		{"opt", F_IVEC, 6, 0.0, 1.0, true},
		{"lowerlimiton", F_IVEC, 6, 0.0, 1.0, true},
		{"lowerlimit", F_VEC, 6, -BIG, BIG, true},
		{"upperlimiton", F_IVEC, 6, 0.0, 1.0, true},
		{"upperlimit", F_VEC, 6, -BIG, BIG, true},
	};

	mc_store(m, req, reply, "force_stop_condition", "{}", FIELDS(f));
}

#define SPEED_LIMIT_DEF "{\"angular_speed_limit\": 10.0, \"speed_limit\": 10.0}"

static const struct field speed_limit_f[] = {
	{"speed_limit", F_NUM, 0, 0.0, BIG, false},
	{"angular_speed_limit", F_NUM, 0, 0.0, BIG, false},
};

HANDLER(set_compliant_speed_limit)
{
	mc_store(m, req, reply, "compliant_speed_limit", SPEED_LIMIT_DEF,
	    FIELDS(speed_limit_f));
}

HANDLER(get_compliant_speed_limit)
{
	mc_show(m, reply, "compliant_speed_limit", SPEED_LIMIT_DEF);
}

#define TOOL_DRIVE_DEF							\
	"{\"force_ctrl_config\": [[1, 0.0, 100.0], "			\
	"[1, 0.30000001192092896, 0.0], "				\
	"[1, 0.30000001192092896, 0.0], "				\
	"[1, 0.30000001192092896, 0.0], "				\
	"[1, 0.30000001192092896, 0.0], "				\
	"[1, 0.30000001192092896, 0.0]]}"

HANDLER(set_tool_drive_config)
{
	static const char *const keys[] = {"opt", "rigidity", "rebound"};
	double r;

	if (mc_req_num(req, reply, "rigidity", 0.0, 0.0, 1.0, &r) == -1 ||
	    mc_req_num(req, reply, "rebound", 0.0, 0.0, BIG, &r) == -1)
		return;
	set_axis_row(m, req, reply, "tool_drive_config", TOOL_DRIVE_DEF,
	    "force_ctrl_config", keys, (int)nitems(keys));
}

HANDLER(get_tool_drive_config)
{
	mc_show(m, reply, "tool_drive_config", TOOL_DRIVE_DEF);
}

HANDLER(enable_cst_force_ctrl)
{
	cJSON *g;
	int on;

	if (mc_req_int(req, reply, "enable_flag", REQ, 0, 1, &on) == -1)
		return;
	if (on && mc_enabled_gate(m, reply) == -1)
		return;
	if ((g = mc_group(m, reply, "cst_force_stat", CST_STAT_DEF)) != NULL)
		mc_put_num(g, "cst_force_ctrl_stat", on);
}

#define CST_CONFIG_DEF							\
	"{\"config\": [[0, 0.0, 0.0, 0.0], [0, 0.0, 0.0, 0.0], "	\
	"[0, 0.0, 0.0, 0.0], [0, 0.0, 0.0, 0.0], [0, 0.0, 0.0, 0.0], "	\
	"[0, 0.0, 0.0, 0.0]]}"

HANDLER(set_cst_force_ctrl_config)
{
	static const char *const keys[] = {
		"opt", "ftDamping", "ftConstant", "ftReboundFK",
	};

	set_axis_row(m, req, reply, "cst_force_config", CST_CONFIG_DEF,
	    "config", keys, (int)nitems(keys));
}

/*
 * The controller's reply carries no fields beyond the usual three, so the
 * mock keeps what set_cst_force_ctrl_config stored to itself.
 */
HANDLER(get_cst_force_ctrl_config)
{
}

HANDLER(set_tool_drive_frame)
{
	static const struct field f[] = {
		{"toolDragFrame", F_INT, 0, 0, 1, false},
	};

	mc_store(m, req, reply, "tool_drive_frame", "{\"toolDragFrame\": 0}",
	    FIELDS(f));
}

HANDLER(get_tool_drive_frame)
{
	mc_show(m, reply, "tool_drive_frame", "{\"toolDragFrame\": 0}");
}

#define CST_TOL_DEF "{\"force_tol\": 0.0, \"torque_tol\": 0.0}"

HANDLER(set_cst_force_ctrl_tol)
{
	static const struct field f[] = {
		{"force_tol", F_NUM, 0, 0.0, BIG, false},
		{"torque_tol", F_NUM, 0, 0.0, BIG, false},
	};

	mc_store(m, req, reply, "cst_force_tol", CST_TOL_DEF, FIELDS(f));
}

HANDLER(get_cst_force_ctrl_tol)
{
	mc_show(m, reply, "cst_force_tol", CST_TOL_DEF);
}

HANDLER(set_approach_speed_limit)
{
	mc_store(m, req, reply, "approach_speed_limit", SPEED_LIMIT_DEF,
	    FIELDS(speed_limit_f));
}

HANDLER(get_approach_speed_limit)
{
	mc_show(m, reply, "approach_speed_limit", SPEED_LIMIT_DEF);
}

HANDLER(get_tool_drive_stat)
{
	mc_show(m, reply, "tool_drive_stat", TOOL_DRIVE_STAT_DEF);
}

HANDLER(get_cst_force_ctrl_stat)
{
	mc_show(m, reply, "cst_force_stat", CST_STAT_DEF);
}
