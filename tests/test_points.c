/*
 * test_points.c: the point store (a set that changes nothing is no
 * change, validity, hooks) and the register map as one view of it: every
 * point shows in the map, every point row follows its point in the
 * configured word order, and the JSON view names every point.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "points.h"
#include "regmap.h"
#include "status_sock.h"

struct hook_log {
	unsigned calls;
	enum point_id last;
	unsigned last_i;
};

static void
hook(void *arg, enum point_id p, unsigned i)
{
	struct hook_log *h = arg;

	h->calls++;
	h->last = p;
	h->last_i = i;
}

static void
test_store_states_not_events(void **state)
{
	struct points *ps = points_new();
	struct hook_log h = {0};

	(void)state;
	assert_non_null(ps);
	assert_int_equal(points_watch(ps, hook, &h), 0);
	assert_false(points_valid(ps, P_CMD_STATE));
	assert_int_equal(points_get(ps, P_CMD_STATE, 0), 0);

	/* 0 on a point not known yet is a change: it becomes known. */
	points_set(ps, P_CMD_STATE, 0, 0);
	assert_true(points_valid(ps, P_CMD_STATE));
	assert_int_equal(h.calls, 1);
	points_set(ps, P_CMD_STATE, 0, 0);	/* the same again: nothing */
	assert_int_equal(h.calls, 1);
	points_set(ps, P_CMD_STATE, 0, 3);
	assert_int_equal(h.calls, 2);
	assert_int_equal(points_get(ps, P_CMD_STATE, 0), 3);

	/* An array: the first set makes every element known. */
	points_set(ps, P_ACTION_DONE, 4, 7);
	assert_int_equal(h.calls, 2 + POINT_ACTIONS);
	assert_int_equal(points_get(ps, P_ACTION_DONE, 4), 1);	/* a bool */
	points_set(ps, P_ACTION_DONE, 5, 1);
	assert_int_equal(h.last, P_ACTION_DONE);
	assert_int_equal(h.last_i, 5);
	points_set(ps, P_ACTION_DONE, POINT_ACTIONS, 1);  /* out of range */
	assert_int_equal(h.last_i, 5);

	/* Types clamp as their registers would. */
	points_set(ps, P_CMD_ERROR, 0, -5);
	assert_int_equal(points_get(ps, P_CMD_ERROR, 0), -5);
	points_set(ps, P_UPTIME, 0, 0x100000002ll);
	assert_int_equal(points_get(ps, P_UPTIME, 0), 2);

	/* Not known again: reads 0, the hooks hear it. */
	h.calls = 0;
	points_invalidate(ps, P_CMD_STATE);
	assert_false(points_valid(ps, P_CMD_STATE));
	assert_int_equal(points_get(ps, P_CMD_STATE, 0), 0);
	assert_int_equal(h.calls, 1);
	points_invalidate(ps, P_CMD_STATE);
	assert_int_equal(h.calls, 1);

	/* Strings: truncated to the point's size, equal text no change. */
	points_set_str(ps, P_ROBOT_ERRMSG, "collision", 9);
	assert_string_equal(points_get_str(ps, P_ROBOT_ERRMSG, NULL),
	    "collision");
	h.calls = 0;
	points_set_str(ps, P_ROBOT_ERRMSG, "collision", 9);
	assert_int_equal(h.calls, 0);
	{
		char big[200];
		size_t len;

		memset(big, 'x', sizeof(big));
		points_set_str(ps, P_ROBOT_ERRMSG, big, sizeof(big));
		(void)points_get_str(ps, P_ROBOT_ERRMSG, &len);
		assert_int_equal(len, point_defs[P_ROBOT_ERRMSG].count);
	}
	points_free(ps);
}

