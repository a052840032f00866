/*
 * mock_cmds.c: the mock controller's command handlers, one per cmdName of
 * the JAKA TCP/IP protocol, and the table the core finds them in. Each
 * handler checks its request, acts on the model (mock_state.c) and adds
 * its reply fields. Settings the model does not act on are kept in
 * st.settings, one JSON object ("group") per feature, created from the
 * values a factory-fresh controller reports.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

#define HANDLER(name)							\
	static void cmd_##name(struct mock *m __attribute__((unused)),	\
	    const cJSON *req __attribute__((unused)),			\
	    cJSON *reply __attribute__((unused)))

static void fail(cJSON *, int, const char *, ...)
    __attribute__((__format__(__printf__, 3, 4)));

/* --- replies ------------------------------------------------------------ */

/* The cmdName the reply is for, for messages. */
static const char *
rname(const cJSON *reply)
{
	const cJSON *n = cJSON_GetObjectItemCaseSensitive(reply, "cmdName");

	return cJSON_IsString(n) ? n->valuestring : "command";
}

/* Sets o[k] to v (taking it), replacing an old value in place. */
static void
put(cJSON *o, const char *k, cJSON *v)
{
	if (v == NULL)
		return;
	if (cJSON_GetObjectItemCaseSensitive(o, k) != NULL) {
		if (!cJSON_ReplaceItemInObjectCaseSensitive(o, k, v))
			cJSON_Delete(v);
	} else if (!cJSON_AddItemToObject(o, k, v))
		cJSON_Delete(v);
}

static void
put_num(cJSON *o, const char *k, double v)
{
	put(o, k, cJSON_CreateNumber(v));
}

static void
put_vec(cJSON *o, const char *k, const double *v, int n)
{
	put(o, k, cJSON_CreateDoubleArray(v, n));
}

void
mock_reply_error(cJSON *reply, int code, const char *msg)
{
	char buf[16];

	snprintf(buf, sizeof(buf), "%d", code);
	put(reply, "errorCode", cJSON_CreateString(buf));
	put(reply, "errorMsg", cJSON_CreateString(msg != NULL ? msg : ""));
}

static void
fail(cJSON *reply, int code, const char *fmt, ...)
{
	char msg[256];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	mock_reply_error(reply, code, msg);
}

/* Refuses the command in the robot's current state. */
static void
refuse(cJSON *reply, const char *why)
{
	fail(reply, ERR_STATE, "call %s failed: %s", rname(reply), why);
}

/* Reports a model function's failure; its msg may be a whole message. */
static void
model_fail(cJSON *reply, const char *msg)
{
	if (msg == NULL)
		msg = "rejected by the controller";
	if (strncmp(msg, "call ", 5) == 0)
		mock_reply_error(reply, ERR_STATE, msg);
	else
		refuse(reply, msg);
}

static void
oom(cJSON *reply)
{
	fail(reply, ERR_STATE, "%s: out of memory", rname(reply));
}

/* --- request members ---------------------------------------------------- */

static const cJSON *
member(const cJSON *req, const char *k)
{
	return cJSON_GetObjectItemCaseSensitive(req, k);
}

/* A JSON value as a number: numbers, bools and numeric strings count. */
static int
json_num(const cJSON *v, double *out)
{
	const char *s;
	char *end;
	double d;

	if (cJSON_IsNumber(v))
		d = v->valuedouble;
	else if (cJSON_IsBool(v))
		d = cJSON_IsTrue(v) ? 1.0 : 0.0;
	else if (cJSON_IsString(v)) {
		s = v->valuestring;
		errno = 0;
		d = strtod(s, &end);
		if (end == s || errno != 0)
			return -1;
		while (*end == ' ')
			end++;
		if (*end != '\0')
			return -1;
	} else
		return -1;
	if (!isfinite(d))
		return -1;
	*out = d;
	return 0;
}

/*
 * Number k of req into *out: def when absent (REQ: it must be there); -1
 * with an error reply when it is no number or outside [min, max].
 */
static int
req_num(const cJSON *req, cJSON *reply, const char *k, double def,
    double min, double max, double *out)
{
	const cJSON *v = member(req, k);
	double d;

	if (v == NULL || cJSON_IsNull(v)) {
		if (isnan(def)) {
			fail(reply, ERR_PARAM, "%s: missing %s", rname(reply),
			    k);
			return -1;
		}
		*out = def;
		return 0;
	}
	if (json_num(v, &d) == -1) {
		fail(reply, ERR_PARAM, "%s: %s is not a number", rname(reply),
		    k);
		return -1;
	}
	if (d < min || d > max) {
		fail(reply, ERR_PARAM, "%s: %s out of range", rname(reply), k);
		return -1;
	}
	*out = d;
	return 0;
}

/* Like req_num, rounded to an integer in [min, max]. */
static int
req_int(const cJSON *req, cJSON *reply, const char *k, double def, int min,
    int max, int *out)
{
	double d;

	if (req_num(req, reply, k, def, (double)min - 0.5, (double)max + 0.5,
	    &d) == -1)
		return -1;
	d = floor(d + 0.5);
	if (d < (double)min || d > (double)max) {
		fail(reply, ERR_PARAM, "%s: %s out of range", rname(reply), k);
		return -1;
	}
	*out = (int)d;
	return 0;
}

/* Array k of exactly n numbers into out; -1 with an error reply. */
static int
req_vec(const cJSON *req, cJSON *reply, const char *k, int n, double *out)
{
	const cJSON *v = member(req, k), *e;
	int i = 0;

	if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != n) {
		fail(reply, ERR_PARAM, "%s: %s must be an array of %d numbers",
		    rname(reply), k, n);
		return -1;
	}
	cJSON_ArrayForEach(e, v) {
		if (json_num(e, &out[i]) == -1) {
			fail(reply, ERR_PARAM, "%s: %s[%d] is not a number",
			    rname(reply), k, i);
			return -1;
		}
		i++;
	}
	return 0;
}

static int
req_vec6(const cJSON *req, cJSON *reply, const char *k, double out[6])
{
	return req_vec(req, reply, k, 6, out);
}

/*
 * String k of req: def when absent (NULL: it must be there); NULL with an
 * error reply when it is no string or longer than max (0: any length).
 */
static const char *
req_str(const cJSON *req, cJSON *reply, const char *k, const char *def,
    size_t max)
{
	const cJSON *v = member(req, k);

	if (v == NULL || cJSON_IsNull(v)) {
		if (def == NULL)
			fail(reply, ERR_PARAM, "%s: missing %s", rname(reply),
			    k);
		return def;
	}
	if (!cJSON_IsString(v)) {
		fail(reply, ERR_PARAM, "%s: %s must be a string",
		    rname(reply), k);
		return NULL;
	}
	if (max > 0 && strlen(v->valuestring) > max) {
		fail(reply, ERR_PARAM, "%s: %s is longer than %zu characters",
		    rname(reply), k, max);
		return NULL;
	}
	return v->valuestring;
}

/* --- settings groups ---------------------------------------------------- */

/*
 * The settings group name, made from the JSON text defs on first use;
 * NULL with an error reply when it cannot be made.
 */
static cJSON *
group(struct mock *m, cJSON *reply, const char *name, const char *defs)
{
	cJSON *g;

	if (m->st.settings == NULL &&
	    (m->st.settings = cJSON_CreateObject()) == NULL)
		goto bad;
	g = cJSON_GetObjectItemCaseSensitive(m->st.settings, name);
	if (g != NULL)
		return g;
	if ((g = cJSON_Parse(defs)) == NULL)
		goto bad;
	if (!cJSON_AddItemToObject(m->st.settings, name, g)) {
		cJSON_Delete(g);
		goto bad;
	}
	return g;
bad:
	fail(reply, ERR_STATE, "%s: cannot keep settings", rname(reply));
	return NULL;
}

/* Adds every member of a settings group to the reply. */
static void
show(struct mock *m, cJSON *reply, const char *name, const char *defs)
{
	const cJSON *g = group(m, reply, name, defs), *c;

	if (g == NULL)
		return;
	cJSON_ArrayForEach(c, g)
		put(reply, c->string, cJSON_Duplicate(c, 1));
}

/* A number stored in a settings group, or def. */
static double
gnum(struct mock *m, cJSON *reply, const char *name, const char *defs,
    const char *k, double def)
{
	const cJSON *g = group(m, reply, name, defs);
	double d;

	if (g == NULL || json_num(member(g, k), &d) == -1)
		return def;
	return d;
}

enum fkind { F_NUM, F_INT, F_STR, F_VEC, F_OBJ };

/* One request member a set_* command stores, and what it may hold. */
struct field {
	const char *name;
	enum fkind kind;
	int len;		/* F_VEC: elements (<= 16); F_STR: longest */
	double min, max;	/* F_NUM, F_INT, and F_VEC elements */
	bool optional;		/* may be left out: the old value stays */
};

#define FIELDS(a) a, nitems(a)
#define BIG	  1e9

/* Field f of req, checked and normalised into *out (NULL when absent). */
static int
field_value(const cJSON *req, cJSON *reply, const struct field *f,
    cJSON **out)
{
	const cJSON *v = member(req, f->name);
	double d, vec[16];
	const char *s;
	int i, k;

	*out = NULL;
	if ((v == NULL || cJSON_IsNull(v)) && f->optional)
		return 0;
	switch (f->kind) {
	case F_NUM:
		if (req_num(req, reply, f->name, REQ, f->min, f->max, &d) == -1)
			return -1;
		*out = cJSON_CreateNumber(d);
		break;
	case F_INT:
		if (req_int(req, reply, f->name, REQ, (int)f->min, (int)f->max,
		    &k) == -1)
			return -1;
		*out = cJSON_CreateNumber(k);
		break;
	case F_STR:
		if ((s = req_str(req, reply, f->name, NULL,
		    (size_t)f->len)) == NULL)
			return -1;
		*out = cJSON_CreateString(s);
		break;
	case F_VEC:
		if (f->len > 16 || req_vec(req, reply, f->name, f->len,
		    vec) == -1)
			return -1;
		for (i = 0; i < f->len; i++)
			if (vec[i] < f->min || vec[i] > f->max) {
				fail(reply, ERR_PARAM,
				    "%s: %s[%d] out of range", rname(reply),
				    f->name, i);
				return -1;
			}
		*out = cJSON_CreateDoubleArray(vec, f->len);
		break;
	case F_OBJ:
		if (!cJSON_IsObject(v)) {
			fail(reply, ERR_PARAM, "%s: %s must be an object",
			    rname(reply), f->name);
			return -1;
		}
		*out = cJSON_Duplicate(v, 1);
		break;
	}
	if (*out == NULL) {
		oom(reply);
		return -1;
	}
	return 0;
}

