/*
 * test_mock_conformance.c: the mock controller answers every cmdName of
 * the protocol document the way the document shows, and its state model
 * shows through the replies.
 *
 * tests/fixtures/mock-conformance.json holds one entry per cmdName, in the
 * document's order: the request and the reply fields it must carry. It is
 * played in sequence against one fresh mock, so each request is chosen to
 * succeed after the ones before it. Entries marked "setup": true repeat a
 * command (power_on after power_off, enable_robot after disable_robot,
 * servo_move relFlag 0 after the servo commands) to put the robot back in
 * the state later entries need. shutdown is marked "skip": true and is
 * tested on its own mock: the controller sends no reply and closes the
 * command connection, and the mock does the same (it keeps listening, so
 * a new client may connect; the robot is powered off by then).
 *
 * The sequence runs against both firmware profiles. The rest compares
 * the mock's output with the real captures (tests/fixtures/): the feed
 * frame and the get_data reply have the capture's shape (keys, order,
 * value types, ints and floats as written), every float of the captures
 * prints back byte for byte, and the profiles differ where the captures
 * and clients show the firmware differs.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <sys/socket.h>

#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "../src/mock/mock_ctl.h"
#include "../src/mock/mock_int.h"
#include "json_wire.h"
#include "mock.h"
#include "util.h"

#define WAIT_MS 2000	/* bound of every request */

/* Sends one request and returns its parsed reply; fails the test if none. */
static cJSON *
request(int fd, const char *json)
{
	char *text = tu_request(fd, json, WAIT_MS);
	cJSON *r;

	if (text == NULL)
		fail_msg("no reply within %d ms to %s", WAIT_MS, json);
	r = cJSON_Parse(text);
	if (r == NULL || !cJSON_IsObject(r))
		fail_msg("reply to %s is not a JSON object: %s", json, text);
	free(text);
	return r;
}

/* The reply's errorCode as text ("0" for success), or NULL. */
static const char *
error_code(const cJSON *r, char *buf, size_t len)
{
	const cJSON *ec = cJSON_GetObjectItemCaseSensitive(r, "errorCode");

	if (cJSON_IsString(ec))
		return ec->valuestring;
	if (cJSON_IsNumber(ec)) {
		snprintf(buf, len, "%d", ec->valueint);
		return buf;
	}
	return NULL;
}

static bool
succeeded(const cJSON *r)
{
	const cJSON *ec = cJSON_GetObjectItemCaseSensitive(r, "errorCode");

	return cJSON_IsString(ec) && strcmp(ec->valuestring, "0") == 0;
}

/* Sends a request that must succeed; returns the reply. */
static cJSON *
must(int fd, const char *json)
{
	cJSON *r = request(fd, json);
	char *text;

	if (!succeeded(r)) {
		text = cJSON_PrintUnformatted(r);
		fail_msg("%s failed: %s", json, text);
	}
	return r;
}

/* Sends a request that must fail; the reply must say so. */
static void
must_fail(int fd, const char *json)
{
	cJSON *r = request(fd, json);
	char buf[16], *text;
	const char *ec = error_code(r, buf, sizeof(buf));

	if (ec == NULL || strcmp(ec, "0") == 0) {
		text = cJSON_PrintUnformatted(r);
		fail_msg("%s should have failed: %s", json, text);
	}
	assert_true(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(r,
	    "errorMsg")));
	assert_true(strlen(cJSON_GetObjectItemCaseSensitive(r,
	    "errorMsg")->valuestring) > 0);
	cJSON_Delete(r);
}

static double
num_field(const cJSON *r, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(r, k);

	if (!cJSON_IsNumber(v))
		fail_msg("reply member %s is not a number", k);
	return v->valuedouble;
}

static struct tmock *
start_fw(int *fd, enum mock_firmware fw)
{
	struct mock_opts o = {0};
	struct tmock *tm;

	o.firmware = fw;
	tm = tm_start(&o);
	*fd = tu_connect(tm->cmd_port, WAIT_MS);
	assert_true(*fd >= 0);
	return tm;
}

static struct tmock *
start(int *fd)
{
	return start_fw(fd, MOCK_FW_DOC);
}

/* In the mock's thread: its counters. */
static void
stats_cb(struct mock *m, void *arg)
{
	*(struct mock_stats *)arg = *mock_get_stats(m);
}

static uint64_t
tolerated(struct tmock *tm)
{
	struct mock_stats st;

	tm_call(tm, stats_cb, &st);
	return st.tolerated;
}

static void
stop(struct tmock *tm, int fd)
{
	if (fd >= 0)
		tu_close(fd);
	tm_stop(tm);
}

static cJSON *
load_fixture(void)
{
	char *text = tu_fixture("mock-conformance.json", NULL);
	cJSON *fix = cJSON_Parse(text);

	free(text);
	assert_non_null(fix);
	assert_true(cJSON_IsArray(fix));
	return fix;
}

/*
 * (a) Every fixture request succeeds and its reply has its fields, in
 * either firmware profile; no request needs a key the mock only
 * tolerates (the fixture spells every key as the document does).
 */
