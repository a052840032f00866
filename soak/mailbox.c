/*
 * mailbox.c: the mailbox client. It submits commands (get_joint_pos,
 * get_rapid_rate, joint_move back and forth, set_digital_output,
 * power_on/enable_robot, action coils, stop during a motion) and checks
 * that every seq ends exactly once, with the right result.
 */
#include "soak_int.h"

enum end_kind { END_DONE, END_ERROR, END_REJECTED, END_LOST, END_UNSENT };

struct mbx_block {
	uint16_t state, ack, done, src, code, busy;
	int32_t err;
	uint32_t elapsed;
};

struct cmdstat {
	const char *name;	/* what the figures call it */
	const char *cmdname;	/* the cmdName its reply carries */
	uint64_t submitted, done, error, rejected, lost;
	uint64_t max_end_us;
};

enum { K_JPOS, K_RATE, K_MOVE, K_MOVE_STOP, K_DOUT, K_POWER, K_ENABLE,
    K__N };

static struct mbx {
	pthread_t th;
	struct mbc c;
	struct th_ctl ctl;
	struct rng r;
	uint16_t seq;
	bool have_end;		/* the last seq that ended (done/error) */
	uint16_t end_seq;
	uint32_t end_elapsed;
	uint16_t end_state;
	bool pose_b;
	struct cmdstat k[K__N];
	uint64_t submitted, done, error, rejected, lost, duplicate, anomalies;
	uint64_t unexpected_errors;	/* errors in a clean window */
	uint64_t err_by_code[32];	/* bridge errors 10001.. */
	uint64_t robot_errors;
	uint64_t results_checked, results_bad, names_checked, names_bad;
	uint64_t motion_checked, motion_bad;
	uint64_t actions, actions_ok, actions_failed, actions_stuck,
	    actions_unexpected;
	uint64_t dout_checked, dout_bad;
	atomic_ullong a_submitted, a_ended, a_lost, a_dup;
	FILE *csv;		/* every seq: when, what, how it ended */
} M;

static const double pose_a[6] = {0.0, 90.0, 90.0, 0.0, 90.0, 0.0};
static const double pose_b[6] = {5.0, 87.0, 93.0, 2.0, 88.0, -4.0};

static int
mbx_read_block(struct mbx_block *b)
{
	uint16_t r[10];

	if (mbc_read(&M.c, OP_RIR, IR_CMD, 10, r) == -1)
		return -1;
	b->state = r[MBO_STATE];
	b->ack = r[MBO_ACK_SEQ];
	b->done = r[MBO_DONE_SEQ];
	b->src = r[MBO_ERROR_SOURCE];
	b->err = (int32_t)((uint32_t)r[MBO_ERROR] << 16 | r[MBO_ERROR + 1]);
	b->code = r[MBO_CODE];
	b->busy = r[MBO_BUSY];
	b->elapsed = (uint32_t)r[MBO_ELAPSED] << 16 | r[MBO_ELAPSED + 1];
	return 0;
}

static uint16_t
next_seq(uint16_t s)
{
	s++;
	return s == 0 ? 1 : s;
}

/* Bound on one command's end: the queue ahead of it, each one's timeout. */
unsigned
mbx_bound_ms(bool motion)
{
	unsigned b = (O.queue_length + 2u) * O.command_timeout_ms + 3000u;

	return motion ? b + O.motion_timeout_ms : b;
}

/* The bridge's error codes (include/bridge.h), for the figures. */
static const char *
err_name(int code)
{
	static const char *const names[] = {"link down", "timeout",
	    "bad parameters", "busy", "unknown code", "denied",
	    "heartbeat watchdog", "queue full", "not armed", "motion stopped",
	    "motion timeout", "bad reply", "bad JSON", "cancelled",
	    "motion ignored", "stale boot id", "tracking lost",
	    "state unknown", "robot stopped", "PLC lost"};

	if (code >= BE_LINK_DOWN && code <= BE_PLC_LOST)
		return names[code - BE_LINK_DOWN];
	return "?";
}

static void
mbx_count_error(const struct mbx_block *b)
{
	if (b->src == ES_ROBOT)
		M.robot_errors++;
	else if (b->err >= BE_LINK_DOWN && b->err < BE_LINK_DOWN + 31)
		M.err_by_code[b->err - BE_LINK_DOWN + 1]++;
	else
		M.err_by_code[0]++;
}

