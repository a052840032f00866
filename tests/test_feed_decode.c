/*
 * test_feed_decode.c: real controller frames decode to the values they
 * hold; the mock's frames and get_data replies, in either firmware
 * profile, decode to the field set of the matching capture and light the
 * same validity bits in the register map; reply values in every
 * firmware's form read as the document's numbers.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <cjson/cJSON.h>

#include "../src/mock/mock_int.h"
#include "config.h"
#include "feed.h"
#include "mock.h"
#include "regmap.h"
#include "reply.h"
#include "util.h"

static struct feed_snapshot snap;

static void
decode_fixture(const char *name, struct feed_decode_stats *st)
{
	size_t len;
	char *text = tu_fixture(name, &len);

	memset(st, 0, sizeof(*st));
	assert_int_equal(feed_decode(&snap, text, len, st), 0);
	assert_int_equal(snap.claimed_len, len);
	free(text);
}

/* The full frame (every optional field on, firmware 1.7). */
static void
test_full_frame(void **state)
{
	struct feed_decode_stats st;

	(void)state;
	decode_fixture("feed-frame-full-len8979.json", &st);
	assert_int_equal(st.type_errors, 0);
	assert_int_equal(st.truncated, 0);
	assert_int_equal(st.unknown_keys, 0);

	assert_true(feed_has(&snap, FF_JOINT_ACTUAL_POSITION));
	assert_near(snap.joint_actual_position[0], -90.93589, 1e-9);
	assert_near(snap.joint_actual_position[5], 286.68364, 1e-9);
	assert_near(snap.actual_position[1], 577.1048922193936, 1e-9);
	assert_near(snap.position[3], -91.16764, 1e-9);
	assert_int_equal(snap.n[FF_DIN], 199);
	assert_int_equal(snap.n[FF_DOUT], 199);
	assert_int_equal(snap.n[FF_AIN], 128);
	assert_int_equal(snap.n[FF_TIO_AIN], 2);
	assert_near(snap.tio_ain[0], 466.0, 0);
	assert_near(snap.tio_ain[1], 469.0, 0);
	assert_int_equal(snap.n[FF_MB_SLAVE_DIN], 128);
	assert_int_equal(snap.n[FF_EIP_ADPT_AIN], 48);
	assert_int_equal(snap.n[FF_RELAY_IO], 2);
	assert_int_equal(snap.task_state, 4);
	assert_int_equal(snap.task_mode, 1);
	assert_int_equal(snap.interp_state, 0);
	assert_int_equal(snap.enabled, 1);
	assert_int_equal(snap.powered_on, 1);
	assert_int_equal(snap.inpos, 1);
	assert_int_equal(snap.current_tool_id, 1);
	assert_int_equal(snap.current_user_id, 0);
	assert_near(snap.rapidrate, 1.0, 0);
	assert_int_equal(snap.motion_line, 0);
	assert_true(feed_has(&snap, FF_MOTION_LINE));
	assert_true(feed_has(&snap, FF_ERR_ADD_LINE));
	assert_int_equal(snap.net_state, 1);
	assert_int_equal(snap.errcode, 0);
	assert_string_equal(snap.errmsg, "");
	assert_int_equal(snap.n[FF_FUNCDI], 15);
	assert_int_equal(snap.funcdi[0][0], -1);

	/* monitor_data with 10 entries: 5 cabinet values, joints, 4 more. */
	assert_true(feed_has(&snap, FF_MONITOR_DATA));
	assert_near(snap.monitor.scb_major, 12338, 0);
	assert_near(snap.monitor.cab_temp, 49.0, 0);
	assert_near(snap.monitor.cab_current, 1.0720000267028809, 1e-12);
	assert_int_equal(snap.monitor.joint_n, 6);
	assert_int_equal(snap.monitor.jval_n, 11);
	assert_near(snap.monitor.joint[1][0], -2.7093505859375, 1e-12);
	assert_near(snap.monitor.joint[1][2], 52.0, 0);
	assert_int_equal(snap.monitor.extra_n, 4);
	assert_near(snap.monitor.extra[3], 23.389999389648438, 1e-12);

	/* torqsensor: settings then status with three 6-vectors. */
	assert_string_equal(snap.torq.ip, "192.168.2.100");
	assert_int_equal(snap.torq.port, 8080);
	assert_near(snap.torq.payload_mass, 0.449, 1e-12);
	assert_near(snap.torq.payload_centroid[2], 20.0, 0);
	assert_int_equal(snap.torq.has_extra, 1);

	/* extio with one module of 10 DI, 10 DO, 8 AI, 8 AO. */
	assert_true(feed_has(&snap, FF_EXTIO));
	assert_int_equal(snap.extio.num, 1);
	assert_int_equal(snap.extio.setup_n, 1);
	assert_int_equal(snap.extio.di_n, 10);
	assert_int_equal(snap.extio.ao_n, 8);
	assert_int_equal(snap.n[FF_TIO_RS_SIGNALS], 8);
	assert_int_equal(snap.n[FF_INSTVEL], 6);
}