static void
fixture_sequence(enum mock_firmware fw)
{
	cJSON *fix = load_fixture(), *r;
	const cJSON *e, *req, *f, *name, *rn;
	struct tmock *tm;
	char *json, *text;
	int fd, n = 0;

	tm = start_fw(&fd, fw);
	cJSON_ArrayForEach(e, fix) {
		name = cJSON_GetObjectItemCaseSensitive(e, "cmdName");
		req = cJSON_GetObjectItemCaseSensitive(e, "request");
		assert_true(cJSON_IsString(name));
		assert_true(cJSON_IsObject(req));
		if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "skip")))
			continue;
		json = cJSON_PrintUnformatted(req);
		r = request(fd, json);
		text = cJSON_PrintUnformatted(r);
		if (!succeeded(r))
			fail_msg("%s failed: %s -> %s", name->valuestring, json,
			    text);
		rn = cJSON_GetObjectItemCaseSensitive(r, "cmdName");
		if (!cJSON_IsString(rn) ||
		    strcmp(rn->valuestring, name->valuestring) != 0)
			fail_msg("%s: reply has another cmdName: %s",
			    name->valuestring, text);
		if (!cJSON_IsString(cJSON_GetObjectItemCaseSensitive(r,
		    "errorMsg")))
			fail_msg("%s: reply lacks errorMsg: %s",
			    name->valuestring, text);
		cJSON_ArrayForEach(f, cJSON_GetObjectItemCaseSensitive(e,
		    "fields")) {
			assert_true(cJSON_IsString(f));
			if (cJSON_GetObjectItemCaseSensitive(r,
			    f->valuestring) == NULL)
				fail_msg("%s: reply lacks %s: %s",
				    name->valuestring, f->valuestring, text);
		}
		free(text);
		free(json);
		cJSON_Delete(r);
		n++;
	}
	/* 155 cmdNames, less shutdown, plus the setup repeats. */
	assert_true(n >= 154);
	assert_int_equal(tolerated(tm), 0);
	cJSON_Delete(fix);
	stop(tm, fd);
}

static void
test_fixture_sequence(void **state)
{
	(void)state;
	fixture_sequence(MOCK_FW_DOC);
}

static void
test_fixture_sequence_v15(void **state)
{
	(void)state;
	fixture_sequence(MOCK_FW_1_5);
}

/* (b) Every cmdName has a handler and a fixture entry; no extras. */
static void
test_every_name_covered(void **state)
{
	cJSON *fix = load_fixture();
	const cJSON *e, *name;
	const struct mock_cmd *c;
	char *text, *line, *save = NULL;
	size_t i, n = 0;
	bool found;

	(void)state;
	text = tu_fixture("cmdnames.txt", NULL);
	for (line = strtok_r(text, "\r\n", &save); line != NULL;
	    line = strtok_r(NULL, "\r\n", &save)) {
		if (line[0] == '\0')
			continue;
		n++;
		c = mock_cmd_find(line);
		if (c == NULL || c->fn == NULL || strcmp(c->name, line) != 0)
			fail_msg("no handler for %s", line);
		found = false;
		cJSON_ArrayForEach(e, fix) {
			name = cJSON_GetObjectItemCaseSensitive(e, "cmdName");
			if (cJSON_IsString(name) &&
			    strcmp(name->valuestring, line) == 0) {
				found = true;
				if (strcmp(line, "shutdown") == 0)
					assert_true(cJSON_IsTrue(
					    cJSON_GetObjectItemCaseSensitive(e,
					    "skip")));
			}
		}
		if (!found)
			fail_msg("no fixture entry for %s", line);
	}
	assert_int_equal(n, 155);
	/* The table holds exactly those names, each once. */
	assert_int_equal(mock_cmds_len, n);
	for (i = 0; i < mock_cmds_len; i++)
		assert_ptr_equal(mock_cmd_find(mock_cmds[i].name),
		    &mock_cmds[i]);
	assert_null(mock_cmd_find("no_such_command"));
	free(text);
	cJSON_Delete(fix);
}

/* (c) An unknown cmdName gets an error reply; the link carries on. */
static void
test_unknown_command(void **state)
{
	struct tmock *tm;
	int fd;

	(void)state;
	tm = start(&fd);
	must_fail(fd, "{\"cmdName\": \"no_such_command\"}");
	cJSON_Delete(must(fd, "{\"cmdName\": \"get_robot_state\"}"));
	stop(tm, fd);
}

/* (d) enable_robot needs power; get_robot_state shows both. */
static void
test_enable_needs_power(void **state)
{
	struct tmock *tm;
	cJSON *r;
	int fd;

	(void)state;
	tm = start(&fd);
	must_fail(fd, "{\"cmdName\": \"enable_robot\"}");
	r = must(fd, "{\"cmdName\": \"get_robot_state\"}");
	assert_true(cJSON_IsFalse(cJSON_GetObjectItemCaseSensitive(r,
	    "enable")));
	assert_true(num_field(r, "power") == 0.0);
	assert_true(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(r,
	    "msg")));
	cJSON_Delete(r);
	cJSON_Delete(must(fd, "{\"cmdName\": \"power_on\"}"));
	cJSON_Delete(must(fd, "{\"cmdName\": \"enable_robot\"}"));
	r = must(fd, "{\"cmdName\": \"get_robot_state\"}");
	assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(r,
	    "enable")));
	assert_true(num_field(r, "power") == 1.0);
	cJSON_Delete(r);
	r = must(fd, "{\"cmdName\": \"protective_stop_status\"}");
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(r,
	    "protective_stop")->valuestring, "0");
	cJSON_Delete(r);
	stop(tm, fd);
}

