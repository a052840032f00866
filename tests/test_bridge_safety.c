/*
 * test_bridge_safety.c: the action coils and the safety rules (PLC
 * heartbeat watchdog, arming), through a real libmodbus client against the
 * bridge and the real mock, with bridges started from edited configs.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <cjson/cJSON.h>
#include <modbus.h>

#include "bridge.h"
#include "cmd_table.h"
#include "config.h"
#include "mock.h"
#include "regmap.h"
#include "util.h"

static const char *const action_names[N_ACTIONS] = {
	"power_on", "power_off", "enable_robot", "disable_robot",
	"play_program", "pause_program", "resume_program", "stop_program",
	"clear_error",
};
enum {
	A_POWER_ON, A_POWER_OFF, A_ENABLE, A_DISABLE, A_PLAY, A_PAUSE,
	A_RESUME, A_STOP, A_CLEAR_ERROR,
};

struct hb {
	pthread_t thread;
	modbus_t *mb;
	atomic_bool run;
	atomic_uint_fast64_t last_ms;	/* time of the last beat written */
	bool started;
};

struct fx {
	struct tbridge *tb;
	modbus_t *mb;
	uint16_t seq;
	struct hb hb;
};

static void
edit_heartbeat(struct config *c, void *arg)
{
	(void)arg;
	c->safety.heartbeat_timeout_ms = 200;
	c->safety.heartbeat_action = HB_STOP_PROGRAM;
}

static void
edit_arm(struct config *c, void *arg)
{
	(void)arg;
	c->safety.require_arm = true;
}

static int
start_with(void **state, void (*edit)(struct config *, void *))
{
	struct fx *f = calloc(1, sizeof(*f));

	assert_non_null(f);
	f->tb = tb_start(edit, NULL);
	assert_true(tb_wait_ready(f->tb, 5000));
	f->mb = tb_client(f->tb);
	assert_non_null(f->mb);
	*state = f;
	return 0;
}

static int
setup(void **state)
{
	return start_with(state, NULL);
}

static int
setup_heartbeat(void **state)
{
	return start_with(state, edit_heartbeat);
}

static int
setup_arm(void **state)
{
	return start_with(state, edit_arm);
}

static void hb_stop(struct fx *f);

static int
teardown(void **state)
{
	struct fx *f = *state;

	hb_stop(f);
	if (f->hb.mb != NULL) {
		modbus_close(f->hb.mb);
		modbus_free(f->hb.mb);
	}
	modbus_close(f->mb);
	modbus_free(f->mb);
	tb_stop(f->tb);
	free(f);
	return 0;
}

/* --- Modbus helpers ------------------------------------------------------ */

static uint16_t
read_ir(struct fx *f, int addr)
{
	uint16_t v = 0xdead;

	assert_int_equal(modbus_read_input_registers(f->mb, addr, 1, &v), 1);
	return v;
}

static void
read_irs(struct fx *f, int addr, int n, uint16_t *out)
{
	assert_int_equal(modbus_read_input_registers(f->mb, addr, n, out), n);
}

static bool
read_di(struct fx *f, int addr)
{
	uint8_t v = 0xff;

	assert_int_equal(modbus_read_input_bits(f->mb, addr, 1, &v), 1);
	return v != 0;
}

static bool
read_coil(struct fx *f, int addr)
{
	uint8_t v = 0xff;

	assert_int_equal(modbus_read_bits(f->mb, addr, 1, &v), 1);
	return v != 0;
}

static int32_t
i32_of(const uint16_t *r)
{
	return (int32_t)((uint32_t)r[0] << 16 | r[1]);	/* ABCD */
}

static int32_t
read_ir_i32(struct fx *f, int addr)
{
	uint16_t r[2];

	read_irs(f, addr, 2, r);
	return i32_of(r);
}

static void
put_f32(uint16_t *r, double v)
{
	float fv = (float)v;
	uint32_t u;

	memcpy(&u, &fv, 4);
	r[0] = (uint16_t)(u >> 16);
	r[1] = (uint16_t)u;
}

static int
put_str(uint16_t *r, const char *s)
{
	size_t i, len = strlen(s), n = (len + 1) / 2;

	for (i = 0; i < n; i++) {
		uint8_t hi = (uint8_t)s[2 * i];
		uint8_t lo = 2 * i + 1 < len ? (uint8_t)s[2 * i + 1] : 0;

		r[i] = (uint16_t)(hi << 8 | lo);
	}
	return (int)n;
}

