/*
 * mock_cmds_motion.c: the mock's handlers of planned motions (jog,
 * joint_move, end_move, moveL, movc, get_motion_state), of servo move mode
 * (servo_move, servo_j, servo_p, the servo filter) and of drag mode.
 */
#include <math.h>
#include <string.h>

#include "mock_cmds.h"

/* --- motion commands ---------------------------------------------------- */

HANDLER(jog)
{
	int mode, coord, axis;
	double vel = 0.0, pos = 0.0;
	const char *msg = NULL;

	if (mc_req_int(req, reply, "jog_mode", REQ, 0, 3, &mode) == -1 ||
	    mc_req_int(req, reply, "coord_map", REQ, 0, 2, &coord) == -1 ||
	    mc_req_int(req, reply, "jnum", REQ, 0, 5, &axis) == -1)
		return;
	if (mode >= 1 &&
	    mc_req_num(req, reply, "jogvel", REQ, -BIG, BIG, &vel) == -1)
		return;
	if (mode >= 2 &&
	    mc_req_num(req, reply, "poscmd", REQ, -BIG, BIG, &pos) == -1)
		return;
	/* Stopping a jog is always accepted. */
	if (mode != 0 && mc_motion_gate(m, reply) == -1)
		return;
	if (mode == 1 && m->st.jog_vel[axis] != 0.0) {
		mc_refuse(reply, "axis is jogging: stop it first");
		return;
	}
	if (mode == 1 && vel == 0.0) {
		mc_fail(reply, ERR_PARAM, "jog: jogvel must not be 0");
		return;
	}
	if (mock_jog(m, mode, coord, axis, vel, pos, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(joint_move)
{
	double jp[6], target[6], speed;
	int rel, line, i;

	if (mc_req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    mc_req_vec6(req, reply, "jointPosition", jp) == -1 ||
	    mc_req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    mc_motion_opts(req, reply, &line) == -1 ||
	    mc_motion_gate(m, reply) == -1)
		return;
	mc_plan_start(m, target);
	for (i = 0; i < 6; i++)
		target[i] = rel ? target[i] + jp[i] : jp[i];
	mc_queue_joint(m, req, reply, target, speed, line);
}

/* end_move: to a Cartesian pose by a joint move; speed is in deg/s. */
HANDLER(end_move)
{
	double pose[6], speed;
	int line;

	if (mc_req_vec6(req, reply, "endPosition", pose) == -1 ||
	    mc_req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    mc_motion_opts(req, reply, &line) == -1 ||
	    mc_motion_gate(m, reply) == -1)
		return;
	mc_queue_pose(m, req, reply, pose, speed, line);
}

/*
 * moveL: the mock does not move in a straight line; it moves to the end
 * pose at the joint speed that makes the move last as long as the line
 * would at the commanded mm/s (see mc_cart_to_joint_speed).
 */
HANDLER(moveL)
{
	double cp[6], ja[6], jb[6], pa[6], pb[6], speed, ori_vel, ori_acc;
	int rel, line, i;

	if (mc_req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    mc_req_vec6(req, reply, "cartPosition", cp) == -1 ||
	    mc_req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    mc_req_num(req, reply, "ori_vel", 180.0, 1e-6, BIG,
	    &ori_vel) == -1 ||
	    mc_req_num(req, reply, "ori_acc", 720.0, 0.0, BIG,
	    &ori_acc) == -1 ||
	    mc_motion_opts(req, reply, &line) == -1 ||
	    mc_motion_gate(m, reply) == -1)
		return;
	mc_plan_start(m, ja);
	mock_tcp_pose(m, ja, pa);
	for (i = 0; i < 6; i++)
		pb[i] = rel ? pa[i] + cp[i] : cp[i];
	if (mc_pose_to_joints(m, pb, ja, jb) == -1) {
		mc_refuse(reply, "target pose is out of reach");
		return;
	}
	mc_queue_pose(m, req, reply, pb,
	    mc_cart_to_joint_speed(pa, pb, ja, jb, mc_dist3(pa, pb), speed,
	    ori_vel), line);
}

/*
 * movc: like moveL, to pos_end, timed by the length of the two chords
 * through pos_mid. Three points on one line define no arc and fail.
 */
HANDLER(movc)
{
	double mid[6], end[6], ja[6], jb[6], pa[6], pm[6], pb[6];
	double a[3], b[3], c[3], speed, d;
	int rel, line, i;

	if (mc_req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    mc_req_vec6(req, reply, "pos_mid", mid) == -1 ||
	    mc_req_vec6(req, reply, "pos_end", end) == -1 ||
	    mc_req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    mc_req_num(req, reply, "circle_mode", 0.0, -BIG, BIG, &d) == -1 ||
	    mc_req_num(req, reply, "circle_cnt", 0.0, 0.0, BIG, &d) == -1 ||
	    mc_motion_opts(req, reply, &line) == -1 ||
	    mc_motion_gate(m, reply) == -1)
		return;
	mc_plan_start(m, ja);
	mock_tcp_pose(m, ja, pa);
	for (i = 0; i < 6; i++) {
		pm[i] = rel ? pa[i] + mid[i] : mid[i];
		pb[i] = rel ? pa[i] + end[i] : end[i];
	}
	for (i = 0; i < 3; i++) {
		a[i] = pm[i] - pa[i];
		b[i] = pb[i] - pa[i];
	}
	c[0] = a[1] * b[2] - a[2] * b[1];
	c[1] = a[2] * b[0] - a[0] * b[2];
	c[2] = a[0] * b[1] - a[1] * b[0];
	d = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
	if (mc_dist3(pa, pm) < 1e-6 || mc_dist3(pm, pb) < 1e-6 ||
	    (mc_dist3(pa, pb) > 1e-6 &&
	    d <= 1e-6 * mc_dist3(pa, pm) * mc_dist3(pa, pb))) {
		mc_refuse(reply, "the three points define no arc");
		return;
	}
	if (mc_pose_to_joints(m, pb, ja, jb) == -1) {
		mc_refuse(reply, "target pose is out of reach");
		return;
	}
	mc_queue_pose(m, req, reply, pb,
	    mc_cart_to_joint_speed(pa, pb, ja, jb,
	    mc_dist3(pa, pm) + mc_dist3(pm, pb), speed, 0.0), line);
}

HANDLER(get_motion_state)
{
	const struct mock_state *st = &m->st;

	cJSON_AddNumberToObject(reply, "queue", st->queue_len);
	cJSON_AddBoolToObject(reply, "queue_full",
	    st->queue_len >= MOCK_MOTION_QUEUE);
	cJSON_AddNumberToObject(reply, "active_queue",
	    mc_is_moving(st) ? 1 : 0);
	cJSON_AddBoolToObject(reply, "inpos", !mc_is_moving(st));
	cJSON_AddBoolToObject(reply, "paused", st->interp_state == JAKA_INTERP_PAUSED);
	cJSON_AddNumberToObject(reply, "err_add_line", 0);
	cJSON_AddNumberToObject(reply, "motion_line", st->motion_line);
}

/* --- servo mode --------------------------------------------------------- */

HANDLER(is_in_servomove)
{
	cJSON_AddBoolToObject(reply, "in_servomove", m->st.servo_mode);
}

/*
 * servo_move: relFlag 1 enters servo mode, 0 leaves it. Entering aborts
 * what the planner still has queued: servo commands own the arm.
 */
HANDLER(servo_move)
{
	double d;
	int on;

	if (mc_req_int(req, reply, "relFlag", REQ, 0, 1, &on) == -1 ||
	    mc_req_num(req, reply, "is_block", 0.0, 0.0, 1.0, &d) == -1)
		return;
	if (!on) {
		m->st.servo_mode = false;
		return;
	}
	if (mc_enabled_gate(m, reply) == -1)
		return;
	if (m->st.drag_mode) {
		mc_refuse(reply, "robot is in drag mode");
		return;
	}
	if (mc_program_active(&m->st)) {
		mc_refuse(reply, "a program is running");
		return;
	}
	mock_stop_motion(m);
	m->st.servo_mode = true;
}

/*
 * Puts the arm at a servo target at once (the mock's servo follows its
 * command exactly), unless a joint would pass the servo speed limit.
 */
static void
servo_apply(struct mock *m, cJSON *reply, const double target[6], int steps)
{
	struct mock_state *st = &m->st;
	double d[6];
	int i;

	for (i = 0; i < 6; i++)
		d[i] = target[i] - st->joint_cmd[i];
	if (mc_max_abs(d, 6) / (SERVO_CYCLE_S * steps) > SERVO_MAX_DEG_S) {
		mc_fail(reply, ERR_PARAM,
		    "%s: step exceeds the joint speed limit", mc_rname(reply));
		return;
	}
	if (mc_max_abs(target, 6) > 720.0) {
		mc_fail(reply, ERR_PARAM, "%s: target out of range",
		    mc_rname(reply));
		return;
	}
	memcpy(st->joint_cmd, target, sizeof(st->joint_cmd));
	memcpy(st->joint, target, sizeof(st->joint));
}

/* Whether servo commands are accepted; replies with an error if not. */
static int
servo_gate(struct mock *m, cJSON *reply)
{
	const char *why;

	if (!m->st.servo_mode) {
		/* The controller's words (port10001-replies.txt, servo_j;
		   servo_p's by analogy), its spelling included. */
		mc_fail(reply, ERR_SERVO, "%s command can only be excuted in "
		    "servo move mode", strcmp(mc_rname(reply), "servo_p") == 0 ?
		    "servop" : "servoj");
		return -1;
	}
	if ((why = mc_cannot_move(&m->st)) != NULL) {
		mc_refuse(reply, why);
		return -1;
	}
	return 0;
}

HANDLER(servo_j)
{
	double jp[6], target[6];
	int rel, steps, i;

	if (mc_req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    mc_req_vec6(req, reply, "jointPosition", jp) == -1 ||
	    mc_req_int(req, reply, "stepNum", 1.0, 1, 10000, &steps) == -1 ||
	    servo_gate(m, reply) == -1)
		return;
	for (i = 0; i < 6; i++)
		target[i] = rel ? m->st.joint_cmd[i] + jp[i] : jp[i];
	servo_apply(m, reply, target, steps);
}

/* The pose comes as "catPosition" (sic, the document's servo_p section);
   "cartPosition" is taken too, and logged as tolerated. */
HANDLER(servo_p)
{
	double cp[6], pose[6], target[6];
	int rel, steps, i;

	if (mc_req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    mc_req_vec6(req, reply, mc_alias(m, req, reply, "catPosition",
	    "cartPosition"), cp) == -1 ||
	    mc_req_int(req, reply, "stepNum", 1.0, 1, 10000, &steps) == -1 ||
	    servo_gate(m, reply) == -1)
		return;
	mock_tcp_pose(m, m->st.joint_cmd, pose);
	for (i = 0; i < 6; i++)
		pose[i] = rel ? pose[i] + cp[i] : cp[i];
	if (mc_pose_to_joints(m, pose, m->st.joint_cmd, target) == -1) {
		mc_refuse(reply, "target pose is out of reach");
		return;
	}
	servo_apply(m, reply, target, steps);
}

/* The filter is chosen out of servo mode; each type has its parameters. */
HANDLER(set_servo_move_filter)
{
	static const char *const params[6][7] = {
		{NULL},
		{"lpf_cf", NULL},
		{"nlf_max_vr", "nlf_max_ar", "nlf_max_jr", NULL},
		{"mmf_max_buf", "mmf_kp", "mmf_kv", "mmf_ka", NULL},
		{"nlf_max_vr", "nlf_max_ar", "nlf_max_jr", "nlf_max_vp",
		    "nlf_max_ap", "nlf_max_jp", NULL},
		{"mmf_max_buf", "mmf_kp", NULL},
	};
	double v[6];
	cJSON *g;
	int type, i;

	if (mc_req_int(req, reply, "filter_type", REQ, 0, 5, &type) == -1)
		return;
	for (i = 0; params[type][i] != NULL; i++)
		if (mc_req_num(req, reply, params[type][i], REQ, 0.0, BIG,
		    &v[i]) == -1)
			return;
	if (m->st.servo_mode) {
		mc_refuse(reply, "leave servo move mode to change the filter");
		return;
	}
	if ((g = mc_group(m, reply, "servo_filter", "{}")) == NULL)
		return;
	/* A new filter replaces the old one and all its parameters. */
	while (g->child != NULL)
		cJSON_DeleteItemFromArray(g, 0);
	mc_put_num(g, "filter_type", type);
	for (i = 0; params[type][i] != NULL; i++)
		mc_put_float(g, params[type][i], v[i]);
}

/* --- drag mode ---------------------------------------------------------- */

HANDLER(torque_control_enable)
{
	int on;

	if (mc_req_int(req, reply, "enable_flag", REQ, 0, 1, &on) == -1)
		return;
	if (on) {
		if (mc_enabled_gate(m, reply) == -1)
			return;
		if (m->st.servo_mode) {
			mc_refuse(reply, "robot is in servo move mode");
			return;
		}
		if (mc_is_moving(&m->st) || mc_program_active(&m->st)) {
			mc_refuse(reply, "robot is moving");
			return;
		}
	}
	m->st.drag_mode = on != 0;
}

HANDLER(get_drag_status)
{
	cJSON_AddBoolToObject(reply, "status", m->st.drag_mode);
}

#define DRAG_DEF							\
	"{\"advanced_mode_supported\": 1, \"mode\": 0, "		\
	"\"friction_compensation_ratio_servo\": "			\
	"[50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 0.0], "			\
	"\"friction_compensation_ratio_controller\": "			\
	"[0.333, 0.333, 0.333, 0.333, 0.333, 0.333, 0.333]}"

/* The six ratios land in the servo ratios, which carry a seventh 0. */
HANDLER(robot_set_drag_parameters)
{
	double r[7];
	cJSON *g;
	int mode, i;

	if (mc_req_int(req, reply, "mode", REQ, 0, 3, &mode) == -1 ||
	    mc_req_vec6(req, reply, "friction_compensation_ratio", r) == -1)
		return;
	for (i = 0; i < 6; i++)
		if (r[i] < 0.0 || r[i] > 150.0) {
			mc_fail(reply, ERR_PARAM, "%s: ratios must be 0..150",
			    mc_rname(reply));
			return;
		}
	r[6] = 0.0;
	if ((g = mc_group(m, reply, "drag_params", DRAG_DEF)) == NULL)
		return;
	mc_put_num(g, "mode", mode);
	mc_put_vec(g, "friction_compensation_ratio_servo", r, 7);
}

HANDLER(robot_get_drag_parameters)
{
	mc_show(m, reply, "drag_params", DRAG_DEF);
}
