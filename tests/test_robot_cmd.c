/*
 * test_robot_cmd.c: the command link against the real mock controller,
 * both in this thread's event loop, over loopback sockets.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <cjson/cJSON.h>
#include <event2/dns.h>
#include <event2/event.h>

#include "log.h"
#include "mock.h"
#include "robot_cmd.h"
#include "util.h"

#define MAX_RESULTS 64

struct result_log {
	size_t n;
	uint64_t id[MAX_RESULTS];
	enum cmd_status status[MAX_RESULTS];
	int32_t code[MAX_RESULTS];
	char name[MAX_RESULTS][48];
	char field[MAX_RESULTS][64];	/* a reply field the test asked for */
	const char *want_field;
};

struct fixture {
	struct event_base *base;
	struct evdns_base *dns;
	struct mock *m;
	struct robot_cmd *rc;
	struct result_log log;
	struct mock_opts mo;
	struct robot_cmd_opts ro;
	unsigned states_up, states_down;
};

static void
on_done(const struct cmd_result *res, void *arg)
{
	struct result_log *rl = arg;
	size_t i = rl->n;
	const cJSON *f;

	assert_true(i < MAX_RESULTS);
	rl->id[i] = res->id;
	rl->status[i] = res->status;
	rl->code[i] = res->error_code;
	snprintf(rl->name[i], sizeof(rl->name[i]), "%s", res->cmdname);
	rl->field[i][0] = '\0';
	if (rl->want_field != NULL && res->reply != NULL) {
		f = cJSON_GetObjectItem(res->reply, rl->want_field);
		if (f != NULL) {
			char *t = cJSON_PrintUnformatted(f);

			snprintf(rl->field[i], sizeof(rl->field[i]), "%s", t);
			free(t);
		}
	}
	rl->n++;
}

static void
on_state(enum link_state s, void *arg)
{
	struct fixture *fx = arg;

	if (s == LINK_UP)
		fx->states_up++;
	else
		fx->states_down++;
}

static bool
link_not_up(void *arg)
{
	return !lt_cmd_up(arg);
}

struct want {
	struct fixture *fx;
	size_t n;
};

static bool
have_results(void *arg)
{
	struct want *w = arg;

	return w->fx->log.n >= w->n;
}

static void
wait_results(struct fixture *fx, size_t n, unsigned ms)
{
	struct want w = {fx, n};

	assert_true(tu_loop_until(fx->base, have_results, &w, ms));
}

static uint64_t
submit(struct fixture *fx, const char *json, unsigned flags, unsigned tmo)
{
	cJSON *req = cJSON_Parse(json);

	assert_non_null(req);
	return robot_cmd_submit(fx->rc, req, flags, tmo, on_done, &fx->log);
}

static int
setup(void **state)
{
	struct fixture *fx = calloc(1, sizeof(*fx));

	log_init("test_robot_cmd", LOG_LVL_INFO);
	fx->mo.feed_period_ms = 50;
	lt_open(&fx->base, &fx->dns, &fx->m, &fx->mo);
	lt_link_opts(&fx->ro.link, NULL, mock_command_port(fx->m));
	fx->ro.command_timeout_ms = 2000;
	fx->ro.queue_length = 4;
	fx->rc = robot_cmd_new(fx->base, fx->dns, &fx->ro);
	assert_non_null(fx->rc);
	robot_cmd_set_state_cb(fx->rc, on_state, fx);
	robot_cmd_start(fx->rc);
	assert_true(tu_loop_until(fx->base, lt_cmd_up, fx->rc, 3000));
	*state = fx;
	return 0;
}

static int
teardown(void **state)
{
	struct fixture *fx = *state;

	robot_cmd_free(fx->rc);
	lt_close(fx->base, fx->dns, fx->m);
	free(fx);
	return 0;
}