static bool
wait_di(struct fx *f, int addr, bool want, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;

	for (;;) {
		if (read_di(f, addr) == want)
			return true;
		if (tu_now_ms() > end)
			return false;
		tu_sleep_ms(5);
	}
}

static bool
wait_ir(struct fx *f, int addr, uint16_t want, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;

	for (;;) {
		if (read_ir(f, addr) == want)
			return true;
		if (tu_now_ms() > end)
			return false;
		tu_sleep_ms(5);
	}
}

static bool
wait_coil(struct fx *f, int addr, bool want, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;

	for (;;) {
		if (read_coil(f, addr) == want)
			return true;
		if (tu_now_ms() > end)
			return false;
		tu_sleep_ms(5);
	}
}

static void
action(struct fx *f, int index)
{
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + index, 1), 1);
	assert_true(wait_coil(f, CO_ACTION + index, false, 3000));
	if (read_di(f, DI_ACTION_FAILED + index))
		fail_msg("action %s failed: %d", action_names[index],
		    read_ir_i32(f, IR_ACTION_ERROR + 2 * index));
}

static void
power_on_enable(struct fx *f)
{
	action(f, A_POWER_ON);
	assert_true(wait_di(f, 303, true, 2000));
	action(f, A_ENABLE);
	assert_true(wait_di(f, 304, true, 2000));
}

/* --- mailbox -------------------------------------------------------------- */

static unsigned
param_off(const struct cmd_def *c, const char *path)
{
	unsigned i, off = 0;

	for (i = 0; i < c->n_params; i++) {
		if (strcmp(c->params[i].path, path) == 0)
			return off;
		off += cmd_arg_regs(&c->params[i]);
	}
	fail_msg("%s has no parameter %s", c->name, path);
	return 0;
}

static uint16_t
submit(struct fx *f, const char *name, const uint16_t *params)
{
	const struct cmd_def *c = cmd_by_name(name);
	int n;

	assert_non_null(c);
	n = (int)cmd_params_regs(c);
	assert_int_equal(modbus_write_register(f->mb, HR_CMD_CODE, c->code),
	    1);
	if (n > 0)
		assert_int_equal(modbus_write_registers(f->mb, HR_CMD_PARAMS, n,
		    params), n);
	f->seq++;
	assert_int_equal(modbus_write_register(f->mb, HR_CMD_SEQ, f->seq), 1);
	return f->seq;
}

static uint16_t
wait_cmd_end(struct fx *f, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;
	uint16_t st;

	for (;;) {
		st = read_ir(f, IR_CMD + MB_STATE);
		if (st == MBX_DONE || st == MBX_ERROR || st == MBX_REJECTED ||
		    tu_now_ms() > end)
			return st;
		tu_sleep_ms(5);
	}
}

static uint16_t
joint_move(struct fx *f, double j1, double speed)
{
	const struct cmd_def *c = cmd_by_name("joint_move");
	uint16_t p[CMD_PARAM_REGS];
	const double home[6] = {0, 90, 90, 0, 90, 0};
	unsigned jp = param_off(c, "jointPosition"), i;

	memset(p, 0, sizeof(p));
	for (i = 0; i < 6; i++)
		put_f32(&p[jp + 2 * i], i == 0 ? j1 : home[i]);
	put_f32(&p[param_off(c, "speed")], speed);
	put_f32(&p[param_off(c, "accel")], 200.0);
	return submit(f, "joint_move", p);
}

static void
expect_rejected(struct fx *f, uint16_t seq, int err)
{
	uint16_t r[8];

	read_irs(f, IR_CMD, 8, r);
	assert_int_equal(r[MB_STATE], MBX_REJECTED);
	assert_int_equal(r[MB_ACK_SEQ], seq);
	assert_int_equal(r[MB_ERROR_SOURCE], ES_BRIDGE);
	assert_int_equal(i32_of(&r[MB_ERROR]), err);
}

static void
expect_error(struct fx *f, uint16_t seq, int err)
{
	uint16_t r[8];

	read_irs(f, IR_CMD, 8, r);
	assert_int_equal(r[MB_STATE], MBX_ERROR);
	assert_int_equal(r[MB_DONE_SEQ], seq);
	assert_int_equal(r[MB_ERROR_SOURCE], ES_BRIDGE);
	assert_int_equal(i32_of(&r[MB_ERROR]), err);
}

