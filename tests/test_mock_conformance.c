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

#include <cjson/cJSON.h>

#include "../src/mock/mock_int.h"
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
start(int *fd)
{
	struct tmock *tm = tm_start(NULL);

	*fd = tu_connect(tm->cmd_port, WAIT_MS);
	assert_true(*fd >= 0);
	return tm;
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

/* (a) Every fixture request succeeds and its reply has its fields. */
static void
test_fixture_sequence(void **state)
{
	cJSON *fix = load_fixture(), *r;
	const cJSON *e, *req, *f, *name, *rn;
	struct tmock *tm;
	char *json, *text;
	int fd, n = 0;

	(void)state;
	tm = start(&fd);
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
	cJSON_Delete(fix);
	stop(tm, fd);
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

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fixture_sequence),
		cmocka_unit_test(test_every_name_covered),
		cmocka_unit_test(test_unknown_command),
		cmocka_unit_test(test_enable_needs_power),
		cmocka_unit_test(test_move_needs_enable),
		cmocka_unit_test(test_digital_output),
		cmocka_unit_test(test_optional_info),
		cmocka_unit_test(test_shutdown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
