/*
 * readers.c: the normal clients (libmodbus), reading status blocks with
 * FC 1/2/3/4 of various sizes and toggling their own cabinet DO coils
 * (FC 5/15), checking that the read-back follows while the robot is
 * healthy.
 */
#include "soak_int.h"

struct reader {
	pthread_t th;
	unsigned idx;
	struct mbc c;
	struct rng r;
	/* DO toggles */
	uint64_t toggles, checked, readback_ok, readback_late, unchecked;
	uint64_t readback_max_us;
	uint64_t bad_values;
};

/* One toggle waiting for its read-back. */
struct pending_do {
	bool active;
	int coil;
	uint8_t value;
	uint64_t t_us;
	unsigned epoch;
	bool clean;		/* healthy at the write */
};

static void
reader_check_do(struct reader *rd, struct pending_do *p)
{
	uint8_t bits[DO_PER_CLIENT];
	int base = (int)rd->idx * DO_PER_CLIENT;
	uint64_t dt;

	if (!p->active || mbc_read(&rd->c, OP_RC, base, DO_PER_CLIENT,
	    bits) == -1)
		return;
	dt = th_now_us() - p->t_us;
	if (bits[p->coil - base] == p->value) {
		p->active = false;
		if (window_clean(p->clean, p->epoch)) {
			rd->checked++;
			rd->readback_ok++;
			if (dt > rd->readback_max_us)
				rd->readback_max_us = dt;
		} else
			rd->unchecked++;
		return;
	}
	if (dt <= (uint64_t)O.readback_ms * 1000u)
		return;
	p->active = false;
	if (window_clean(p->clean, p->epoch)) {
		rd->checked++;
		rd->readback_late++;
		failf("%s: coil %d written %u %.0f ms ago, still reads %u "
		    "(robot healthy)", rd->c.name, p->coil, p->value,
		    (double)dt / 1000.0, bits[p->coil - base]);
	} else
		rd->unchecked++;
}

static void
reader_toggle(struct reader *rd, struct pending_do *p)
{
	uint8_t bits[DO_PER_CLIENT];
	int base = (int)rd->idx * DO_PER_CLIENT, j, rc;
	bool clean = atomic_load(&g_healthy) != 0;
	unsigned epoch = atomic_load(&g_epoch);

	if (mbc_read(&rd->c, OP_RC, base, DO_PER_CLIENT, bits) == -1)
		return;
	j = (int)rng_range(&rd->r, 0, DO_PER_CLIENT - 1);
	bits[j] = !bits[j];
	if (rng_next(&rd->r) % 2 == 0)
		rc = mbc_write_bit(&rd->c, base + j, bits[j]);
	else
		rc = mbc_write_bits(&rd->c, base, DO_PER_CLIENT, bits);
	if (rc == -1)
		return;
	rd->toggles++;
	p->active = true;
	p->coil = base + j;
	p->value = bits[j];
	p->t_us = th_now_us();
	p->epoch = epoch;
	p->clean = clean;
}

