/*
 * mock_cmds_util.c: the helpers the mock's command handlers share: replies
 * and error replies (mock_reply_error), request members read and checked,
 * the settings groups, the state gates that refuse a command in the
 * robot's current state, the kinematics the handlers need on top of the
 * model's, and the queueing of planned motions. Settings the model does
 * not act on are kept in st.settings, one JSON object ("group") per
 * feature, created from the values a factory-fresh controller reports.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_wire.h"
#include "log.h"
#include "mock_cmds.h"

/* --- replies ------------------------------------------------------------ */

/* The cmdName the reply is for, for messages. */
const char *
mc_rname(const cJSON *reply)
{
	const cJSON *n = cJSON_GetObjectItemCaseSensitive(reply, "cmdName");

	return cJSON_IsString(n) ? n->valuestring : "command";
}

/* Sets o[k] to v (taking it), replacing an old value in place. */
void
mc_put(cJSON *o, const char *k, cJSON *v)
{
	if (v == NULL)
		return;
	if (cJSON_GetObjectItemCaseSensitive(o, k) != NULL) {
		if (!cJSON_ReplaceItemInObjectCaseSensitive(o, k, v))
			cJSON_Delete(v);
	} else if (!cJSON_AddItemToObject(o, k, v))
		cJSON_Delete(v);
}

void
mc_put_num(cJSON *o, const char *k, double v)
{
	mc_put(o, k, cJSON_CreateNumber(v));
}

/* A value the controller keeps as a float: 90.0 on the wire, never 90. */
void
mc_put_float(cJSON *o, const char *k, double v)
{
	mc_put(o, k, json_wire_float_item(v));
}

/* Vectors (poses, joints, offsets, centroids) are floats throughout. */
void
mc_put_vec(cJSON *o, const char *k, const double *v, int n)
{
	mc_put(o, k, json_wire_float_array(v, n));
}

void
mock_reply_error(cJSON *reply, int code, const char *msg)
{
	char buf[16];

	snprintf(buf, sizeof(buf), "%d", code);
	mc_put(reply, "errorCode", cJSON_CreateString(buf));
	mc_put(reply, "errorMsg", cJSON_CreateString(msg != NULL ? msg : ""));
}

void
mc_fail(cJSON *reply, int code, const char *fmt, ...)
{
	char msg[256];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	mock_reply_error(reply, code, msg);
}

/*
 * Refuses the command in the robot's current state, in the controller's
 * words ("call moveL failed", port10001-replies.txt): it gives no reason,
 * the mock's log does.
 */
void
mc_refuse(cJSON *reply, const char *why)
{
	log_info("mock: %s refused: %s", mc_rname(reply), why);
	mc_fail(reply, ERR_STATE, "call %s failed", mc_rname(reply));
}

/* Reports a model function's failure; its msg may be a whole message. */
void
mc_model_fail(cJSON *reply, const char *msg)
{
	if (msg == NULL)
		msg = "rejected by the controller";
	if (strncmp(msg, "call ", 5) == 0)
		mock_reply_error(reply, ERR_STATE, msg);
	else
		mc_refuse(reply, msg);
}

void
mc_oom(cJSON *reply)
{
	mc_fail(reply, ERR_STATE, "%s: out of memory", mc_rname(reply));
}

/* --- request members ---------------------------------------------------- */

/*
 * The members of the request being handled that a handler looked at, one
 * bit per member in order, so that the core can name those it ignored.
 * The mock handles one request at a time on one thread.
 */
static const cJSON *mc_track_req;
static uint64_t mc_track_seen;

void
mc_track_begin(const cJSON *req)
{
	mc_track_req = req;
	mc_track_seen = 0;
}

uint64_t
mc_track_end(void)
{
	mc_track_req = NULL;
	return mc_track_seen;
}

const cJSON *
mc_member(const cJSON *req, const char *k)
{
	const cJSON *c;
	unsigned i = 0;

	if (req == NULL || req != mc_track_req)
		return cJSON_GetObjectItemCaseSensitive(req, k);
	for (c = req->child; c != NULL; c = c->next, i++)
		if (c->string != NULL && strcmp(c->string, k) == 0) {
			if (i < 64)
				mc_track_seen |= 1ull << i;
			return c;
		}
	return NULL;
}

/*
 * The key to read a member under: doc_key, the spelling the document
 * gives; alt_key when only that is there, which the controller is not
 * known to take, so the mock says that it tolerated it.
 */