/* Replies come back to the right commands, in order, with their fields. */
static void
test_ordered(void **state)
{
	struct fixture *fx = *state;
	uint64_t ids[4];

	fx->log.want_field = "cmdName";
	ids[0] = submit(fx, "{\"cmdName\": \"get_joint_pos\"}", 0, 0);
	ids[1] = submit(fx, "{\"cmdName\": \"power_on\"}", 0, 0);
	ids[2] = submit(fx, "{\"cmdName\": \"get_robot_state\"}", 0, 0);
	ids[3] = submit(fx, "{\"cmdName\": \"enable_robot\"}", 0, 0);
	wait_results(fx, 4, 3000);
	assert_int_equal(fx->log.id[0], ids[0]);
	assert_int_equal(fx->log.id[3], ids[3]);
	assert_string_equal(fx->log.name[2], "get_robot_state");
	assert_string_equal(fx->log.field[2], "\"get_robot_state\"");
	assert_int_equal(fx->log.status[0], CMDS_OK);
	assert_int_equal(fx->log.status[3], CMDS_OK);
	{
		struct mock_view v;

		mock_get_view(fx->m, &v);
		assert_true(v.powered);
		assert_true(v.enabled);
	}
}

/* A robot error carries the controller's errorCode. */
static void
test_robot_error(void **state)
{
	struct fixture *fx = *state;

	submit(fx, "{\"cmdName\": \"enable_robot\"}", 0, 0);
	wait_results(fx, 1, 2000);
	assert_int_equal(fx->log.status[0], CMDS_ROBOT_ERROR);
	assert_int_not_equal(fx->log.code[0], 0);
	submit(fx, "{\"cmdName\": \"no_such_command\"}", 0, 0);
	wait_results(fx, 2, 2000);
	assert_int_equal(fx->log.status[1], CMDS_ROBOT_ERROR);
}

/* A withheld reply times out; the link resets and works again. */
static void
test_timeout(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);
	uint64_t connects = robot_cmd_link_stats(fx->rc)->connects;

	f.withhold = 1;
	mock_set_faults(fx->m, &f);
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 300);
	wait_results(fx, 1, 2000);
	assert_int_equal(fx->log.status[0], CMDS_TIMEOUT);
	assert_true(tu_loop_until(fx->base, lt_cmd_up, fx->rc, 3000));
	assert_int_equal(robot_cmd_link_stats(fx->rc)->connects, connects + 1);
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 0);
	wait_results(fx, 2, 2000);
	assert_int_equal(fx->log.status[1], CMDS_OK);
}

/* The mock goes away and comes back on the same port: we reconnect. */
static void
test_reconnect(void **state)
{
	struct fixture *fx = *state;
	uint16_t cport = mock_command_port(fx->m);
	uint16_t fport = mock_feed_port(fx->m);

	mock_free(fx->m);
	assert_true(tu_loop_until(fx->base, link_not_up, fx->rc, 2000));
	/* While it is away, commands fail at once with link down. */
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 0);
	wait_results(fx, 1, 1000);
	assert_int_equal(fx->log.status[0], CMDS_LINK_DOWN);
	tu_loop_for(fx->base, 300);	/* a few refused attempts */
	assert_true(robot_cmd_link_stats(fx->rc)->failures >= 1);
	fx->mo.command_port = cport;
	fx->mo.feed_port = fport;
	fx->m = mock_new(fx->base, &fx->mo);
	assert_non_null(fx->m);
	assert_true(tu_loop_until(fx->base, lt_cmd_up, fx->rc, 3000));
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 0);
	wait_results(fx, 2, 2000);
	assert_int_equal(fx->log.status[1], CMDS_OK);
	assert_true(fx->states_up >= 2);
}

/* The queue holds queue_length commands behind the one in flight. */
static void
test_queue_full(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);
	size_t i, ok = 0, full = 0;

	f.reply_delay_ms = 30;
	mock_set_faults(fx->m, &f);
	for (i = 0; i < 7; i++)
		submit(fx, "{\"cmdName\": \"get_rapid_rate\"}", 0, 0);
	wait_results(fx, 7, 3000);
	for (i = 0; i < 7; i++) {
		if (fx->log.status[i] == CMDS_OK)
			ok++;
		if (fx->log.status[i] == CMDS_QUEUE_FULL)
			full++;
	}
	/* 1 in flight + 4 queued, 2 refused. */
	assert_int_equal(ok, 5);
	assert_int_equal(full, 2);
	/* The refusals are delivered first: they never waited. */
	assert_int_equal(fx->log.status[0], CMDS_QUEUE_FULL);
}