/* The 1.5 frame: fewer fields, din of 135, monitor_data of 6. */
static void
test_v15_frame(void **state)
{
	struct feed_decode_stats st;

	(void)state;
	decode_fixture("feed-frame-v1.5-len3208.json", &st);
	assert_int_equal(st.type_errors, 0);
	assert_int_equal(snap.n[FF_DIN], 135);
	assert_int_equal(snap.n[FF_AIN], 64);
	assert_false(feed_has(&snap, FF_EXTIO));
	assert_false(feed_has(&snap, FF_JOINT_POSITION));
	assert_false(feed_has(&snap, FF_MB_SLAVE_DIN));
	assert_false(feed_has(&snap, FF_MOTION_LINE));
	assert_false(feed_has(&snap, FF_TIO_KEY));
	assert_near(snap.joint_actual_position[0], -263.40236, 1e-9);
	assert_near(snap.actual_position[5], -159.85328, 1e-9);
	assert_int_equal(snap.task_state, 1);
	assert_int_equal(snap.powered_on, 0);
	assert_int_equal(snap.enabled, 0);
	assert_int_equal(snap.current_user_id, 1);
	assert_near(snap.tio_ain[0], 474.0, 0);
	assert_int_equal(snap.monitor.joint_n, 6);
	assert_int_equal(snap.monitor.extra_n, 0);
	assert_near(snap.monitor.cab_temp, 47.0, 0);
	assert_int_equal(snap.torq.has_extra, 0);
}

/* A get_data reply on port 10001 decodes with the same code. */
static void
test_get_data_reply(void **state)
{
	struct feed_decode_stats st;

	(void)state;
	decode_fixture("get_data-reply-len6838.json", &st);
	assert_int_equal(snap.n[FF_DIN], 199);
	assert_int_equal(snap.din[5], 1);
	assert_near(snap.actual_position[2], 767.4883880615234, 1e-9);
	assert_int_equal(snap.task_state, 4);
	/* cmdName, errorCode, errorMsg and executing_line are not feed keys. */
	assert_int_equal(st.unknown_keys, 4);
}

/* Wrong types are counted and skipped; nothing crashes. */
static void
test_tolerance(void **state)
{
	static const char *bad =
	    "{\"len\": 1, \"din\": \"no\", \"dout\": [1, \"x\", true, null],"
	    " \"task_state\": \"4\", \"enabled\": 1, \"errcode\": \"0x10f0005\","
	    " \"rapidrate\": {}, \"joint_actual_position\": [1, 2, 3],"
	    " \"monitor_data\": [1, 2], \"torqsensor\": 7,"
	    " \"extio\": {\"status\": \"[[1, 0], [], [2.5], []]\", \"num\": 1,"
	    " \"setup\": \"[]\", \"mode\": 0}, \"new_key\": 1,"
	    " \"funcdi\": [[1, 2], \"x\"], \"ain\": [" ;
	struct feed_decode_stats st;
	char big[8192];
	size_t i;

	(void)state;
	snprintf(big, sizeof(big), "%s", bad);
	for (i = 0; i < 300; i++)
		strcat(big, i ? ", 1.5" : "1.5");
	strcat(big, "]}");
	memset(&st, 0, sizeof(st));
	assert_int_equal(feed_decode(&snap, big, strlen(big), &st), 0);
	assert_false(feed_has(&snap, FF_DIN));
	/* "x", true and null in dout: the whole field is invalid (map 2). */
	assert_false(feed_has(&snap, FF_DOUT));
	assert_false(feed_has(&snap, FF_FUNCDI));
	assert_int_equal(snap.task_state, 4);
	assert_int_equal(snap.enabled, 1);
	assert_int_equal(snap.errcode, 0x10f0005);
	assert_false(feed_has(&snap, FF_RAPIDRATE));
	assert_int_equal(snap.n[FF_JOINT_ACTUAL_POSITION], 3);
	assert_false(feed_has(&snap, FF_TORQSENSOR));
	assert_true(feed_has(&snap, FF_EXTIO));
	assert_int_equal(snap.extio.di_n, 2);
	assert_near(snap.extio.ai[0], 2.5, 0);
	assert_int_equal(snap.n[FF_AIN], FEED_MAX_AIO);
	assert_int_equal(st.truncated, 1);
	assert_int_equal(st.unknown_keys, 1);
	/* din, rapidrate, torqsensor; "x", null in dout; "x" in funcdi. */
	assert_true(st.type_errors >= 6);

	assert_int_equal(feed_decode(&snap, "[1, 2]", 6, &st), -1);
	assert_int_equal(feed_decode(&snap, "{\"a\": ", 6, &st), -1);
	assert_int_equal(st.bad_json, 2);
}

