/*
 * faults.c: the fault injector. On the mock's control port it applies a
 * random fault every 1-3 s, clears it, and measures how long the
 * bridge's status registers take to show the mock's true state again.
 */
#include "soak_int.h"

enum fault {
	F_DROP_CMD,
	F_DROP_FEED,
	F_DELAY,
	F_WITHHOLD,
	F_SPLIT,
	F_STICK,
	F_GARBAGE,
	F_FEED_STOP,
	F_NO_CMDNAME,
	F_INT_ERRCODE,
	F_BAD_LEN,
	F_PSTOP,
	F_TAKE_PORT,
	F_REFUSE,
	F_WITHHOLD_STOP,
	F_SIGHUP,
	F__N
};

static const char *const fault_names[F__N] = {
	"drop_command", "drop_feed", "reply_delay", "withhold", "split_chunk",
	"stick", "garbage", "feed_stopped", "no_cmdname", "int_errorcode",
	"bad_len", "protective_stop", "take_port", "refuse_commands",
	"withhold_stop", "sighup",
};

struct fstat {
	uint64_t injected, recovered, failed;
	uint64_t max_recover_ms, sum_recover_ms;
};

static struct inj {
	pthread_t th;
	struct mbc c;
	struct th_ctl ctl;
	struct rng r;
	bool enabled[F__N];
	struct fstat f[F__N];
	uint64_t injected, recoveries, recover_fail, max_recover_ms;
	int max_recover_kind;
	uint64_t takeovers, clear_retries;
	uint64_t forced;	/* recoveries forced by reconnecting */
	uint64_t relapses;	/* out of step again after settling */
	uint64_t stops_behind;	/* stop coil written behind a lost reply */
	bool final_ok;
	unsigned final_ms;
	FILE *csv;		/* every fault: when, which, recovery */
} I;

/*
 * Whether the bridge shows the mock's true state: links up, feed fresh,
 * power, enable and protective stop as the mock has them, and the joints
 * equal while the robot is still. why says what is still off.
 */
static bool
recovered_now(char *why, size_t len)
{
	struct th_mock_state s1, s2;
	uint16_t ir[3], jr[12];
	uint8_t di[6];
	double j[6], d;

	if (mbc_read(&I.c, OP_RIR, IR_CMD_LINK, 3, ir) == -1) {
		snprintf(why, len, "status not readable");
		return false;
	}
	if (ir[0] != LINK_UP || ir[1] != LINK_UP || ir[2] != 1) {
		snprintf(why, len, "cmd_link %u feed_link %u feed_fresh %u",
		    ir[0], ir[1], ir[2]);
		return false;
	}
	if (th_ctl_state(&I.ctl, &s1) == -1) {
		snprintf(why, len, "mock state not readable");
		return false;
	}
	if (mbc_read(&I.c, OP_RDI, DI_POWERED, 6, di) == -1 ||
	    mbc_read(&I.c, OP_RIR, IR_JOINTS, 12, jr) == -1 ||
	    th_ctl_state(&I.ctl, &s2) == -1) {
		snprintf(why, len, "status not readable");
		return false;
	}
	if (s1.moving || s2.moving ||
	    !joints_equal(s1.joint, s2.joint, 1e-9, NULL)) {
		snprintf(why, len, "robot moving");
		return false;
	}
	if (di[0] != (s2.powered > 0) || di[1] != (s2.enabled > 0) ||
	    di[5] != (s2.pstop > 0)) {
		snprintf(why, len, "powered %u/%d enabled %u/%d pstop %u/%d "
		    "(bridge/mock)", di[0], s2.powered, di[1], s2.enabled,
		    di[5], s2.pstop);
		return false;
	}
	regs_to_joints(jr, j);
	if (!joints_equal(j, s2.joint, 1e-3, &d)) {
		snprintf(why, len, "joints %.4f from the mock's (j1 %.4f/%.4f)",
		    d, j[0], s2.joint[0]);
		return false;
	}
	return true;
}

/* Waits for a recovery; its time in ms, or -1 after bound_ms. */
static long
wait_recovered(unsigned bound_ms, char *why, size_t len)
{
	uint64_t t0 = th_now_ms();

	snprintf(why, len, "not checked");
	while (!atomic_load(&g_abort)) {
		if (recovered_now(why, len))
			return (long)(th_now_ms() - t0);
		if (th_now_ms() - t0 > bound_ms)
			return -1;
		th_sleep_ms(20);
	}
	return -1;
}