const char *
mc_alias(struct mock *m, const cJSON *req, const cJSON *reply,
    const char *doc_key, const char *alt_key)
{
	if (mc_member(req, doc_key) != NULL || mc_member(req, alt_key) == NULL)
		return doc_key;
	mock_tolerated(m, "%s: %s taken for %s (the document spells it %s)",
	    mc_rname(reply), alt_key, doc_key, doc_key);
	return alt_key;
}

/* A JSON value as a number: numbers, bools and numeric strings count. */
int
mc_json_num(const cJSON *v, double *out)
{
	return json_number(v, out) ? 0 : -1;
}

/*
 * Number k of req into *out: def when absent (REQ: it must be there); -1
 * with an error reply when it is no number or outside [min, max].
 */
int
mc_req_num(const cJSON *req, cJSON *reply, const char *k, double def,
    double min, double max, double *out)
{
	const cJSON *v = mc_member(req, k);
	double d;

	if (v == NULL || cJSON_IsNull(v)) {
		if (isnan(def)) {
			mc_fail(reply, ERR_PARAM, "%s: missing %s",
			    mc_rname(reply), k);
			return -1;
		}
		*out = def;
		return 0;
	}
	if (mc_json_num(v, &d) == -1) {
		mc_fail(reply, ERR_PARAM, "%s: %s is not a number",
		    mc_rname(reply), k);
		return -1;
	}
	if (d < min || d > max) {
		mc_fail(reply, ERR_PARAM, "%s: %s out of range",
		    mc_rname(reply), k);
		return -1;
	}
	*out = d;
	return 0;
}

/* Like mc_req_num, rounded to an integer in [min, max]. */
int
mc_req_int(const cJSON *req, cJSON *reply, const char *k, double def, int min,
    int max, int *out)
{
	double d;

	if (mc_req_num(req, reply, k, def, (double)min - 0.5, (double)max + 0.5,
	    &d) == -1)
		return -1;
	d = floor(d + 0.5);
	if (d < (double)min || d > (double)max) {
		mc_fail(reply, ERR_PARAM, "%s: %s out of range",
		    mc_rname(reply), k);
		return -1;
	}
	*out = (int)d;
	return 0;
}

/* Array k of exactly n numbers into out; -1 with an error reply. */
int
mc_req_vec(const cJSON *req, cJSON *reply, const char *k, int n, double *out)
{
	const cJSON *v = mc_member(req, k), *e;
	int i = 0;

	if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != n) {
		mc_fail(reply, ERR_PARAM,
		    "%s: %s must be an array of %d numbers", mc_rname(reply), k,
		    n);
		return -1;
	}
	cJSON_ArrayForEach(e, v) {
		if (mc_json_num(e, &out[i]) == -1) {
			mc_fail(reply, ERR_PARAM, "%s: %s[%d] is not a number",
			    mc_rname(reply), k, i);
			return -1;
		}
		i++;
	}
	return 0;
}

int
mc_req_vec6(const cJSON *req, cJSON *reply, const char *k, double out[6])
{
	return mc_req_vec(req, reply, k, 6, out);
}

/*
 * String k of req: def when absent (NULL: it must be there); NULL with an
 * error reply when it is no string or longer than max (0: any length).
 */
const char *
mc_req_str(const cJSON *req, cJSON *reply, const char *k, const char *def,
    size_t max)
{
	const cJSON *v = mc_member(req, k);

	if (v == NULL || cJSON_IsNull(v)) {
		if (def == NULL)
			mc_fail(reply, ERR_PARAM, "%s: missing %s",
			    mc_rname(reply), k);
		return def;
	}
	if (!cJSON_IsString(v)) {
		mc_fail(reply, ERR_PARAM, "%s: %s must be a string",
		    mc_rname(reply), k);
		return NULL;
	}
	if (max > 0 && strlen(v->valuestring) > max) {
		mc_fail(reply, ERR_PARAM,
		    "%s: %s is longer than %zu characters", mc_rname(reply), k,
		    max);
		return NULL;
	}
	return v->valuestring;
}

/* --- settings groups ---------------------------------------------------- */

/*
 * The settings group name, made from the JSON text defs on first use;
 * NULL with an error reply when it cannot be made.
 */