/*
 * A field with any element that is no number, or a number beyond what
 * float32 (int32) holds, is invalid: it never reads as a valid number.
 */
static void
test_garbage_elements(void **state)
{
	static const struct {
		const char *frame;
		enum feed_field f;
	} bad[] = {
		{"{\"joint_actual_position\": [1, \"x\", null, true, {}, 1e300]}",
		    FF_JOINT_ACTUAL_POSITION},
		{"{\"joint_actual_position\": [1, 2, 3, 4, 5, 1e300]}",
		    FF_JOINT_ACTUAL_POSITION},
		{"{\"joint_actual_position\": [1, 2, 3, 4, 5, \"6\"]}",
		    FF_JOINT_ACTUAL_POSITION},
		{"{\"joint_actual_position\": [1, 2, 3, 4, 5, true]}",
		    FF_JOINT_ACTUAL_POSITION},
		{"{\"joint_actual_position\": [1, 2, 3, 4, 5, null]}",
		    FF_JOINT_ACTUAL_POSITION},
		{"{\"joint_actual_position\": [1, 2, 3, 4, 5, []]}",
		    FF_JOINT_ACTUAL_POSITION},
		{"{\"rapidrate\": 1e300}", FF_RAPIDRATE},
		{"{\"rapidrate\": -3.5e38}", FF_RAPIDRATE},
		{"{\"din\": [0, 1, \"x\"]}", FF_DIN},
		{"{\"dout\": [0, {}, 1]}", FF_DOUT},
		{"{\"motion_line\": 3e9}", FF_MOTION_LINE},
		{"{\"task_state\": null}", FF_TASK_STATE},
		{"{\"monitor_data\": [1, 2, 3, 4, \"x\", []]}", FF_MONITOR_DATA},
		{"{\"monitor_data\": [1, 2, 3, 4, 5, [[1, 1e300]]]}",
		    FF_MONITOR_DATA},
		{"{\"torqsensor\": [[1, [\"ip\", 1], [1, [0, 0, 0]]], "
		    "[1, 0, [1, 2, 3, 4, 5, \"x\"], [0, 0, 0, 0, 0, 0]]]}",
		    FF_TORQSENSOR},
		{"{\"extio\": {\"status\": [[1, null], [], [], []]}}", FF_EXTIO},
	};
	struct feed_decode_stats st;
	size_t i;

	(void)state;
	for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		memset(&st, 0, sizeof(st));
		assert_int_equal(feed_decode(&snap, bad[i].frame,
		    strlen(bad[i].frame), &st), 0);
		if (feed_has(&snap, bad[i].f))
			fail_msg("%s: field still valid", bad[i].frame);
		assert_true(st.type_errors > 0);
	}
	/* Float32's largest value itself, and numbers as numbers, pass. */
	{
		const char *ok = "{\"joint_actual_position\": [1, -2.5, 0, "
		    "3.4e38, 5, 6], \"rapidrate\": 0.5}";

		memset(&st, 0, sizeof(st));
		assert_int_equal(feed_decode(&snap, ok, strlen(ok), &st), 0);
		assert_true(feed_has(&snap, FF_JOINT_ACTUAL_POSITION));
		assert_true(feed_has(&snap, FF_RAPIDRATE));
		assert_int_equal(snap.n[FF_JOINT_ACTUAL_POSITION], 6);
		assert_int_equal(st.type_errors, 0);
	}
}

