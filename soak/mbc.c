/*
 * mbc.c: a libmodbus client that accounts for every request it sends:
 * answered in time, late, unanswered, exceptions, connection errors.
 */
#include "soak_int.h"

/* Totals the progress line shows (the per-client figures are exact). */
atomic_ullong g_answered, g_late, g_unanswered;


int
mbc_init(struct mbc *c, const char *name)
{
	memset(c, 0, sizeof(*c));
	snprintf(c->name, sizeof(c->name), "%s", name);
	c->h = calloc(1, sizeof(*c->h));
	/* 5 s, far above the latency bound: late and unanswered are told
	   apart. */
	c->ctx = th_modbus_new(g_mb_port, 5000);
	if (c->h == NULL || c->ctx == NULL)
		return -1;
	return 0;
}

void
mbc_free(struct mbc *c)
{
	if (c->ctx != NULL) {
		modbus_close(c->ctx);
		modbus_free(c->ctx);
		c->ctx = NULL;
	}
	free(c->h);
	c->h = NULL;
}

/* Connects when not connected; false while the server does not accept. */
bool
mbc_ensure(struct mbc *c)
{
	if (c->up)
		return true;
	if (modbus_connect(c->ctx) == -1) {
		/* The bridge must always take a well-behaved client. */
		c->st.conn_errors++;
		if (running() && th_now_ms() - c->last_fail_ms > 1000) {
			c->last_fail_ms = th_now_ms();
			failf("%s: cannot connect: %s", c->name,
			    modbus_strerror(errno));
		}
		return false;
	}
	c->up = true;
	return true;
}

static void
mbc_drop(struct mbc *c)
{
	modbus_close(c->ctx);
	c->up = false;
	c->st.reconnects++;
}

/*
 * Accounts for one request: rc is libmodbus's return, t0 when it was sent.
 * Returns 0 when answered with data, -1 otherwise.
 */
static int
mbc_account(struct mbc *c, int rc, uint64_t t0, const char *what, int addr,
    int n)
{
	uint64_t dt = th_now_us() - t0;
	int err = errno;

	if (rc >= 0 || (err > MODBUS_ENOBASE && err < EMBXGTAR + 1)) {
		c->st.answered++;
		atomic_fetch_add_explicit(&g_answered, 1, memory_order_relaxed);
		hist_add(c->h, dt);
		if (dt > (uint64_t)O.latency_ms * 1000u) {
			c->st.late++;
			atomic_fetch_add(&g_late, 1);
			failf("%s: %s %d+%d answered after %.1f ms (bound %u)",
			    c->name, what, addr, n, (double)dt / 1000.0,
			    O.latency_ms);
		}
		if (rc >= 0)
			return 0;
		c->st.exceptions++;
		failf("%s: %s %d+%d: unexpected exception: %s", c->name, what,
		    addr, n, modbus_strerror(err));
		return -1;
	}
	if (err == ETIMEDOUT) {
		c->st.unanswered++;
		atomic_fetch_add(&g_unanswered, 1);
		failf("%s: %s %d+%d: no answer within 5 s", c->name, what, addr,
		    n);
	} else if (err == EMBBADDATA || err == EMBBADEXC || err == EMBMDATA ||
	    err == EMBBADSLAVE || err == EMBBADCRC) {
		c->st.bad_data++;
		failf("%s: %s %d+%d: bad response: %s", c->name, what, addr, n,
		    modbus_strerror(err));
	} else {
		c->st.conn_errors++;
		failf("%s: %s %d+%d: connection error: %s", c->name, what, addr,
		    n, modbus_strerror(err));
	}
	mbc_drop(c);
	return -1;
}

int
mbc_read(struct mbc *c, enum mb_op op, int addr, int n, void *dst)
{
	static const char *const names[] = {"FC1", "FC2", "FC3", "FC4"};
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	switch (op) {
	case OP_RC:
		rc = modbus_read_bits(c->ctx, addr, n, dst);
		break;
	case OP_RDI:
		rc = modbus_read_input_bits(c->ctx, addr, n, dst);
		break;
	case OP_RHR:
		rc = modbus_read_registers(c->ctx, addr, n, dst);
		break;
	default:
		rc = modbus_read_input_registers(c->ctx, addr, n, dst);
		break;
	}
	if (rc >= 0 && rc != n) {
		errno = EMBBADDATA;
		rc = -1;
	}
	return mbc_account(c, rc, t0, names[op], addr, n);
}

int
mbc_write_bit(struct mbc *c, int addr, int v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	rc = modbus_write_bit(c->ctx, addr, v);
	return mbc_account(c, rc, t0, "FC5", addr, 1);
}

int
mbc_write_bits(struct mbc *c, int addr, int n, const uint8_t *v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	rc = modbus_write_bits(c->ctx, addr, n, v);
	return mbc_account(c, rc, t0, "FC15", addr, n);
}

/* An action coil acts on a 0 -> 1 edge of what the PLC writes. */
int
mbc_coil_edge(struct mbc *c, int addr)
{
	if (mbc_write_bit(c, addr, 0) == -1)
		return -1;
	return mbc_write_bit(c, addr, 1);
}

int
mbc_write_reg(struct mbc *c, int addr, int v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	rc = modbus_write_register(c->ctx, addr, (uint16_t)v);
	return mbc_account(c, rc, t0, "FC6", addr, 1);
}

int
mbc_mask_write(struct mbc *c, int addr, uint16_t and, uint16_t or)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	rc = modbus_mask_write_register(c->ctx, addr, and, or);
	return mbc_account(c, rc, t0, "FC22", addr, 1);
}

int
mbc_write_and_read(struct mbc *c, int waddr, uint16_t v, int raddr, int n,
    uint16_t *dst)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	rc = modbus_write_and_read_registers(c->ctx, waddr, 1, &v, raddr, n,
	    dst);
	if (rc >= 0 && rc != n) {
		errno = EMBBADDATA;
		rc = -1;
	}
	return mbc_account(c, rc, t0, "FC23", raddr, n);
}

int
mbc_report_id(struct mbc *c, uint8_t *dst, int cap)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	rc = modbus_report_slave_id(c->ctx, cap, dst);
	return mbc_account(c, rc, t0, "FC17", 0, 0);
}

int
mbc_write_regs(struct mbc *c, int addr, int n, const uint16_t *v)
{
	uint64_t t0;
	int rc;

	if (!mbc_ensure(c))
		return -1;
	t0 = th_now_us();
	rc = modbus_write_registers(c->ctx, addr, n, v);
	return mbc_account(c, rc, t0, "FC16", addr, n);
}

/*
 * A client that also drives the mock (the mailbox, the injector): its
 * Modbus client, the mock's control port, and <workdir>/csv_name with
 * its header line (none when it cannot be made: the run goes on).
 */
int
client_open(struct mbc *c, const char *name, struct th_ctl *ctl,
    const char *csv_name, FILE **csv, const char *header)
{
	char path[300];

	ctl->fd = -1;
	if (mbc_init(c, name) == -1)
		return -1;
	if (th_ctl_open(ctl, g_ctl_port) == -1) {
		fprintf(stderr, "soak: cannot reach the mock's control port\n");
		return -1;
	}
	snprintf(path, sizeof(path), "%s/%s", g_workdir, csv_name);
	if ((*csv = fopen(path, "w")) != NULL)
		fprintf(*csv, "%s\n", header);
	return 0;
}