/* Polls get_motion_state until inpos, within WAIT_MS. */
static bool
wait_inpos(int fd)
{
	uint64_t end = tu_now_ms() + WAIT_MS;
	cJSON *r;
	bool in;

	for (;;) {
		r = must(fd, "{\"cmdName\": \"get_motion_state\"}");
		in = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(r,
		    "inpos"));
		cJSON_Delete(r);
		if (in)
			return true;
		if (tu_now_ms() >= end)
			return false;
		tu_sleep_ms(10);
	}
}

/* (d) Motion is refused until the robot is enabled, then runs. */
static void
test_move_needs_enable(void **state)
{
	static const char move[] = "{\"cmdName\": \"joint_move\", "
	    "\"relFlag\": 0, \"jointPosition\": [1, 90, 90, 0, 90, 0], "
	    "\"speed\": 100, \"accel\": 100, \"executing_line_id\": 42}";
	const cJSON *jp;
	struct tmock *tm;
	cJSON *r;
	int fd;

	(void)state;
	tm = start(&fd);
	must_fail(fd, move);
	cJSON_Delete(must(fd, "{\"cmdName\": \"power_on\"}"));
	must_fail(fd, move);
	must_fail(fd, "{\"cmdName\": \"jog\", \"jog_mode\": 1, "
	    "\"coord_map\": 1, \"jnum\": 0, \"jogvel\": 10}");
	cJSON_Delete(must(fd, "{\"cmdName\": \"enable_robot\"}"));
	cJSON_Delete(must(fd, move));
	assert_true(wait_inpos(fd));
	r = must(fd, "{\"cmdName\": \"get_joint_pos\"}");
	jp = cJSON_GetObjectItemCaseSensitive(r, "joint_pos");
	assert_int_equal(cJSON_GetArraySize(jp), 6);
	assert_true(fabs(cJSON_GetArrayItem(jp, 0)->valuedouble - 1.0) < 1e-6);
	cJSON_Delete(r);
	r = must(fd, "{\"cmdName\": \"get_motion_state\"}");
	assert_true(num_field(r, "motion_line") == 42.0);
	cJSON_Delete(r);
	/* Servo commands need servo mode; planned motion is refused in it. */
	must_fail(fd, "{\"cmdName\": \"servo_j\", \"relFlag\": 1, "
	    "\"jointPosition\": [0.1, 0, 0, 0, 0, 0], \"stepNum\": 1}");
	cJSON_Delete(must(fd, "{\"cmdName\": \"servo_move\", \"relFlag\": 1}"));
	must_fail(fd, move);
	cJSON_Delete(must(fd, "{\"cmdName\": \"servo_move\", \"relFlag\": 0}"));
	stop(tm, fd);
}

/* (d) A digital output reads back what was set; a bad index fails. */
static void
test_digital_output(void **state)
{
	struct tmock *tm;
	cJSON *r;
	int fd;

	(void)state;
	tm = start(&fd);
	cJSON_Delete(must(fd, "{\"cmdName\": \"set_digital_output\", "
	    "\"type\": 0, \"index\": 5, \"value\": 1}"));
	r = must(fd, "{\"cmdName\": \"get_digital_output\", \"type\": 0, "
	    "\"index\": 5}");
	assert_true(num_field(r, "value") == 1.0);
	cJSON_Delete(r);
	r = must(fd, "{\"cmdName\": \"get_digital_output\", \"type\": 0, "
	    "\"index\": 6}");
	assert_true(num_field(r, "value") == 0.0);
	cJSON_Delete(r);
	cJSON_Delete(must(fd, "{\"cmdName\": \"set_digital_output\", "
	    "\"type\": 0, \"index\": 5, \"value\": 0}"));
	r = must(fd, "{\"cmdName\": \"get_digital_output\", \"type\": 0, "
	    "\"index\": 5}");
	assert_true(num_field(r, "value") == 0.0);
	cJSON_Delete(r);
	must_fail(fd, "{\"cmdName\": \"set_digital_output\", \"type\": 0, "
	    "\"index\": 0, \"value\": 1}");
	stop(tm, fd);
}

/* In the mock's thread: whether the feed sends din. */
static void
opt_din_cb(struct mock *m, void *arg)
{
	*(bool *)arg = mock_opt_enabled(m, "din");
}

/* (d) optionalInfoConfig reads back what was set, in either section. */
static void
test_optional_info(void **state)
{
	struct tmock *tm;
	bool on = true;
	cJSON *r;
	int fd;

	(void)state;
	tm = start(&fd);
	cJSON_Delete(must(fd, "{\"cmdName\": \"setOptionalInfoConfig\", "
	    "\"section\": \"ATTROPTIONALDATA\", \"key\": \"din\", "
	    "\"value\": 0}"));
	r = must(fd, "{\"cmdName\": \"getOptionalInfoConfig\", "
	    "\"section\": \"ATTROPTIONALDATA\", \"key\": \"din\"}");
	assert_true(num_field(r, "value") == 0.0);
	cJSON_Delete(r);
	tm_call(tm, opt_din_cb, &on);
	assert_false(on);
	r = must(fd, "{\"cmdName\": \"getOptionalInfoConfig\", "
	    "\"section\": \"STATOPTIONALDATA\", \"key\": \"errcode\"}");
	assert_true(num_field(r, "value") == 1.0);
	cJSON_Delete(r);
	cJSON_Delete(must(fd, "{\"cmdName\": \"setOptionalInfoConfig\", "
	    "\"section\": \"PORTCONFIG\", \"key\": \"port10000_delay_ms\", "
	    "\"value\": \"250\"}"));
	r = must(fd, "{\"cmdName\": \"getOptionalInfoConfig\", "
	    "\"section\": \"PORTCONFIG\", \"key\": \"port10000_delay_ms\"}");
	assert_true(num_field(r, "value") == 250.0);
	cJSON_Delete(r);
	r = must(fd, "{\"cmdName\": \"get_port10000_delay_ms\"}");
	assert_true(num_field(r, "port10000_delay_ms") == 250.0);
	cJSON_Delete(r);
	must_fail(fd, "{\"cmdName\": \"getOptionalInfoConfig\", "
	    "\"section\": \"NOSUCHSECTION\", \"key\": \"din\"}");
	must_fail(fd, "{\"cmdName\": \"getOptionalInfoConfig\", "
	    "\"section\": \"ATTROPTIONALDATA\", \"key\": \"errcode\"}");
	must_fail(fd, "{\"cmdName\": \"setOptionalInfoConfig\", "
	    "\"section\": \"ATTROPTIONALDATA\", \"key\": \"no_such_key\", "
	    "\"value\": 1}");
	stop(tm, fd);
}