/* Reads the reply text block (its first 240 characters) into text. */
static unsigned
mbx_reply_text(char *text, size_t cap)
{
	uint16_t r[125];
	unsigned len, n, i;

	text[0] = '\0';
	if (mbc_read(&M.c, OP_RIR, IR_CMD_REPLY_LEN, 2, r) == -1)
		return 0;
	len = r[0] > 240 ? 240 : r[0];
	if (len == 0 || cap < 242)
		return 0;
	n = (len + 1) / 2;
	if (mbc_read(&M.c, OP_RIR, IR_CMD_REPLY, (int)n, r) == -1)
		return 0;
	for (i = 0; i < n; i++) {
		text[2 * i] = (char)(r[i] >> 8);
		text[2 * i + 1] = (char)(r[i] & 0xff);
	}
	text[len] = '\0';
	return len;
}

/* Checks the reply text names the command it was matched to. */
static void
mbx_check_reply_name(const char *name)
{
	char text[256];
	const cJSON *cn;
	cJSON *o;

	if (mbx_reply_text(text, sizeof(text)) == 0)
		return;
	o = cJSON_Parse(text);
	cn = cJSON_GetObjectItemCaseSensitive(o, "cmdName");
	if (cJSON_IsString(cn)) {
		M.names_checked++;
		if (strcmp(cn->valuestring, name) != 0) {
			M.names_bad++;
			failf("mailbox: seq %u (%s) ended with the reply of %s: "
			    "%.120s", M.seq, name, cn->valuestring, text);
		}
	}
	cJSON_Delete(o);
}

/*
 * Submits code with params under the next seq and waits for its end.
 * stop_when_moving: write the stop_program coil once it is moving.
 */