/* A raw JSON command (raw.text, raw.len, then a new raw.seq). */
static uint16_t
raw_submit(struct fx *f, const char *json)
{
	static uint16_t raw_seq;
	uint16_t r[RAW_TEXT_REGS];
	int n;

	memset(r, 0, sizeof(r));
	n = put_str(r, json) + 1;
	assert_true(n <= 120);
	assert_int_equal(modbus_write_registers(f->mb, HR_RAW_TEXT, n, r), n);
	assert_int_equal(modbus_write_register(f->mb, HR_RAW_LEN,
	    (uint16_t)strlen(json)), 1);
	raw_seq++;
	assert_int_equal(modbus_write_register(f->mb, HR_RAW_SEQ, raw_seq), 1);
	return raw_seq;
}

/* --- mock access ---------------------------------------------------------- */

static void
cb_view(struct tbridge *tb, void *arg)
{
	mock_get_view(tb->m, arg);
}

static void
view(struct fx *f, struct mock_view *v)
{
	tb_call(f->tb, cb_view, v);
}

static void
cb_get_faults(struct tbridge *tb, void *arg)
{
	*(struct mock_faults *)arg = *mock_get_faults(tb->m);
}

static void
cb_set_faults(struct tbridge *tb, void *arg)
{
	mock_set_faults(tb->m, arg);
}

static void
set_reply_delay(struct fx *f, unsigned ms)
{
	struct mock_faults mf;

	tb_call(f->tb, cb_get_faults, &mf);
	mf.reply_delay_ms = ms;
	tb_call(f->tb, cb_set_faults, &mf);
}

struct last_q {
	char name[4][64];
	uint64_t commands;
	uint8_t dout6;
};

static void
cb_last(struct tbridge *tb, void *arg)
{
	struct last_q *q = arg;
	unsigned i;

	for (i = 0; i < 4; i++) {
		const char *n = mock_last_command(tb->m, i);

		snprintf(q->name[i], sizeof(q->name[i]), "%s",
		    n != NULL ? n : "");
	}
	q->commands = mock_get_stats(tb->m)->commands;
	q->dout6 = mock_dout(tb->m, 0, 6);
}

static void
last(struct fx *f, struct last_q *q)
{
	tb_call(f->tb, cb_last, q);
}

static bool
wait_last(struct fx *f, const char *name, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;
	struct last_q q;

	for (;;) {
		last(f, &q);
		if (strcmp(q.name[0], name) == 0)
			return true;
		if (tu_now_ms() > end)
			return false;
		tu_sleep_ms(2);
	}
}

static bool
wait_moving(struct fx *f, bool want, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;
	struct mock_view v;

	for (;;) {
		view(f, &v);
		if (v.moving == want)
			return true;
		if (tu_now_ms() > end)
			return false;
		tu_sleep_ms(5);
	}
}

/* --- the PLC heartbeat, from its own thread and client -------------------- */

static void *
hb_main(void *arg)
{
	struct hb *h = arg;
	uint16_t v = 1;

	while (atomic_load(&h->run)) {
		if (modbus_write_register(h->mb, HR_HEARTBEAT, v) == 1)
			atomic_store(&h->last_ms, tu_now_ms());
		v = (uint16_t)(v + 1);
		tu_sleep_ms(40);
	}
	return NULL;
}

static void
hb_start(struct fx *f)
{
	if (f->hb.mb == NULL) {
		f->hb.mb = tb_client(f->tb);
		assert_non_null(f->hb.mb);
	}
	atomic_store(&f->hb.run, true);
	atomic_store(&f->hb.last_ms, 0);
	assert_int_equal(pthread_create(&f->hb.thread, NULL, hb_main, &f->hb),
	    0);
	f->hb.started = true;
}

static void
hb_stop(struct fx *f)
{
	if (!f->hb.started)
		return;
	atomic_store(&f->hb.run, false);
	pthread_join(f->hb.thread, NULL);
	f->hb.started = false;
}

/* --- 9. action coils ------------------------------------------------------ */

