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

static void
test_joint_move(void **state)
{
	struct mbt_fx *f = *state;
	uint16_t p[40] = {0}, seq, st, regs[12];
	double target[6] = {10, 80, 95, 5, 85, 20};
	bool saw_moving = false;
	uint64_t end;
	int i;

	assert_false(mbt_read_di(f->mb, 303));	/* powered_on */
	mbt_action(f->mb, 0, 2000);		/* power_on */
	assert_true(mbt_wait_di(f->mb, 303, true, 2000));
	mbt_action(f->mb, 2, 2000);		/* enable_robot */
	assert_true(mbt_wait_di(f->mb, 304, true, 2000));

	/* joint_move, map 2 (commands.md): relFlag at HR 10, a pad at 11,
	   jointPosition[6] at 12, speed at 24, accel at 26, ... */
	p[0] = 0;
	for (i = 0; i < 6; i++)
		mbt_put_f32(&p[2 + 2 * i], (float)target[i]);
	mbt_put_f32(&p[14], 60.0f);
	mbt_put_f32(&p[16], 200.0f);
	seq = mbt_submit_code(f->mb, &f->seq, mbt_cmd("joint_move")->code, p,
	    31);
	assert_int_equal(mbt_read_ir(f->mb, IR_CMD + MBO_ACK_SEQ), seq);
	end = tu_now_ms() + 5000;
	for (;;) {
		st = mbt_read_ir(f->mb, IR_CMD + MBO_STATE);
		if (st == MBX_MOVING)
			saw_moving = true;
		if (st == MBX_DONE || st == MBX_ERROR || tu_now_ms() > end)
			break;
		tu_sleep_ms(5);
	}
	assert_int_equal(st, MBX_DONE);
	assert_true(saw_moving);
	assert_int_equal(mbt_read_ir(f->mb, IR_CMD + MBO_DONE_SEQ), seq);
	/* The joints reached the target. */
	assert_int_equal(modbus_read_input_registers(f->mb, 200, 12, regs), 12);
	for (i = 0; i < 6; i++)
		assert_near(modbus_get_float_abcd(&regs[2 * i]), target[i],
		    1e-3);
	/* The same seq again does nothing. */
	assert_int_equal(modbus_write_register(f->mb, HR_CMD_SEQ, seq), 1);
	assert_int_equal(mbt_read_ir(f->mb, IR_CMD + MBO_STATE), MBX_DONE);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_joint_move, mbt_setup,
		    mbt_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