static enum end_kind
mbx_run(int kind, uint16_t code, const uint16_t *params, int np,
    bool motion, bool stop_when_moving, struct mbx_block *out)
{
	struct cmdstat *ks = &M.k[kind];
	uint16_t regs[10 + 120];
	struct mbx_block b;
	uint64_t t0, deadline;
	bool clean = atomic_load(&g_healthy) != 0, stopped = false;
	unsigned epoch = atomic_load(&g_epoch);
	uint16_t seq = next_seq(M.seq);
	enum end_kind ek = END_LOST;

	memset(regs, 0, sizeof(regs));
	/* The boot id of the bridge as it runs now (a restart makes it
	   new; a block with the old one is rejected). */
	if (mbc_read(&M.c, OP_RIR, IR_BOOT_ID, 2, &regs[HR_CMD_BOOT_ID]) == -1)
		return END_UNSENT;
	regs[HR_CMD_CODE] = code;
	regs[HR_CMD_SEQ] = seq;
	regs[HR_CMD_NUM_FORMAT] = 0;
	if (np > 0)
		memcpy(&regs[HR_CMD_PARAMS], params, (size_t)np * 2u);
	if (mbc_write_regs(&M.c, 0, HR_CMD_PARAMS + np, regs) == -1) {
		/* Unknown whether the bridge took it: resynchronise. */
		if (mbx_read_block(&b) == 0 && b.ack == seq) {
			M.seq = seq;
			failf("mailbox: seq %u taken but its write unanswered",
			    seq);
		}
		return END_UNSENT;
	}
	M.seq = seq;
	M.submitted++;
	ks->submitted++;
	atomic_fetch_add(&M.a_submitted, 1);
	t0 = th_now_us();
	deadline = th_now_ms() + mbx_bound_ms(motion);
	while (th_now_ms() < deadline && !atomic_load(&g_abort)) {
		if (mbx_read_block(&b) == -1) {
			th_sleep_ms(20);
			continue;
		}
		if (b.ack != seq) {
			M.anomalies++;
			failf("mailbox: seq %u written, ack_seq reads %u", seq,
			    b.ack);
			th_sleep_ms(10);
			continue;
		}
		if (b.done != seq && M.have_end && b.done != M.end_seq) {
			M.anomalies++;
			failf("mailbox: waiting for seq %u, done_seq reads %u "
			    "(last ended %u)", seq, b.done, M.end_seq);
		}
		if (M.have_end && b.done == M.end_seq && b.done != seq &&
		    b.elapsed != M.end_elapsed) {
			M.duplicate++;
			atomic_fetch_add(&M.a_dup, 1);
			failf("mailbox: seq %u ended again while seq %u runs "
			    "(elapsed %u, was %u)", M.end_seq, seq, b.elapsed,
			    M.end_elapsed);
			M.end_elapsed = b.elapsed;
		}
		if (b.state == MBX_REJECTED) {
			ek = END_REJECTED;
			break;
		}
		if (b.state == MBX_DONE || b.state == MBX_ERROR) {
			if (b.done == seq) {
				ek = b.state == MBX_DONE ? END_DONE : END_ERROR;
				break;
			}
			M.anomalies++;
			failf("mailbox: seq %u: state %u but done_seq %u", seq,
			    b.state, b.done);
		} else if (b.state == MBX_IDLE) {
			M.anomalies++;
			failf("mailbox: seq %u: state idle after ack", seq);
		} else if (b.state == MBX_MOVING && stop_when_moving &&
		    !stopped) {
			stopped = true;
			mbc_coil_edge(&M.c, CO_STOP_PROGRAM);
		}
		th_sleep_ms(O.pace_ms > 5 ? O.pace_ms : 5);
	}
	*out = b;
	if (M.csv != NULL)
		fprintf(M.csv, "%.3f,%u,%s,%s,%u,%u,%d,%.1f\n", t_rel(), seq,
		    ks->name, ek == END_DONE ? "done" : ek == END_ERROR ?
		    "error" : ek == END_REJECTED ? "rejected" : "LOST",
		    b.state, b.src, b.err, (double)(th_now_us() - t0) / 1000.0);
	if (ek == END_LOST) {
		M.lost++;
		ks->lost++;
		atomic_fetch_add(&M.a_lost, 1);
		failf("mailbox: seq %u (%s) did not end within %u ms (state "
		    "%u ack %u done %u)", seq, ks->name, mbx_bound_ms(motion),
		    b.state, b.ack, b.done);
		return ek;
	}
	atomic_fetch_add(&M.a_ended, 1);
	if (th_now_us() - t0 > ks->max_end_us)
		ks->max_end_us = th_now_us() - t0;
	switch (ek) {
	case END_DONE:
		M.done++;
		ks->done++;
		break;
	case END_ERROR:
		M.error++;
		ks->error++;
		mbx_count_error(&b);
		/* An error with no fault around it is the bridge's doing. */
		if (window_clean(clean, epoch) && !stop_when_moving) {
			char text[256];

			M.unexpected_errors++;
			mbx_reply_text(text, sizeof(text));
			failf("mailbox: seq %u (%s) ended in error %d (source "
			    "%u) with no fault injected; reply %.160s", seq,
			    ks->name, b.err, b.src, text);
		}
		break;
	case END_REJECTED:
		M.rejected++;
		ks->rejected++;
		if (window_clean(clean, epoch)) {
			M.unexpected_errors++;
			failf("mailbox: seq %u (%s) rejected (%d) with no fault "
			    "injected", seq, ks->name, b.err);
		}
		break;
	default:
		break;
	}
	if (ek == END_DONE || ek == END_ERROR) {
		M.have_end = true;
		M.end_seq = seq;
		M.end_elapsed = b.elapsed;
		M.end_state = b.state;
		/* Ends once: a moment later the block must read the same. */
		th_sleep_ms(20);
		if (mbx_read_block(&b) == 0 && (b.done != seq ||
		    b.state != M.end_state || b.elapsed != M.end_elapsed ||
		    b.ack != seq)) {
			M.duplicate++;
			atomic_fetch_add(&M.a_dup, 1);
			failf("mailbox: seq %u ended as state %u, 20 ms later "
			    "state %u done_seq %u elapsed %u (was %u)", seq,
			    M.end_state, b.state, b.done, b.elapsed,
			    M.end_elapsed);
			M.end_elapsed = b.elapsed;
		}
		if (ek == END_DONE || b.src == ES_ROBOT)
			mbx_check_reply_name(ks->cmdname);
	}
	return ek;
}

/* Runs action coil 300 + idx (a 0 -> 1 edge) and waits until its
   action.busy bit reads 0 again. */