/* Clears a protective stop with the clear_error coil. */
static void
inj_clear_pstop(void)
{
	uint64_t deadline;
	uint8_t bit = 1, failed = 0;
	int attempt;

	for (attempt = 0; attempt < 3; attempt++) {
		if (attempt > 0)
			I.clear_retries++;
		if (mbc_coil_edge(&I.c, CO_CLEAR_ERROR) == -1)
			continue;
		deadline = th_now_ms() + mbx_bound_ms(false);
		while (th_now_ms() < deadline) {
			if (mbc_read(&I.c, OP_RDI, DI_ACTION_BUSY +
			    (CO_CLEAR_ERROR - CO_ACTION), 1, &bit) == 0 &&
			    bit == 0)
				break;
			th_sleep_ms(10);
		}
		mbc_write_bit(&I.c, CO_CLEAR_ERROR, 0);
		if (bit != 0) {
			failf("injector: clear_error coil still 1 after %u ms",
			    mbx_bound_ms(false));
			continue;
		}
		if (mbc_read(&I.c, OP_RDI, DI_ACTION_FAILED + 8, 1,
		    &failed) == 0 && !failed)
			return;
		note(1, "clear_error failed, again");
		th_sleep_ms(200);
	}
	failf("injector: clear_error did not clear the protective stop");
}

static void inj_hold(unsigned ms);

/* The mock's count of commands received minus replies sent, or -1. */
static long
inj_unanswered(void)
{
	char ans[400];
	cJSON *o;
	const cJSON *c, *r;
	long v = -1;

	if (th_ctl_cmd(&I.ctl, "stats", ans, sizeof(ans)) == -1)
		return -1;
	o = cJSON_Parse(ans);
	c = cJSON_GetObjectItemCaseSensitive(o, "commands");
	r = cJSON_GetObjectItemCaseSensitive(o, "replies");
	if (cJSON_IsNumber(c) && cJSON_IsNumber(r))
		v = (long)(c->valuedouble - r->valuedouble);
	cJSON_Delete(o);
	return v;
}

/*
 * A reply goes missing, and while its command waits for it the PLC
 * presses stop (an urgent command, sent at once behind the one in
 * flight). Whatever the bridge does, no command may end with another
 * one's reply: the mailbox client checks the cmdName of each reply.
 */
static void
inj_withhold_stop(unsigned hold)
{
	uint64_t end = th_now_ms() + hold;
	long base = inj_unanswered();

	ctl_ok(&I.ctl, "set withhold 1");
	/* Wait until a reply was withheld (a command now hangs). */
	while (th_now_ms() < end && running() && base >= 0 &&
	    inj_unanswered() <= base)
		th_sleep_ms(5);
	if (inj_unanswered() > base) {
		I.stops_behind++;
		mbc_coil_edge(&I.c, CO_STOP_PROGRAM);
	}
	inj_hold((unsigned)(end > th_now_ms() ? end - th_now_ms() : 0));
	ctl_ok(&I.ctl, "set withhold 0");
}

/* Another client takes port 10001 for a while, again when kicked out. */
static void
inj_take_port(unsigned hold_ms)
{
	static const char req[] = "{\"cmdName\":\"get_robot_state\"}";
	uint64_t end = th_now_ms() + hold_ms, next = 0;
	uint8_t buf[4096];
	int fd = -1;
	ssize_t r;

	while (th_now_ms() < end && running()) {
		if (fd == -1 && th_now_ms() >= next) {
			fd = th_connect_from(NULL, g_cmd_port, 1000);
			next = th_now_ms() + 300;
			if (fd != -1) {
				I.takeovers++;
				th_send_all(fd, req, sizeof(req) - 1);
			}
		}
		if (fd != -1 && th_readable(fd, 50) == 1) {
			r = recv(fd, buf, sizeof(buf), 0);
			if (r <= 0) {	/* the bridge took the port back */
				close(fd);
				fd = -1;
			}
		} else
			th_sleep_ms(50);
	}
	if (fd != -1)
		close(fd);
}