/* When the link drops, queued and in-flight commands fail, each once. */
static void
test_fail_on_drop(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);
	uint64_t ids[4];
	size_t i, j;

	f.reply_delay_ms = 500;
	mock_set_faults(fx->m, &f);
	for (i = 0; i < 4; i++)
		ids[i] = submit(fx, "{\"cmdName\": \"get_tcp_pos\"}", 0, 0);
	tu_loop_for(fx->base, 50);
	assert_int_equal(robot_cmd_in_flight(fx->rc), 1);
	assert_int_equal(robot_cmd_queued(fx->rc), 3);
	mock_drop_command(fx->m);
	wait_results(fx, 4, 2000);
	tu_loop_for(fx->base, 700);	/* a late reply must not surface */
	assert_int_equal(fx->log.n, 4);
	for (i = 0; i < 4; i++) {
		unsigned seen = 0;

		assert_int_equal(fx->log.status[i], CMDS_LINK_DOWN);
		for (j = 0; j < 4; j++)
			if (fx->log.id[j] == ids[i])
				seen++;
		assert_int_equal(seen, 1);
	}
	assert_int_equal(robot_cmd_queued(fx->rc), 0);
	assert_int_equal(robot_cmd_in_flight(fx->rc), 0);
	assert_true(tu_loop_until(fx->base, lt_cmd_up, fx->rc, 3000));
}

/* Replies without cmdName, and errorCode as an integer, still match. */
static void
test_reply_variants(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.no_cmdname = true;
	f.int_errorcode = true;
	f.garbage = true;
	mock_set_faults(fx->m, &f);
	submit(fx, "{\"cmdName\": \"get_rapid_rate\"}", 0, 0);
	submit(fx, "{\"cmdName\": \"enable_robot\"}", 0, 0);
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 0);
	wait_results(fx, 3, 2000);
	assert_int_equal(fx->log.status[0], CMDS_OK);
	assert_int_equal(fx->log.status[1], CMDS_ROBOT_ERROR);
	assert_int_equal(fx->log.status[2], CMDS_OK);
	assert_int_equal(robot_cmd_stats(fx->rc)->name_mismatch, 0);
}

/*
 * The reply matching rule (robot_cmd.h) against the mock's fault
 * injection. A second reply to get_robot_state must not complete the
 * get_joint_pos sent after it (it did, with the wrong payload).
 */
static void
test_duplicate_reply(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.dup_reply = 1;
	mock_set_faults(fx->m, &f);
	fx->log.want_field = "cmdName";
	submit(fx, "{\"cmdName\": \"get_robot_state\"}", 0, 0);
	submit(fx, "{\"cmdName\": \"get_joint_pos\"}", 0, 0);
	wait_results(fx, 2, 2000);
	assert_string_equal(fx->log.name[0], "get_robot_state");
	assert_string_equal(fx->log.field[0], "\"get_robot_state\"");
	assert_int_equal(fx->log.status[0], CMDS_OK);
	assert_string_equal(fx->log.name[1], "get_joint_pos");
	assert_string_equal(fx->log.field[1], "\"get_joint_pos\"");
	assert_int_equal(fx->log.status[1], CMDS_OK);
	assert_int_equal(mock_get_stats(fx->m)->replies, 3);
	assert_int_equal(robot_cmd_stats(fx->rc)->duplicates, 1);
	assert_int_equal(robot_cmd_stats(fx->rc)->name_mismatch, 0);
	assert_int_equal(robot_cmd_stats(fx->rc)->lost_replies, 0);
	/* Still in step: the next command gets its own reply. */
	fx->log.want_field = "joint_pos";
	submit(fx, "{\"cmdName\": \"get_joint_pos\"}", 0, 0);
	wait_results(fx, 3, 2000);
	assert_int_equal(fx->log.status[2], CMDS_OK);
	assert_true(fx->log.field[2][0] == '[');
}