/* shutdown: no reply, the command connection closes. */
static void
test_shutdown(void **state)
{
	static const char bye[] = "{\"cmdName\": \"shutdown\"}";
	struct pollfd pfd;
	struct tmock *tm;
	char *text, c;
	cJSON *r;
	int fd;

	(void)state;
	tm = start(&fd);
	cJSON_Delete(must(fd, "{\"cmdName\": \"power_on\"}"));
	assert_int_equal(tu_send_all(fd, bye, strlen(bye)), 0);
	text = tu_read_frame(fd, 500);
	if (text != NULL)
		fail_msg("shutdown got a reply: %s", text);
	pfd.fd = fd;
	pfd.events = POLLIN;
	pfd.revents = 0;
	assert_int_equal(poll(&pfd, 1, WAIT_MS), 1);
	assert_int_equal(recv(fd, &c, 1, MSG_DONTWAIT), 0);
	tu_close(fd);
	/* The mock still listens; the robot went down with the controller. */
	fd = tu_connect(tm->cmd_port, WAIT_MS);
	assert_true(fd >= 0);
	r = must(fd, "{\"cmdName\": \"get_robot_state\"}");
	assert_true(num_field(r, "power") == 0.0);
	cJSON_Delete(r);
	stop(tm, fd);
}

/* --- the mock's output against the captures ---------------------------- */

static void
shape_ws(const char **p)
{
	while (**p == ' ' || **p == '\n' || **p == '\r' || **p == '\t')
		(*p)++;
}

/* Skips a JSON string at *p; false when it does not end. */
static bool
shape_skip_string(const char **p)
{
	for ((*p)++; **p != '"'; (*p)++) {
		if (**p == '\0')
			return false;
		if (**p == '\\' && (*p)[1] != '\0')
			(*p)++;
	}
	(*p)++;
	return true;
}

/*
 * The shape of one JSON value: keys as written, "s" a string, "b" a bool,
 * "n" null, "i" a number written as an integer, "f" one written with a
 * point or an exponent; runs of equal elements of an array written once
 * with a "*", so that a din of 135 and one of 199 have the same shape.
 */
static void
shape_value(const char **p, struct sbuf *o)
{
	const char *start;
	char *prev = NULL, *cur;
	bool rep = false;
	struct sbuf e;

	shape_ws(p);
	switch (**p) {
	case '{':
		(*p)++;
		sbuf_add(o, "{", 1);
		for (shape_ws(p); **p == '"';) {
			start = *p;
			if (!shape_skip_string(p))
				fail_msg("unterminated key");
			sbuf_add(o, start, (size_t)(*p - start));
			shape_ws(p);
			assert_int_equal(**p, ':');
			(*p)++;
			sbuf_add(o, ":", 1);
			shape_value(p, o);
			shape_ws(p);
			if (**p != ',')
				break;
			(*p)++;
			sbuf_add(o, ",", 1);
			shape_ws(p);
		}
		assert_int_equal(**p, '}');
		(*p)++;
		sbuf_add(o, "}", 1);
		return;
	case '[':
		(*p)++;
		sbuf_add(o, "[", 1);
		for (shape_ws(p); **p != ']';) {
			sbuf_init(&e);
			shape_value(p, &e);
			cur = sbuf_take(&e, NULL);
			assert_non_null(cur);
			if (prev != NULL && strcmp(prev, cur) == 0) {
				if (!rep)
					sbuf_add(o, "*", 1);
				rep = true;
				free(cur);
			} else {
				if (prev != NULL)
					sbuf_add(o, ",", 1);
				sbuf_adds(o, cur);
				free(prev);
				prev = cur;
				rep = false;
			}
			shape_ws(p);
			if (**p == ',') {
				(*p)++;
				shape_ws(p);
			}
		}
		free(prev);
		(*p)++;
		sbuf_add(o, "]", 1);
		return;
	case '"':
		if (!shape_skip_string(p))
			fail_msg("unterminated string");
		sbuf_add(o, "s", 1);
		return;
	case 't':
	case 'f':
		*p += **p == 't' ? 4 : 5;
		sbuf_add(o, "b", 1);
		return;
	case 'n':
		*p += 4;
		sbuf_add(o, "n", 1);
		return;
	default:
		start = *p;
		while (**p != '\0' && strchr("+-.0123456789eE", **p) != NULL)
			(*p)++;
		if (*p == start)
			fail_msg("not JSON at \"%.20s\"", start);
		sbuf_add(o, memchr(start, '.', (size_t)(*p - start)) != NULL ||
		    memchr(start, 'e', (size_t)(*p - start)) != NULL ||
		    memchr(start, 'E', (size_t)(*p - start)) != NULL ? "f" : "i",
		    1);
	}
}

