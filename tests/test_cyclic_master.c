/*
 * test_cyclic_master.c: the bridge as a PLC's cyclic I/O image meets it.
 *
 * A client that behaves like a CODESYS/TIA/Rockwell Modbus master: every
 * 10 ms it writes its whole mailbox block (code, seq, boot id, parameters)
 * in one FC 16, its action coils and a block of digital outputs in FC 15,
 * and reads the mailbox status block. A few deliberate changes happen
 * between the cycles, and the bridge is restarted in the middle while
 * the master keeps writing its image. The mock must receive exactly one
 * command per deliberate submission, per 0 -> 1 edge of an action coil
 * and per change of an output, and nothing after the restart until the
 * master makes a new submission.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <modbus.h>

#include "bridge.h"
#include "cmd_table.h"
#include "config.h"
#include "feed.h"
#include "mock.h"
#include "regmap.h"
#include "util.h"

#define CYCLE_MS	10
#define MBX_REGS	123	/* HR 0..122: code, seq, boot id, params (FC 16 max) */
#define DOUT_N		64	/* outputs the image covers (the mock has 199) */
#define MOCK_DOUT_N	199	/* cabinet outputs the mock's feed reports */
#define DOUT_ROW_N	(CO_TIO_DOUT - CO_DOUT)	/* robot.dout's 256 coils */
/* Output rows of the fieldbus blocks, looked up in the map by name. */
#define CO_MB_SLAVE_DOUT mbt_addr("robot.mb_slave_dout")
#define CO_PN_DEV_DOUT	 mbt_addr("robot.pn_dev_dout")

struct counts {
	pthread_mutex_t lock;
	unsigned get_tcp_pos, get_joint_pos, clear_error, set_dout, total;
};

static void
count_hook(const char *name, void *arg)
{
	struct counts *c = arg;

	pthread_mutex_lock(&c->lock);
	c->total++;
	if (strcmp(name, "get_tcp_pos") == 0)
		c->get_tcp_pos++;
	else if (strcmp(name, "get_joint_pos") == 0)
		c->get_joint_pos++;
	else if (strcmp(name, "clear_error") == 0)
		c->clear_error++;
	else if (strcmp(name, "set_digital_output") == 0)
		c->set_dout++;
	pthread_mutex_unlock(&c->lock);
}

static void
cb_hook(struct tbridge *tb, void *arg)
{
	mock_set_command_hook(tb->m, count_hook, arg);
}

/* The master's output image. */
struct image {
	uint16_t mbx[MBX_REGS];
	uint8_t actions[N_ACTIONS];
	uint8_t dout[DOUT_N];
};

struct master {
	struct tbridge *tb;
	modbus_t *mb;
	struct image img;
	unsigned exceptions;	/* answers that were exceptions or failed */
	uint16_t status[MBO_BLOCK_REGS];
};

/* One cycle: write the whole image, read the status block. A lost
   connection (the bridge restarted) is made again, as masters do. */
static void
cycle(struct master *m)
{
	if (m->mb == NULL) {
		m->mb = tb_client(m->tb);
		if (m->mb == NULL)
			return;
	}
	if (modbus_write_registers(m->mb, HR_CMD_CODE, MBX_REGS,
	    m->img.mbx) != MBX_REGS || modbus_write_bits(m->mb, CO_ACTION, N_ACTIONS,
	    m->img.actions) != N_ACTIONS || modbus_write_bits(m->mb, CO_DOUT,
	    DOUT_N, m->img.dout) != DOUT_N || modbus_read_input_registers(m->mb,
	    IR_CMD, MBO_BLOCK_REGS, m->status) != MBO_BLOCK_REGS) {
		print_message("cycle failed: %s\n", modbus_strerror(errno));
		m->exceptions++;
		modbus_close(m->mb);
		modbus_free(m->mb);
		m->mb = NULL;
	}
}

static void
run_cycles(struct master *m, unsigned ms)
{
	uint64_t end = tu_now_ms() + ms, next = tu_now_ms();

	while (tu_now_ms() < end) {
		cycle(m);
		next += CYCLE_MS;
		if (next > tu_now_ms())
			tu_sleep_ms((unsigned)(next - tu_now_ms()));
	}
}