/* One action with a delayed reply: 1 until answered, then 0, error 0. */
static void
run_action(struct fx *f, int i)
{
	struct last_q q;
	uint64_t before, t0;

	last(f, &q);
	before = q.commands;
	t0 = tu_now_ms();
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + i, 1), 1);
	assert_true(read_coil(f, CO_ACTION + i));
	/* Written again while pending: still 1, not sent twice. */
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + i, 0), 1);
	assert_true(read_coil(f, CO_ACTION + i));
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + i, 1), 1);
	assert_true(read_coil(f, CO_ACTION + i));
	assert_true(wait_coil(f, CO_ACTION + i, false, 2000));
	/* The mock delays replies by 150 ms. */
	if (tu_now_ms() - t0 < 120)
		fail_msg("%s: coil cleared after %llu ms, before the reply",
		    action_names[i], (unsigned long long)(tu_now_ms() - t0));
	if (read_di(f, DI_ACTION_FAILED + i))
		fail_msg("action %s failed: %d", action_names[i],
		    read_ir_i32(f, IR_ACTION_ERROR + 2 * i));
	assert_int_equal(read_ir_i32(f, IR_ACTION_ERROR + 2 * i), 0);
	last(f, &q);
	assert_string_equal(q.name[0], action_names[i]);
	assert_true(q.commands == before + 1);
}

static void
test_action_coils(void **state)
{
	struct fx *f = *state;
	const struct cmd_def *lp = cmd_by_name("load_program");
	uint16_t p[CMD_PARAM_REGS];
	struct mock_view v;

	set_reply_delay(f, 150);
	run_action(f, A_POWER_ON);
	view(f, &v);
	assert_true(v.powered);
	run_action(f, A_ENABLE);
	view(f, &v);
	assert_true(v.enabled);

	memset(p, 0, sizeof(p));
	put_str(&p[param_off(lp, "programName")], "test.jks");
	submit(f, "load_program", p);
	assert_int_equal(wait_cmd_end(f, 2000), MBX_DONE);

	run_action(f, A_PLAY);
	view(f, &v);
	assert_int_equal(v.interp_state, 3);
	assert_true(wait_ir(f, 102, 3, 1000));
	run_action(f, A_PAUSE);
	view(f, &v);
	assert_int_equal(v.interp_state, 2);
	run_action(f, A_RESUME);
	view(f, &v);
	assert_int_equal(v.interp_state, 3);
	run_action(f, A_STOP);
	view(f, &v);
	assert_int_equal(v.interp_state, 0);
	run_action(f, A_CLEAR_ERROR);
	run_action(f, A_DISABLE);
	view(f, &v);
	assert_false(v.enabled);
	run_action(f, A_POWER_OFF);
	view(f, &v);
	assert_false(v.powered);
	assert_true(wait_di(f, 303, false, 1000));
}

static void
test_action_failure(void **state)
{
	struct fx *f = *state;

	/* enable_robot before power_on: failed, with the robot's code. */
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + A_ENABLE, 1), 1);
	assert_true(wait_coil(f, CO_ACTION + A_ENABLE, false, 2000));
	assert_true(read_di(f, DI_ACTION_FAILED + A_ENABLE));
	/* The mock's errorCode for a command refused in this state. */
	assert_int_equal(read_ir_i32(f, IR_ACTION_ERROR + 2 * A_ENABLE), 2);
	/* The other actions are untouched. */
	assert_false(read_di(f, DI_ACTION_FAILED + A_POWER_ON));
	assert_int_equal(read_ir_i32(f, IR_ACTION_ERROR + 2 * A_POWER_ON), 0);

	/* pause_program with nothing running fails too. */
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + A_PAUSE, 1), 1);
	assert_true(wait_coil(f, CO_ACTION + A_PAUSE, false, 2000));
	assert_true(read_di(f, DI_ACTION_FAILED + A_PAUSE));
	assert_true(read_ir_i32(f, IR_ACTION_ERROR + 2 * A_PAUSE) != 0);

	/* After power_on, enable_robot works and its failure clears. */
	action(f, A_POWER_ON);
	action(f, A_ENABLE);
	assert_false(read_di(f, DI_ACTION_FAILED + A_ENABLE));
	assert_int_equal(read_ir_i32(f, IR_ACTION_ERROR + 2 * A_ENABLE), 0);
	assert_true(wait_di(f, 304, true, 1000));
}