static void
mbx_action(unsigned idx)
{
	bool clean = atomic_load(&g_healthy) != 0;
	unsigned epoch = atomic_load(&g_epoch);
	uint64_t deadline;
	uint16_t err[2];
	uint8_t bit = 1, failed = 0;

	if (mbc_coil_edge(&M.c, (int)(CO_ACTION + idx)) == -1)
		return;
	M.actions++;
	deadline = th_now_ms() + mbx_bound_ms(false);
	while (th_now_ms() < deadline && !atomic_load(&g_abort)) {
		if (mbc_read(&M.c, OP_RDI, (int)(DI_ACTION_BUSY + idx), 1,
		    &bit) == 0 && bit == 0)
			break;
		th_sleep_ms(10);
	}
	mbc_write_bit(&M.c, (int)(CO_ACTION + idx), 0);
	if (bit != 0) {
		M.actions_stuck++;
		failf("mailbox: action %u still busy after %u ms",
		    CO_ACTION + idx, mbx_bound_ms(false));
		return;
	}
	if (mbc_read(&M.c, OP_RDI, (int)(DI_ACTION_FAILED + idx), 1,
	    &failed) == -1 || mbc_read(&M.c, OP_RIR,
	    (int)(IR_ACTION_ERROR + 2 * idx), 2, err) == -1)
		return;
	if (!failed) {
		M.actions_ok++;
		return;
	}
	M.actions_failed++;
	if (window_clean(clean, epoch)) {
		M.actions_unexpected++;
		failf("mailbox: action coil %u failed with %d, no fault "
		    "injected", CO_ACTION + idx, (int)((uint32_t)err[0] << 16 |
		    err[1]));
	}
}

static void
mbx_joint_move(bool stop)
{
	const double *t = M.pose_b ? pose_b : pose_a;
	uint16_t p[26], regs[12];
	struct mbx_block b;
	double j[6], d;
	int i;

	memset(p, 0, sizeof(p));
	/* Map 2 layout (commands.md): relFlag, a pad, then the floats on
	   even addresses. */
	p[0] = 0;	/* relFlag: absolute */
	for (i = 0; i < 6; i++)
		th_put_f32(&p[2 + 2 * i], t[i]);
	th_put_f32(&p[14], 30.0);	/* speed, deg/s */
	th_put_f32(&p[16], 200.0);	/* accel */
	/* tol 0, executing_line_id 0 (the bridge assigns), no end_cond */
	if (mbx_run(stop ? K_MOVE_STOP : K_MOVE, C_JOINT_MOVE, p, 26, true,
	    stop, &b) != END_DONE)
		return;
	M.pose_b = !M.pose_b;
	if (stop)
		return;
	/* Done means the feed showed the motion finished: at the target. */
	if (mbc_read(&M.c, OP_RIR, IR_JOINTS, 12, regs) == -1)
		return;
	regs_to_joints(regs, j);
	M.motion_checked++;
	if (!joints_equal(j, t, 1e-3, &d)) {
		M.motion_bad++;
		failf("mailbox: joint_move seq %u done, joints %.4f %.4f %.4f "
		    "%.4f %.4f %.4f are %.4f from the target", M.seq, j[0],
		    j[1], j[2], j[3], j[4], j[5], d);
	}
}

static void
mbx_get_joint_pos(void)
{
	struct th_mock_state s1, s2;
	struct mbx_block b;
	uint16_t regs[12];
	double j[6], d;
	bool still;

	still = th_ctl_state(&M.ctl, &s1) == 0 && !s1.moving;
	if (mbx_run(K_JPOS, C_GET_JOINT_POS, NULL, 0, false, false, &b) !=
	    END_DONE)
		return;
	if (mbc_read(&M.c, OP_RIR, IR_CMD_RESULT, 12, regs) == -1)
		return;
	if (!still || th_ctl_state(&M.ctl, &s2) == -1 || s2.moving ||
	    !joints_equal(s1.joint, s2.joint, 1e-9, NULL))
		return;	/* it may have moved meanwhile: nothing to compare */
	regs_to_joints(regs, j);
	M.results_checked++;
	if (!joints_equal(j, s1.joint, 1e-3, &d)) {
		M.results_bad++;
		failf("mailbox: get_joint_pos seq %u returned %.4f %.4f %.4f "
		    "%.4f %.4f %.4f, the mock is %.4f away", M.seq, j[0], j[1],
		    j[2], j[3], j[4], j[5], d);
	}
}

static void
mbx_get_rapid_rate(void)
{
	struct mbx_block b;
	uint16_t regs[2];
	double v;

	if (mbx_run(K_RATE, C_GET_RAPID_RATE, NULL, 0, false, false, &b) !=
	    END_DONE)
		return;
	if (mbc_read(&M.c, OP_RIR, IR_CMD_RESULT, 2, regs) == -1)
		return;
	v = th_f32(regs);
	M.results_checked++;
	if (fabs(v - 1.0) > 1e-6) {
		M.results_bad++;
		failf("mailbox: get_rapid_rate seq %u returned %g, not 1",
		    M.seq, v);
	}
}