/* Reply envelopes as real controllers send them. */
static void
test_replies(void **state)
{
	char *text = tu_fixture("port10001-replies.txt", NULL);
	char *line, *save = NULL;
	struct robot_reply rr;
	int n = 0, errors = 0, nameless = 0;

	(void)state;
	for (line = strtok_r(text, "\n", &save); line != NULL;
	     line = strtok_r(NULL, "\n", &save)) {
		cJSON *j = cJSON_Parse(line);

		assert_non_null(j);
		assert_int_equal(reply_decode(j, &rr), 0);
		if (rr.error_code != 0)
			errors++;
		if (!rr.has_cmdname)
			nameless++;
		n++;
		cJSON_Delete(j);
	}
	assert_int_equal(n, 9);
	assert_int_equal(errors, 5);
	assert_int_equal(nameless, 1);
	free(text);
	{
		cJSON *j = cJSON_Parse("{\"errorCode\": -4, \"errorMsg\": \"x\","
		    " \"cmdName\": \" get_tcp_pos\"}");

		assert_int_equal(reply_decode(j, &rr), 0);
		assert_int_equal(rr.error_code, -4);
		assert_string_equal(rr.cmdname, "get_tcp_pos");
		cJSON_Delete(j);
		j = cJSON_Parse("{\"errorCode\": null, \"cmdName\": \"x\"}");
		assert_int_equal(reply_decode(j, &rr), -1);
		cJSON_Delete(j);
		j = cJSON_Parse("{\"errorCode\": \"0x\", \"cmdName\": \"x\"}");
		assert_int_equal(reply_decode(j, &rr), -1);
		cJSON_Delete(j);
	}
}

/* get_robot_state in the document's form and the 1.5 words. */
static void
test_reply_number(void **state)
{
	static const struct {
		const char *cmd, *key, *json;
		bool ok;
		double want;
	} cases[] = {
		{"get_robot_state", "enable", "true", true, 1},
		{"get_robot_state", "enable", "false", true, 0},
		{"get_robot_state", "enable", "\"robot_enabled\"", true, 1},
		{"get_robot_state", "enable", "\"robot_disabled\"", true, 0},
		{"get_robot_state", "power", "1", true, 1},
		{"get_robot_state", "power", "\"powered_on\"", true, 1},
		{"get_robot_state", "power", "\"powered_off\"", true, 0},
		{"get_robot_state", "power", "\"on\"", false, 0},
		{"get_robot_state", "enable", "\"powered_on\"", false, 0},
		{"get_motion_state", "enable", "\"robot_enabled\"", false, 0},
		{"protective_stop_status", "protective_stop", "\"0\"", true, 0},
		{"protective_stop_status", "protective_stop", "\"1\"", true, 1},
		{"get_robot_state", "power", "null", false, 0},
	};
	size_t i;
	double d;

	(void)state;
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		cJSON *v = cJSON_Parse(cases[i].json);
		bool ok;

		assert_non_null(v);
		d = -7.0;
		ok = reply_number(cases[i].cmd, cases[i].key, v, &d);
		if (ok != cases[i].ok || (ok && d != cases[i].want) ||
		    (!ok && d != -7.0))
			fail_msg("%s %s %s: %d %g", cases[i].cmd, cases[i].key,
			    cases[i].json, ok, d);
		cJSON_Delete(v);
	}
}

struct render_q {
	enum mock_firmware fw;
	char *feed, *get_data;
	size_t feed_len, get_data_len;
};

static void
render_cb(struct mock *m, void *arg)
{
	struct render_q *q = arg;

	mock_set_firmware(m, q->fw);
	q->feed = mock_feed_render(m, &q->feed_len);
	q->get_data = mock_get_data_render(m, &q->get_data_len);
}