static void
test_catalogue(void **state)
{
	int p;

	(void)state;
	for (p = 0; p < P__COUNT; p++) {
		assert_non_null(point_defs[p].name);
		assert_true(point_defs[p].count >= 1);
		assert_int_equal(point_find(point_defs[p].name), p);
	}
	assert_int_equal(point_find("no.such.point"), -1);
	/* Both mailboxes' outcome points lie in the same order. */
	assert_int_equal(POINT_MAILBOX(P_RAW_STATE, RUN_CODE), P_RAW_RUN_CODE);
	assert_int_equal(POINT_MAILBOX(P_CMD_STATE, REPLY_TEXT),
	    P_CMD_REPLY_TEXT);
}

/* Every point shows in at least one row; rows stay inside their point. */
static void
test_every_point_in_the_map(void **state)
{
	unsigned rows[P__COUNT] = {0};
	size_t i;
	int p;

	(void)state;
	for (i = 0; i < regmap_rows_len; i++) {
		const struct reg_def *d = &regmap_rows[i];
		const struct point_def *pd;

		if (d->src != RS_POINT)
			continue;
		assert_true(d->point >= 0 && d->point < P__COUNT);
		pd = &point_defs[d->point];
		rows[d->point]++;
		if (pd->type == PT_STR) {
			assert_int_equal(d->type, RT_STR);
			assert_true(d->count <= pd->count);
		} else {
			assert_true(d->elem + d->count <= pd->count);
			if (pd->type == PT_BOOL)
				assert_true(d->type == RT_BOOL ||
				    d->type == RT_U16);
		}
	}
	for (p = 0; p < P__COUNT; p++)
		if (rows[p] == 0)
			fail_msg("point %s shows in no register row",
			    point_defs[p].name);
}

/* A distinct value for element i of point p, in its type's range. */
static int64_t
probe_value(enum point_id p, unsigned i)
{
	switch (point_defs[p].type) {
	case PT_BOOL:
		return 1;
	case PT_U16:
		return 100 + p + i;
	case PT_I32:
		return -70000 - (int64_t)p - i;
	case PT_U32:
		return 0x12340000ll + p + i;
	case PT_STR:
		break;
	}
	return 0;
}

static void
check_view(enum word_order wo)
{
	struct points *ps = points_new();
	struct regmap *rm = regmap_new(wo);
	size_t i;
	unsigned k;
	int p;

	assert_non_null(ps);
	assert_non_null(rm);
	assert_int_equal(regmap_attach_points(rm, ps), 0);
	for (p = 0; p < P__COUNT; p++) {
		if (point_defs[p].type == PT_STR) {
			points_set_str(ps, (enum point_id)p, point_defs[p].name,
			    strlen(point_defs[p].name));
			continue;
		}
		for (k = 0; k < point_defs[p].count; k++)
			points_set(ps, (enum point_id)p, k,
			    probe_value((enum point_id)p, k));
	}
	for (i = 0; i < regmap_rows_len; i++) {
		const struct reg_def *d = &regmap_rows[i];
		enum point_id pt = (enum point_id)d->point;

		if (d->src != RS_POINT)
			continue;
		if (d->type == RT_STR) {
			char out[8192];

			regmap_get_str(rm, d->table, d->addr,
			    (uint16_t)reg_def_regs(d), out, sizeof(out));
			assert_string_equal(out, point_defs[pt].name);
			continue;
		}
		for (k = 0; k < d->count; k++) {
			int64_t want = probe_value(pt, d->elem + k), got;
			uint16_t a = (uint16_t)(d->addr +
			    (reg_def_regs(d) / d->count) * k);

			if (d->type == RT_U32)
				got = regmap_get_u32(rm, d->table, a);
			else if (d->type == RT_I32)
				got = (int32_t)regmap_get_u32(rm, d->table, a);
			else
				got = regmap_get_u16(rm, d->table, a);
			if (got != want)
				fail_msg("%s[%u] at %s %u reads %lld, point %s "
				    "holds %lld", d->name, k,
				    regmap_table_name(d->table), a,
				    (long long)got, point_defs[pt].name,
				    (long long)want);
		}
	}
	regmap_free(rm);
	points_free(ps);
}