static void
mbx_set_dout(void)
{
	unsigned index = rng_range(&M.r, MBX_DOUT_BASE + 1,
	    MBX_DOUT_BASE + MBX_DOUT_N);	/* 1-based */
	/* type, index, value, a pad, submod (i32, even): map 2 */
	uint16_t p[6] = {0, (uint16_t)index, 0, 0, 0, 0};
	bool clean = atomic_load(&g_healthy) != 0;
	unsigned epoch = atomic_load(&g_epoch);
	struct mbx_block b;
	uint64_t deadline;
	uint8_t bit = 2;

	if (mbc_read(&M.c, OP_RC, (int)index - 1, 1, &bit) == -1)
		return;
	p[2] = !bit;
	if (mbx_run(K_DOUT, C_SET_DOUT, p, 6, false, false, &b) != END_DONE ||
	    !window_clean(clean, epoch))
		return;
	deadline = th_now_ms() + O.readback_ms;
	while (th_now_ms() < deadline) {
		if (mbc_read(&M.c, OP_RC, (int)index - 1, 1, &bit) == 0 &&
		    bit == p[2])
			break;
		th_sleep_ms(10);
	}
	if (!window_clean(clean, epoch))
		return;
	M.dout_checked++;
	if (bit != p[2]) {
		M.dout_bad++;
		failf("mailbox: set_digital_output %u -> %u done, coil %u "
		    "reads %u after %u ms", index, p[2], index - 1, bit,
		    O.readback_ms);
	}
}

/* Powers and enables the robot when the mock says it is not. */
static void
mbx_ensure_enabled(void)
{
	struct th_mock_state s;
	struct mbx_block b;

	if (th_ctl_state(&M.ctl, &s) == -1)
		return;
	if (!s.powered) {
		if (rng_next(&M.r) % 2)
			mbx_action(CO_POWER_ON - CO_ACTION);
		else
			mbx_run(K_POWER, C_POWER_ON, NULL, 0, false, false, &b);
	}
	if (!s.enabled) {
		if (rng_next(&M.r) % 2)
			mbx_action(CO_ENABLE - CO_ACTION);
		else
			mbx_run(K_ENABLE, C_ENABLE, NULL, 0, false, false, &b);
	}
}

static void *
mbx_main(void *arg)
{
	struct mbx_block b;
	unsigned w;

	(void)arg;
	while (running()) {
		if (!mbc_ensure(&M.c)) {
			th_sleep_ms(50);
			continue;
		}
		w = rng_range(&M.r, 0, 99);
		if (w < 30)
			mbx_get_joint_pos();
		else if (w < 45)
			mbx_get_rapid_rate();
		else if (w < 70) {
			mbx_ensure_enabled();
			mbx_joint_move(false);
		} else if (w < 74) {
			mbx_ensure_enabled();
			mbx_joint_move(true);
		} else if (w < 88)
			mbx_set_dout();
		else if (w < 91)
			mbx_run(K_POWER, C_POWER_ON, NULL, 0, false, false, &b);
		else if (w < 94)
			mbx_run(K_ENABLE, C_ENABLE, NULL, 0, false, false, &b);
		else if (w < 97)
			mbx_action(CO_POWER_ON - CO_ACTION);
		else
			mbx_action(CO_ENABLE - CO_ACTION);
		if (O.pace_ms > 0)
			th_sleep_ms(rng_range(&M.r, O.pace_ms, O.pace_ms * 4));
	}
	return NULL;
}

/* The client, the mock's control port, the CSV of every seq; -1 when one
   cannot be had. */
int
mbx_setup(void)
{
	if (client_open(&M.c, "mailbox", &M.ctl, "mailbox.csv", &M.csv,
	    "t_s,seq,command,end,state,error_source,error,ms") == -1)
		return -1;
	rng_seed(&M.r, O.seed + 1);
	M.k[K_JPOS].name = M.k[K_JPOS].cmdname = "get_joint_pos";
	M.k[K_RATE].name = M.k[K_RATE].cmdname = "get_rapid_rate";
	M.k[K_MOVE].name = M.k[K_MOVE].cmdname = "joint_move";
	M.k[K_MOVE_STOP].name = "joint_move+stop";
	M.k[K_MOVE_STOP].cmdname = "joint_move";
	M.k[K_DOUT].name = M.k[K_DOUT].cmdname = "set_digital_output";
	M.k[K_POWER].name = M.k[K_POWER].cmdname = "power_on";
	M.k[K_ENABLE].name = M.k[K_ENABLE].cmdname = "enable_robot";
	return 0;
}