static void
test_urgent_actions(void **state)
{
	struct fx *f = *state;
	const struct cmd_def *lp = cmd_by_name("load_program");
	uint16_t p[CMD_PARAM_REGS], seq;
	struct last_q q;
	struct mock_view v;
	uint64_t t0;
	int i;

	power_on_enable(f);
	memset(p, 0, sizeof(p));
	put_str(&p[param_off(lp, "programName")], "test.jks");
	submit(f, "load_program", p);
	assert_int_equal(wait_cmd_end(f, 2000), MBX_DONE);
	action(f, A_PLAY);

	/* A slow command in flight and an ordinary one queued behind it. */
	set_reply_delay(f, 500);
	t0 = tu_now_ms();
	seq = submit(f, "get_version", NULL);
	assert_true(wait_last(f, "get_version", 200));
	assert_int_equal(modbus_write_bit(f->mb, CO_DOUT + 5, 1), 1);

	/* pause_program and stop_program go out at once, ahead of it. */
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + A_PAUSE, 1), 1);
	assert_true(wait_last(f, "pause_program", 200));
	last(f, &q);
	assert_string_equal(q.name[1], "get_version");
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + A_STOP, 1), 1);
	assert_true(wait_last(f, "stop_program", 200));
	last(f, &q);
	assert_string_equal(q.name[1], "pause_program");
	assert_string_equal(q.name[2], "get_version");
	for (i = 0; i < 4; i++)
		assert_string_not_equal(q.name[i], "set_digital_output");
	assert_int_equal(q.dout6, 0);
	/* All of that before the first reply came back. */
	if (tu_now_ms() - t0 >= 450)
		fail_msg("ordering checked too late (%llu ms) to mean anything",
		    (unsigned long long)(tu_now_ms() - t0));
	assert_int_equal(read_ir(f, IR_CMD + MB_STATE), MBX_BUSY);
	assert_true(read_coil(f, CO_ACTION + A_PAUSE));
	assert_true(read_coil(f, CO_ACTION + A_STOP));

	/* Then everything ends, in order. */
	assert_int_equal(wait_cmd_end(f, 2000), MBX_DONE);
	assert_int_equal(read_ir(f, IR_CMD + MB_DONE_SEQ), seq);
	assert_true(wait_coil(f, CO_ACTION + A_PAUSE, false, 2000));
	assert_true(wait_coil(f, CO_ACTION + A_STOP, false, 2000));
	assert_false(read_di(f, DI_ACTION_FAILED + A_PAUSE));
	assert_false(read_di(f, DI_ACTION_FAILED + A_STOP));
	assert_true(wait_last(f, "set_digital_output", 2000));
	view(f, &v);
	assert_int_equal(v.interp_state, 0);
	set_reply_delay(f, 0);
	assert_true(wait_coil(f, CO_DOUT + 5, true, 2000));
}

static void
cb_drop_command(struct tbridge *tb, void *arg)
{
	(void)arg;
	mock_drop_command(tb->m);
}

static void
set_refuse(struct fx *f, bool on)
{
	struct mock_faults mf;

	tb_call(f->tb, cb_get_faults, &mf);
	mf.refuse_commands = on;
	tb_call(f->tb, cb_set_faults, &mf);
}

/* With the command link down, an action fails at once with link down. */
static void
test_actions_link_down(void **state)
{
	struct fx *f = *state;
	uint64_t t0;

	set_refuse(f, true);
	tb_call(f->tb, cb_drop_command, NULL);
	t0 = tu_now_ms();
	while (read_ir(f, 7) == 2 && tu_now_ms() - t0 < 1000)
		tu_sleep_ms(2);
	assert_int_not_equal(read_ir(f, 7), 2);
	assert_false(read_di(f, 300));
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + A_POWER_ON, 1), 1);
	assert_true(wait_coil(f, CO_ACTION + A_POWER_ON, false, 500));
	assert_true(read_di(f, DI_ACTION_FAILED + A_POWER_ON));
	assert_int_equal(read_ir_i32(f, IR_ACTION_ERROR + 2 * A_POWER_ON),
	    BE_LINK_DOWN);
	/* So does a mailbox command. */
	submit(f, "get_version", NULL);
	assert_int_equal(wait_cmd_end(f, 500), MBX_ERROR);
	assert_int_equal(read_ir_i32(f, IR_CMD + MB_ERROR), BE_LINK_DOWN);

	set_refuse(f, false);
	assert_true(wait_ir(f, 7, 2, 3000));
	assert_true(tb_wait_ready(f->tb, 3000));
	action(f, A_POWER_ON);
	assert_int_equal(read_ir_i32(f, IR_ACTION_ERROR + 2 * A_POWER_ON), 0);
	assert_true(wait_di(f, 303, true, 1000));
}