/*
 * Checks every field of req first, then stores those present in group
 * name; 0, or -1 with an error reply and nothing changed.
 */
static int
store(struct mock *m, const cJSON *req, cJSON *reply, const char *name,
    const char *defs, const struct field *f, size_t n)
{
	cJSON *vals[16] = {NULL}, *g;
	size_t i;

	if (n > nitems(vals))
		n = nitems(vals);
	for (i = 0; i < n; i++)
		if (field_value(req, reply, &f[i], &vals[i]) == -1)
			goto bad;
	if ((g = group(m, reply, name, defs)) == NULL)
		goto bad;
	for (i = 0; i < n; i++)
		if (vals[i] != NULL)
			put(g, f[i].name, vals[i]);
	return 0;
bad:
	for (i = 0; i < n; i++)
		cJSON_Delete(vals[i]);
	return -1;
}

/* --- state -------------------------------------------------------------- */

/* Whether anything moves or is queued to move. */
static bool
is_moving(const struct mock_state *st)
{
	size_t i;

	if (st->moving || st->queue_len > 0)
		return true;
	for (i = 0; i < 6; i++)
		if (st->jog_vel[i] != 0.0)
			return true;
	return false;
}

static bool
program_active(const struct mock_state *st)
{
	return st->interp_state == 2 || st->interp_state == 3;
}

/* Why the robot cannot be commanded to move now, or NULL. */
static const char *
cannot_move(const struct mock_state *st)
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
static int
motion_gate(struct mock *m, cJSON *reply)
{
	const struct mock_state *st = &m->st;
	const char *why = cannot_move(st);

	if (why == NULL && st->servo_mode)
		why = "robot is in servo move mode";
	if (why == NULL && st->drag_mode)
		why = "robot is in drag mode";
	if (why == NULL && program_active(st))
		why = "a program is running";
	if (why == NULL)
		return 0;
	refuse(reply, why);
	return -1;
}

/* Requires the robot to be enabled; refuses the command if not. */
static int
enabled_gate(struct mock *m, cJSON *reply)
{
	const char *why = cannot_move(&m->st);

	if (why == NULL)
		return 0;
	refuse(reply, why);
	return -1;
}

/* Where the next queued motion starts: the end of the queue. */
static void
plan_start(const struct mock *m, double j[6])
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