cJSON *
mc_group(struct mock *m, cJSON *reply, const char *name, const char *defs)
{
	cJSON *g;

	if (m->st.settings == NULL &&
	    (m->st.settings = cJSON_CreateObject()) == NULL)
		goto bad;
	g = cJSON_GetObjectItemCaseSensitive(m->st.settings, name);
	if (g != NULL)
		return g;
	if ((g = json_wire_parse(defs, strlen(defs))) == NULL)
		goto bad;
	if (!cJSON_AddItemToObject(m->st.settings, name, g)) {
		cJSON_Delete(g);
		goto bad;
	}
	return g;
bad:
	mc_fail(reply, ERR_STATE, "%s: cannot keep settings", mc_rname(reply));
	return NULL;
}

/* Adds every member of a settings group to the reply. */
void
mc_show(struct mock *m, cJSON *reply, const char *name, const char *defs)
{
	const cJSON *g = mc_group(m, reply, name, defs), *c;

	if (g == NULL)
		return;
	cJSON_ArrayForEach(c, g)
		mc_put(reply, c->string, cJSON_Duplicate(c, 1));
}

/* A number stored in a settings group, or def. */
double
mc_gnum(struct mock *m, cJSON *reply, const char *name, const char *defs,
    const char *k, double def)
{
	const cJSON *g = mc_group(m, reply, name, defs);
	double d;

	if (g == NULL || mc_json_num(mc_member(g, k), &d) == -1)
		return def;
	return d;
}

/* Field f of req, checked and normalised into *out (NULL when absent). */
int
mc_field_value(const cJSON *req, cJSON *reply, const struct field *f,
    cJSON **out)
{
	const cJSON *v = mc_member(req, f->name);
	double d, vec[16];
	const char *s;
	int i, k;

	*out = NULL;
	if ((v == NULL || cJSON_IsNull(v)) && f->optional)
		return 0;
	switch (f->kind) {
	case F_NUM:
		if (mc_req_num(req, reply, f->name, REQ, f->min, f->max,
		    &d) == -1)
			return -1;
		*out = json_wire_float_item(d);
		break;
	case F_INT:
		if (mc_req_int(req, reply, f->name, REQ, (int)f->min,
		    (int)f->max, &k) == -1)
			return -1;
		*out = cJSON_CreateNumber(k);
		break;
	case F_STR:
		if ((s = mc_req_str(req, reply, f->name, NULL,
		    (size_t)f->len)) == NULL)
			return -1;
		*out = cJSON_CreateString(s);
		break;
	case F_VEC:
	case F_IVEC:
		if (f->len > 16 || mc_req_vec(req, reply, f->name, f->len,
		    vec) == -1)
			return -1;
		for (i = 0; i < f->len; i++)
			if (vec[i] < f->min || vec[i] > f->max) {
				mc_fail(reply, ERR_PARAM,
				    "%s: %s[%d] out of range", mc_rname(reply),
				    f->name, i);
				return -1;
			}
		if (f->kind == F_IVEC) {
			for (i = 0; i < f->len; i++)
				vec[i] = floor(vec[i] + 0.5);
			*out = cJSON_CreateDoubleArray(vec, f->len);
		} else
			*out = json_wire_float_array(vec, f->len);
		break;
	case F_OBJ:
		if (!cJSON_IsObject(v)) {
			mc_fail(reply, ERR_PARAM, "%s: %s must be an object",
			    mc_rname(reply), f->name);
			return -1;
		}
		*out = cJSON_Duplicate(v, 1);
		break;
	}
	if (*out == NULL) {
		mc_oom(reply);
		return -1;
	}
	return 0;
}

/*
 * Checks every field of req first, then stores those present in group
 * name; 0, or -1 with an error reply and nothing changed.
 */
int
mc_store(struct mock *m, const cJSON *req, cJSON *reply, const char *name,
    const char *defs, const struct field *f, size_t n)
{
	cJSON *vals[16] = {NULL}, *g;
	size_t i;

	if (n > nitems(vals))
		n = nitems(vals);
	for (i = 0; i < n; i++)
		if (mc_field_value(req, reply, &f[i], &vals[i]) == -1)
			goto bad;
	if ((g = mc_group(m, reply, name, defs)) == NULL)
		goto bad;
	for (i = 0; i < n; i++)
		if (vals[i] != NULL)
			mc_put(g, f[i].name, vals[i]);
	return 0;
bad:
	for (i = 0; i < n; i++)
		cJSON_Delete(vals[i]);
	return -1;
}

/* --- state -------------------------------------------------------------- */

/* Whether anything moves or is queued to move. */
bool
mc_is_moving(const struct mock_state *st)
{
	size_t i;

	if (st->moving || st->queue_len > 0)
		return true;
	for (i = 0; i < 6; i++)
		if (st->jog_vel[i] != 0.0)
			return true;
	return false;
}