/* a and b carry the same fields, with arrays of the same lengths. */
static void
assert_same_fields(const char *what, const struct feed_snapshot *a,
    const struct feed_snapshot *b)
{
	int f;

	for (f = 0; f < FF_COUNT; f++) {
		if (feed_has(a, (enum feed_field)f) !=
		    feed_has(b, (enum feed_field)f))
			fail_msg("%s: %s %s in the mock's, %s in the capture",
			    what, feed_fields[f].name,
			    feed_has(a, (enum feed_field)f) ? "present" :
			    "absent", feed_has(b, (enum feed_field)f) ?
			    "present" : "absent");
		if (a->n[f] != b->n[f])
			fail_msg("%s: %s has %u entries, the capture %u", what,
			    feed_fields[f].name, a->n[f], b->n[f]);
	}
}

/* The register map lights the same validity bits for both. */
static void
assert_same_validity(const char *what, const struct feed_snapshot *a,
    const struct feed_snapshot *b)
{
	struct regmap *ra = regmap_new(WO_ABCD), *rb = regmap_new(WO_ABCD);
	int f;

	assert_non_null(ra);
	assert_non_null(rb);
	regmap_apply_feed(ra, a);
	regmap_set_fresh(ra, true);
	regmap_apply_feed(rb, b);
	regmap_set_fresh(rb, true);
	for (f = 0; f < FF_COUNT; f++)
		if (regmap_field_valid(ra, f) != regmap_field_valid(rb, f) ||
		    regmap_get_u16(ra, MT_DISCRETE, (uint16_t)(DI_VALID + f)) !=
		    regmap_get_u16(rb, MT_DISCRETE, (uint16_t)(DI_VALID + f)))
			fail_msg("%s: validity of %s differs", what,
			    feed_fields[f].name);
	regmap_free(ra);
	regmap_free(rb);
}

static void
decode_text(struct feed_snapshot *s, const char *text, size_t len)
{
	struct feed_decode_stats st;

	memset(&st, 0, sizeof(st));
	assert_int_equal(feed_decode(s, text, len, &st), 0);
	assert_int_equal(s->claimed_len, len);
	assert_int_equal(st.type_errors, 0);
	assert_int_equal(st.truncated, 0);
}

/* The mock's output in one profile against the captures it follows. */
static void
mock_profile(enum mock_firmware fw, const char *feed_fixture)
{
	static struct feed_snapshot mine, theirs;
	struct render_q q = {fw, NULL, NULL, 0, 0};
	struct tmock *tm = tm_start(NULL);
	size_t len;
	char *text;

	tm_call(tm, render_cb, &q);
	assert_non_null(q.feed);
	assert_non_null(q.get_data);
	decode_text(&mine, q.feed, q.feed_len);
	text = tu_fixture(feed_fixture, &len);
	decode_text(&theirs, text, len);
	free(text);
	assert_same_fields(feed_fixture, &mine, &theirs);
	assert_same_validity(feed_fixture, &mine, &theirs);

	decode_text(&mine, q.get_data, q.get_data_len);
	text = tu_fixture("get_data-reply-len6838.json", &len);
	decode_text(&theirs, text, len);
	free(text);
	if (fw == MOCK_FW_DOC)
		assert_same_fields("get_data", &mine, &theirs);
	else	/* the same fields; din and ain as the 1.5 feed has them */
		assert_int_equal(mine.present, theirs.present);
	assert_same_validity("get_data", &mine, &theirs);
	free(q.feed);
	free(q.get_data);
	tm_stop(tm);
}

static void
test_mock_doc_profile(void **state)
{
	(void)state;
	mock_profile(MOCK_FW_DOC, "feed-frame-full-len8979.json");
}

static void
test_mock_v15_profile(void **state)
{
	(void)state;
	mock_profile(MOCK_FW_1_5, "feed-frame-v1.5-len3208.json");
}

/*
 * The scan (feed_decode without a cJSON tree) against the tree: one text
 * decodes to the same snapshot, the same counts and the same verdict
 * either way. Reference: cJSON_ParseWithLength + feed_decode_object, the
 * decoder as it was.
 */
static struct feed_snapshot scan_snap, tree_snap;