static void
inj_hold(unsigned ms)
{
	uint64_t end = th_now_ms() + ms;

	while (th_now_ms() < end && running())
		th_sleep_ms(20);
}

/*
 * Applies fault f, holds it, clears it. Returns how much longer than
 * --recover-ms its recovery may take; *settle is how long its effects
 * can linger after the recovery (replies already delayed, a withheld
 * reply's timeout still to come), before the window counts as healthy.
 */
static unsigned
inj_apply(enum fault f, unsigned hold, unsigned *settle)
{
	unsigned extra = 0, v;

	*settle = 0;

	switch (f) {
	case F_DROP_CMD:
		ctl_ok(&I.ctl, "drop command");
		break;
	case F_DROP_FEED:
		ctl_ok(&I.ctl, "drop feed");
		break;
	case F_DELAY:
		v = rng_range(&I.r, 50, 1500);
		note(2, "reply delay %u ms", v);
		ctl_ok(&I.ctl, "set reply_delay_ms %u", v);
		inj_hold(hold);
		ctl_ok(&I.ctl, "set reply_delay_ms 0");
		*settle = v + 100;
		break;
	case F_WITHHOLD:
		ctl_ok(&I.ctl, "set withhold 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set withhold 0");
		/* A reply withheld just now is noticed only at its timeout. */
		extra = O.command_timeout_ms;
		*settle = O.command_timeout_ms + 200;
		break;
	case F_SPLIT:
		v = rng_range(&I.r, 1, 64);
		note(2, "split chunk %u", v);
		ctl_ok(&I.ctl, "set split_chunk %u", v);
		inj_hold(hold);
		ctl_ok(&I.ctl, "set split_chunk 0");
		break;
	case F_STICK:
		ctl_ok(&I.ctl, "set stick %u", rng_range(&I.r, 2, 5));
		inj_hold(hold);
		ctl_ok(&I.ctl, "set stick 0");
		break;
	case F_GARBAGE:
		ctl_ok(&I.ctl, "set garbage 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set garbage 0");
		break;
	case F_FEED_STOP:
		ctl_ok(&I.ctl, "set feed_stopped 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set feed_stopped 0");
		break;
	case F_NO_CMDNAME:
		ctl_ok(&I.ctl, "set no_cmdname 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set no_cmdname 0");
		break;
	case F_INT_ERRCODE:
		ctl_ok(&I.ctl, "set int_errorcode 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set int_errorcode 0");
		break;
	case F_BAD_LEN:
		ctl_ok(&I.ctl, "set bad_len 1");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set bad_len 0");
		break;
	case F_PSTOP:
		ctl_ok(&I.ctl, "pstop");
		inj_hold(hold);
		inj_clear_pstop();
		break;
	case F_TAKE_PORT:
		inj_take_port(hold);
		break;
	case F_WITHHOLD_STOP:
		inj_withhold_stop(hold);
		extra = O.command_timeout_ms;
		*settle = O.command_timeout_ms + 200;
		break;
	case F_SIGHUP:
		/* Reload the same configuration under load. */
		atomic_store(&g_hup_ms, th_now_ms());
		kill(g_daemon_pid, SIGHUP);
		inj_hold(hold / 4);
		break;
	case F_REFUSE:
		ctl_ok(&I.ctl, "set refuse_commands 1");
		ctl_ok(&I.ctl, "drop command");
		inj_hold(hold);
		ctl_ok(&I.ctl, "set refuse_commands 0");
		break;
	case F__N:
		break;
	}
	return extra;
}

/*
 * The next fault: from a bag holding each enabled kind once, in random
 * order, refilled when empty, so that every kind comes up every round.
 */
static enum fault
inj_pick(void)
{
	static enum fault bag[F__N];
	static unsigned left;
	unsigned i, j;
	enum fault t;

	if (left == 0) {
		for (i = 0; i < F__N; i++)
			if (I.enabled[i])
				bag[left++] = (enum fault)i;
		for (i = left - 1; i > 0; i--) {
			j = rng_next(&I.r) % (i + 1);
			t = bag[i];
			bag[i] = bag[j];
			bag[j] = t;
		}
	}
	return bag[--left];
}