/* A deliberate submission: the current boot id, a code, a new seq. */
static void
submit(struct master *m, uint16_t code)
{
	uint16_t boot[2];

	assert_non_null(m->mb);
	assert_int_equal(modbus_read_input_registers(m->mb, IR_BOOT_ID, 2,
	    boot), 2);
	m->img.mbx[HR_CMD_CODE] = code;
	m->img.mbx[HR_CMD_BOOT_ID] = boot[0];
	m->img.mbx[HR_CMD_BOOT_ID + 1] = boot[1];
	m->img.mbx[HR_CMD_SEQ]++;
}

static void
snapshot(struct counts *c, struct counts *out)
{
	pthread_mutex_lock(&c->lock);
	out->get_tcp_pos = c->get_tcp_pos;
	out->get_joint_pos = c->get_joint_pos;
	out->clear_error = c->clear_error;
	out->set_dout = c->set_dout;
	out->total = c->total;
	pthread_mutex_unlock(&c->lock);
}

static void
expect(struct counts *c, unsigned gv, unsigned gj, unsigned ce, unsigned sd,
    const char *when)
{
	struct counts s;

	snapshot(c, &s);
	if (s.get_tcp_pos != gv || s.get_joint_pos != gj ||
	    s.clear_error != ce || s.set_dout != sd)
		fail_msg("%s: the mock got get_tcp_pos %u (want %u), "
		    "get_joint_pos %u (%u), clear_error %u (%u), "
		    "set_digital_output %u (%u)", when, s.get_tcp_pos, gv,
		    s.get_joint_pos, gj, s.clear_error, ce, s.set_dout, sd);
}

static void
test_cyclic_master_with_restart(void **state)
{
	struct counts c;
	struct master m;
	uint16_t gv = mbt_cmd("get_tcp_pos")->code;
	uint16_t gj = mbt_cmd("get_joint_pos")->code;

	(void)state;
	memset(&c, 0, sizeof(c));
	memset(&m, 0, sizeof(m));
	pthread_mutex_init(&c.lock, NULL);
	m.mb = mbt_start(&m.tb, NULL, NULL);
	tb_call(m.tb, cb_hook, &c);

	/* The image as the PLC starts: all 0, no submission. */
	run_cycles(&m, 300);
	expect(&c, 0, 0, 0, 0, "idle image");

	/* One submission, held for a second of cycles: one command. */
	submit(&m, gv);
	run_cycles(&m, 1000);
	expect(&c, 1, 0, 0, 0, "seq 1 held");
	assert_int_equal(m.status[MBO_ACK_SEQ], 1);
	assert_int_equal(m.status[MBO_STATE], MBX_DONE);

	/* A second one, and an action coil taken 0 -> 1 and held. */
	submit(&m, gj);
	m.img.actions[8] = 1;	/* clear_error */
	m.img.dout[3] = 1;
	run_cycles(&m, 1000);
	expect(&c, 1, 1, 1, 1, "seq 2, clear_error held at 1, DO4 held");

	/* The bridge restarts; the master keeps writing the same image
	   (seq 2, the old boot id, clear_error 1, DO4 1). */
	tb_restart_bridge(m.tb);
	assert_true(tb_wait_ready(m.tb, 5000));
	run_cycles(&m, 1500);
	expect(&c, 1, 1, 1, 1, "after the restart, same image");
	assert_int_equal(m.status[MBO_ACK_SEQ], 2);
	assert_int_equal(m.status[MBO_STATE], MBX_REJECTED);
	assert_int_equal((int32_t)((uint32_t)m.status[MBO_ERROR] << 16 |
	    m.status[MBO_ERROR + 1]), BE_STALE_BOOT_ID);

	/* Deliberate again: a new submission, and the coil 0 then 1. */
	submit(&m, gv);
	run_cycles(&m, 500);
	m.img.actions[8] = 0;
	run_cycles(&m, 200);
	m.img.actions[8] = 1;
	run_cycles(&m, 500);
	expect(&c, 2, 1, 2, 1, "new submission and a new edge");
	assert_int_equal(m.status[MBO_ACK_SEQ], 3);
	assert_int_equal(m.status[MBO_STATE], MBX_DONE);
	/* The only failed cycles were the ones the restart cut off. */
	if (m.exceptions > 5)
		fail_msg("%u cycles failed", m.exceptions);

	modbus_close(m.mb);
	modbus_free(m.mb);
	tb_stop(m.tb);
	pthread_mutex_destroy(&c.lock);
}

/* Outputs as desired state: one command per change, changes during a
   slow command folded into the latest, exception 02 past the robot's
   outputs, and a pending bit until the feed agrees. */
