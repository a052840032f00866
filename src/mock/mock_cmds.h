/*
 * mock_cmds.h: what the mock's command files share (mock_cmds.c, the table,
 * and mock_cmds_*.c, the handlers and their helpers): the errorCode values
 * and limits, the HANDLER macro every handler is defined with, the fields a
 * set_* command stores, the prototypes of the helpers (mock_cmds_util.c,
 * prefix mc_) and of every handler (mock_cmd_<cmdName>). Not for the
 * daemon nor for the rest of the mock.
 */
#ifndef JB_MOCK_CMDS_H
#define JB_MOCK_CMDS_H

#include <math.h>

#include "json_wire.h"
#include "mock_int.h"

#define nitems(a) (sizeof(a) / sizeof((a)[0]))

/* errorCode values of failed commands. */
#define ERR_PARAM 1	/* a parameter is missing, mistyped or out of range */
#define ERR_STATE 2	/* refused in the robot's current state */
#define ERR_SERVO (-1)	/* servo_j/servo_p outside servo move mode */
#define ERR_KINE  (-4)	/* no inverse kinematics solution */

/* The "default" of a request member that must be present. */
#define REQ NAN

/* The controller's servo cycle, and the joint speed servo steps may reach. */
#define SERVO_CYCLE_S	0.008
#define SERVO_MAX_DEG_S 180.0

/* Slowest and fastest joint speed a Cartesian move is converted to. */
#define CART_MIN_DEG_S 0.01
#define CART_MAX_DEG_S 180.0

/* Defines the handler of cmdName name; "HANDLER(name);" declares it. */
#define HANDLER(name)							\
	void mock_cmd_##name(struct mock *m __attribute__((unused)),	\
	    const cJSON *req __attribute__((unused)),			\
	    cJSON *reply __attribute__((unused)))

/* The kinds of request member a set_* command stores. Numbers and
   vectors are stored as floats (90.0 on the wire), F_INT and F_IVEC
   (flags, levels) as integers. */
enum fkind { F_NUM, F_INT, F_STR, F_VEC, F_IVEC, F_OBJ };

/* One request member a set_* command stores, and what it may hold. */
struct field {
	const char *name;
	enum fkind kind;
	int len;		/* F_VEC, F_IVEC: elements (<= 16); F_STR:
				   longest */
	double min, max;	/* F_NUM, F_INT, and vector elements */
	bool optional;		/* may be left out: the old value stays */
};

#define FIELDS(a) a, nitems(a)
#define BIG	  1e9

/*
 * mock_cmds_util.c: the shared helpers (see there).
 */

/* replies */
const char *mc_rname(const cJSON *reply);
void mc_put(cJSON *o, const char *k, cJSON *v);
void mc_put_num(cJSON *o, const char *k, double v);
void mc_put_float(cJSON *o, const char *k, double v);
void mc_put_vec(cJSON *o, const char *k, const double *v, int n);
void mc_fail(cJSON *reply, int code, const char *fmt, ...)
    __attribute__((__format__(__printf__, 3, 4)));
void mc_refuse(cJSON *reply, const char *why);
void mc_model_fail(cJSON *reply, const char *msg);
void mc_oom(cJSON *reply);

/* request members */
const cJSON *mc_member(const cJSON *req, const char *k);
const char *mc_alias(struct mock *m, const cJSON *req, const cJSON *reply,
    const char *doc_key, const char *alt_key);
int mc_json_num(const cJSON *v, double *out);
int mc_req_num(const cJSON *req, cJSON *reply, const char *k, double def,
    double min, double max, double *out);
int mc_req_int(const cJSON *req, cJSON *reply, const char *k, double def,
    int min, int max, int *out);
int mc_req_vec(const cJSON *req, cJSON *reply, const char *k, int n,
    double *out);
int mc_req_vec6(const cJSON *req, cJSON *reply, const char *k, double out[6]);
const char *mc_req_str(const cJSON *req, cJSON *reply, const char *k,
    const char *def, size_t max);

/* settings groups */
cJSON *mc_group(struct mock *m, cJSON *reply, const char *name,
    const char *defs);