static void
test_view_follows_points(void **state)
{
	(void)state;
	check_view(WO_ABCD);
	check_view(WO_CDAB);
}

/* A shorter reply text leaves no characters of the longer one. */
static void
test_view_text_shrinks(void **state)
{
	struct points *ps = points_new();
	struct regmap *rm = regmap_new(WO_ABCD);
	char out[64];

	(void)state;
	assert_int_equal(regmap_attach_points(rm, ps), 0);
	points_set_str(ps, P_CMD_REPLY_TEXT, "{\"errorCode\":\"0\"}", 17);
	points_set_str(ps, P_CMD_REPLY_TEXT, "{}", 2);
	regmap_get_str(rm, MT_INPUT, IR_CMD_REPLY, 16, out, sizeof(out));
	assert_string_equal(out, "{}");
	assert_int_equal(regmap_get_u16(rm, MT_INPUT, IR_CMD_REPLY + 5), 0);
	/* The word order changes: the points are shown again in it. */
	points_set(ps, P_BOOT_ID, 0, 0x00010002);
	regmap_set_word_order(rm, WO_CDAB);
	assert_int_equal(regmap_get_u16(rm, MT_INPUT, IR_BOOT_ID), 2);
	assert_int_equal(regmap_get_u16(rm, MT_INPUT, IR_BOOT_ID + 1), 1);
	regmap_free(rm);
	points_free(ps);
}

static void
refresh_count(void *arg)
{
	(*(unsigned *)arg)++;
}

/* The JSON view: every point by name, null while not known. */
static void
test_json_view(void **state)
{
	struct points *ps = points_new();
	unsigned refreshed = 0;
	const struct status_sock_ctx ctx = {
		.ps = ps,
		.refresh = refresh_count,
		.arg = &refreshed,
	};
	cJSON *root, *pts;
	char *text;
	int p;

	(void)state;
	points_set(ps, P_CMD_STATE, 0, 2);
	points_set(ps, P_ACTION_BUSY, 3, 1);
	points_set_str(ps, P_ROBOT_ERRMSG, "e\"1", 3);
	text = status_sock_json(&ctx);
	assert_non_null(text);
	assert_int_equal(refreshed, 1);
	root = cJSON_Parse(text);
	assert_non_null(root);
	pts = cJSON_GetObjectItemCaseSensitive(root, "points");
	assert_int_equal(cJSON_GetArraySize(pts), P__COUNT);
	for (p = 0; p < P__COUNT; p++)
		assert_non_null(cJSON_GetObjectItemCaseSensitive(pts,
		    point_defs[p].name));
	assert_int_equal(cJSON_GetObjectItemCaseSensitive(pts,
	    "cmd.state")->valueint, 2);
	assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(pts,
	    "cmd.ack_seq")));
	assert_true(cJSON_IsTrue(cJSON_GetArrayItem(
	    cJSON_GetObjectItemCaseSensitive(pts, "action.busy"), 3)));
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(pts,
	    "robot.errmsg")->valuestring, "e\"1");
	/* No status source: the robot's fields are not known. */
	assert_true(cJSON_IsFalse(cJSON_GetObjectItemCaseSensitive(
	    cJSON_GetObjectItemCaseSensitive(root, "robot"), "fresh")));
	assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(
	    cJSON_GetObjectItemCaseSensitive(root, "robot"), "powered_on")));
	cJSON_Delete(root);
	free(text);
	points_free(ps);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_store_states_not_events),
		cmocka_unit_test(test_catalogue),
		cmocka_unit_test(test_every_point_in_the_map),
		cmocka_unit_test(test_view_follows_points),
		cmocka_unit_test(test_view_text_shrinks),
		cmocka_unit_test(test_json_view),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