static void
test_outputs_desired_state(void **state)
{
	struct counts c;
	struct master m;
	uint8_t bits[256];
	int i;

	(void)state;
	memset(&c, 0, sizeof(c));
	memset(&m, 0, sizeof(m));
	pthread_mutex_init(&c.lock, NULL);
	m.mb = mbt_start(&m.tb, NULL, NULL);
	tb_call(m.tb, cb_hook, &c);

	/* The robot reports 199 cabinet outputs: DO200.. do not exist. */
	memset(bits, 0, sizeof(bits));
	errno = 0;
	assert_int_equal(modbus_write_bits(m.mb, CO_DOUT, DOUT_ROW_N, bits),
	    -1);
	assert_int_equal(errno, EMBXILADD);
	assert_int_equal(modbus_write_bit(m.mb, CO_DOUT + MOCK_DOUT_N, 1), -1);
	assert_int_equal(errno, EMBXILADD);
	assert_int_equal(modbus_write_bits(m.mb, CO_DOUT, MOCK_DOUT_N, bits),
	    MOCK_DOUT_N);
	/* An absence (nothing is sent): let time pass, then look. */
	tu_sleep_ms(50);
	expect(&c, 0, 0, 0, 0, "outputs written as the robot shows them");

	/* While one command is slow, DO6 changes 1, 0, 1: the latest value
	   goes once the first is answered. */
	mbt_set_reply_delay(m.tb, 200);
	assert_int_equal(modbus_write_bit(m.mb, CO_DOUT + 5, 1), 1);
	assert_true(mbt_read_di(m.mb, DI_OUT_PENDING));
	for (i = 0; i < 10; i++) {
		assert_int_equal(modbus_write_bit(m.mb, CO_DOUT + 5, 0), 1);
		assert_int_equal(modbus_write_bit(m.mb, CO_DOUT + 5, 1), 1);
	}
	assert_int_equal(modbus_write_bit(m.mb, CO_DOUT + 5, 0), 1);
	assert_true(mbt_wait_di(m.mb, DI_OUT_PENDING, false, 3000));
	mbt_set_reply_delay(m.tb, 0);
	/* One command for the first change, one for the folded latest. */
	expect(&c, 0, 0, 0, 2, "DO6 toggled while one was in flight");
	assert_false(mbt_read_coil(m.mb, CO_DOUT + 5));

	modbus_close(m.mb);
	modbus_free(m.mb);
	tb_stop(m.tb);
	pthread_mutex_destroy(&c.lock);
}

static void
edit_outputs(struct config *c, void *arg)
{
	(void)arg;
	c->robot.status_source = SSRC_FEED;
	snprintf(c->robot.outputs[0].key, sizeof(c->robot.outputs[0].key),
	    "mb_slave_dout");
	c->robot.outputs[0].count = 16;
	c->robot.n_outputs = 1;
}

static void
cb_firmware_15(struct tbridge *tb, void *arg)
{
	(void)arg;
	mock_set_firmware(tb->m, MOCK_FW_1_5);
}

/* A block the feed does not report (a 1.5 controller has no Modbus slave
   IO): robot.outputs says how many there are; none configured, none. */
static void
test_outputs_count_from_config(void **state)
{
	struct tbridge *tb;
	modbus_t *mb;
	uint8_t bits[20];

	(void)state;
	memset(bits, 0, sizeof(bits));
	mb = mbt_start(&tb, edit_outputs, NULL);
	tb_call(tb, cb_firmware_15, NULL);
	assert_true(mbt_wait_di(mb, DI_VALID + FF_MB_SLAVE_DOUT, false, 2000));
	assert_int_equal(modbus_write_bits(mb, CO_MB_SLAVE_DOUT, 16, bits), 16);
	errno = 0;
	assert_int_equal(modbus_write_bits(mb, CO_MB_SLAVE_DOUT, 17, bits),
	    -1);
	assert_int_equal(errno, EMBXILADD);
	/* PROFINET outputs: not in this feed, not configured. */
	errno = 0;
	assert_int_equal(modbus_write_bit(mb, CO_PN_DEV_DOUT, 1), -1);
	assert_int_equal(errno, EMBXILADD);
	mbt_stop(tb, mb);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_cyclic_master_with_restart),
		cmocka_unit_test(test_outputs_desired_state),
		cmocka_unit_test(test_outputs_count_from_config),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