/* A reply naming a command never sent is dropped, not taken in order. */
static void
test_unsolicited_reply(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.unsolicited = 1;
	mock_set_faults(fx->m, &f);
	fx->log.want_field = "cmdName";
	submit(fx, "{\"cmdName\": \"get_joint_pos\"}", 0, 0);
	submit(fx, "{\"cmdName\": \"power_on\"}", 0, 0);
	wait_results(fx, 2, 2000);
	/* The get_version reply came first; get_joint_pos waited for its
	   own. */
	assert_string_equal(fx->log.field[0], "\"get_joint_pos\"");
	assert_int_equal(fx->log.status[0], CMDS_OK);
	assert_string_equal(fx->log.field[1], "\"power_on\"");
	assert_int_equal(robot_cmd_stats(fx->rc)->unmatched, 1);
	assert_int_equal(robot_cmd_stats(fx->rc)->name_mismatch, 0);
	assert_int_equal(robot_cmd_stats(fx->rc)->by_status[CMDS_OK], 2);
}

/* A leading blank (" get_tcp_pos", as the protocol document shows) is
   the command's own name. */
static void
test_misnamed_blank(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.misname = 1;
	mock_set_faults(fx->m, &f);
	fx->log.want_field = "cmdName";
	submit(fx, "{\"cmdName\": \"get_tcp_pos\"}", 0, 0);
	submit(fx, "{\"cmdName\": \"get_joint_pos\"}", 0, 0);
	wait_results(fx, 2, 2000);
	assert_string_equal(fx->log.field[0], "\" get_tcp_pos\"");
	assert_int_equal(fx->log.status[0], CMDS_OK);
	assert_string_equal(fx->log.field[1], "\" get_joint_pos\"");
	assert_int_equal(fx->log.status[1], CMDS_OK);
	assert_int_equal(robot_cmd_stats(fx->rc)->name_mismatch, 0);
	assert_int_equal(robot_cmd_stats(fx->rc)->unmatched, 0);
}

/*
 * A sibling's name (same protocol section, as the document shows for
 * get_compliant_speed_limit): taken for the command when the members fit.
 */
static void
test_misnamed_sibling(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.misname = 2;
	mock_set_faults(fx->m, &f);
	fx->log.want_field = "joint_pos";
	/* get_joint_pos is answered as "get_payload", power_on as
	   "power_off". */
	submit(fx, "{\"cmdName\": \"get_joint_pos\"}", 0, 0);
	submit(fx, "{\"cmdName\": \"power_on\"}", 0, 0);
	wait_results(fx, 2, 2000);
	assert_int_equal(fx->log.status[0], CMDS_OK);
	assert_true(fx->log.field[0][0] == '[');
	assert_string_equal(fx->log.name[1], "power_on");
	assert_int_equal(fx->log.status[1], CMDS_OK);
	assert_int_equal(robot_cmd_stats(fx->rc)->name_mismatch, 2);
	{
		struct mock_view v;

		mock_get_view(fx->m, &v);
		assert_true(v.powered);
	}
}

/*
 * A reply naming a command of another section is not this command's: it
 * is dropped and the command, which gets no reply of its own, times out
 * (rather than completing with another command's answer).
 */
static void
test_misnamed_other_section(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.misname = 3;
	mock_set_faults(fx->m, &f);
	submit(fx, "{\"cmdName\": \"get_joint_pos\"}", 0, 300);
	wait_results(fx, 1, 2000);
	assert_int_equal(fx->log.status[0], CMDS_TIMEOUT);
	assert_int_equal(robot_cmd_stats(fx->rc)->unmatched, 1);
	assert_int_equal(robot_cmd_stats(fx->rc)->by_status[CMDS_OK], 0);
}

/* Urgent commands go out at once, ahead of what is queued. */
static void
test_urgent(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.reply_delay_ms = 200;
	mock_set_faults(fx->m, &f);
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 0);
	submit(fx, "{\"cmdName\": \"get_rapid_rate\"}", 0, 0);
	tu_loop_for(fx->base, 30);
	submit(fx, "{\"cmdName\": \"stop_program\"}", RC_URGENT, 0);
	tu_loop_for(fx->base, 50);
	/* The mock saw stop_program right after the one in flight. */
	assert_string_equal(mock_last_command(fx->m, 0), "stop_program");
	assert_string_equal(mock_last_command(fx->m, 1), "get_version");
	wait_results(fx, 3, 3000);
	assert_string_equal(fx->log.name[0], "get_version");
	assert_string_equal(fx->log.name[1], "stop_program");
	assert_string_equal(fx->log.name[2], "get_rapid_rate");
	assert_int_equal(fx->log.status[1], CMDS_OK);
}