static double
max_abs(const double *v, int n)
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
static int
pose_to_joints(const struct mock *m, const double pose[6],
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
		if (max_abs(e, 6) < 1e-10 ||
		    (it == 20 && max_abs(e, 6) < 1e-6)) {
			if (max_abs(j, 6) > 720.0)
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
static double
cart_to_joint_speed(const double pa[6], const double pb[6],
    const double ja[6], const double jb[6], double path_mm, double v,
    double ori_vel)
{
	double d[6], t, rot, far = 0.0, s;
	int i;

	pose_sub(pb, pa, d);
	rot = max_abs(d + 3, 3);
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

static double
dist3(const double a[3], const double b[3])
{
	return sqrt((a[0] - b[0]) * (a[0] - b[0]) +
	    (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* --- motion ------------------------------------------------------------- */

/* The optional members every planned motion takes; -1 on a bad one. */
static int
motion_opts(const cJSON *req, cJSON *reply, int *line)
{
	double d;

	if (req_num(req, reply, "accel", 0.0, 0.0, BIG, &d) == -1 ||
	    req_num(req, reply, "tol", 0.0, 0.0, BIG, &d) == -1 ||
	    req_int(req, reply, "executing_line_id", 0.0, -2147483647,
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
	const cJSON *ec = member(req, "end_cond");
	double type, idx, state;
	const char *msg = NULL;
	int v;

	if (!cJSON_IsObject(ec))
		return false;
	if (json_num(member(ec, "di_type"), &type) == -1 ||
	    json_num(member(ec, "di_index"), &idx) == -1 ||
	    json_num(member(ec, "di_state"), &state) == -1)
		return false;
	if (fabs(type) > 100.0 || fabs(idx) > 100000.0)
		return false;
	if (mock_get_din(m, (int)type, (int)idx, &v, &msg) == -1)
		return false;
	return (v != 0) == (state != 0.0);
}

/* Queues a joint target, or skips it when its end condition holds. */
static void
queue_joint(struct mock *m, const cJSON *req, cJSON *reply,
    const double target[6], double speed, int line)
{
	const char *msg = NULL;

	if (end_cond_met(m, req))
		return;
	if (mock_move_joint(m, target, speed, line, &msg) == -1)
		model_fail(reply, msg);
}

/* Queues a Cartesian target, or skips it when its end condition holds. */
static void
queue_pose(struct mock *m, const cJSON *req, cJSON *reply,
    const double pose[6], double speed, int line)
{
	const char *msg = NULL;

	if (end_cond_met(m, req))
		return;
	if (mock_move_pose(m, pose, speed, line, &msg) == -1)
		model_fail(reply, msg);
}

/* --- port 10000 settings ------------------------------------------------ */

static int
set_period(struct mock *m, cJSON *reply, double v)
{
	if (v < 1.0 || v > 60000.0) {
		fail(reply, ERR_PARAM,
		    "%s: port10000_delay_ms must be 1..60000", rname(reply));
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

	if (req_num(req, reply, "port10000_delay_ms", REQ, -BIG, BIG,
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

	if ((sec = req_str(req, reply, "section", NULL, 0)) == NULL ||
	    (key = req_str(req, reply, "key", NULL, 0)) == NULL)
		return -1;
	if (strcmp(sec, "PORTCONFIG") == 0) {
		if (strcmp(key, "port10000_delay_ms") == 0)
			return -2;
		fail(reply, ERR_STATE, "%s: no key %s in section %s",
		    rname(reply), key, sec);
		return -1;
	}
	if (strcmp(sec, "ATTROPTIONALDATA") == 0)
		fs = FS_ATTR;
	else if (strcmp(sec, "STATOPTIONALDATA") == 0)
		fs = FS_STAT;
	else {
		fail(reply, ERR_STATE, "%s: no section %s", rname(reply), sec);
		return -1;
	}
	i = mock_opt_index(key);
	if (i < 0 || (size_t)i >= sizeof(m->st.opt) ||
	    feed_opt_keys[i].section != fs) {
		fail(reply, ERR_STATE, "%s: no key %s in section %s",
		    rname(reply), key, sec);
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

	if (i == -1 || req_num(req, reply, "value", REQ, -BIG, BIG, &v) == -1)
		return;
	if (i == -2) {
		set_period(m, reply, v);
		return;
	}
	if (v != 0.0 && v != 1.0) {
		fail(reply, ERR_PARAM, "%s: value must be 0 or 1",
		    rname(reply));
		return;
	}
	m->st.opt[i] = v != 0.0;
}

/* --- basic robot operations -------------------------------------------- */

HANDLER(power_on)
{
	const char *msg = NULL;

	if (mock_power(m, true, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(power_off)
{
	const char *msg = NULL;

	if (mock_power(m, false, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(enable_robot)
{
	const char *msg = NULL;

	if (mock_enable(m, true, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(disable_robot)
{
	const char *msg = NULL;

	if (mock_enable(m, false, &msg) == -1)
		model_fail(reply, msg);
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

	cJSON_AddBoolToObject(reply, "enable", st->enabled);
	cJSON_AddNumberToObject(reply, "power", st->powered ? 1 : 0);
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

	ax = gnum(m, reply, "installation", INSTALL_DEF, "angleX", 0.0);
	az = gnum(m, reply, "installation", INSTALL_DEF, "angleZ", 0.0);
	q[0] = cos(az * M_PI / 360.0) * sin(ax * M_PI / 360.0);
	q[1] = sin(az * M_PI / 360.0) * sin(ax * M_PI / 360.0);
	q[2] = cos(ax * M_PI / 360.0) * sin(az * M_PI / 360.0);
	q[3] = cos(az * M_PI / 360.0) * cos(ax * M_PI / 360.0);
	e[0] = ax;
	e[1] = 0.0;
	e[2] = az;
	if ((a = cJSON_CreateArray()) == NULL) {
		oom(reply);
		return;
	}
	cJSON_AddItemToArray(a, cJSON_CreateDoubleArray(q, 4));
	cJSON_AddItemToArray(a, cJSON_CreateDoubleArray(e, 3));
	put(reply, "installation_angle", a);
}

HANDLER(set_installation_angle)
{
	static const struct field f[] = {
		{"angleX", F_NUM, 0, 0.0, 180.0, false},
		{"angleZ", F_NUM, 0, 0.0, 360.0, false},
	};
	double az;

	if (req_num(req, reply, "angleZ", 0.0, 0.0, 360.0, &az) == -1)
		return;
	if (az >= 360.0) {
		fail(reply, ERR_PARAM, "%s: angleZ must be below 360",
		    rname(reply));
		return;
	}
	store(m, req, reply, "installation", INSTALL_DEF, FIELDS(f));
}

HANDLER(set_auto_manual_mode)
{
	int mode;

	if (req_int(req, reply, "mode", REQ, 0, 1, &mode) == 0)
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

	store(m, req, reply, "vibsuppress", VIB_DEF, FIELDS(f));
}

HANDLER(vib_suppress_on)
{
	static const struct field f[] = {
		{"frequency", F_NUM, 0, 0.1, 405.0, false},
	};
	cJSON *g;

	if (store(m, req, reply, "vibsuppress", VIB_DEF, FIELDS(f)) == 0 &&
	    (g = group(m, reply, "vibsuppress", VIB_DEF)) != NULL)
		put_num(g, "on", 1);
}

HANDLER(vib_suppress_off)
{
	cJSON *g = group(m, reply, "vibsuppress", VIB_DEF);

	if (g != NULL)
		put_num(g, "on", 0);
}

/* --- motion commands ---------------------------------------------------- */

HANDLER(jog)
{
	int mode, coord, axis;
	double vel = 0.0, pos = 0.0;
	const char *msg = NULL;

	if (req_int(req, reply, "jog_mode", REQ, 0, 3, &mode) == -1 ||
	    req_int(req, reply, "coord_map", REQ, 0, 2, &coord) == -1 ||
	    req_int(req, reply, "jnum", REQ, 0, 5, &axis) == -1)
		return;
	if (mode >= 1 &&
	    req_num(req, reply, "jogvel", REQ, -BIG, BIG, &vel) == -1)
		return;
	if (mode >= 2 &&
	    req_num(req, reply, "poscmd", REQ, -BIG, BIG, &pos) == -1)
		return;
	/* Stopping a jog is always accepted. */
	if (mode != 0 && motion_gate(m, reply) == -1)
		return;
	if (mode == 1 && m->st.jog_vel[axis] != 0.0) {
		refuse(reply, "axis is jogging: stop it first");
		return;
	}
	if (mode == 1 && vel == 0.0) {
		fail(reply, ERR_PARAM, "jog: jogvel must not be 0");
		return;
	}
	if (mock_jog(m, mode, coord, axis, vel, pos, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(joint_move)
{
	double jp[6], target[6], speed;
	int rel, line, i;

	if (req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    req_vec6(req, reply, "jointPosition", jp) == -1 ||
	    req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    motion_opts(req, reply, &line) == -1 ||
	    motion_gate(m, reply) == -1)
		return;
	plan_start(m, target);
	for (i = 0; i < 6; i++)
		target[i] = rel ? target[i] + jp[i] : jp[i];
	queue_joint(m, req, reply, target, speed, line);
}

/* end_move: to a Cartesian pose by a joint move; speed is in deg/s. */
HANDLER(end_move)
{
	double pose[6], speed;
	int line;

	if (req_vec6(req, reply, "endPosition", pose) == -1 ||
	    req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    motion_opts(req, reply, &line) == -1 ||
	    motion_gate(m, reply) == -1)
		return;
	queue_pose(m, req, reply, pose, speed, line);
}

/*
 * moveL: the mock does not move in a straight line; it moves to the end
 * pose at the joint speed that makes the move last as long as the line
 * would at the commanded mm/s (see cart_to_joint_speed).
 */
HANDLER(moveL)
{
	double cp[6], ja[6], jb[6], pa[6], pb[6], speed, ori_vel, ori_acc;
	int rel, line, i;

	if (req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    req_vec6(req, reply, "cartPosition", cp) == -1 ||
	    req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    req_num(req, reply, "ori_vel", 180.0, 1e-6, BIG, &ori_vel) == -1 ||
	    req_num(req, reply, "ori_acc", 720.0, 0.0, BIG, &ori_acc) == -1 ||
	    motion_opts(req, reply, &line) == -1 ||
	    motion_gate(m, reply) == -1)
		return;
	plan_start(m, ja);
	mock_tcp_pose(m, ja, pa);
	for (i = 0; i < 6; i++)
		pb[i] = rel ? pa[i] + cp[i] : cp[i];
	if (pose_to_joints(m, pb, ja, jb) == -1) {
		refuse(reply, "target pose is out of reach");
		return;
	}
	queue_pose(m, req, reply, pb,
	    cart_to_joint_speed(pa, pb, ja, jb, dist3(pa, pb), speed, ori_vel),
	    line);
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

	if (req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    req_vec6(req, reply, "pos_mid", mid) == -1 ||
	    req_vec6(req, reply, "pos_end", end) == -1 ||
	    req_num(req, reply, "speed", REQ, 1e-6, BIG, &speed) == -1 ||
	    req_num(req, reply, "circle_mode", 0.0, -BIG, BIG, &d) == -1 ||
	    req_num(req, reply, "circle_cnt", 0.0, 0.0, BIG, &d) == -1 ||
	    motion_opts(req, reply, &line) == -1 ||
	    motion_gate(m, reply) == -1)
		return;
	plan_start(m, ja);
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
	if (dist3(pa, pm) < 1e-6 || dist3(pm, pb) < 1e-6 ||
	    (dist3(pa, pb) > 1e-6 &&
	    d <= 1e-6 * dist3(pa, pm) * dist3(pa, pb))) {
		refuse(reply, "the three points define no arc");
		return;
	}
	if (pose_to_joints(m, pb, ja, jb) == -1) {
		refuse(reply, "target pose is out of reach");
		return;
	}
	queue_pose(m, req, reply, pb,
	    cart_to_joint_speed(pa, pb, ja, jb,
	    dist3(pa, pm) + dist3(pm, pb), speed, 0.0), line);
}

HANDLER(get_motion_state)
{
	const struct mock_state *st = &m->st;

	cJSON_AddNumberToObject(reply, "queue", st->queue_len);
	cJSON_AddBoolToObject(reply, "queue_full",
	    st->queue_len >= MOCK_MOTION_QUEUE);
	cJSON_AddNumberToObject(reply, "active_queue", is_moving(st) ? 1 : 0);
	cJSON_AddBoolToObject(reply, "inpos", !is_moving(st));
	cJSON_AddBoolToObject(reply, "paused", st->interp_state == 2);
	cJSON_AddNumberToObject(reply, "err_add_line", 0);
	cJSON_AddNumberToObject(reply, "motion_line", st->motion_line);
}

/* --- frames and robot parameters ---------------------------------------- */

HANDLER(get_dh_param)
{
	show(m, reply, "dh_param",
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
		cJSON_AddItemToArray(a, cJSON_CreateDoubleArray(v[i], 6));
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

	if (req_int(req, reply, "id", REQ, 1, 15, &id) == -1 ||
	    req_vec6(req, reply, vkey, v) == -1 ||
	    (name = req_str(req, reply, "name", "", MOCK_NAME_MAX - 1)) == NULL)
		return;
	memcpy(offs[id], v, sizeof(v));
	if (name[0] != '\0')
		snprintf(names[id], MOCK_NAME_MAX, "%s", name);
}

HANDLER(get_user_offsets)
{
	put(reply, "user_offsets",
	    vec6_list((const double (*)[6])m->st.user_offsets, MOCK_USERS));
}

/* The offset comes as "userffset" (sic); "useroffset" is taken too. */
HANDLER(set_user_offsets)
{
	set_frame(reply, req, member(req, "userffset") == NULL &&
	    member(req, "useroffset") != NULL ? "useroffset" : "userffset",
	    m->st.user_offsets, m->st.user_names);
}

HANDLER(get_curr_user_offset)
{
	put_vec(reply, "user_offset", m->st.user_offsets[m->st.user_id], 6);
}

HANDLER(set_user_id)
{
	int id;

	if (req_int(req, reply, "user_frame_id", REQ, 0, MOCK_USERS - 1,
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

	if (req_int(req, reply, "tool_id", REQ, 0, MOCK_TOOLS - 1, &id) == 0)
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
	put(reply, "tool_offsets",
	    vec6_list((const double (*)[6])m->st.tool_offsets, MOCK_TOOLS));
}

HANDLER(get_curr_tool_offset)
{
	put_vec(reply, "tool_offset", m->st.tool_offsets[m->st.tool_id], 6);
}

HANDLER(set_payload)
{
	double mass, c[3];

	if (req_num(req, reply, "mass", REQ, 0.0, 1000.0, &mass) == -1)
		return;
	if (member(req, "centroid") != NULL) {
		if (req_vec(req, reply, "centroid", 3, c) == -1)
			return;
		memcpy(m->st.payload_centroid, c, sizeof(c));
	}
	m->st.payload_mass = mass;
}

HANDLER(get_payload)
{
	put_vec(reply, "centroid", m->st.payload_centroid, 3);
	cJSON_AddNumberToObject(reply, "mass", m->st.payload_mass);
}

/* --- positions ---------------------------------------------------------- */

HANDLER(get_joint_pos)
{
	put_vec(reply, "joint_pos", m->st.joint_cmd, 6);
}

HANDLER(get_actual_joint_pos)
{
	put_vec(reply, "position", m->st.joint, 6);
}

HANDLER(get_tcp_pos)
{
	double p[6];

	mock_tcp_pose(m, m->st.joint_cmd, p);
	put_vec(reply, "tcp_pos", p, 6);
}

HANDLER(get_actual_tcp_pos)
{
	double p[6];

	mock_tcp_pose(m, m->st.joint, p);
	put_vec(reply, "position", p, 6);
}

HANDLER(rapid_rate)
{
	double r;

	if (req_num(req, reply, "rate_value", REQ, 0.0, 1.0, &r) == 0)
		m->st.rapidrate = r;
}

HANDLER(get_rapid_rate)
{
	cJSON_AddNumberToObject(reply, "value", m->st.rapidrate);
}

/* The mock's soft limit is +-360 degrees on every joint (see jogging). */
HANDLER(is_on_limit)
{
	cJSON_AddNumberToObject(reply, "on_limit",
	    max_abs(m->st.joint_cmd, 6) >= 360.0 - 1e-9 ? 1 : 0);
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

	store(m, req, reply, "motion_planner", "{\"type\": 1}", FIELDS(f));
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

	if (req_int(req, reply, "relFlag", REQ, 0, 1, &on) == -1 ||
	    req_num(req, reply, "is_block", 0.0, 0.0, 1.0, &d) == -1)
		return;
	if (!on) {
		m->st.servo_mode = false;
		return;
	}
	if (enabled_gate(m, reply) == -1)
		return;
	if (m->st.drag_mode) {
		refuse(reply, "robot is in drag mode");
		return;
	}
	if (program_active(&m->st)) {
		refuse(reply, "a program is running");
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
	if (max_abs(d, 6) / (SERVO_CYCLE_S * steps) > SERVO_MAX_DEG_S) {
		fail(reply, ERR_PARAM, "%s: step exceeds the joint speed limit",
		    rname(reply));
		return;
	}
	if (max_abs(target, 6) > 720.0) {
		fail(reply, ERR_PARAM, "%s: target out of range",
		    rname(reply));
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
		fail(reply, ERR_SERVO, "%s is only accepted in servo move mode",
		    rname(reply));
		return -1;
	}
	if ((why = cannot_move(&m->st)) != NULL) {
		refuse(reply, why);
		return -1;
	}
	return 0;
}

HANDLER(servo_j)
{
	double jp[6], target[6];
	int rel, steps, i;

	if (req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    req_vec6(req, reply, "jointPosition", jp) == -1 ||
	    req_int(req, reply, "stepNum", 1.0, 1, 10000, &steps) == -1 ||
	    servo_gate(m, reply) == -1)
		return;
	for (i = 0; i < 6; i++)
		target[i] = rel ? m->st.joint_cmd[i] + jp[i] : jp[i];
	servo_apply(m, reply, target, steps);
}

/* The pose comes as "catPosition" (sic); "cartPosition" is taken too. */
HANDLER(servo_p)
{
	double cp[6], pose[6], target[6];
	int rel, steps, i;

	if (req_int(req, reply, "relFlag", 0.0, 0, 1, &rel) == -1 ||
	    req_vec6(req, reply, member(req, "catPosition") == NULL &&
	    member(req, "cartPosition") != NULL ? "cartPosition" :
	    "catPosition", cp) == -1 ||
	    req_int(req, reply, "stepNum", 1.0, 1, 10000, &steps) == -1 ||
	    servo_gate(m, reply) == -1)
		return;
	mock_tcp_pose(m, m->st.joint_cmd, pose);
	for (i = 0; i < 6; i++)
		pose[i] = rel ? pose[i] + cp[i] : cp[i];
	if (pose_to_joints(m, pose, m->st.joint_cmd, target) == -1) {
		refuse(reply, "target pose is out of reach");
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

	if (req_int(req, reply, "filter_type", REQ, 0, 5, &type) == -1)
		return;
	for (i = 0; params[type][i] != NULL; i++)
		if (req_num(req, reply, params[type][i], REQ, 0.0, BIG,
		    &v[i]) == -1)
			return;
	if (m->st.servo_mode) {
		refuse(reply, "leave servo move mode to change the filter");
		return;
	}
	if ((g = group(m, reply, "servo_filter", "{}")) == NULL)
		return;
	/* A new filter replaces the old one and all its parameters. */
	while (g->child != NULL)
		cJSON_DeleteItemFromArray(g, 0);
	put_num(g, "filter_type", type);
	for (i = 0; params[type][i] != NULL; i++)
		put_num(g, params[type][i], v[i]);
}

/* --- drag mode ---------------------------------------------------------- */

HANDLER(torque_control_enable)
{
	int on;

	if (req_int(req, reply, "enable_flag", REQ, 0, 1, &on) == -1)
		return;
	if (on) {
		if (enabled_gate(m, reply) == -1)
			return;
		if (m->st.servo_mode) {
			refuse(reply, "robot is in servo move mode");
			return;
		}
		if (is_moving(&m->st) || program_active(&m->st)) {
			refuse(reply, "robot is moving");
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

	if (req_int(req, reply, "mode", REQ, 0, 3, &mode) == -1 ||
	    req_vec6(req, reply, "friction_compensation_ratio", r) == -1)
		return;
	for (i = 0; i < 6; i++)
		if (r[i] < 0.0 || r[i] > 150.0) {
			fail(reply, ERR_PARAM, "%s: ratios must be 0..150",
			    rname(reply));
			return;
		}
	r[6] = 0.0;
	if ((g = group(m, reply, "drag_params", DRAG_DEF)) == NULL)
		return;
	put_num(g, "mode", mode);
	put_vec(g, "friction_compensation_ratio_servo", r, 7);
}

HANDLER(robot_get_drag_parameters)
{
	show(m, reply, "drag_params", DRAG_DEF);
}

/* --- IO ----------------------------------------------------------------- */

/* type (default cabinet), 1-based index and the ignored submod. */
static int
io_args(const cJSON *req, cJSON *reply, int *type, int *idx)
{
	double d;

	if (req_int(req, reply, "type", 0.0, 0, 6, type) == -1 ||
	    req_int(req, reply, "index", REQ, -100000, 100000, idx) == -1 ||
	    req_num(req, reply, "submod", 0.0, -BIG, BIG, &d) == -1)
		return -1;
	return 0;
}

HANDLER(set_digital_output)
{
	const char *msg = NULL;
	int type, idx, v;

	if (io_args(req, reply, &type, &idx) == -1 ||
	    req_int(req, reply, "value", REQ, 0, 1, &v) == -1)
		return;
	if (mock_set_dout(m, type, idx, v, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(get_digital_output)
{
	const char *msg = NULL;
	int type, idx, v;

	if (io_args(req, reply, &type, &idx) == -1)
		return;
	if (mock_get_dout(m, type, idx, &v, &msg) == -1)
		model_fail(reply, msg);
	else
		cJSON_AddNumberToObject(reply, "value", v);
}

HANDLER(get_digital_input)
{
	const char *msg = NULL;
	int type, idx, v;

	if (io_args(req, reply, &type, &idx) == -1)
		return;
	if (mock_get_din(m, type, idx, &v, &msg) == -1)
		model_fail(reply, msg);
	else
		cJSON_AddNumberToObject(reply, "value", v);
}

/*
 * Every input of one type: the cabinet's 16 physical inputs, or as many
 * as the model has of another type.
 */
HANDLER(get_digital_input_status)
{
	const char *msg = NULL;
	cJSON *a;
	double d;
	int type, i, v, n;

	if (req_int(req, reply, "type", 0.0, 0, 6, &type) == -1 ||
	    req_num(req, reply, "submod", 0.0, -BIG, BIG, &d) == -1)
		return;
	if (mock_get_din(m, type, 1, &v, &msg) == -1) {
		model_fail(reply, msg);
		return;
	}
	if ((a = cJSON_CreateArray()) == NULL) {
		oom(reply);
		return;
	}
	n = type == MOCK_IO_CABINET ? 16 : 256;
	for (i = 1; i <= n && mock_get_din(m, type, i, &v, &msg) == 0; i++)
		cJSON_AddItemToArray(a, cJSON_CreateNumber(v));
	put(reply, "din_status", a);
}

HANDLER(set_analog_output)
{
	const char *msg = NULL;
	double v;
	int type, idx;

	if (io_args(req, reply, &type, &idx) == -1 ||
	    req_num(req, reply, "value", REQ, -BIG, BIG, &v) == -1)
		return;
	if (mock_set_aout(m, type, idx, v, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(get_analog_output)
{
	const char *msg = NULL;
	double v;
	int type, idx;

	if (io_args(req, reply, &type, &idx) == -1)
		return;
	if (mock_get_aout(m, type, idx, &v, &msg) == -1)
		model_fail(reply, msg);
	else
		cJSON_AddNumberToObject(reply, "value", v);
}

/* Appends "[v, v, ...]" of n values to a text buffer. */
static void
list_text(char *buf, size_t size, const double *v, size_t n, bool pairs)
{
	size_t i, len;

	len = strlen(buf);
	snprintf(buf + len, size - len, "[");
	for (i = 0; i < n; i++) {
		len = strlen(buf);
		if (pairs)
			snprintf(buf + len, size - len, "%s[0, %g]",
			    i > 0 ? ", " : "", v[i]);
		else
			snprintf(buf + len, size - len, "%s%g",
			    i > 0 ? ", " : "", v[i]);
	}
	len = strlen(buf);
	snprintf(buf + len, size - len, "]");
}

/*
 * The one extension module the mock's feed shows (Modbus TCP, 16 DI/DO,
 * 8 AI/AO); setup and status are JSON text inside strings, as on the
 * controller.
 */
HANDLER(get_extio_status)
{
	const struct mock_state *st = &m->st;
	char status[2048];
	double di[16], dout[16];
	cJSON *o;
	size_t i;

	for (i = 0; i < 16; i++) {
		di[i] = st->ext_din[i];
		dout[i] = st->ext_dout[i];
	}
	snprintf(status, sizeof(status), "[[1, 0, 0, ");
	list_text(status, sizeof(status), di, 16, false);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    ", ");
	list_text(status, sizeof(status), dout, 16, false);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    ", ");
	list_text(status, sizeof(status), st->ext_ain, 8, true);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    ", ");
	list_text(status, sizeof(status), st->ext_aout, 8, true);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    "]]");
	if ((o = cJSON_CreateObject()) == NULL) {
		oom(reply);
		return;
	}
	cJSON_AddNumberToObject(o, "num", 1);
	put(o, "mode", cJSON_Parse("[[1, 0, 0]]"));
	cJSON_AddStringToObject(o, "setup",
	    "[[1, \"MOCKIO\", [1, \"192.168.1.5\", 502], "
	    "[[0, 16], [0, 16], [0, 8], [0, 8]], \"ext_mock0001\", 1, "
	    "1000.0, 3, 1000, 1]]");
	cJSON_AddStringToObject(o, "status", status);
	put(reply, "extio_status", o);
}

/* No input is a function input, as in the feed's funcdi. */
HANDLER(get_funcdi_status)
{
	cJSON *a = cJSON_CreateArray();
	int i;

	for (i = 0; a != NULL && i < 15; i++)
		cJSON_AddItemToArray(a, cJSON_Parse("[-1, -1]"));
	if (a == NULL)
		oom(reply);
	else
		put(reply, "funcdi_status", a);
}

/* --- TIO and RS485 ------------------------------------------------------ */

#define TIO_VOUT_DEF "{\"tio_vout_ena\": 0, \"tio_vout_vol\": 0}"

HANDLER(set_tio_vout_param)
{
	static const struct field f[] = {
		{"tio_vout_ena", F_INT, 0, 0, 1, false},
		{"tio_vout_vol", F_INT, 0, 0, 1, false},
	};

	store(m, req, reply, "tio_vout", TIO_VOUT_DEF, FIELDS(f));
}

HANDLER(get_tio_vout_param)
{
	show(m, reply, "tio_vout", TIO_VOUT_DEF);
}

#define RS_SIGNALS_MAX 8

/* Adds a signal, or changes the one of that name. */
HANDLER(add_tio_rs_signal)
{
	static const char *const reserved[] = {
		"cmdName", "errorCode", "errorMsg", "num",
	};
	const char *name;
	double freq;
	int chn, type, addr;
	cJSON *g, *s;
	size_t i;

	if ((name = req_str(req, reply, "tio_signal_name", NULL, 20)) ==
	    NULL ||
	    req_int(req, reply, "tio_signal_chnId", REQ, 0, 1, &chn) == -1 ||
	    req_int(req, reply, "tio_signal_sigType", REQ, 0, 255,
	    &type) == -1 ||
	    req_int(req, reply, "tio_signal_sigAddr", REQ, 0, 65535,
	    &addr) == -1 ||
	    req_num(req, reply, "frequency", 1.0, 1e-3, 10.0, &freq) == -1)
		return;
	for (i = 0; i < nitems(reserved); i++)
		if (name[0] == '\0' || strcmp(name, reserved[i]) == 0) {
			fail(reply, ERR_PARAM, "%s: bad signal name",
			    rname(reply));
			return;
		}
	if ((g = group(m, reply, "rs_signals", "{}")) == NULL)
		return;
	if (member(g, name) == NULL &&
	    cJSON_GetArraySize(g) >= RS_SIGNALS_MAX) {
		refuse(reply, "too many signals");
		return;
	}
	if ((s = cJSON_CreateObject()) == NULL) {
		oom(reply);
		return;
	}
	put_num(s, "sigType", type);
	put_num(s, "sigAddr", addr);
	put_num(s, "chnId", chn);
	put_num(s, "frequency", freq);
	put_num(s, "value", 0);
	put(g, name, s);
}

HANDLER(get_rs485_signal_list)
{
	const cJSON *g = group(m, reply, "rs_signals", "{}"), *s;

	if (g == NULL)
		return;
	cJSON_AddNumberToObject(reply, "num", cJSON_GetArraySize(g));
	cJSON_ArrayForEach(s, g)
		put(reply, s->string, cJSON_Duplicate(s, 1));
}

HANDLER(del_tio_rs_signal)
{
	const char *name;
	cJSON *g;

	if ((name = req_str(req, reply, "tio_signal_name", NULL, 0)) == NULL ||
	    (g = group(m, reply, "rs_signals", "{}")) == NULL)
		return;
	if (member(g, name) == NULL) {
		refuse(reply, "no such signal");
		return;
	}
	cJSON_DeleteItemFromObjectCaseSensitive(g, name);
}

/*
 * pinMode by pinType: DI two nibbles of 0 (NPN) or 1 (PNP), reported as
 * 0..3; DO two nibbles of 0, 1, 2 or 0xF; AI 0 (analog) or 1 (RS485).
 */
HANDLER(set_tio_pin_mode)
{
	char key[8];
	int type, mode, lo, hi;
	cJSON *g;
	bool ok;

	if (req_int(req, reply, "pinType", REQ, 0, 2, &type) == -1 ||
	    req_int(req, reply, "pinMode", REQ, 0, 255, &mode) == -1)
		return;
	lo = mode & 0xf;
	hi = mode >> 4;
	if (type == 0)
		ok = lo <= 1 && hi <= 1;
	else if (type == 1)
		ok = (lo <= 2 || lo == 0xf) && (hi <= 2 || hi == 0xf);
	else
		ok = mode <= 1;
	if (!ok) {
		fail(reply, ERR_PARAM, "%s: pinMode 0x%x not valid for pinType "
		    "%d", rname(reply), (unsigned)mode, type);
		return;
	}
	if ((g = group(m, reply, "tio_pin_mode", "{}")) == NULL)
		return;
	snprintf(key, sizeof(key), "%d", type);
	put_num(g, key, type == 0 ? (hi << 1) | lo : mode);
}

HANDLER(get_tio_pin_mode)
{
	char key[8];
	int type;

	if (req_int(req, reply, "pinType", REQ, 0, 2, &type) == -1)
		return;
	snprintf(key, sizeof(key), "%d", type);
	cJSON_AddNumberToObject(reply, "pinMode",
	    gnum(m, reply, "tio_pin_mode", "{}", key, 0.0));
}

#define RS485_COMM_DEF							\
	"{\"parity\": 78, \"baudrate\": 115200, \"stopbit\": 1, "	\
	"\"databit\": 8, \"slaveId\": 0}"

HANDLER(set_rs485_chn_comm)
{
	static const struct field f[] = {
		{"slaveId", F_INT, 0, 0, 247, true},
		{"baudrate", F_INT, 0, 4800, 230400, false},
		{"databit", F_INT, 0, 7, 9, false},
		{"stopbit", F_INT, 0, 1, 2, false},
		{"parity", F_INT, 0, 69, 79, false},
	};
	static const int bauds[] = {
		4800, 9600, 14400, 19200, 38400, 57600, 115200, 230400,
	};
	char name[24];
	int chn, baud, parity;
	size_t i;

	if (req_int(req, reply, "chn_id", REQ, 0, 1, &chn) == -1 ||
	    req_int(req, reply, "baudrate", REQ, 0, 1000000, &baud) == -1 ||
	    req_int(req, reply, "parity", REQ, 0, 255, &parity) == -1)
		return;
	for (i = 0; i < nitems(bauds) && bauds[i] != baud; i++)
		;
	if (i == nitems(bauds)) {
		fail(reply, ERR_PARAM, "%s: unsupported baudrate %d",
		    rname(reply), baud);
		return;
	}
	if (parity != 69 && parity != 78 && parity != 79) {
		fail(reply, ERR_PARAM, "%s: parity must be 78, 79 or 69",
		    rname(reply));
		return;
	}
	snprintf(name, sizeof(name), "rs485_comm.%d", chn);
	store(m, req, reply, name, RS485_COMM_DEF, FIELDS(f));
}

HANDLER(get_rs485_chn_comm)
{
	char name[24];
	int chn;

	if (req_int(req, reply, "chn_id", REQ, 0, 1, &chn) == -1)
		return;
	snprintf(name, sizeof(name), "rs485_comm.%d", chn);
	show(m, reply, name, RS485_COMM_DEF);
}

/* Channel modes: 0 Modbus RTU, 1 raw RS485, 2 torque sensor. */
HANDLER(set_rs485_chn_mode)
{
	char key[8];
	int chn, mode;
	cJSON *g;

	if (req_int(req, reply, "chnId", REQ, 0, 1, &chn) == -1 ||
	    req_int(req, reply, "chnMode", REQ, 0, 2, &mode) == -1 ||
	    (g = group(m, reply, "rs485_mode", "{}")) == NULL)
		return;
	snprintf(key, sizeof(key), "%d", chn);
	put_num(g, key, mode);
}

static int
chn_mode(struct mock *m, cJSON *reply, int chn)
{
	char key[8];

	snprintf(key, sizeof(key), "%d", chn);
	return (int)gnum(m, reply, "rs485_mode", "{}", key, 0.0);
}

HANDLER(get_rs485_chn_mode)
{
	int chn;

	if (req_int(req, reply, "chnId", REQ, 0, 1, &chn) == 0)
		cJSON_AddNumberToObject(reply, "chnMode", chn_mode(m, reply,
		    chn));
}

/* Raw bytes go out only on a channel in raw RS485 mode. */
HANDLER(send_tio_rs_command)
{
	const cJSON *buf = member(req, "cmdBuf");
	int chn;

	if (req_int(req, reply, "chn_id", REQ, 0, 1, &chn) == -1)
		return;
	if (buf == NULL || cJSON_IsNull(buf)) {
		fail(reply, ERR_PARAM, "%s: missing cmdBuf", rname(reply));
		return;
	}
	if (chn_mode(m, reply, chn) != 1)
		refuse(reply, "channel is not in raw RS485 mode");
}

/* Each signal as [name, chnId, sigType, sigAddr, value, frequency]. */
HANDLER(get_tio_signals)
{
	static const char *const cols[] = {
		"chnId", "sigType", "sigAddr", "value", "frequency",
	};
	const cJSON *g = group(m, reply, "rs_signals", "{}"), *s;
	cJSON *a, *e;
	double d;
	size_t i;

	if (g == NULL || (a = cJSON_CreateArray()) == NULL)
		return;
	cJSON_ArrayForEach(s, g) {
		if ((e = cJSON_CreateArray()) == NULL)
			break;
		cJSON_AddItemToArray(e, cJSON_CreateString(s->string));
		for (i = 0; i < nitems(cols); i++) {
			if (json_num(member(s, cols[i]), &d) == -1)
				d = 0.0;
			cJSON_AddItemToArray(e, cJSON_CreateNumber(d));
		}
		cJSON_AddItemToArray(a, e);
	}
	put(reply, "signals", a);
}

/* --- programs ----------------------------------------------------------- */

HANDLER(load_program)
{
	const char *name, *msg = NULL;

	if ((name = req_str(req, reply, "programName", NULL,
	    sizeof(m->st.program) - 1)) == NULL)
		return;
	if (mock_program_load(m, name, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(get_loaded_program)
{
	if (m->st.program[0] == '\0')
		refuse(reply, "no program loaded");
	else
		cJSON_AddStringToObject(reply, "programName", m->st.program);
}

HANDLER(play_program)
{
	const char *msg = NULL;

	if (m->st.servo_mode) {
		refuse(reply, "robot is in servo move mode");
		return;
	}
	if (m->st.drag_mode) {
		refuse(reply, "robot is in drag mode");
		return;
	}
	if (mock_program_play(m, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(pause_program)
{
	const char *msg = NULL;

	if (mock_program_pause(m, &msg) == -1)
		model_fail(reply, msg);
}

HANDLER(resume_program)
{
	const char *msg = NULL;

	if (mock_program_resume(m, &msg) == -1)
		model_fail(reply, msg);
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
	case 2:
		return "paused";
	case 3:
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

	if ((alias = req_str(req, reply, "alias", NULL, 0)) == NULL ||
	    (g = group(m, reply, "variables", VARS_DEF)) == NULL)
		return;
	if ((v = member(g, alias)) == NULL) {
		refuse(reply, "no such variable");
		return;
	}
	cJSON_AddStringToObject(reply, "alias", alias);
	put(reply, "type", cJSON_Duplicate(member(v, "type"), 1));
	put(reply, "value", cJSON_Duplicate(member(v, "value"), 1));
}

/*
 * Changes an existing variable; a numeric one (type 0) takes a number or
 * a numeric string and keeps it as a number.
 */
HANDLER(modify_user_defined_variable)
{
	const cJSON *val = member(req, "value");
	const char *alias;
	double d, cur;
	cJSON *g, *v;
	int type;

	if ((alias = req_str(req, reply, "alias", NULL, 0)) == NULL ||
	    (g = group(m, reply, "variables", VARS_DEF)) == NULL)
		return;
	if ((v = cJSON_GetObjectItemCaseSensitive(g, alias)) == NULL) {
		refuse(reply, "no such variable");
		return;
	}
	if (json_num(member(v, "type"), &cur) == -1)
		cur = 0.0;
	if (req_int(req, reply, "type", cur, 0, 4, &type) == -1)
		return;
	if ((double)type != cur) {
		refuse(reply, "variable has another type");
		return;
	}
	if (val == NULL) {
		fail(reply, ERR_PARAM, "%s: missing value", rname(reply));
		return;
	}
	if (type == 0) {
		if (json_num(val, &d) == -1) {
			fail(reply, ERR_PARAM, "%s: value is not a number",
			    rname(reply));
			return;
		}
		put_num(v, "value", d);
	} else
		put(v, "value", cJSON_Duplicate(val, 1));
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

	if (req_int(req, reply, "sensitivityVal", REQ, 0, 7, &level) == 0)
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

	if (req_vec6(req, reply, "jointPosition", j) == -1)
		return;
	mock_tcp_pose(m, j, p);
	put_vec(reply, "cartPosition", p, 6);
}

/* The reference joints default to the commanded ones. */
HANDLER(kine_inverse)
{
	double ref[6], p[6], j[6];

	if (req_vec6(req, reply, "cartPosition", p) == -1)
		return;
	if (member(req, "jointPosition") == NULL)
		memcpy(ref, m->st.joint_cmd, sizeof(ref));
	else if (req_vec6(req, reply, "jointPosition", ref) == -1)
		return;
	if (pose_to_joints(m, p, ref, j) == -1) {
		fail(reply, ERR_KINE, "call kine_inverse failed: no solution");
		return;
	}
	put_vec(reply, "jointPosition", j, 6);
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

	store(m, req, reply, "traj_config", TRAJ_CONFIG_DEF, FIELDS(f));
}

HANDLER(get_traj_config)
{
	show(m, reply, "traj_config", TRAJ_CONFIG_DEF);
}

#define TRAJ_SAMPLE_DEF "{\"sampleStatus\": 0, \"filename\": \"\"}"
#define TRAJ_FILES_DEF	"{\"trajTrackFileName\": [\"pythonTrack1\", \"test\"]}"

/* The recorded files' names, as a JSON array in the settings. */
static cJSON *
traj_files(struct mock *m, cJSON *reply)
{
	cJSON *g = group(m, reply, "traj_files", TRAJ_FILES_DEF);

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

	if (req_int(req, reply, "mode", REQ, 0, 1, &mode) == -1 ||
	    (name = req_str(req, reply, "filename", mode ? NULL : "",
	    100)) == NULL ||
	    (g = group(m, reply, "traj_sample", TRAJ_SAMPLE_DEF)) == NULL ||
	    (files = traj_files(m, reply)) == NULL)
		return;
	if (mode == 1) {
		if (name[0] == '\0') {
			fail(reply, ERR_PARAM, "%s: filename is empty",
			    rname(reply));
			return;
		}
		if (gnum(m, reply, "traj_sample", TRAJ_SAMPLE_DEF,
		    "sampleStatus", 0.0) != 0.0) {
			refuse(reply, "already recording");
			return;
		}
		put_num(g, "sampleStatus", 1);
		put(g, "filename", cJSON_CreateString(name));
		return;
	}
	if (gnum(m, reply, "traj_sample", TRAJ_SAMPLE_DEF, "sampleStatus",
	    0.0) != 0.0) {
		name = cJSON_GetStringValue(member(g, "filename"));
		if (name != NULL && name[0] != '\0' &&
		    traj_find(files, name) == -1)
			cJSON_AddItemToArray(files, cJSON_CreateString(name));
	}
	put_num(g, "sampleStatus", 0);
}

HANDLER(get_traj_sample_status)
{
	cJSON_AddNumberToObject(reply, "sampleStatus",
	    gnum(m, reply, "traj_sample", TRAJ_SAMPLE_DEF, "sampleStatus",
	    0.0));
}

HANDLER(get_exist_traj_file_name)
{
	show(m, reply, "traj_files", TRAJ_FILES_DEF);
}

HANDLER(rename_traj_file_name)
{
	const char *src, *dest;
	cJSON *files;
	int i;

	if ((src = req_str(req, reply, "src", NULL, 0)) == NULL ||
	    (dest = req_str(req, reply, "dest", NULL, 100)) == NULL ||
	    (files = traj_files(m, reply)) == NULL)
		return;
	if ((i = traj_find(files, src)) == -1) {
		refuse(reply, "no such trajectory file");
		return;
	}
	if (dest[0] == '\0' || traj_find(files, dest) != -1) {
		refuse(reply, "destination name is empty or taken");
		return;
	}
	cJSON_ReplaceItemInArray(files, i, cJSON_CreateString(dest));
}

/* The file name of a trajectory command: "fileName", or "filename". */
static const char *
traj_arg(const cJSON *req, cJSON *reply, cJSON *files, int *i)
{
	const char *name;

	name = req_str(req, reply, member(req, "fileName") == NULL &&
	    member(req, "filename") != NULL ? "filename" : "fileName", NULL, 0);
	if (name == NULL)
		return NULL;
	if ((*i = traj_find(files, name)) == -1) {
		refuse(reply, "no such trajectory file");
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

/* --- force and torque sensors ------------------------------------------- */

HANDLER(get_ft_sensor_basic_info)
{
	show(m, reply, "ft_sensors",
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
	const cJSON *rules = member(req, "rules"), *r;
	cJSON *g, *stored, *slot[3] = {NULL}, *v;
	int id;
	size_t i;

	if (!cJSON_IsArray(rules) || cJSON_GetArraySize(rules) == 0) {
		fail(reply, ERR_PARAM, "%s: rules must be a non-empty array",
		    rname(reply));
		return;
	}
	if ((g = group(m, reply, "ft_rules", FT_RULES_DEF)) == NULL)
		return;
	stored = cJSON_GetObjectItemCaseSensitive(g, "rules");
	/* Check them all on copies first, then swap the copies in. */
	cJSON_ArrayForEach(r, rules) {
		if (!cJSON_IsObject(r)) {
			fail(reply, ERR_PARAM,
			    "%s: each rule must be an object", rname(reply));
			goto bad;
		}
		if (req_int(r, reply, "rule_id", REQ, 0, 2, &id) == -1)
			goto bad;
		if (slot[id] == NULL &&
		    (slot[id] = cJSON_Duplicate(cJSON_GetArrayItem(stored, id),
		    1)) == NULL) {
			oom(reply);
			goto bad;
		}
		for (i = 0; i < nitems(f); i++) {
			if (field_value(r, reply, &f[i], &v) == -1)
				goto bad;
			if (v != NULL)
				put(slot[id], f[i].name, v);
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
	show(m, reply, "ft_rules", FT_RULES_DEF);
}

/* Sensor models 1..6, or 10 for the one built into the flange. */
HANDLER(set_torsenosr_brand)
{
	static const struct field f[] = {
		{"sensor_brand", F_INT, 0, 1, 10, false},
	};
	int b;

	if (req_int(req, reply, "sensor_brand", REQ, 1, 10, &b) == -1)
		return;
	if (b > 6 && b != 10) {
		fail(reply, ERR_PARAM, "%s: sensor_brand must be 1..6 or 10",
		    rname(reply));
		return;
	}
	store(m, req, reply, "torsensor_brand", "{\"sensor_brand\": 1}",
	    FIELDS(f));
}

HANDLER(get_torsenosr_brand)
{
	show(m, reply, "torsensor_brand", "{\"sensor_brand\": 1}");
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

	if (req_vec6(req, reply, "jointPosition", j) == -1 ||
	    motion_gate(m, reply) == -1 ||
	    (g = group(m, reply, "payload_identify", IDENT_DEF)) == NULL)
		return;
	put_num(g, "identify_status", 0);
	put_num(g, "mass", m->st.payload_mass);
	put_vec(g, "centroid", m->st.payload_centroid, 3);
}

HANDLER(get_torq_sensor_identify_staus)
{
	cJSON_AddNumberToObject(reply, "identify_status",
	    gnum(m, reply, "payload_identify", IDENT_DEF, "identify_status",
	    1.0));
}

HANDLER(get_torq_sensor_payload_identify_result)
{
	cJSON *g = group(m, reply, "payload_identify", IDENT_DEF);

	if (g == NULL)
		return;
	put(reply, "centroid", cJSON_Duplicate(member(g, "centroid"), 1));
	put(reply, "mass", cJSON_Duplicate(member(g, "mass"), 1));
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

	if (req_int(req, reply, "sensor_id", REQ, 0, 16, &id) == -1)
		return;
	snprintf(name, sizeof(name), "tool_payload.%d", id);
	store(m, req, reply, name, TOOL_PAYLOAD_DEF, FIELDS(f));
}

HANDLER(get_tool_payload)
{
	char name[32];
	int id;

	if (req_int(req, reply, "sensor_id", 1.0, 0, 16, &id) == -1)
		return;
	snprintf(name, sizeof(name), "tool_payload.%d", id);
	show(m, reply, name, TOOL_PAYLOAD_DEF);
}

HANDLER(set_cst_force_ctrl_frame)
{
	static const struct field f[] = {
		{"cstForceFrame", F_INT, 0, 0, 1, false},
	};

	store(m, req, reply, "cst_force_frame", "{\"cstForceFrame\": 1}",
	    FIELDS(f));
}

HANDLER(get_cst_force_ctrl_frame)
{
	show(m, reply, "cst_force_frame", "{\"cstForceFrame\": 1}");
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
	cJSON *g, *rows, *row;
	int axis, i;

	if (req_int(req, reply, "axis", REQ, 0, 5, &axis) == -1 ||
	    (g = group(m, reply, name, defs)) == NULL)
		return;
	rows = cJSON_GetObjectItemCaseSensitive(g, table);
	row = cJSON_GetArrayItem(rows, axis);
	for (i = 0; i < n && i < 8; i++) {
		if (json_num(cJSON_GetArrayItem(row, i), &d) == -1)
			d = 0.0;
		if (req_num(req, reply, keys[i], d, -BIG, BIG, &v[i]) == -1)
			return;
	}
	if (strcmp(keys[0], "opt") == 0 && v[0] != 0.0 && v[0] != 1.0) {
		fail(reply, ERR_PARAM, "%s: opt must be 0 or 1", rname(reply));
		return;
	}
	cJSON_ReplaceItemInArray(rows, axis, cJSON_CreateDoubleArray(v, n));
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
	show(m, reply, "admit_config", ADMIT_DEF);
}

HANDLER(set_torque_sensor_mode)
{
	static const struct field f[] = {
		{"sensor_mode", F_INT, 0, 0, 1, false},
	};

	store(m, req, reply, "torque_sensor_mode", "{\"sensor_mode\": 1}",
	    FIELDS(f));
}

#define TOOL_DRIVE_STAT_DEF "{\"enable_flag\": 0, \"drive_stat\": 0}"

/* Tool drive needs an enabled robot and a sensor that is on. */
HANDLER(enable_tool_drive)
{
	cJSON *g;
	int on;

	if (req_int(req, reply, "enable_flag", REQ, 0, 1, &on) == -1)
		return;
	if (on && (enabled_gate(m, reply) == -1))
		return;
	if (on && gnum(m, reply, "torque_sensor_mode", "{\"sensor_mode\": 1}",
	    "sensor_mode", 1.0) == 0.0) {
		refuse(reply, "torque sensor is off");
		return;
	}
	if ((g = group(m, reply, "tool_drive_stat", TOOL_DRIVE_STAT_DEF)) !=
	    NULL)
		put_num(g, "enable_flag", on);
}

#define COMPLIANT_DEF "{\"compliance_type\": 0, \"sensor_compensation\": 1}"

HANDLER(get_compliant_type)
{
	show(m, reply, "compliant_type", COMPLIANT_DEF);
}

HANDLER(set_compliant_type)
{
	static const struct field f[] = {
		{"sensor_compensation", F_INT, 0, 0, 1, false},
		{"compliance_type", F_INT, 0, 0, 2, false},
	};

	store(m, req, reply, "compliant_type", COMPLIANT_DEF, FIELDS(f));
}

HANDLER(get_torque_sensor_mode)
{
	double d;

	if (req_num(req, reply, "sensor_id", 1.0, 0.0, 16.0, &d) == 0)
		show(m, reply, "torque_sensor_mode", "{\"sensor_mode\": 1}");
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

	store(m, req, reply, "torque_sensor_comm", TORQUE_COMM_DEF, FIELDS(f));
}

HANDLER(get_torque_sensor_comm)
{
	show(m, reply, "torque_sensor_comm", TORQUE_COMM_DEF);
}

HANDLER(set_torque_sensor_filter)
{
	static const struct field f[] = {
		{"torqueSensorFilter", F_NUM, 0, 0.0, 10000.0, false},
	};

	store(m, req, reply, "torque_sensor_filter",
	    "{\"torqueSensorFilter\": 1.0}", FIELDS(f));
}

HANDLER(get_torque_sensor_filter)
{
	show(m, reply, "torque_sensor_filter", "{\"torqueSensorFilter\": 1.0}");
}

#define CST_STAT_DEF "{\"cst_force_ctrl_stat\": 0}"

/* Ends constant force and speed compliance (tool drive stays). */
HANDLER(disable_force_control)
{
	cJSON *g;

	if ((g = group(m, reply, "compliant_type", COMPLIANT_DEF)) != NULL)
		put_num(g, "compliance_type", 0);
	if ((g = group(m, reply, "cst_force_stat", CST_STAT_DEF)) != NULL)
		put_num(g, "cst_force_ctrl_stat", 0);
}

HANDLER(set_vel_compliant_ctrl)
{
	static const struct field f[] = {
		{"compliant_ctrl", F_VEC, 5, 0.0, BIG, false},
	};

	store(m, req, reply, "vel_compliant", "{}", FIELDS(f));
}

HANDLER(set_compliance_condition)
{
	static const struct field f[] = {
		{"compliant_condition", F_VEC, 6, -BIG, BIG, false},
	};

	store(m, req, reply, "compliance_condition", "{}", FIELDS(f));
}

#define SOFT_LIMIT_DEF							\
	"{\"torqueSensorSoftLimit\": {\"Fx\": 1.0, \"Fy\": 1.0, "	\
	"\"Fz\": 1.0, \"Mx\": 1.0, \"My\": 1.0, \"Mz\": 1.0}}"

/* Each of Fx .. Mz given replaces the stored limit. */
HANDLER(set_torque_sensor_soft_limit)
{
	static const char *const keys[] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
	const cJSON *lim = member(req, "torqueSensorSoftLimit");
	double v[6];
	cJSON *g, *stored;
	size_t i;

	if (!cJSON_IsObject(lim)) {
		fail(reply, ERR_PARAM, "%s: torqueSensorSoftLimit must be an "
		    "object", rname(reply));
		return;
	}
	if ((g = group(m, reply, "torque_soft_limit", SOFT_LIMIT_DEF)) == NULL)
		return;
	stored = cJSON_GetObjectItemCaseSensitive(g, "torqueSensorSoftLimit");
	for (i = 0; i < 6; i++)
		if (json_num(member(stored, keys[i]), &v[i]) == -1 ||
		    req_num(lim, reply, keys[i], v[i], 0.0, BIG, &v[i]) == -1)
			return;
	for (i = 0; i < 6; i++)
		put_num(stored, keys[i], v[i]);
}

HANDLER(get_torque_sensor_soft_limit)
{
	show(m, reply, "torque_soft_limit", SOFT_LIMIT_DEF);
}

#define REF_POINT_DEF "{\"torque_ref_point\": [0.0, 0.0, 0.0]}"

HANDLER(set_torque_ref_point)
{
	static const struct field f[] = {
		{"torque_ref_point", F_VEC, 3, -BIG, BIG, false},
	};

	store(m, req, reply, "torque_ref_point", REF_POINT_DEF, FIELDS(f));
}

HANDLER(get_torque_ref_point)
{
	show(m, reply, "torque_ref_point", REF_POINT_DEF);
}

#define SENSITIVITY_DEF							\
	"{\"threshold\": [30.5, 1.6250000000000002], "			\
	"\"threshold_percent\": [0.3, 0.3, 0.3, 0.3, 0.3, 0.3]}"

HANDLER(set_end_sensor_sensitivity_threshold)
{
	static const struct field f[] = {
		{"threshold_percent", F_VEC, 6, 0.0, 1.0, false},
	};

	store(m, req, reply, "end_sensitivity", SENSITIVITY_DEF, FIELDS(f));
}

HANDLER(get_end_sensor_sensitivity_threshold)
{
	show(m, reply, "end_sensitivity", SENSITIVITY_DEF);
}

HANDLER(set_fusion_drive_sensitivity_level)
{
	static const struct field f[] = {
		{"sensitivity_level", F_INT, 0, 0, 5, false},
	};

	store(m, req, reply, "fusion_drive", "{\"sensitivity_level\": 0}",
	    FIELDS(f));
}

HANDLER(get_fusion_drive_sensitivity_level)
{
	show(m, reply, "fusion_drive", "{\"sensitivity_level\": 0}");
}

HANDLER(set_motion_limit_warning_range)
{
	static const struct field f[] = {
		{"range_level", F_INT, 0, 1, 5, false},
	};

	store(m, req, reply, "motion_limit_warning", "{\"range_level\": 1}",
	    FIELDS(f));
}

HANDLER(get_motion_limit_warning_range)
{
	show(m, reply, "motion_limit_warning", "{\"range_level\": 1}");
}

HANDLER(get_torque_sensor_data)
{
	double d;

	if (req_num(req, reply, "type", 1.0, 1.0, 3.0, &d) == 0)
		show(m, reply, "torque_sensor_data",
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
		{"opt", F_VEC, 6, -BIG, BIG, true},
		{"lowerlimiton", F_VEC, 6, -BIG, BIG, true},
		{"lowerlimit", F_VEC, 6, -BIG, BIG, true},
		{"upperlimiton", F_VEC, 6, -BIG, BIG, true},
		{"upperlimit", F_VEC, 6, -BIG, BIG, true},
	};

	store(m, req, reply, "force_stop_condition", "{}", FIELDS(f));
}

#define SPEED_LIMIT_DEF "{\"angular_speed_limit\": 10.0, \"speed_limit\": 10.0}"

static const struct field speed_limit_f[] = {
	{"speed_limit", F_NUM, 0, 0.0, BIG, false},
	{"angular_speed_limit", F_NUM, 0, 0.0, BIG, false},
};

HANDLER(set_compliant_speed_limit)
{
	store(m, req, reply, "compliant_speed_limit", SPEED_LIMIT_DEF,
	    FIELDS(speed_limit_f));
}

HANDLER(get_compliant_speed_limit)
{
	show(m, reply, "compliant_speed_limit", SPEED_LIMIT_DEF);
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

	if (req_num(req, reply, "rigidity", 0.0, 0.0, 1.0, &r) == -1 ||
	    req_num(req, reply, "rebound", 0.0, 0.0, BIG, &r) == -1)
		return;
	set_axis_row(m, req, reply, "tool_drive_config", TOOL_DRIVE_DEF,
	    "force_ctrl_config", keys, (int)nitems(keys));
}

HANDLER(get_tool_drive_config)
{
	show(m, reply, "tool_drive_config", TOOL_DRIVE_DEF);
}

HANDLER(enable_cst_force_ctrl)
{
	cJSON *g;
	int on;

	if (req_int(req, reply, "enable_flag", REQ, 0, 1, &on) == -1)
		return;
	if (on && enabled_gate(m, reply) == -1)
		return;
	if ((g = group(m, reply, "cst_force_stat", CST_STAT_DEF)) != NULL)
		put_num(g, "cst_force_ctrl_stat", on);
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

	store(m, req, reply, "tool_drive_frame", "{\"toolDragFrame\": 0}",
	    FIELDS(f));
}

HANDLER(get_tool_drive_frame)
{
	show(m, reply, "tool_drive_frame", "{\"toolDragFrame\": 0}");
}

#define CST_TOL_DEF "{\"force_tol\": 0.0, \"torque_tol\": 0.0}"

HANDLER(set_cst_force_ctrl_tol)
{
	static const struct field f[] = {
		{"force_tol", F_NUM, 0, 0.0, BIG, false},
		{"torque_tol", F_NUM, 0, 0.0, BIG, false},
	};

	store(m, req, reply, "cst_force_tol", CST_TOL_DEF, FIELDS(f));
}

HANDLER(get_cst_force_ctrl_tol)
{
	show(m, reply, "cst_force_tol", CST_TOL_DEF);
}

HANDLER(set_approach_speed_limit)
{
	store(m, req, reply, "approach_speed_limit", SPEED_LIMIT_DEF,
	    FIELDS(speed_limit_f));
}

HANDLER(get_approach_speed_limit)
{
	show(m, reply, "approach_speed_limit", SPEED_LIMIT_DEF);
}

HANDLER(get_tool_drive_stat)
{
	show(m, reply, "tool_drive_stat", TOOL_DRIVE_STAT_DEF);
}

HANDLER(get_cst_force_ctrl_stat)
{
	show(m, reply, "cst_force_stat", CST_STAT_DEF);
}

/* --- the table ---------------------------------------------------------- */

#define E(name) {#name, cmd_##name}

/* In the order of the protocol document. */
const struct mock_cmd mock_cmds[] = {
	E(get_port10000_delay_ms),
	E(set_port10000_delay_ms),
	E(getOptionalInfoConfig),
	E(setOptionalInfoConfig),
	E(power_on),
	E(power_off),
	E(enable_robot),
	E(disable_robot),
	E(shutdown),
	E(get_robot_state),
	E(get_version),
	E(get_installation_angle),
	E(set_installation_angle),
	E(set_auto_manual_mode),
	E(get_auto_manual_mode),
	E(enable_vibsuppress_override),
	E(vib_suppress_on),
	E(vib_suppress_off),
	E(jog),
	E(joint_move),
	E(end_move),
	E(moveL),
	E(movc),
	E(get_motion_state),
	E(get_dh_param),
	E(get_user_offsets),
	E(set_user_offsets),
	E(get_curr_user_offset),
	E(set_user_id),
	E(get_curr_user_id),
	E(set_tool_id),
	E(get_curr_tool_id),
	E(set_tool_offsets),
	E(get_tool_offsets),
	E(get_curr_tool_offset),
	E(set_payload),
	E(get_payload),
	E(get_joint_pos),
	E(get_actual_joint_pos),
	E(get_tcp_pos),
	E(get_actual_tcp_pos),
	E(rapid_rate),
	E(get_rapid_rate),
	E(is_on_limit),
	E(emergency_stop_status),
	E(set_motion_planner),
	E(is_in_servomove),
	E(servo_move),
	E(servo_j),
	E(servo_p),
	E(set_servo_move_filter),
	E(torque_control_enable),
	E(get_drag_status),
	E(robot_set_drag_parameters),
	E(robot_get_drag_parameters),
	E(set_digital_output),
	E(get_digital_output),
	E(get_digital_input),
	E(get_digital_input_status),
	E(set_analog_output),
	E(get_analog_output),
	E(get_extio_status),
	E(get_funcdi_status),
	E(set_tio_vout_param),
	E(get_tio_vout_param),
	E(add_tio_rs_signal),
	E(get_rs485_signal_list),
	E(del_tio_rs_signal),
	E(set_tio_pin_mode),
	E(get_tio_pin_mode),
	E(set_rs485_chn_comm),
	E(get_rs485_chn_comm),
	E(set_rs485_chn_mode),
	E(get_rs485_chn_mode),
	E(send_tio_rs_command),
	E(get_tio_signals),
	E(load_program),
	E(get_loaded_program),
	E(play_program),
	E(pause_program),
	E(resume_program),
	E(stop_program),
	E(get_program_state),
	E(query_user_defined_variable),
	E(modify_user_defined_variable),
	E(get_current_line),
	E(get_program_info),
	E(protective_stop_status),
	E(set_clsn_sensitivity),
	E(get_clsn_sensitivity),
	E(clear_error),
	E(kine_forward),
	E(kine_inverse),
	E(set_traj_config),
	E(get_traj_config),
	E(set_traj_sample_mode),
	E(get_traj_sample_status),
	E(get_exist_traj_file_name),
	E(rename_traj_file_name),
	E(remove_traj_file),
	E(generate_traj_exe_file),
	E(get_ft_sensor_basic_info),
	E(set_ft_sensor_soft_limit_rules),
	E(get_ft_sensor_soft_limit_rules),
	E(set_torsenosr_brand),
	E(get_torsenosr_brand),
	E(start_torq_sensor_payload_identify),
	E(get_torq_sensor_identify_staus),
	E(get_torq_sensor_payload_identify_result),
	E(set_tool_payload),
	E(get_tool_payload),
	E(set_cst_force_ctrl_frame),
	E(get_cst_force_ctrl_frame),
	E(set_admit_ctrl_config),
	E(get_admit_ctrl_config),
	E(set_torque_sensor_mode),
	E(enable_tool_drive),
	E(get_compliant_type),
	E(set_compliant_type),
	E(get_torque_sensor_mode),
	E(set_torque_sensor_comm),
	E(get_torque_sensor_comm),
	E(set_torque_sensor_filter),
	E(get_torque_sensor_filter),
	E(disable_force_control),
	E(set_vel_compliant_ctrl),
	E(set_compliance_condition),
	E(set_torque_sensor_soft_limit),
	E(get_torque_sensor_soft_limit),
	E(set_torque_ref_point),
	E(get_torque_ref_point),
	E(set_end_sensor_sensitivity_threshold),
	E(get_end_sensor_sensitivity_threshold),
	E(set_fusion_drive_sensitivity_level),
	E(get_fusion_drive_sensitivity_level),
	E(set_motion_limit_warning_range),
	E(get_motion_limit_warning_range),
	E(get_torque_sensor_data),
	E(zero_end_sensor),
	E(set_force_stop_condition),
	E(set_compliant_speed_limit),
	E(get_compliant_speed_limit),
	E(set_tool_drive_config),
	E(get_tool_drive_config),
	E(enable_cst_force_ctrl),
	E(set_cst_force_ctrl_config),
	E(get_cst_force_ctrl_config),
	E(set_tool_drive_frame),
	E(get_tool_drive_frame),
	E(set_cst_force_ctrl_tol),
	E(get_cst_force_ctrl_tol),
	E(set_approach_speed_limit),
	E(get_approach_speed_limit),
	E(get_tool_drive_stat),
	E(get_cst_force_ctrl_stat),
};
const size_t mock_cmds_len = nitems(mock_cmds);

const struct mock_cmd *
mock_cmd_find(const char *name)
{
	size_t i;

	if (name == NULL)
		return NULL;
	for (i = 0; i < mock_cmds_len; i++)
		if (strcmp(mock_cmds[i].name, name) == 0)
			return &mock_cmds[i];
	return NULL;
}
