/*
 * test_mailbox.c: the command mailbox, the action coils and the status
 * registers, driven by a real libmodbus client against the bridge and the
 * real mock robot over loopback.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <modbus.h>

#include "bridge.h"
#include "cmd_table.h"
#include "mock.h"
#include "regmap.h"
#include "util.h"

struct fx {
	struct tbridge *tb;
	modbus_t *mb;
	uint16_t seq;
};

static int
setup(void **state)
{
	struct fx *f = calloc(1, sizeof(*f));

	f->tb = tb_start(NULL, NULL);
	assert_true(tb_wait_ready(f->tb, 5000));
	f->mb = tb_client(f->tb);
	assert_non_null(f->mb);
	*state = f;
	return 0;
}

static int
teardown(void **state)
{
	struct fx *f = *state;

	modbus_close(f->mb);
	modbus_free(f->mb);
	tb_stop(f->tb);
	free(f);
	return 0;
}

static uint16_t
read_ir(struct fx *f, int addr)
{
	uint16_t v = 0xdead;

	assert_int_equal(modbus_read_input_registers(f->mb, addr, 1, &v), 1);
	return v;
}

static bool
read_di(struct fx *f, int addr)
{
	uint8_t v = 0;

	assert_int_equal(modbus_read_input_bits(f->mb, addr, 1, &v), 1);
	return v != 0;
}

/* Polls an input register until it has value want (bounded). */
static bool
wait_ir(struct fx *f, int addr, uint16_t want, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;

	while (tu_now_ms() < end) {
		if (read_ir(f, addr) == want)
			return true;
		tu_sleep_ms(10);
	}
	return read_ir(f, addr) == want;
}

static bool
wait_di(struct fx *f, int addr, bool want, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms;

	while (tu_now_ms() < end) {
		if (read_di(f, addr) == want)
			return true;
		tu_sleep_ms(10);
	}
	return false;
}

/* Writes an action coil and waits until it reads 0 again. */
static void
action(struct fx *f, int index)
{
	uint8_t v = 1;

	assert_int_equal(modbus_write_bit(f->mb, CO_ACTION + index, 1), 1);
	{
		uint64_t end = tu_now_ms() + 2000;

		do {
			assert_int_equal(modbus_read_bits(f->mb,
			    CO_ACTION + index, 1, &v), 1);
			if (v == 0)
				break;
			tu_sleep_ms(5);
		} while (tu_now_ms() < end);
	}
	assert_int_equal(v, 0);
	assert_false(read_di(f, DI_ACTION_FAILED + index));
}

/* Submits a command: code and params first, then a new seq. */
static uint16_t
submit(struct fx *f, const char *name, const uint16_t *params, int n)
{
	const struct cmd_def *c = cmd_by_name(name);
	uint16_t code;

	assert_non_null(c);
	code = c->code;
	assert_int_equal(modbus_write_register(f->mb, HR_CMD_CODE, code), 1);
	if (n > 0)
		assert_int_equal(modbus_write_registers(f->mb, HR_CMD_PARAMS, n,
		    params), n);
	f->seq++;
	assert_int_equal(modbus_write_register(f->mb, HR_CMD_SEQ, f->seq), 1);
	return f->seq;
}

static void
put_f32(uint16_t *r, float v)
{
	/* ABCD, the default word order. */
	uint32_t u;

	memcpy(&u, &v, 4);
	r[0] = (uint16_t)(u >> 16);
	r[1] = (uint16_t)u;
}

static void
test_joint_move(void **state)
{
	struct fx *f = *state;
	uint16_t p[40] = {0}, seq, st, regs[12];
	double target[6] = {10, 80, 95, 5, 85, 20};
	bool saw_moving = false;
	uint64_t end;
	int i;

	assert_false(read_di(f, 303));	/* powered_on */
	action(f, 0);			/* power_on */
	assert_true(wait_di(f, 303, true, 2000));
	action(f, 2);			/* enable_robot */
	assert_true(wait_di(f, 304, true, 2000));

	/* joint_move: relFlag, jointPosition[6], speed, accel, ... */
	p[0] = 0;
	for (i = 0; i < 6; i++)
		put_f32(&p[1 + 2 * i], (float)target[i]);
	put_f32(&p[13], 60.0f);
	put_f32(&p[15], 200.0f);
	seq = submit(f, "joint_move", p, 31);
	assert_int_equal(read_ir(f, IR_CMD + MB_ACK_SEQ), seq);
	end = tu_now_ms() + 5000;
	for (;;) {
		st = read_ir(f, IR_CMD + MB_STATE);
		if (st == MBX_MOVING)
			saw_moving = true;
		if (st == MBX_DONE || st == MBX_ERROR || tu_now_ms() > end)
			break;
		tu_sleep_ms(5);
	}
	assert_int_equal(st, MBX_DONE);
	assert_true(saw_moving);
	assert_int_equal(read_ir(f, IR_CMD + MB_DONE_SEQ), seq);
	/* The joints reached the target. */
	assert_int_equal(modbus_read_input_registers(f->mb, 200, 12, regs), 12);
	for (i = 0; i < 6; i++)
		assert_near(modbus_get_float_abcd(&regs[2 * i]), target[i],
		    1e-3);
	/* The same seq again does nothing. */
	assert_int_equal(modbus_write_register(f->mb, HR_CMD_SEQ, seq), 1);
	assert_int_equal(read_ir(f, IR_CMD + MB_STATE), MBX_DONE);
	(void)wait_ir;
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_joint_move, setup,
		    teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
