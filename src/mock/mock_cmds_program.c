/*
 * mock_cmds_program.c: the mock's handlers of programs (load, play, pause,
 * resume, stop, state, user variables), of safety and the kinematics
 * commands (protective stop, collision sensitivity, clear_error,
 * kine_forward, kine_inverse), and of trajectory recording and its files.
 */
#include <math.h>
#include <string.h>

#include "mock_cmds.h"

/* --- programs ----------------------------------------------------------- */

HANDLER(load_program)
{
	const char *name, *msg = NULL;

	if ((name = mc_req_str(req, reply, "programName", NULL,
	    sizeof(m->st.program) - 1)) == NULL)
		return;
	if (mock_program_load(m, name, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(get_loaded_program)
{
	if (m->st.program[0] == '\0')
		mc_refuse(reply, "no program loaded");
	else
		cJSON_AddStringToObject(reply, "programName", m->st.program);
}

HANDLER(play_program)
{
	const char *msg = NULL;

	if (m->st.servo_mode) {
		mc_refuse(reply, "robot is in servo move mode");
		return;
	}
	if (m->st.drag_mode) {
		mc_refuse(reply, "robot is in drag mode");
		return;
	}
	if (mock_program_play(m, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(pause_program)
{
	const char *msg = NULL;

	if (mock_program_pause(m, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(resume_program)
{
	const char *msg = NULL;

	if (mock_program_resume(m, &msg) == -1)
		mc_model_fail(reply, msg);
}

/* Stops the program and any motion, running or not. */
HANDLER(stop_program)
{
	mock_program_stop(m);
}

static const char *
program_state(const struct mock_state *st)
{
	switch (st->interp_state) {
	case JAKA_INTERP_PAUSED:
		return "paused";
	case JAKA_INTERP_RUNNING:
		return "running";
	default:
		return "idle";
	}
}

HANDLER(get_program_state)
{
	cJSON_AddStringToObject(reply, "programState", program_state(&m->st));
}

#define VARS_DEF "{\"test\": {\"type\": 0, \"value\": 10.0}}"

HANDLER(query_user_defined_variable)
{
	const char *alias;
	const cJSON *v;
	cJSON *g;

	if ((alias = mc_req_str(req, reply, "alias", NULL, 0)) == NULL ||
	    (g = mc_group(m, reply, "variables", VARS_DEF)) == NULL)
		return;
	if ((v = mc_member(g, alias)) == NULL) {
		mc_refuse(reply, "no such variable");
		return;
	}
	cJSON_AddStringToObject(reply, "alias", alias);
	mc_put(reply, "type", cJSON_Duplicate(mc_member(v, "type"), 1));
	mc_put(reply, "value", cJSON_Duplicate(mc_member(v, "value"), 1));
}

/*
 * Changes an existing variable; a numeric one (type 0) takes a number or
 * a numeric string and keeps it as a number.
 */
HANDLER(modify_user_defined_variable)
{
	const cJSON *val = mc_member(req, "value");
	const char *alias;
	double d, cur;
	cJSON *g, *v;
	int type;

	if ((alias = mc_req_str(req, reply, "alias", NULL, 0)) == NULL ||
	    (g = mc_group(m, reply, "variables", VARS_DEF)) == NULL)
		return;
	if ((v = cJSON_GetObjectItemCaseSensitive(g, alias)) == NULL) {
		mc_refuse(reply, "no such variable");
		return;
	}
	if (mc_json_num(mc_member(v, "type"), &cur) == -1)
		cur = 0.0;
	if (mc_req_int(req, reply, "type", cur, 0, 4, &type) == -1)
		return;
	if ((double)type != cur) {
		mc_refuse(reply, "variable has another type");
		return;
	}
	if (val == NULL) {
		mc_fail(reply, ERR_PARAM, "%s: missing value", mc_rname(reply));
		return;
	}
	if (type == 0) {
		if (mc_json_num(val, &d) == -1) {
			mc_fail(reply, ERR_PARAM, "%s: value is not a number",
			    mc_rname(reply));
			return;
		}
		mc_put_float(v, "value", d);
	} else
		mc_put(v, "value", cJSON_Duplicate(val, 1));
}

HANDLER(get_current_line)
{
	cJSON_AddNumberToObject(reply, "current_line", m->st.current_line);
}

HANDLER(get_program_info)
{
	const struct mock_state *st = &m->st;

	cJSON_AddNumberToObject(reply, "current_line", st->current_line);
	cJSON_AddStringToObject(reply, "programName", st->program);
	cJSON_AddStringToObject(reply, "programState", program_state(st));
	cJSON_AddNumberToObject(reply, "motion_line", st->motion_line);
}

/* --- safety and kinematics ---------------------------------------------- */

HANDLER(protective_stop_status)
{
	cJSON_AddStringToObject(reply, "protective_stop",
	    m->st.protective_stop ? "1" : "0");
}

HANDLER(set_clsn_sensitivity)
{
	int level;

	if (mc_req_int(req, reply, "sensitivityVal", REQ, 0, 7, &level) == 0)
		m->st.clsn_level = level;
}

HANDLER(get_clsn_sensitivity)
{
	cJSON_AddNumberToObject(reply, "sensitivityLevel", m->st.clsn_level);
}

HANDLER(clear_error)
{
	mock_clear_error(m);
}

/* In the current tool and user frames, as the model reports poses. */
HANDLER(kine_forward)
{
	double j[6], p[6];

	if (mc_req_vec6(req, reply, "jointPosition", j) == -1)
		return;
	mock_tcp_pose(m, j, p);
	mc_put_vec(reply, "cartPosition", p, 6);
}

/* The reference joints default to the commanded ones. */
HANDLER(kine_inverse)
{
	double ref[6], p[6], j[6];

	if (mc_req_vec6(req, reply, "cartPosition", p) == -1)
		return;
	if (mc_member(req, "jointPosition") == NULL)
		memcpy(ref, m->st.joint_cmd, sizeof(ref));
	else if (mc_req_vec6(req, reply, "jointPosition", ref) == -1)
		return;
	if (mc_pose_to_joints(m, p, ref, j) == -1) {
		mc_fail(reply, ERR_KINE,
		    "call kine_inverse failed: no solution");
		return;
	}
	mc_put_vec(reply, "jointPosition", j, 6);
}

/* --- trajectory recording ----------------------------------------------- */

#define TRAJ_CONFIG_DEF							\
	"{\"acc\": 100.0, \"vel\": 20.0, \"xyz_interval\": 0.1, "	\
	"\"rpy_interval\": 0.1}"

HANDLER(set_traj_config)
{
	static const struct field f[] = {
		{"acc", F_NUM, 0, 1e-6, BIG, false},
		{"vel", F_NUM, 0, 1e-6, BIG, false},
		{"xyz_interval", F_NUM, 0, 1e-6, BIG, false},
		{"rpy_interval", F_NUM, 0, 1e-6, BIG, false},
	};

	mc_store(m, req, reply, "traj_config", TRAJ_CONFIG_DEF, FIELDS(f));
}

HANDLER(get_traj_config)
{
	mc_show(m, reply, "traj_config", TRAJ_CONFIG_DEF);
}

#define TRAJ_SAMPLE_DEF "{\"sampleStatus\": 0, \"filename\": \"\"}"
#define TRAJ_FILES_DEF	"{\"trajTrackFileName\": [\"pythonTrack1\", \"test\"]}"

/* The recorded files' names, as a JSON array in the settings. */
static cJSON *
traj_files(struct mock *m, cJSON *reply)
{
	cJSON *g = mc_group(m, reply, "traj_files", TRAJ_FILES_DEF);

	return g != NULL ? cJSON_GetObjectItemCaseSensitive(g,
	    "trajTrackFileName") : NULL;
}

/* Index of file name in the list, or -1. */
static int
traj_find(const cJSON *files, const char *name)
{
	const cJSON *e;
	int i = 0;

	cJSON_ArrayForEach(e, files) {
		if (cJSON_IsString(e) && strcmp(e->valuestring, name) == 0)
			return i;
		i++;
	}
	return -1;
}

/* Mode 1 starts recording into filename; 0 stops and keeps the file. */
HANDLER(set_traj_sample_mode)
{
	const char *name;
	cJSON *g, *files;
	int mode;

	if (mc_req_int(req, reply, "mode", REQ, 0, 1, &mode) == -1 ||
	    (name = mc_req_str(req, reply, "filename", mode ? NULL : "",
	    100)) == NULL ||
	    (g = mc_group(m, reply, "traj_sample", TRAJ_SAMPLE_DEF)) == NULL ||
	    (files = traj_files(m, reply)) == NULL)
		return;
	if (mode == 1) {
		if (name[0] == '\0') {
			mc_fail(reply, ERR_PARAM, "%s: filename is empty",
			    mc_rname(reply));
			return;
		}
		if (mc_gnum(m, reply, "traj_sample", TRAJ_SAMPLE_DEF,
		    "sampleStatus", 0.0) != 0.0) {
			mc_refuse(reply, "already recording");
			return;
		}
		mc_put_num(g, "sampleStatus", 1);
		mc_put(g, "filename", cJSON_CreateString(name));
		return;
	}
	if (mc_gnum(m, reply, "traj_sample", TRAJ_SAMPLE_DEF, "sampleStatus",
	    0.0) != 0.0) {
		name = cJSON_GetStringValue(mc_member(g, "filename"));
		if (name != NULL && name[0] != '\0' &&
		    traj_find(files, name) == -1)
			cJSON_AddItemToArray(files, cJSON_CreateString(name));
	}
	mc_put_num(g, "sampleStatus", 0);
}

HANDLER(get_traj_sample_status)
{
	cJSON_AddNumberToObject(reply, "sampleStatus",
	    mc_gnum(m, reply, "traj_sample", TRAJ_SAMPLE_DEF, "sampleStatus",
	    0.0));
}

HANDLER(get_exist_traj_file_name)
{
	mc_show(m, reply, "traj_files", TRAJ_FILES_DEF);
}

HANDLER(rename_traj_file_name)
{
	const char *src, *dest;
	cJSON *files;
	int i;

	if ((src = mc_req_str(req, reply, "src", NULL, 0)) == NULL ||
	    (dest = mc_req_str(req, reply, "dest", NULL, 100)) == NULL ||
	    (files = traj_files(m, reply)) == NULL)
		return;
	if ((i = traj_find(files, src)) == -1) {
		mc_refuse(reply, "no such trajectory file");
		return;
	}
	if (dest[0] == '\0' || traj_find(files, dest) != -1) {
		mc_refuse(reply, "destination name is empty or taken");
		return;
	}
	cJSON_ReplaceItemInArray(files, i, cJSON_CreateString(dest));
}

/* The file name of a trajectory command: "fileName", or "filename". */
static const char *
traj_arg(const cJSON *req, cJSON *reply, cJSON *files, int *i)
{
	const char *name;

	name = mc_req_str(req, reply, mc_member(req, "fileName") == NULL &&
	    mc_member(req, "filename") != NULL ? "filename" : "fileName",
	    NULL, 0);
	if (name == NULL)
		return NULL;
	if ((*i = traj_find(files, name)) == -1) {
		mc_refuse(reply, "no such trajectory file");
		return NULL;
	}
	return name;
}

HANDLER(remove_traj_file)
{
	cJSON *files;
	int i;

	if ((files = traj_files(m, reply)) != NULL &&
	    traj_arg(req, reply, files, &i) != NULL)
		cJSON_DeleteItemFromArray(files, i);
}

/* Makes a program of the file; the mock keeps nothing of it. */
HANDLER(generate_traj_exe_file)
{
	cJSON *files;
	int i;

	if ((files = traj_files(m, reply)) != NULL)
		traj_arg(req, reply, files, &i);
}