static char *
shape_of(const char *text)
{
	struct sbuf o;
	const char *p = text;
	char *s;

	sbuf_init(&o);
	shape_value(&p, &o);
	s = sbuf_take(&o, NULL);
	assert_non_null(s);
	return s;
}

/* Fails naming the first key whose shape differs. */
static void
assert_same_shape(const char *what, const char *mock, const char *capture)
{
	char *a = shape_of(mock), *b = shape_of(capture);
	size_t i;

	if (strcmp(a, b) != 0) {
		for (i = 0; a[i] == b[i]; i++)
			;
		while (i > 0 && a[i] != '"')
			i--;
		fail_msg("%s: the mock's shape differs from the capture's "
		    "from %.120s\n  capture: %.120s", what, a + i, b + i);
	}
	free(a);
	free(b);
}

/* The top-level arrays of both frames have the same lengths. */
static void
assert_same_lengths(const char *what, const char *mock, const char *capture)
{
	cJSON *a = cJSON_Parse(mock), *b = cJSON_Parse(capture);
	const cJSON *e, *o;

	assert_non_null(a);
	assert_non_null(b);
	cJSON_ArrayForEach(e, b) {
		o = cJSON_GetObjectItemCaseSensitive(a, e->string);
		if (cJSON_IsArray(e) &&
		    cJSON_GetArraySize(o) != cJSON_GetArraySize(e))
			fail_msg("%s: %s has %d entries, the capture %d", what,
			    e->string, cJSON_GetArraySize(o),
			    cJSON_GetArraySize(e));
	}
	cJSON_Delete(a);
	cJSON_Delete(b);
}

struct render_q {
	char *text;
	size_t len;
};

static void
render_cb(struct mock *m, void *arg)
{
	struct render_q *q = arg;

	q->text = mock_feed_render(m, &q->len);
}

/* "len" is the frame's whole length in bytes (captures README). */
static void
assert_len_exact(const char *what, const char *text)
{
	cJSON *r = cJSON_Parse(text);

	assert_non_null(r);
	if (num_field(r, "len") != (double)strlen(text))
		fail_msg("%s: len %g, %zu bytes", what, num_field(r, "len"),
		    strlen(text));
	assert_int_equal(strncmp(text, "{\"len\": ", 8), 0);
	cJSON_Delete(r);
}

/* The feed frame of each profile has its capture's shape and sizes. */
static void
feed_shape(enum mock_firmware fw, const char *fixture)
{
	char *capture = tu_fixture(fixture, NULL);
	struct render_q q = {NULL, 0};
	struct tmock *tm;
	int fd;

	tm = start_fw(&fd, fw);
	tm_call(tm, render_cb, &q);
	assert_non_null(q.text);
	assert_int_equal(strlen(q.text), q.len);
	assert_len_exact(fixture, q.text);
	assert_same_shape(fixture, q.text, capture);
	assert_same_lengths(fixture, q.text, capture);
	free(q.text);
	free(capture);
	stop(tm, fd);
}

static void
test_feed_shape(void **state)
{
	(void)state;
	feed_shape(MOCK_FW_DOC, "feed-frame-full-len8979.json");
}

static void
test_feed_shape_v15(void **state)
{
	(void)state;
	feed_shape(MOCK_FW_1_5, "feed-frame-v1.5-len3208.json");
}

static void
din_cb(struct mock *m, void *arg)
{
	(void)arg;
	mock_set_din(m, 5, true);
}

/*
 * get_data: the capture's keys, order and forms, an exact len, and the
 * state the other commands report.
 */
static void
get_data(enum mock_firmware fw)
{
	char *capture = tu_fixture("get_data-reply-len6838.json", NULL);
	const cJSON *jp, *pos, *din;
	cJSON *r, *act;
	struct tmock *tm;
	char *text;
	int fd, i;

	tm = start_fw(&fd, fw);
	cJSON_Delete(must(fd, "{\"cmdName\": \"power_on\"}"));
	cJSON_Delete(must(fd, "{\"cmdName\": \"enable_robot\"}"));
	tm_call(tm, din_cb, NULL);
	text = tu_request(fd, "{\"cmdName\": \"get_data\"}", WAIT_MS);
	assert_non_null(text);
	assert_len_exact("get_data", text);
	assert_same_shape("get_data", text, capture);
	if (fw == MOCK_FW_DOC)
		assert_same_lengths("get_data", text, capture);
	r = cJSON_Parse(text);
	assert_true(succeeded(r));
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(r,
	    "cmdName")->valuestring, "get_data");
	assert_true(num_field(r, "powered_on") == 1.0);
	assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(r,
	    "enabled")));
	assert_true(num_field(r, "task_state") == 4.0);
	din = cJSON_GetObjectItemCaseSensitive(r, "din");
	assert_int_equal(cJSON_GetArraySize(din),
	    fw == MOCK_FW_1_5 ? MOCK_V15_DIO : MOCK_DIO);
	assert_true(cJSON_GetArrayItem(din, 5)->valuedouble == 1.0);
	assert_true(cJSON_GetArrayItem(din, 4)->valuedouble == 0.0);
	act = must(fd, "{\"cmdName\": \"get_actual_joint_pos\"}");
	jp = cJSON_GetObjectItemCaseSensitive(r, "joint_actual_position");
	pos = cJSON_GetObjectItemCaseSensitive(act, "position");
	for (i = 0; i < 6; i++)
		assert_true(cJSON_GetArrayItem(jp, i)->valuedouble ==
		    cJSON_GetArrayItem(pos, i)->valuedouble);
	cJSON_Delete(act);
	cJSON_Delete(r);
	free(text);
	free(capture);
	stop(tm, fd);
}