static void *
reader_main(void *arg)
{
	struct reader *rd = arg;
	struct pending_do pd = {0};
	uint16_t regs[125];
	uint8_t bits[2000];
	uint64_t next_toggle = th_now_ms() + rng_range(&rd->r, 200, 1000);
	int addr, n;

	while (running()) {
		if (!mbc_ensure(&rd->c)) {
			th_sleep_ms(50);
			continue;
		}
		switch (rng_next(&rd->r) % 10) {
		case 0:	/* the bridge's status block */
			if (mbc_read(&rd->c, OP_RIR, 0, 70, regs) == 0 &&
			    (regs[IR_MAP_VERSION] != REGMAP_VERSION ||
			    regs[IR_CMD_LINK] > 3 ||
			    regs[IR_FEED_LINK] > 3 || regs[IR_FEED_FRESH] > 1)) {
				rd->bad_values++;
				failf("%s: status block reads map %u version "
				    "%u links %u/%u fresh %u", rd->c.name,
				    regs[0], regs[1], regs[IR_CMD_LINK],
				    regs[IR_FEED_LINK], regs[IR_FEED_FRESH]);
			}
			break;
		case 1:	/* joints and their milli mirror */
			mbc_read(&rd->c, OP_RIR, IR_JOINTS, 12, regs);
			break;
		case 2:	/* the mailbox status, read only */
			mbc_read(&rd->c, OP_RIR, IR_CMD, 10, regs);
			break;
		case 3:
			n = (int)rng_range(&rd->r, 1, 125);
			addr = (int)rng_range(&rd->r, 0, 12000u - (unsigned)n);
			mbc_read(&rd->c, OP_RIR, addr, n, regs);
			break;
		case 4:
			n = (int)rng_range(&rd->r, 1, 125);
			addr = (int)rng_range(&rd->r, 0, 4200u - (unsigned)n);
			mbc_read(&rd->c, OP_RHR, addr, n, regs);
			break;
		case 5:
			n = (int)rng_range(&rd->r, 1, 1200);
			addr = (int)rng_range(&rd->r, 0, 1200u - (unsigned)n);
			mbc_read(&rd->c, OP_RDI, addr, n, bits);
			break;
		case 6:
			n = (int)rng_range(&rd->r, 1, 1000);
			addr = (int)rng_range(&rd->r, 0, 1000u - (unsigned)n);
			mbc_read(&rd->c, OP_RC, addr, n, bits);
			break;
		case 7:	/* a whole block of the reply text */
			mbc_read(&rd->c, OP_RIR, IR_CMD_REPLY, 125, regs);
			break;
		case 8:
			mbc_read(&rd->c, OP_RDI, 300, 15, bits);
			break;
		default:
			/* Writes that change nothing (safety.heartbeat, off),
			   FC 23, FC 22, FC 17, and the robot status block. */
			switch (rng_next(&rd->r) % 5) {
			case 0:
				mbc_write_reg(&rd->c, HR_HEARTBEAT,
				    (int)(rng_next(&rd->r) & 0xffff));
				break;
			case 1:
				mbc_write_and_read(&rd->c, HR_HEARTBEAT,
				    (uint16_t)rng_next(&rd->r), 4000, 67, regs);
				break;
			case 2:
				mbc_mask_write(&rd->c, HR_HEARTBEAT,
				    (uint16_t)rng_next(&rd->r),
				    (uint16_t)rng_next(&rd->r));
				break;
			case 3:
				memset(bits, 0, 64);
				if (mbc_report_id(&rd->c, bits, 64) == 0 &&
				    memmem(bits, 64, "jakabridge", 10) == NULL) {
					rd->bad_values++;
					failf("%s: FC 17 does not name "
					    "jakabridge", rd->c.name);
				}
				break;
			default:
				mbc_read(&rd->c, OP_RIR, 100, 30, regs);
				break;
			}
			break;
		}
		if (pd.active)
			reader_check_do(rd, &pd);
		else if (th_now_ms() >= next_toggle) {
			reader_toggle(rd, &pd);
			next_toggle = th_now_ms() + rng_range(&rd->r, 300, 1000);
		}
		if (O.pace_ms > 0)
			th_sleep_ms(rng_range(&rd->r, O.pace_ms / 2, O.pace_ms * 3 / 2));
	}
	return NULL;
}

static struct reader rd[MAX_CLIENTS];

/* O.clients readers, each with its own seed; -1 when one cannot start. */
int
readers_setup(void)
{
	char name[24];
	unsigned i;

	for (i = 0; i < O.clients; i++) {
		snprintf(name, sizeof(name), "client%u", i);
		rd[i].idx = i;
		rng_seed(&rd[i].r, O.seed + 100u + i);
		if (mbc_init(&rd[i].c, name) == -1)
			return -1;
	}
	return 0;
}

void
readers_start(void)
{
	unsigned i;

	for (i = 0; i < O.clients; i++)
		pthread_create(&rd[i].th, NULL, reader_main, &rd[i]);
}

void
readers_join(void)
{
	unsigned i;

	for (i = 0; i < O.clients; i++)
		pthread_join(rd[i].th, NULL);
}

/* The readers' clients into cs; their count. */
unsigned
readers_clients(struct mbc **cs)
{
	unsigned i;

	for (i = 0; i < O.clients; i++)
		cs[i] = &rd[i].c;
	return O.clients;
}

/* The DO coils line, with the mailbox's own DO checks. */
void
readers_report(uint64_t mbx_checked, uint64_t mbx_bad)
{
	uint64_t tg = 0, ck = 0, ok = 0, late = 0, un = 0, mx = 0, bv = 0;
	unsigned i;

	for (i = 0; i < O.clients; i++) {
		tg += rd[i].toggles;
		ck += rd[i].checked;
		ok += rd[i].readback_ok;
		late += rd[i].readback_late;
		un += rd[i].unchecked;
		bv += rd[i].bad_values;
		if (rd[i].readback_max_us > mx)
			mx = rd[i].readback_max_us;
	}
	printf("DO coils:  %llu toggles, %llu checked while "
	    "healthy: %llu followed (max %.1f ms), %llu late; "
	    "%llu during faults unchecked; mailbox DO %llu "
	    "checked, %llu bad; bad status values %llu\n",
	    (unsigned long long)tg, (unsigned long long)ck,
	    (unsigned long long)ok, (double)mx / 1000.0,
	    (unsigned long long)late, (unsigned long long)un,
	    (unsigned long long)mbx_checked,
	    (unsigned long long)mbx_bad,
	    (unsigned long long)bv);
}