void mc_show(struct mock *m, cJSON *reply, const char *name, const char *defs);
double mc_gnum(struct mock *m, cJSON *reply, const char *name, const char *defs,
    const char *k, double def);
int mc_field_value(const cJSON *req, cJSON *reply, const struct field *f,
    cJSON **out);
int mc_store(struct mock *m, const cJSON *req, cJSON *reply, const char *name,
    const char *defs, const struct field *f, size_t n);

/* state */
bool mc_is_moving(const struct mock_state *st);
bool mc_program_active(const struct mock_state *st);
const char *mc_cannot_move(const struct mock_state *st);
int mc_motion_gate(struct mock *m, cJSON *reply);
int mc_enabled_gate(struct mock *m, cJSON *reply);
void mc_plan_start(const struct mock *m, double j[6]);

/* kinematics */
double mc_max_abs(const double *v, int n);
int mc_pose_to_joints(const struct mock *m, const double pose[6],
    const double ref[6], double out[6]);
double mc_cart_to_joint_speed(const double pa[6], const double pb[6],
    const double ja[6], const double jb[6], double path_mm, double v,
    double ori_vel);
double mc_dist3(const double a[3], const double b[3]);

/* motion */
int mc_motion_opts(const cJSON *req, cJSON *reply, int *line);
void mc_queue_joint(struct mock *m, const cJSON *req, cJSON *reply,
    const double target[6], double speed, int line);
void mc_queue_pose(struct mock *m, const cJSON *req, cJSON *reply,
    const double pose[6], double speed, int line);

/*
 * The handlers, one per cmdName, by file; mock_cmds.c lists them in the
 * table.
 */

/* mock_cmds_robot.c */
HANDLER(get_port10000_delay_ms);
HANDLER(set_port10000_delay_ms);
HANDLER(getOptionalInfoConfig);
HANDLER(setOptionalInfoConfig);
HANDLER(power_on);
HANDLER(power_off);
HANDLER(enable_robot);
HANDLER(disable_robot);
HANDLER(shutdown);
HANDLER(get_robot_state);
HANDLER(get_version);
HANDLER(get_installation_angle);
HANDLER(set_installation_angle);
HANDLER(set_auto_manual_mode);
HANDLER(get_auto_manual_mode);
HANDLER(enable_vibsuppress_override);
HANDLER(vib_suppress_on);
HANDLER(vib_suppress_off);
HANDLER(get_dh_param);
HANDLER(get_user_offsets);
HANDLER(set_user_offsets);
HANDLER(get_curr_user_offset);
HANDLER(set_user_id);
HANDLER(get_curr_user_id);
HANDLER(set_tool_id);
HANDLER(get_curr_tool_id);
HANDLER(set_tool_offsets);
HANDLER(get_tool_offsets);
HANDLER(get_curr_tool_offset);
HANDLER(set_payload);
HANDLER(get_payload);
HANDLER(get_joint_pos);
HANDLER(get_actual_joint_pos);
HANDLER(get_tcp_pos);
HANDLER(get_actual_tcp_pos);
HANDLER(rapid_rate);
HANDLER(get_rapid_rate);
HANDLER(is_on_limit);
HANDLER(emergency_stop_status);
HANDLER(set_motion_planner);

/* mock_cmds_motion.c */
HANDLER(jog);
HANDLER(joint_move);
HANDLER(end_move);
HANDLER(moveL);
HANDLER(movc);
HANDLER(get_motion_state);
HANDLER(is_in_servomove);
HANDLER(servo_move);
HANDLER(servo_j);
HANDLER(servo_p);
HANDLER(set_servo_move_filter);
HANDLER(torque_control_enable);
HANDLER(get_drag_status);
HANDLER(robot_set_drag_parameters);
HANDLER(robot_get_drag_parameters);