static void
assert_scan_is_tree(const char *text, size_t len)
{
	struct feed_decode_stats a, b;
	cJSON *root;
	int rc;

	memset(&scan_snap, 0, sizeof(scan_snap));
	memset(&tree_snap, 0, sizeof(tree_snap));
	memset(&a, 0, sizeof(a));
	memset(&b, 0, sizeof(b));
	rc = feed_decode(&scan_snap, text, len, &a);
	root = cJSON_ParseWithLength(text, len);
	if (root == NULL || !cJSON_IsObject(root)) {
		if (rc != -1)
			fail_msg("accepted what cJSON refuses: %.*s", (int)len,
			    text);
		assert_int_equal(a.bad_json, 1);
		assert_int_equal(a.frames, 0);
		cJSON_Delete(root);
		return;
	}
	feed_decode_object(&tree_snap, root, &b);
	cJSON_Delete(root);
	if (rc != 0)
		fail_msg("refused what cJSON reads: %.*s", (int)len, text);
	if (memcmp(&a, &b, sizeof(a)) != 0)
		fail_msg("counts differ (type errors %llu/%llu, unknown %llu/"
		    "%llu, truncated %llu/%llu): %.*s",
		    (unsigned long long)a.type_errors,
		    (unsigned long long)b.type_errors,
		    (unsigned long long)a.unknown_keys,
		    (unsigned long long)b.unknown_keys,
		    (unsigned long long)a.truncated,
		    (unsigned long long)b.truncated, (int)len, text);
	if (memcmp(&scan_snap, &tree_snap, sizeof(scan_snap)) != 0)
		fail_msg("snapshots differ (present %llx/%llx): %.*s",
		    (unsigned long long)scan_snap.present,
		    (unsigned long long)tree_snap.present, (int)len, text);
}

/* Numbers of every form, where a scalar and an array element go. */
static void
test_scan_numbers(void **state)
{
	static const char *const nums[] = {"0", "-0", "1", "-1", "0.1",
	    "1e5", "1E+2", "-1.5E-3", "2.5e-22", "00012", "0.000123",
	    "123456789012345", "1234567890123456", "123456789012345.6",
	    "9007199254740993", "0.30000000000000004",
	    "0.10000000149011612", "1.7976931348623157e308", "1e400",
	    "-1e400", "4e-320", "3.4028235e38", "3.5e38", "2147483647",
	    "2147483648", "-2147483648.5", "1e22", "1e23", "12345e-30",
	    "1.", ".5", "-", "1e", "1e+", "+1", "1-2", "1.2.3", "0x10",
	    "1e5e", "--1", "1ee2", "true", "false", "null", "tru", "\"5\"",
	    "\"x\"", "[]", "{}", "[1]"};
	char buf[512];
	size_t i;
	int n;

	(void)state;
	for (i = 0; i < sizeof(nums) / sizeof(nums[0]); i++) {
		n = snprintf(buf, sizeof(buf), "{\"len\": %s, \"rapidrate\": "
		    "%s, \"task_state\": %s, \"enabled\": %s, "
		    "\"joint_position\": [%s, 1, %s], \"din\": [0, %s], "
		    "\"errcode\": %s, \"x\": %s}", nums[i], nums[i], nums[i],
		    nums[i], nums[i], nums[i], nums[i], nums[i], nums[i]);
		assert_true(n > 0 && (size_t)n < sizeof(buf));
		assert_scan_is_tree(buf, (size_t)n);
	}
}

/* Shapes around the numbers: duplicate keys, escapes, nesting, arrays
   past their capacity, blanks cJSON skips. */