/*
 * A reply that never comes, then an urgent stop: the stop's reply must not
 * be taken for the lost one (the soak found get_rapid_rate "done" with
 * stop_program's reply).
 */
static void
test_lost_reply_then_urgent(void **state)
{
	struct fixture *fx = *state;
	struct mock_faults f = *mock_get_faults(fx->m);

	f.withhold = 1;
	mock_set_faults(fx->m, &f);
	submit(fx, "{\"cmdName\": \"get_rapid_rate\"}", 0, 1500);
	tu_loop_for(fx->base, 50);
	submit(fx, "{\"cmdName\": \"stop_program\"}", RC_URGENT, 0);
	wait_results(fx, 2, 2000);
	assert_string_equal(fx->log.name[0], "get_rapid_rate");
	assert_int_equal(fx->log.status[0], CMDS_TIMEOUT);
	assert_string_equal(fx->log.name[1], "stop_program");
	assert_int_equal(fx->log.status[1], CMDS_OK);
	assert_int_equal(robot_cmd_stats(fx->rc)->lost_replies, 1);
	/* The link stayed up and in step. */
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 0);
	wait_results(fx, 3, 2000);
	assert_int_equal(fx->log.status[2], CMDS_OK);
}

/* shutdown expects no reply: it is done once written. */
static void
test_no_reply(void **state)
{
	struct fixture *fx = *state;

	submit(fx, "{\"cmdName\": \"shutdown\"}", RC_NO_REPLY, 0);
	wait_results(fx, 1, 2000);
	assert_int_equal(fx->log.status[0], CMDS_OK);
	/* The mock closes everything, as a controller shutting down does. */
	assert_true(tu_loop_until(fx->base, link_not_up, fx->rc, 2000));
	assert_true(tu_loop_until(fx->base, lt_cmd_up, fx->rc, 3000));
}

/* Another client takes port 10001: we notice and take it back. */
static void
test_replaced(void **state)
{
	struct fixture *fx = *state;
	uint64_t drops = robot_cmd_link_stats(fx->rc)->drops;
	int fd;

	fd = tu_connect(mock_command_port(fx->m), 1000);
	assert_true(fd >= 0);
	tu_loop_for(fx->base, 100);
	assert_true(mock_get_stats(fx->m)->replaced >= 1);
	assert_true(robot_cmd_link_stats(fx->rc)->drops == drops + 1);
	assert_true(tu_loop_until(fx->base, lt_cmd_up, fx->rc, 3000));
	submit(fx, "{\"cmdName\": \"get_version\"}", 0, 0);
	wait_results(fx, 1, 2000);
	assert_int_equal(fx->log.status[0], CMDS_OK);
	tu_close(fd);
}

/* Backoff doubles from the floor to the ceiling, with +-20% jitter. */
static void
test_backoff(void **state)
{
	unsigned f, d;
	uint32_t r;

	(void)state;
	for (r = 0; r < 1000; r += 37) {
		d = robot_link_backoff_ms(200, 10000, 1, r);
		assert_in_range(d, 160, 240);
		d = robot_link_backoff_ms(200, 10000, 3, r);
		assert_in_range(d, 640, 960);
		for (f = 7; f < 40; f++) {
			d = robot_link_backoff_ms(200, 10000, f, r);
			assert_in_range(d, 8000, 12000);
		}
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_ordered, setup, teardown),
		cmocka_unit_test_setup_teardown(test_robot_error, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_timeout, setup, teardown),
		cmocka_unit_test_setup_teardown(test_reconnect, setup, teardown),
		cmocka_unit_test_setup_teardown(test_queue_full, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_fail_on_drop, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_reply_variants, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_duplicate_reply, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_unsolicited_reply, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_misnamed_blank, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_misnamed_sibling, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_misnamed_other_section,
		    setup, teardown),
		cmocka_unit_test_setup_teardown(test_urgent, setup, teardown),
		cmocka_unit_test_setup_teardown(test_lost_reply_then_urgent,
		    setup, teardown),
		cmocka_unit_test_setup_teardown(test_no_reply, setup, teardown),
		cmocka_unit_test_setup_teardown(test_replaced, setup, teardown),
		cmocka_unit_test(test_backoff),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