static void *
inj_main(void *arg)
{
	char why[200];
	unsigned hold, extra, settle;
	enum fault f;
	long ms, ms2;

	(void)arg;
	while (running()) {
		inj_hold(rng_range(&I.r, O.gap_min_ms, O.gap_max_ms));
		if (!running())
			break;
		f = inj_pick();
		hold = rng_range(&I.r, O.hold_min_ms, O.hold_max_ms);
		atomic_store(&g_healthy, 0);
		atomic_fetch_add(&g_epoch, 1);
		I.injected++;
		I.f[f].injected++;
		note(1, "fault %s (hold %u ms)", fault_names[f], hold);
		extra = inj_apply(f, hold, &settle);
		ms = wait_recovered(O.recover_ms + extra, why, sizeof(why));
		if (I.csv != NULL)
			fprintf(I.csv, "%.3f,%s,%u,%ld,%s\n", t_rel(),
			    fault_names[f], hold, ms, ms >= 0 ? "in step" : why);
		if (ms >= 0 && settle > 0) {
			/* What lingers must also leave the bridge in step. */
			inj_hold(settle);
			ms2 = wait_recovered(O.recover_ms, why, sizeof(why));
			if (ms2 < 0) {
				I.relapses++;
				failf("injector: in step after %s, then not "
				    "again within %u ms of settling: %s",
				    fault_names[f], O.recover_ms, why);
				ms2 = wait_recovered(30000, why, sizeof(why));
			}
		}
		if (ms < 0) {
			I.recover_fail++;
			I.f[f].failed++;
			failf("injector: no recovery within %u ms after %s "
			    "cleared: %s", O.recover_ms + extra, fault_names[f],
			    why);
			/*
			 * Give it another bound; then force both links to
			 * reconnect (a fresh connection is what an operator
			 * would try), so that the rest of the run still
			 * tests something. Counted apart: still a FAIL.
			 */
			ms = wait_recovered(O.recover_ms, why, sizeof(why));
			if (ms < 0) {
				I.forced++;
				ctl_ok(&I.ctl, "drop feed");
				ctl_ok(&I.ctl, "drop command");
				ms = wait_recovered(30000, why, sizeof(why));
				fprintf(stderr, "soak: [%8.3f] after %s: forced "
				    "both links to reconnect: %s (%ld ms)\n",
				    t_rel(), fault_names[f], ms >= 0 ?
				    "recovered" : why, ms);
			} else
				fprintf(stderr, "soak: [%8.3f] after %s: "
				    "recovered late, %ld ms past the bound\n",
				    t_rel(), fault_names[f], ms);
		} else {
			I.recoveries++;
			I.f[f].recovered++;
			I.f[f].sum_recover_ms += (uint64_t)ms;
			if ((uint64_t)ms > I.f[f].max_recover_ms)
				I.f[f].max_recover_ms = (uint64_t)ms;
			if ((uint64_t)ms > I.max_recover_ms) {
				I.max_recover_ms = (uint64_t)ms;
				I.max_recover_kind = (int)f;
			}
			note(1, "recovered from %s in %ld ms", fault_names[f],
			    ms);
		}
		atomic_store(&g_healthy, 1);
	}
	/* Whatever is left on: off, then the bridge must be in step. */
	ctl_ok(&I.ctl, "reset");
	ms = wait_recovered(O.recover_ms + O.command_timeout_ms, why,
	    sizeof(why));
	I.final_ok = ms >= 0;
	I.final_ms = ms >= 0 ? (unsigned)ms : 0;
	if (!I.final_ok)
		failf("injector: final state not recovered: %s", why);
	return NULL;
}

/* Sets (on) or clears each fault kind of a comma list. */
static void
fault_list(const char *list, bool on)
{
	char *dup, *tok, *save = NULL;
	int i;

	dup = strdup(list);
	for (tok = strtok_r(dup, ",", &save); tok != NULL;
	    tok = strtok_r(NULL, ",", &save)) {
		for (i = 0; i < F__N; i++)
			if (strcmp(tok, fault_names[i]) == 0) {
				I.enabled[i] = on;
				break;
			}
		if (i == F__N) {
			fprintf(stderr, "soak: unknown fault %s; known:", tok);
			for (i = 0; i < F__N; i++)
				fprintf(stderr, " %s", fault_names[i]);
			fprintf(stderr, "\n");
			exit(2);
		}
	}
	free(dup);
}