bool
mc_program_active(const struct mock_state *st)
{
	return st->interp_state == JAKA_INTERP_PAUSED || st->interp_state == JAKA_INTERP_RUNNING;
}

/* Why the robot cannot be commanded to move now, or NULL. */
const char *
mc_cannot_move(const struct mock_state *st)
{
	if (!st->powered)
		return "robot is not powered on";
	if (!st->enabled)
		return "robot is not enabled";
	if (st->estop)
		return "emergency stop is pressed";
	if (st->protective_stop)
		return "robot is in protective stop";
	return NULL;
}

/* Whether a planned motion may be queued; refuses the command if not. */
int
mc_motion_gate(struct mock *m, cJSON *reply)
{
	const struct mock_state *st = &m->st;
	const char *why = mc_cannot_move(st);

	if (why == NULL && st->servo_mode)
		why = "robot is in servo move mode";
	if (why == NULL && st->drag_mode)
		why = "robot is in drag mode";
	if (why == NULL && mc_program_active(st))
		why = "a program is running";
	if (why == NULL)
		return 0;
	mc_refuse(reply, why);
	return -1;
}

/* Requires the robot to be enabled; refuses the command if not. */
int
mc_enabled_gate(struct mock *m, cJSON *reply)
{
	const char *why = mc_cannot_move(&m->st);

	if (why == NULL)
		return 0;
	mc_refuse(reply, why);
	return -1;
}

/* Where the next queued motion starts: the end of the queue. */
void
mc_plan_start(const struct mock *m, double j[6])
{
	const struct mock_state *st = &m->st;

	if (st->queue_len > 0)
		memcpy(j, st->queue[st->queue_len - 1].target,
		    sizeof(double) * 6);
	else
		memcpy(j, st->joint_cmd, sizeof(double) * 6);
}

/* --- kinematics --------------------------------------------------------- */

/* An angle in [-180, 180). */
static double
wrap180(double a)
{
	a = fmod(a + 180.0, 360.0);
	return a < 0 ? a + 180.0 : a - 180.0;
}

/* Pose difference a - b, rotations wrapped. */
static void
pose_sub(const double a[6], const double b[6], double d[6])
{
	int i;

	for (i = 0; i < 6; i++)
		d[i] = i < 3 ? a[i] - b[i] : wrap180(a[i] - b[i]);
}

double
mc_max_abs(const double *v, int n)
{
	double mx = 0.0;
	int i;

	for (i = 0; i < n; i++)
		if (fabs(v[i]) > mx)
			mx = fabs(v[i]);
	return mx;
}

/* Solves a x = b for six unknowns; -1 when a is singular. */
static int
solve6(double a[6][6], double b[6], double x[6])
{
	double t, row[6];
	int i, j, k, p;

	for (k = 0; k < 6; k++) {
		p = k;
		for (i = k + 1; i < 6; i++)
			if (fabs(a[i][k]) > fabs(a[p][k]))
				p = i;
		if (fabs(a[p][k]) < 1e-12)
			return -1;
		if (p != k) {
			memcpy(row, a[p], sizeof(row));
			memcpy(a[p], a[k], sizeof(row));
			memcpy(a[k], row, sizeof(row));
			t = b[p];
			b[p] = b[k];
			b[k] = t;
		}
		for (i = k + 1; i < 6; i++) {
			t = a[i][k] / a[k][k];
			for (j = k; j < 6; j++)
				a[i][j] -= t * a[k][j];
			b[i] -= t * b[k];
		}
	}
	for (i = 5; i >= 0; i--) {
		t = b[i];
		for (j = i + 1; j < 6; j++)
			t -= a[i][j] * x[j];
		x[i] = t / a[i][i];
	}
	return 0;
}

/*
 * Joints near ref that put the tool at pose in the current tool and user
 * frames: Newton's method on mock_tcp_pose(), so it agrees with the model
 * whatever its kinematics. -1 when there is no solution in reach.
 */