/* --- 11. heartbeat watchdog ----------------------------------------------- */

static void
test_heartbeat_watchdog(void **state)
{
	struct fx *f = *state;
	uint16_t seq;
	uint64_t t_last, dt;
	struct last_q q;

	/* No heartbeat yet: waiting, motion refused. */
	assert_int_equal(read_ir(f, 62), SS_WAITING);
	assert_int_equal(read_ir(f, 63), 0);
	assert_false(read_di(f, 311));
	assert_false(read_di(f, 312));
	power_on_enable(f);	/* not motion: allowed */
	seq = joint_move(f, 40, 20);
	expect_rejected(f, seq, BE_WATCHDOG);
	/* So is a motion sent raw. */
	{
		uint16_t r[6], rs;
		struct last_q q0;

		rs = raw_submit(f, "{\"cmdName\":\"joint_move\",\"relFlag\":1,"
		    "\"jointPosition\":[5,0,0,0,0,0],\"speed\":10}");
		read_irs(f, IR_RAW, 6, r);
		assert_int_equal(r[MB_STATE], MBX_REJECTED);
		assert_int_equal(r[MB_ACK_SEQ], rs);
		assert_int_equal(i32_of(&r[MB_ERROR]), BE_WATCHDOG);
		last(f, &q0);
		assert_string_not_equal(q0.name[0], "joint_move");
	}
	/* A motion action coil is refused the same way. */
	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + A_PLAY, 1), 1);
	assert_true(wait_coil(f, CO_ACTION + A_PLAY, false, 1000));
	assert_true(read_di(f, DI_ACTION_FAILED + A_PLAY));
	assert_int_equal(read_ir_i32(f, IR_ACTION_ERROR + 2 * A_PLAY),
	    BE_WATCHDOG);

	/* Beating: ok, motion allowed. */
	hb_start(f);
	assert_true(wait_ir(f, 62, SS_OK, 1000));
	assert_int_equal(read_ir(f, 63), 1);
	assert_true(read_di(f, 312));
	seq = joint_move(f, 60, 20);	/* 3 s of motion */
	assert_true(wait_ir(f, IR_CMD + MB_STATE, MBX_MOVING, 1000));
	tu_sleep_ms(300);
	assert_int_equal(read_ir(f, IR_CMD + MB_STATE), MBX_MOVING);

	/* The heartbeat stops during the move. */
	hb_stop(f);
	t_last = atomic_load(&f->hb.last_ms);
	assert_int_equal(wait_cmd_end(f, 1500), MBX_ERROR);
	dt = tu_now_ms() - t_last;
	if (dt < 190 || dt > 700)
		fail_msg("watchdog ended the move %llu ms after the last beat "
		    "(timeout 200)", (unsigned long long)dt);
	expect_error(f, seq, BE_WATCHDOG);
	assert_true(wait_last(f, "stop_program", 500));
	assert_true(wait_moving(f, false, 500));
	assert_true(read_di(f, 311));
	assert_int_equal(read_ir(f, 62), SS_FAULT);
	assert_int_equal(read_ir(f, 63), 0);
	assert_false(read_di(f, 312));
	seq = joint_move(f, 0, 60);
	expect_rejected(f, seq, BE_WATCHDOG);

	/* A reset while the heartbeat is dead is refused. */
	assert_int_equal(modbus_write_bit(f->mb, CO_FAULT_RESET, 1), 1);
	assert_false(read_coil(f, CO_FAULT_RESET));
	tu_sleep_ms(100);
	assert_int_equal(read_ir(f, 62), SS_FAULT);

	/* Alive again: still latched until the reset. */
	hb_start(f);
	tu_sleep_ms(200);
	assert_int_equal(read_ir(f, 62), SS_FAULT);
	assert_true(read_di(f, 311));
	seq = joint_move(f, 0, 60);
	expect_rejected(f, seq, BE_WATCHDOG);
	last(f, &q);
	assert_string_not_equal(q.name[0], "joint_move");

	/* Alive and reset: motion again. */
	assert_int_equal(modbus_write_bit(f->mb, CO_FAULT_RESET, 1), 1);
	assert_false(read_coil(f, CO_FAULT_RESET));	/* momentary */
	assert_true(wait_ir(f, 62, SS_OK, 500));
	assert_false(read_di(f, 311));
	assert_int_equal(read_ir(f, 63), 1);
	seq = joint_move(f, 0, 90);
	assert_int_equal(wait_cmd_end(f, 3000), MBX_DONE);
	assert_int_equal(read_ir(f, IR_CMD + MB_DONE_SEQ), seq);
	hb_stop(f);
}