static void
test_get_data(void **state)
{
	(void)state;
	get_data(MOCK_FW_DOC);
}

static void
test_get_data_v15(void **state)
{
	(void)state;
	get_data(MOCK_FW_1_5);
}

/* Every float of a capture, read and printed again, as the capture has
   it; returns how many there were. */
static int
floats_round_trip(const char *fixture)
{
	char *text = tu_fixture(fixture, NULL), *p, *end, *got;
	struct sbuf b;
	int n = 0;

	for (p = text; *p != '\0'; p++) {
		if (*p == '"') {
			const char *q = p;

			assert_true(shape_skip_string(&q));
			p = (char *)(uintptr_t)q - 1;
			continue;
		}
		if (*p != '-' && (*p < '0' || *p > '9'))
			continue;
		end = p + strspn(p, "+-.0123456789eE");
		if (memchr(p, '.', (size_t)(end - p)) != NULL ||
		    memchr(p, 'e', (size_t)(end - p)) != NULL) {
			sbuf_init(&b);
			json_wire_float(&b, strtod(p, NULL));
			got = sbuf_take(&b, NULL);
			assert_non_null(got);
			if (strlen(got) != (size_t)(end - p) ||
			    strncmp(got, p, (size_t)(end - p)) != 0)
				fail_msg("%s: %.*s printed as %s", fixture,
				    (int)(end - p), p, got);
			free(got);
			n++;
		}
		p = end - 1;
	}
	free(text);
	return n;
}

static void
expect_float(double v, const char *want)
{
	struct sbuf b;
	char *got;

	sbuf_init(&b);
	json_wire_float(&b, v);
	got = sbuf_take(&b, NULL);
	assert_non_null(got);
	assert_string_equal(got, want);
	free(got);
}

/*
 * Wire floats: what the captures hold prints back byte for byte; whole
 * floats keep ".0" in replies; exponents only where Python writes them.
 */
static void
test_wire_floats(void **state)
{
	struct tmock *tm;
	char *text;
	int fd, n;

	(void)state;
	n = floats_round_trip("feed-frame-full-len8979.json");
	n += floats_round_trip("feed-frame-v1.5-len3208.json");
	n += floats_round_trip("get_data-reply-len6838.json");
	assert_true(n > 1000);
	expect_float(90.0, "90.0");
	expect_float(2888860.0, "2888860.0");
	expect_float(1.0720000267028809, "1.0720000267028809");
	expect_float(-0.0, "-0.0");
	expect_float(0.0001, "0.0001");
	expect_float(0.00001, "1e-05");
	expect_float(1e16, "1e+16");
	expect_float(1.5e16, "1.5e+16");
	expect_float(123456789012345.0, "123456789012345.0");
	tm = start(&fd);
	text = tu_request(fd, "{\"cmdName\": \"get_joint_pos\"}", WAIT_MS);
	assert_non_null(text);
	if (strstr(text, "\"joint_pos\": [0.0, 90.0, 90.0, 0.0, 90.0, 0.0]")
	    == NULL)
		fail_msg("joint_pos not in wire form: %s", text);
	free(text);
	text = tu_request(fd, "{\"cmdName\": \"get_payload\"}", WAIT_MS);
	assert_non_null(text);
	if (strstr(text, "\"centroid\": [0.0, 0.0, 0.0], \"mass\": 0.0") ==
	    NULL)
		fail_msg("get_payload not in wire form: %s", text);
	free(text);
	/* A float sent is stored and returned as a float, an int as an
	   int: set_tool_payload's mass, get_rapid_rate's value. */
	cJSON_Delete(must(fd, "{\"cmdName\": \"set_payload\", \"mass\": 2, "
	    "\"centroid\": [0, 0, 10]}"));
	text = tu_request(fd, "{\"cmdName\": \"get_payload\"}", WAIT_MS);
	assert_non_null(text);
	if (strstr(text, "\"centroid\": [0.0, 0.0, 10.0], \"mass\": 2.0") ==
	    NULL)
		fail_msg("get_payload not in wire form: %s", text);
	free(text);
	text = tu_request(fd, "{\"cmdName\": \"get_rapid_rate\"}", WAIT_MS);
	assert_non_null(text);
	if (strstr(text, "\"value\": 1.0") == NULL)
		fail_msg("get_rapid_rate not in wire form: %s", text);
	free(text);
	stop(tm, fd);
}

/* The capture's line that answers an unknown command, byte for byte. */
static char *
capture_line(const char *needle)
{
	char *text = tu_fixture("port10001-replies.txt", NULL), *line, *save;
	char *found = NULL;

	for (line = strtok_r(text, "\r\n", &save); line != NULL;
	    line = strtok_r(NULL, "\r\n", &save))
		if (strstr(line, needle) != NULL)
			found = strdup(line);
	free(text);
	assert_non_null(found);
	return found;
}

/* Sends json; the reply must be the capture's line for cmdName, byte for
   byte. */
static void
expect_capture_reply(int fd, const char *json, const char *needle)
{
	char *want = capture_line(needle), *text;

	text = tu_request(fd, json, WAIT_MS);
	assert_non_null(text);
	if (strcmp(text, want) != 0)
		fail_msg("%s: the mock answers\n  %s\nthe capture has\n  %s",
		    json, text, want);
	free(text);
	free(want);
}