/* mock_cmds_io.c */
HANDLER(set_digital_output);
HANDLER(get_digital_output);
HANDLER(get_digital_input);
HANDLER(get_digital_input_status);
HANDLER(set_analog_output);
HANDLER(get_analog_output);
HANDLER(get_extio_status);
HANDLER(get_funcdi_status);
HANDLER(set_tio_vout_param);
HANDLER(get_tio_vout_param);
HANDLER(add_tio_rs_signal);
HANDLER(get_rs485_signal_list);
HANDLER(del_tio_rs_signal);
HANDLER(set_tio_pin_mode);
HANDLER(get_tio_pin_mode);
HANDLER(set_rs485_chn_comm);
HANDLER(get_rs485_chn_comm);
HANDLER(set_rs485_chn_mode);
HANDLER(get_rs485_chn_mode);
HANDLER(send_tio_rs_command);
HANDLER(get_tio_signals);

/* mock_cmds_program.c */
HANDLER(load_program);
HANDLER(get_loaded_program);
HANDLER(play_program);
HANDLER(pause_program);
HANDLER(resume_program);
HANDLER(stop_program);
HANDLER(get_program_state);
HANDLER(query_user_defined_variable);
HANDLER(modify_user_defined_variable);
HANDLER(get_current_line);
HANDLER(get_program_info);
HANDLER(protective_stop_status);
HANDLER(set_clsn_sensitivity);
HANDLER(get_clsn_sensitivity);
HANDLER(clear_error);
HANDLER(kine_forward);
HANDLER(kine_inverse);
HANDLER(set_traj_config);
HANDLER(get_traj_config);
HANDLER(set_traj_sample_mode);
HANDLER(get_traj_sample_status);
HANDLER(get_exist_traj_file_name);
HANDLER(rename_traj_file_name);
HANDLER(remove_traj_file);
HANDLER(generate_traj_exe_file);

/* mock_cmds_force.c */
HANDLER(get_ft_sensor_basic_info);
HANDLER(set_ft_sensor_soft_limit_rules);
HANDLER(get_ft_sensor_soft_limit_rules);
HANDLER(set_torsenosr_brand);
HANDLER(get_torsenosr_brand);
HANDLER(start_torq_sensor_payload_identify);
HANDLER(get_torq_sensor_identify_staus);
HANDLER(get_torq_sensor_payload_identify_result);
HANDLER(set_tool_payload);
HANDLER(get_tool_payload);
HANDLER(set_cst_force_ctrl_frame);
HANDLER(get_cst_force_ctrl_frame);
HANDLER(set_admit_ctrl_config);
HANDLER(get_admit_ctrl_config);
HANDLER(set_torque_sensor_mode);
HANDLER(enable_tool_drive);
HANDLER(get_compliant_type);
HANDLER(set_compliant_type);
HANDLER(get_torque_sensor_mode);
HANDLER(set_torque_sensor_comm);
HANDLER(get_torque_sensor_comm);
HANDLER(set_torque_sensor_filter);
HANDLER(get_torque_sensor_filter);
HANDLER(disable_force_control);
HANDLER(set_vel_compliant_ctrl);
HANDLER(set_compliance_condition);
HANDLER(set_torque_sensor_soft_limit);
HANDLER(get_torque_sensor_soft_limit);
HANDLER(set_torque_ref_point);
HANDLER(get_torque_ref_point);
HANDLER(set_end_sensor_sensitivity_threshold);
HANDLER(get_end_sensor_sensitivity_threshold);
HANDLER(set_fusion_drive_sensitivity_level);
HANDLER(get_fusion_drive_sensitivity_level);
HANDLER(set_motion_limit_warning_range);
HANDLER(get_motion_limit_warning_range);
HANDLER(get_torque_sensor_data);
HANDLER(zero_end_sensor);
HANDLER(set_force_stop_condition);
HANDLER(set_compliant_speed_limit);
HANDLER(get_compliant_speed_limit);
HANDLER(set_tool_drive_config);
HANDLER(get_tool_drive_config);
HANDLER(enable_cst_force_ctrl);
HANDLER(set_cst_force_ctrl_config);
HANDLER(get_cst_force_ctrl_config);
HANDLER(set_tool_drive_frame);
HANDLER(get_tool_drive_frame);
HANDLER(set_cst_force_ctrl_tol);
HANDLER(get_cst_force_ctrl_tol);
HANDLER(set_approach_speed_limit);
HANDLER(get_approach_speed_limit);
HANDLER(get_tool_drive_stat);
HANDLER(get_cst_force_ctrl_stat);

#endif