void
parse_faults(const char *list, const char *without)
{
	int i;
	bool any = false;

	for (i = 0; i < F__N; i++)
		I.enabled[i] = list == NULL;
	if (list != NULL)
		fault_list(list, true);
	if (without != NULL)
		fault_list(without, false);
	for (i = 0; i < F__N; i++)
		any = any || I.enabled[i];
	if (!any) {
		fprintf(stderr, "soak: no fault kind left to inject\n");
		exit(2);
	}
}


/* The fault kinds, for the usage. */
void
faults_usage(FILE *f)
{
	int i;

	for (i = 0; i < F__N; i++)
		fprintf(f, "%s%s", i % 6 == 0 ? "\n  " : " ", fault_names[i]);
	fprintf(f, "\n");
}

/* The injector's client, the mock's control port, the CSV of every
   fault; -1 when one cannot be had. */
int
inj_setup(void)
{
	if (client_open(&I.c, "injector", &I.ctl, "faults.csv", &I.csv,
	    "t_s,fault,hold_ms,recovery_ms,state") == -1)
		return -1;
	rng_seed(&I.r, O.seed + 2);
	return 0;
}

void
inj_start(void)
{
	pthread_create(&I.th, NULL, inj_main, NULL);
}

void
inj_join(void)
{
	pthread_join(I.th, NULL);
	if (I.csv != NULL)
		fclose(I.csv);
	I.csv = NULL;
}

struct mbc *
inj_client(void)
{
	return &I.c;
}

unsigned long long
inj_injected(void)
{
	return I.injected;
}

/*
 * After the run, over the injector's connections: the daemon's request
 * counters (bridge.modbus_requests and _exceptions, 4 registers), its
 * server's (evictions, frame timeouts, host refusals, 6 registers) and
 * the mock's stats line; then the control port is closed.
 */
void
inj_counters(uint16_t dreg[4], uint16_t lreg[6], char *mstats, size_t len)
{
	if (g_daemon_pid != -1 && mbc_ensure(&I.c))
		mbc_read(&I.c, OP_RIR, IR_MB_REQUESTS, 4, dreg);
	if (g_daemon_pid != -1 && mbc_ensure(&I.c))
		mbc_read(&I.c, OP_RIR, IR_EVICTIONS, 6, lreg);
	if (g_mock_pid != -1)
		th_ctl_cmd(&I.ctl, "stats", mstats, len);
	th_ctl_close(&I.ctl);
}

/* The faults lines, with the mock's stats line. */
void
inj_report(const char *mstats)
{
	unsigned k;

	printf("faults:    %llu injected, %llu recovered within bound, "
	    "%llu not; longest recovery %llu ms (%s); final state %s "
	    "(%u ms)\n", (unsigned long long)I.injected,
	    (unsigned long long)I.recoveries,
	    (unsigned long long)I.recover_fail,
	    (unsigned long long)I.max_recover_ms,
	    I.recoveries ? fault_names[I.max_recover_kind] : "-",
	    I.final_ok ? "in step" : "NOT in step", I.final_ms);
	for (k = 0; k < F__N; k++)
		if (I.f[k].injected > 0)
			printf("           %-16s %4llu: recovered %llu "
			    "(mean %.0f ms, max %llu ms), failed %llu\n",
			    fault_names[k],
			    (unsigned long long)I.f[k].injected,
			    (unsigned long long)I.f[k].recovered,
			    I.f[k].recovered ? (double)I.f[k].
			    sum_recover_ms / (double)I.f[k].recovered :
			    0.0, (unsigned long long)
			    I.f[k].max_recover_ms,
			    (unsigned long long)I.f[k].failed);
	printf("           port takeovers %llu, stops behind a lost "
	    "reply %llu, clear_error retries %llu, relapses %llu, "
	    "recoveries forced by a reconnect %llu; mock: %s\n",
	    (unsigned long long)I.takeovers,
	    (unsigned long long)I.stops_behind,
	    (unsigned long long)I.clear_retries,
	    (unsigned long long)I.relapses,
	    (unsigned long long)I.forced,
	    mstats[0] ? mstats : "-");
}