/* --- 11. arming ----------------------------------------------------------- */

static void
test_require_arm(void **state)
{
	struct fx *f = *state;
	uint16_t seq;

	assert_int_equal(read_ir(f, 62), SS_OFF);
	assert_int_equal(read_ir(f, 63), 0);
	assert_false(read_di(f, 312));
	power_on_enable(f);
	seq = joint_move(f, 40, 20);
	expect_rejected(f, seq, BE_NOT_ARMED);

	assert_int_equal(modbus_write_bit(f->mb, CO_ARM, 1), 1);
	assert_true(read_coil(f, CO_ARM));
	assert_int_equal(read_ir(f, 63), 1);
	assert_true(read_di(f, 312));
	seq = joint_move(f, 60, 20);
	assert_true(wait_ir(f, IR_CMD + MB_STATE, MBX_MOVING, 1000));
	tu_sleep_ms(200);

	/* Disarm during the motion: stop_program, the command ends. */
	assert_int_equal(modbus_write_bit(f->mb, CO_ARM, 0), 1);
	assert_true(wait_last(f, "stop_program", 500));
	assert_int_equal(wait_cmd_end(f, 1000), MBX_ERROR);
	expect_error(f, seq, BE_NOT_ARMED);
	assert_true(wait_moving(f, false, 500));
	assert_int_equal(read_ir(f, 63), 0);
	seq = joint_move(f, 0, 60);
	expect_rejected(f, seq, BE_NOT_ARMED);

	/* Armed again, motion runs to the end. */
	assert_int_equal(modbus_write_bit(f->mb, CO_ARM, 1), 1);
	seq = joint_move(f, 0, 90);
	assert_int_equal(wait_cmd_end(f, 3000), MBX_DONE);
	assert_int_equal(read_ir(f, IR_CMD + MB_DONE_SEQ), seq);
}

/* Writing the same value again is no beat: the watchdog trips. */
static void
test_heartbeat_constant_value(void **state)
{
	struct fx *f = *state;
	uint64_t end;
	int n = 0;

	assert_int_equal(read_ir(f, 62), SS_WAITING);
	assert_int_equal(modbus_write_register(f->mb, HR_HEARTBEAT, 7), 1);
	assert_int_equal(read_ir(f, 62), SS_OK);
	end = tu_now_ms() + 800;
	while (tu_now_ms() < end) {
		assert_int_equal(modbus_write_register(f->mb, HR_HEARTBEAT, 7),
		    1);
		if (read_ir(f, 62) == SS_FAULT)
			break;
		n++;
		tu_sleep_ms(40);
	}
	assert_int_equal(read_ir(f, 62), SS_FAULT);
	assert_true(read_di(f, 311));
	/* About 200 ms of writes of 7 went by first. */
	assert_true(n >= 3);
	/* A changing value, then the reset, clears it. */
	assert_int_equal(modbus_write_register(f->mb, HR_HEARTBEAT, 8), 1);
	assert_int_equal(modbus_write_bit(f->mb, CO_FAULT_RESET, 1), 1);
	assert_int_equal(read_ir(f, 62), SS_OK);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_action_coils, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_action_failure, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_urgent_actions, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_actions_link_down, setup,
		    teardown),
		cmocka_unit_test_setup_teardown(test_heartbeat_watchdog,
		    setup_heartbeat, teardown),
		cmocka_unit_test_setup_teardown(test_heartbeat_constant_value,
		    setup_heartbeat, teardown),
		cmocka_unit_test_setup_teardown(test_require_arm, setup_arm,
		    teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