/* The replies of port10001-replies.txt that a request can provoke. */
static void
capture_replies(enum mock_firmware fw)
{
	struct tmock *tm;
	int fd;

	tm = start_fw(&fd, fw);
	/* Motion refused while the robot is off. */
	expect_capture_reply(fd, "{\"cmdName\": \"joint_move\", \"relFlag\": "
	    "0, \"jointPosition\": [0, 90, 90, 0, 90, 0], \"speed\": 10, "
	    "\"accel\": 10}", "\"joint_move\"");
	expect_capture_reply(fd, "{\"cmdName\": \"end_move\", "
	    "\"endPosition\": [300, 180, 380, 0, 90, 0], \"speed\": 10, "
	    "\"accel\": 10}", "\"end_move\"");
	expect_capture_reply(fd, "{\"cmdName\": \"moveL\", \"relFlag\": 1, "
	    "\"cartPosition\": [0, 0, 10, 0, 0, 0], \"speed\": 10, "
	    "\"accel\": 10, \"tol\": 0.5}", "\"moveL\"");
	expect_capture_reply(fd, "{\"cmdName\": \"power_on\"}",
	    "\"power_on\"");
	expect_capture_reply(fd, "{\"cmdName\": \"enable_robot\"}",
	    "\"enable_robot\"");
	expect_capture_reply(fd, "{\"cmdName\": \"servo_j\", \"relFlag\": 1, "
	    "\"jointPosition\": [0, 0, 0, 0, 0, 0], \"stepNum\": 1}",
	    "\"servo_j\"");
	expect_capture_reply(fd, "{\"cmdName\": \"servo_move\", "
	    "\"relFlag\": 1}", "\"servo_move\"");
	expect_capture_reply(fd, "{\"cmdName\": \"servo_p\", \"relFlag\": 1, "
	    "\"catPosition\": [0, 0, 0, 0, 0, 0], \"stepNum\": 1}",
	    "\"servo_p\"");
	assert_int_equal(tolerated(tm), 0);
	stop(tm, fd);
}

static void
test_capture_replies(void **state)
{
	(void)state;
	capture_replies(MOCK_FW_DOC);
	capture_replies(MOCK_FW_1_5);
}

/* 1.5.14 answers an unknown command as the capture shows; the document
   profile keeps the document's envelope (with cmdName). */
static void
test_unknown_command_v15(void **state)
{
	char *want = capture_line("Exception:function call failed"), *text;
	struct tmock *tm;
	cJSON *r;
	int fd;

	(void)state;
	tm = start_fw(&fd, MOCK_FW_1_5);
	text = tu_request(fd, "{\"cmdName\": \"no_such_command\"}", WAIT_MS);
	assert_non_null(text);
	assert_string_equal(text, want);
	free(text);
	stop(tm, fd);
	tm = start(&fd);
	r = request(fd, "{\"cmdName\": \"no_such_command\"}");
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(r,
	    "cmdName")->valuestring, "no_such_command");
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(r,
	    "errorCode")->valuestring, "1");
	cJSON_Delete(r);
	free(want);
	stop(tm, fd);
}

static const char *
str_field(const cJSON *r, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(r, k);

	if (!cJSON_IsString(v))
		fail_msg("reply member %s is not a string", k);
	return v->valuestring;
}

/* get_robot_state in the 1.5 form: words where the document has a bool
   and an int. */
static void
test_robot_state_v15(void **state)
{
	struct tmock *tm;
	cJSON *r;
	int fd;

	(void)state;
	tm = start_fw(&fd, MOCK_FW_1_5);
	r = must(fd, "{\"cmdName\": \"get_robot_state\"}");
	assert_string_equal(str_field(r, "enable"), "robot_disabled");
	assert_string_equal(str_field(r, "power"), "powered_off");
	cJSON_Delete(r);
	cJSON_Delete(must(fd, "{\"cmdName\": \"power_on\"}"));
	cJSON_Delete(must(fd, "{\"cmdName\": \"enable_robot\"}"));
	r = must(fd, "{\"cmdName\": \"get_robot_state\"}");
	assert_string_equal(str_field(r, "enable"), "robot_enabled");
	assert_string_equal(str_field(r, "power"), "powered_on");
	cJSON_Delete(r);
	stop(tm, fd);
}

struct ctl_q {
	struct mock_ctl *ctl;
	uint16_t port;
};

static void
ctl_new_cb(struct mock *m, void *arg)
{
	struct ctl_q *q = arg;

	q->ctl = mock_ctl_new(m, 0);
	q->port = q->ctl != NULL ? mock_ctl_port(q->ctl) : 0;
}

static void
ctl_free_cb(struct mock *m, void *arg)
{
	(void)m;
	mock_ctl_free(((struct ctl_q *)arg)->ctl);
}

/* One control-port line and its one-line answer. */
static char *
ctl_line(int cfd, const char *line)
{
	char buf[512];
	size_t n = 0;
	struct pollfd pfd = {cfd, POLLIN, 0};
	ssize_t k;

	assert_int_equal(tu_send_all(cfd, line, strlen(line)), 0);
	while (n + 1 < sizeof(buf) && (n == 0 || buf[n - 1] != '\n')) {
		assert_int_equal(poll(&pfd, 1, WAIT_MS), 1);
		k = recv(cfd, buf + n, sizeof(buf) - 1 - n, 0);
		assert_true(k > 0);
		n += (size_t)k;
	}
	buf[n] = '\0';
	return strdup(buf);
}