/* Power and enable first, so that motions can run. */
void
mbx_power_enable(void)
{
	if (mbc_ensure(&M.c)) {
		mbx_action(CO_POWER_ON - CO_ACTION);
		mbx_action(CO_ENABLE - CO_ACTION);
	}
}

void
mbx_start(void)
{
	pthread_create(&M.th, NULL, mbx_main, NULL);
}

void
mbx_join(void)
{
	pthread_join(M.th, NULL);
	if (M.csv != NULL)
		fclose(M.csv);
	M.csv = NULL;
	th_ctl_close(&M.ctl);
}

struct mbc *
mbx_client(void)
{
	return &M.c;
}

/* The progress line's part. */
void
mbx_progress(char *buf, size_t len)
{
	snprintf(buf, len, "mailbox %llu submitted %llu ended %llu lost %llu "
	    "dup", (unsigned long long)atomic_load(&M.a_submitted),
	    (unsigned long long)atomic_load(&M.a_ended),
	    (unsigned long long)atomic_load(&M.a_lost),
	    (unsigned long long)atomic_load(&M.a_dup));
}

/* The mailbox's set_digital_output read-backs: checked, bad. */
void
mbx_dout(uint64_t *checked, uint64_t *bad)
{
	*checked = M.dout_checked;
	*bad = M.dout_bad;
}

/* The mailbox, per command, errors, results and actions lines; a run
   without a single command fails. */
void
mbx_report(void)
{
	unsigned k;

	printf("mailbox:   %llu submitted: %llu done, %llu error, %llu "
	    "rejected, %llu lost, %llu duplicate, %llu anomalies; "
	    "%llu errors with no fault\n",
	    (unsigned long long)M.submitted,
	    (unsigned long long)M.done, (unsigned long long)M.error,
	    (unsigned long long)M.rejected,
	    (unsigned long long)M.lost,
	    (unsigned long long)M.duplicate,
	    (unsigned long long)M.anomalies,
	    (unsigned long long)M.unexpected_errors);
	for (k = 0; k < K__N; k++)
		if (M.k[k].submitted > 0)
			printf("           %-20s %5llu: done %llu, error "
			    "%llu, rejected %llu, lost %llu; longest "
			    "%.0f ms\n", M.k[k].name,
			    (unsigned long long)M.k[k].submitted,
			    (unsigned long long)M.k[k].done,
			    (unsigned long long)M.k[k].error,
			    (unsigned long long)M.k[k].rejected,
			    (unsigned long long)M.k[k].lost,
			    (double)M.k[k].max_end_us / 1000.0);
	printf("           errors: robot %llu", (unsigned long long)
	    M.robot_errors);
	for (k = 1; k < 32; k++)
		if (M.err_by_code[k] > 0)
			printf(", %s %llu", err_name((int)(
			    BE_LINK_DOWN + k - 1)),
			    (unsigned long long)M.err_by_code[k]);
	if (M.err_by_code[0] > 0)
		printf(", other %llu",
		    (unsigned long long)M.err_by_code[0]);
	printf("\n           results checked %llu (bad %llu), reply "
	    "names checked %llu (wrong %llu), motions at target %llu "
	    "(off %llu)\n", (unsigned long long)M.results_checked,
	    (unsigned long long)M.results_bad,
	    (unsigned long long)M.names_checked,
	    (unsigned long long)M.names_bad,
	    (unsigned long long)M.motion_checked,
	    (unsigned long long)M.motion_bad);
	printf("actions:   %llu coil actions: %llu ok, %llu failed "
	    "(during faults), %llu stuck, %llu failed with no fault\n",
	    (unsigned long long)M.actions,
	    (unsigned long long)M.actions_ok,
	    (unsigned long long)M.actions_failed,
	    (unsigned long long)M.actions_stuck,
	    (unsigned long long)M.actions_unexpected);
}

/* Whether any command was submitted. */
bool
mbx_submitted_any(void)
{
	return M.submitted > 0;
}