int
mc_pose_to_joints(const struct mock *m, const double pose[6],
    const double ref[6], double out[6])
{
	const double h = 1e-3;
	double j[6], jh[6], p[6], ph[6], e[6], d[6], jac[6][6], dx[6];
	int it, r, c;

	memcpy(j, ref, sizeof(j));
	for (it = 0;; it++) {
		mock_tcp_pose(m, j, p);
		pose_sub(pose, p, e);
		/* Polish to rounding noise; accept 1e-6 when that is all. */
		if (mc_max_abs(e, 6) < 1e-10 ||
		    (it == 20 && mc_max_abs(e, 6) < 1e-6)) {
			if (mc_max_abs(j, 6) > 720.0)
				return -1;
			memcpy(out, j, sizeof(j));
			return 0;
		}
		if (it == 20)
			return -1;
		for (c = 0; c < 6; c++) {
			memcpy(jh, j, sizeof(jh));
			jh[c] += h;
			mock_tcp_pose(m, jh, ph);
			pose_sub(ph, p, d);
			for (r = 0; r < 6; r++)
				jac[r][c] = d[r] / h;
		}
		if (solve6(jac, e, dx) == -1)
			return -1;
		for (c = 0; c < 6; c++) {
			j[c] += dx[c];
			if (!isfinite(j[c]))
				return -1;
		}
	}
}

/*
 * The joint speed (deg/s) the model's planner needs so that a Cartesian
 * move of path_mm at v mm/s takes as long as it would on a real arm: the
 * move lasts path_mm / v (or its rotation / ori_vel, when longer), and the
 * joint that travels farthest covers its way in that time.
 */
double
mc_cart_to_joint_speed(const double pa[6], const double pb[6],
    const double ja[6], const double jb[6], double path_mm, double v,
    double ori_vel)
{
	double d[6], t, rot, far = 0.0, s;
	int i;

	pose_sub(pb, pa, d);
	rot = mc_max_abs(d + 3, 3);
	t = path_mm / v;
	if (ori_vel > 0.0 && rot / ori_vel > t)
		t = rot / ori_vel;
	for (i = 0; i < 6; i++)
		if (fabs(jb[i] - ja[i]) > far)
			far = fabs(jb[i] - ja[i]);
	if (t <= 0.0 || far <= 0.0)
		return CART_MAX_DEG_S;
	s = far / t;
	if (s < CART_MIN_DEG_S)
		s = CART_MIN_DEG_S;
	if (s > CART_MAX_DEG_S)
		s = CART_MAX_DEG_S;
	return s;
}

double
mc_dist3(const double a[3], const double b[3])
{
	return sqrt((a[0] - b[0]) * (a[0] - b[0]) +
	    (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* --- motion ------------------------------------------------------------- */

/* The optional members every planned motion takes; -1 on a bad one. */
int
mc_motion_opts(const cJSON *req, cJSON *reply, int *line)
{
	double d;

	if (mc_req_num(req, reply, "accel", 0.0, 0.0, BIG, &d) == -1 ||
	    mc_req_num(req, reply, "tol", 0.0, 0.0, BIG, &d) == -1 ||
	    mc_req_int(req, reply, "executing_line_id", 0.0, -2147483647,
	    2147483647, line) == -1)
		return -1;
	return 0;
}

/*
 * Whether the end condition of a motion holds already, so the motion is
 * skipped: the mock checks it once, when the motion is queued. A condition
 * on an input that does not exist (di_index 0, say) never holds.
 */
static bool
end_cond_met(const struct mock *m, const cJSON *req)
{
	const cJSON *ec = mc_member(req, "end_cond");
	double type, idx, state;
	const char *msg = NULL;
	int v;

	if (!cJSON_IsObject(ec))
		return false;
	if (mc_json_num(mc_member(ec, "di_type"), &type) == -1 ||
	    mc_json_num(mc_member(ec, "di_index"), &idx) == -1 ||
	    mc_json_num(mc_member(ec, "di_state"), &state) == -1)
		return false;
	if (fabs(type) > 100.0 || fabs(idx) > 100000.0)
		return false;
	if (mock_get_din(m, (int)type, (int)idx, &v, &msg) == -1)
		return false;
	return (v != 0) == (state != 0.0);
}

/* Queues a joint target, or skips it when its end condition holds. */
void
mc_queue_joint(struct mock *m, const cJSON *req, cJSON *reply,
    const double target[6], double speed, int line)
{
	const char *msg = NULL;

	if (end_cond_met(m, req))
		return;
	if (mock_move_joint(m, target, speed, line, &msg) == -1)
		mc_model_fail(reply, msg);
}

/* Queues a Cartesian target, or skips it when its end condition holds. */
void
mc_queue_pose(struct mock *m, const cJSON *req, cJSON *reply,
    const double pose[6], double speed, int line)
{
	const char *msg = NULL;

	if (end_cond_met(m, req))
		return;
	if (mock_move_pose(m, pose, speed, line, &msg) == -1)
		mc_model_fail(reply, msg);
}