/* The profile switches from the control port, as --firmware sets it. */
static void
test_firmware_control_port(void **state)
{
	struct ctl_q q = {NULL, 0};
	struct tmock *tm;
	char *ans;
	cJSON *r;
	int fd, cfd;

	(void)state;
	tm = start(&fd);
	tm_call(tm, ctl_new_cb, &q);
	assert_non_null(q.ctl);
	cfd = tu_connect(q.port, WAIT_MS);
	assert_true(cfd >= 0);
	ans = ctl_line(cfd, "firmware 1.5\n");
	assert_string_equal(ans, "ok\n");
	free(ans);
	r = must(fd, "{\"cmdName\": \"get_robot_state\"}");
	assert_string_equal(str_field(r, "power"), "powered_off");
	cJSON_Delete(r);
	ans = ctl_line(cfd, "state\n");
	assert_non_null(strstr(ans, "\"firmware\": \"1.5\""));
	free(ans);
	ans = ctl_line(cfd, "firmware 2.0\n");
	assert_int_equal(strncmp(ans, "error", 5), 0);
	free(ans);
	ans = ctl_line(cfd, "firmware doc\n");
	assert_string_equal(ans, "ok\n");
	free(ans);
	r = must(fd, "{\"cmdName\": \"get_robot_state\"}");
	assert_true(num_field(r, "power") == 0.0);
	cJSON_Delete(r);
	close(cfd);
	tm_call(tm, ctl_free_cb, &q);
	stop(tm, fd);
}

static void
last_tolerated_cb(struct mock *m, void *arg)
{
	snprintf(arg, 96, "%s", mock_last_tolerated(m));
}

/* The mock's last tolerated oddity contains what. */
static void
assert_tolerated(struct tmock *tm, uint64_t n, const char *what)
{
	char last[96];

	assert_int_equal(tolerated(tm), n);
	tm_call(tm, last_tolerated_cb, last);
	if (strstr(last, what) == NULL)
		fail_msg("last tolerated is \"%s\", not about %s", last, what);
}

/*
 * Spellings: the document's (userffset, servo_p's catPosition) are taken
 * silently; the other spelling, and unknown keys, are taken and counted
 * as tolerated, since no capture shows what the controller does.
 */
static void
test_tolerated_spellings(void **state)
{
	struct tmock *tm;
	int fd;

	(void)state;
	tm = start(&fd);
	cJSON_Delete(must(fd, "{\"cmdName\": \"set_user_offsets\", \"id\": 2, "
	    "\"userffset\": [1, 2, 3, 0, 0, 0], \"name\": \"u2\"}"));
	assert_int_equal(tolerated(tm), 0);
	cJSON_Delete(must(fd, "{\"cmdName\": \"set_user_offsets\", \"id\": 3, "
	    "\"useroffset\": [1, 2, 3, 0, 0, 0]}"));
	assert_tolerated(tm, 1, "useroffset");
	cJSON_Delete(must(fd, "{\"cmdName\": \"power_on\"}"));
	cJSON_Delete(must(fd, "{\"cmdName\": \"enable_robot\"}"));
	cJSON_Delete(must(fd, "{\"cmdName\": \"servo_move\", \"relFlag\": 1}"));
	cJSON_Delete(must(fd, "{\"cmdName\": \"servo_p\", \"relFlag\": 1, "
	    "\"catPosition\": [0, 0, 0, 0, 0, 0], \"stepNum\": 1}"));
	assert_int_equal(tolerated(tm), 1);
	cJSON_Delete(must(fd, "{\"cmdName\": \"servo_p\", \"relFlag\": 1, "
	    "\"cartPosition\": [0, 0, 0, 0, 0, 0], \"stepNum\": 1}"));
	assert_tolerated(tm, 2, "cartPosition");
	cJSON_Delete(must(fd, "{\"cmdName\": \"servo_move\", \"relFlag\": 0}"));
	cJSON_Delete(must(fd, "{\"cmdName\": \"get_robot_state\", "
	    "\"verbose\": 1}"));
	assert_tolerated(tm, 3, "verbose");
	/* A refused request is not reported for the keys it never read. */
	must_fail(fd, "{\"cmdName\": \"set_user_offsets\", \"id\": 99, "
	    "\"userffset\": [1, 2, 3, 0, 0, 0], \"extra\": 1}");
	assert_int_equal(tolerated(tm), 3);
	stop(tm, fd);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fixture_sequence),
		cmocka_unit_test(test_fixture_sequence_v15),
		cmocka_unit_test(test_every_name_covered),
		cmocka_unit_test(test_unknown_command),
		cmocka_unit_test(test_enable_needs_power),
		cmocka_unit_test(test_move_needs_enable),
		cmocka_unit_test(test_digital_output),
		cmocka_unit_test(test_optional_info),
		cmocka_unit_test(test_shutdown),
		cmocka_unit_test(test_feed_shape),
		cmocka_unit_test(test_feed_shape_v15),
		cmocka_unit_test(test_get_data),
		cmocka_unit_test(test_get_data_v15),
		cmocka_unit_test(test_wire_floats),
		cmocka_unit_test(test_unknown_command_v15),
		cmocka_unit_test(test_capture_replies),
		cmocka_unit_test(test_robot_state_v15),
		cmocka_unit_test(test_firmware_control_port),
		cmocka_unit_test(test_tolerated_spellings),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