static void
test_scan_shapes(void **state)
{
	static const char *const frames[] = {
	    "{}", " \t\r\n{ }", "{\"rapidrate\": 1, \"rapidrate\": \"x\"}",
	    "{\"joint_position\": [1, 2], \"joint_position\": [1, true]}",
	    "{\"joint_position\": [1, 2], \"joint_position\": 3}",
	    "{\"ra\\u0070idrate\": 0.5}", "{\"a\\\"b\": [\"]\", {\"}\": 1}]}",
	    "{\"joint_position\":[1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16]}",
	    "{\"din\": [0, 1, \"1\", 0]}", "{\"din\": [0, 1,]}",
	    "{\"din\": [0 1]}", "{\"din\": [[0], 1]}", "{\"rapidrate\" 1}",
	    "{\"rapidrate\": 1,}", "{\"rapidrate\": 1", "{\"rapidrate\": ",
	    "{\"x\": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]"
	    "]]]]]]]]]]]]]]]]}", "{\"x\": \"\\\"}\"}", "{\"x\": \"a",
	    "{\"errmsg\": \"boom\", \"errcode\": \"0x10f0005\"}",
	    "{\"errcode\": 17}", "{\x01\"rapidrate\"\x02:\x03 2\x04}",
	    "{\"rapidrate\": 1} trailing", "[1, 2]", "\"x\"", "",
	    "{\"\": 1}", "{\"len\": \"12\"}", "{\"enabled\": true}",
	    "{\"enabled\": nul}", "{\"enabled\": falsey}",
	    "{\"monitor_data\": []}", "{\"monitor_data\": [1, 2]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, []]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [[1, 2], [3]], 7, 8]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [[1], [2, 3]], 7]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [[1], [2], [3], [4], [5], "
	    "[6], [7]]]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [[1, 2, 3, 4, 5, 6, 7, 8, 9, "
	    "10, 11, 12]]]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [], 1, 2, 3, 4, 5, 6, 7, 8, "
	    "9, 10]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, 6]}",
	    "{\"monitor_data\": [1, \"2\", 3, 4, 5, []]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [[1, true]]]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [1]]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 5, [[1], ]]}",
	    "{\"monitor_data\": [1, 2, 3, 4, 1e39, []]}",
	    "{\"monitor_data\": 5}", "{\"monitor_data\": [1, 2, 3, 4, 5, [",
	    "{\"errmsg\": \"a\\nb\", \"errcode\": \"\"}",
	    "{\"errcode\": \"zz\", \"errmsg\": 4}",
	    "{\"errmsg\": \"0123456789012345678901234567890123456789012345"
	    "678901234567890123456789012345678901234567890123456789012345678"
	    "9012345678901234567890123456789\"}",
	    "{\"rapidrate\": \" 7 \", \"task_state\": \"3\"}",
	    "{\"errmsg\": \"unterminated}",
	};
	size_t i;

	(void)state;
	for (i = 0; i < sizeof(frames) / sizeof(frames[0]); i++)
		assert_scan_is_tree(frames[i], strlen(frames[i]));
}

/* Real frames, and thousands of them broken at random: a byte changed
   to one that matters to JSON, dropped, doubled, or the frame cut. */
static void
test_scan_mutated(void **state)
{
	static const char *const fixtures[] = {
	    "feed-frame-full-len8979.json", "feed-frame-v1.5-len3208.json",
	    "get_data-reply-len6838.json"};
	static const char marks[] = "{}[],:\"\\ 0-.eE19tfnx\x01";
	uint32_t rnd = 12345;
	size_t f, len, n, at;
	char *text, *m;
	int i, k;

	(void)state;
	for (f = 0; f < sizeof(fixtures) / sizeof(fixtures[0]); f++) {
		text = tu_fixture(fixtures[f], &len);
		assert_scan_is_tree(text, len);
		m = malloc(len + 8);
		assert_non_null(m);
		for (i = 0; i < 700; i++) {
			memcpy(m, text, len);
			n = len;
			for (k = 0; k < 1 + i % 3; k++) {
				rnd = rnd * 1103515245u + 12345u;
				at = (rnd >> 8) % n;
				switch ((rnd >> 4) % 4) {
				case 0:
					m[at] = marks[(rnd >> 20) %
					    (sizeof(marks) - 1)];
					break;
				case 1:
					memmove(m + at, m + at + 1, n - at - 1);
					n--;
					break;
				case 2:
					memmove(m + at + 1, m + at, n - at);
					n++;
					break;
				default:
					n = at + 1;
					break;
				}
			}
			assert_scan_is_tree(m, n);
		}
		free(m);
		free(text);
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_full_frame),
		cmocka_unit_test(test_v15_frame),
		cmocka_unit_test(test_get_data_reply),
		cmocka_unit_test(test_tolerance),
		cmocka_unit_test(test_garbage_elements),
		cmocka_unit_test(test_replies),
		cmocka_unit_test(test_reply_number),
		cmocka_unit_test(test_mock_doc_profile),
		cmocka_unit_test(test_mock_v15_profile),
		cmocka_unit_test(test_scan_numbers),
		cmocka_unit_test(test_scan_shapes),
		cmocka_unit_test(test_scan_mutated),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
