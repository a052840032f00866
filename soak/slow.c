/*
 * slow.c: the clients that misbehave on purpose, over raw Modbus frames:
 * the slow client (byte by byte, stalls mid-frame, pipelines), the
 * slowloris share (connections from other loopback addresses that never
 * finish a request, more from one host than the cap) and the malformed
 * client (garbage, broken MBAP headers, bad PDUs, reconnects). None of
 * the well-behaved clients may notice.
 */
#include "soak_int.h"

/* ---- raw Modbus frames ---------------------------------------------------- */

static size_t
adu_read_req(uint8_t *b, uint16_t tid, uint8_t unit, uint8_t fc,
    uint16_t addr, uint16_t qty)
{
	b[0] = (uint8_t)(tid >> 8);
	b[1] = (uint8_t)tid;
	b[2] = 0;
	b[3] = 0;
	b[4] = 0;
	b[5] = 6;
	b[6] = unit;
	b[7] = fc;
	b[8] = (uint8_t)(addr >> 8);
	b[9] = (uint8_t)addr;
	b[10] = (uint8_t)(qty >> 8);
	b[11] = (uint8_t)qty;
	return 12;
}

/*
 * Reads one MBAP frame, byte by byte when slow (a pause of gap_ms
 * between bytes). Returns its length, 0 on EOF, -1 on timeout or error.
 */
static int
adu_read(int fd, uint8_t *b, size_t cap, int timeout_ms, bool slow,
    unsigned gap_ms)
{
	uint64_t deadline = th_now_ms() + (uint64_t)timeout_ms;
	size_t have = 0, need = 7;
	ssize_t r;
	int left;

	while (have < need) {
		if (th_now_ms() >= deadline)
			return -1;
		left = (int)(deadline - th_now_ms());
		if (th_readable(fd, left) <= 0)
			return -1;
		r = recv(fd, b + have, slow ? 1 : need - have, 0);
		if (r == 0)
			return 0;
		if (r < 0) {
			if (errno == EINTR)
				continue;
			return errno == ECONNRESET ? 0 : -1;
		}
		have += (size_t)r;
		if (have == 7) {
			need = 6u + ((size_t)b[4] << 8 | b[5]);
			if (need > cap || need < 8)
				return -1;
		}
		if (slow && gap_ms > 0)
			th_sleep_ms(gap_ms);
	}
	return (int)have;
}

/* Whether the peer closes the connection within timeout_ms. */
static bool
peer_closes(int fd, int timeout_ms)
{
	uint64_t deadline = th_now_ms() + (uint64_t)timeout_ms;
	uint8_t buf[512];
	ssize_t r;

	while (th_now_ms() < deadline) {
		if (th_readable(fd, (int)(deadline - th_now_ms())) <= 0)
			return false;
		r = recv(fd, buf, sizeof(buf), 0);
		if (r == 0 || (r < 0 && errno == ECONNRESET))
			return true;
		if (r < 0 && errno != EINTR)
			return true;
	}
	return false;
}

struct rawstats {
	uint64_t answered, bad, late, connections, max_us, idle_closed;
	uint64_t idle_after_hup;	/* closed late: a reload restarted it */
	uint64_t closed_ok, not_closed, exceptions_ok, truncated, garbage;
	uint64_t refused;
};

/* Checks a response to an FC 4 read of qty registers. */
static bool
adu_ok_read(const uint8_t *b, int len, uint16_t tid, uint16_t qty)
{
	return len == 9 + 2 * qty && b[0] == (uint8_t)(tid >> 8) &&
	    b[1] == (uint8_t)tid && b[2] == 0 && b[3] == 0 && b[7] == 4 &&
	    b[8] == 2 * qty;
}

/* ---- the slow client ----------------------------------------------------- */

static struct slow {
	pthread_t th;
	struct rng r;
	struct rawstats st;
} S;

static void
slow_account(uint64_t t0, bool ok, const char *what)
{
	uint64_t dt = th_now_us() - t0;

	if (!ok) {
		S.st.bad++;
		failf("slow client: %s: no valid response", what);
		return;
	}
	S.st.answered++;
	if (dt > S.st.max_us)
		S.st.max_us = dt;
	if (dt > (uint64_t)O.latency_ms * 1000u) {
		S.st.late++;
		failf("slow client: %s: first response byte after %.1f ms",
		    what, (double)dt / 1000.0);
	}
}

static void *
slow_main(void *arg)
{
	uint8_t req[12 * 20], rsp[300];
	uint16_t tid = 1;
	uint64_t t0;
	int fd = -1, len, i, k, mode;
	size_t n;

	(void)arg;
	while (running()) {
		if (fd == -1) {
			fd = th_connect_from(NULL, g_mb_port, 2000);
			if (fd == -1) {
				th_sleep_ms(100);
				continue;
			}
			S.st.connections++;
		}
		mode = (int)(rng_next(&S.r) % 3);
		if (rng_next(&S.r) % 40 == 0 &&
		    th_now_ms() + 20000 < atomic_load(&g_t_end_ms)) {
			/* Stall mid-frame past modbus.frame_timeout_ms (5 s)
			   and idle_timeout_s (10): the bridge must drop us,
			   nobody else may notice. */
			uint64_t t_stall = th_now_ms(), due;
			bool closed = false;

			n = adu_read_req(req, ++tid, 1, 4, 0, 10);
			if (th_send_all(fd, req, 5) == -1)
				goto reconnect;
			/* A reload restarts every client's idle clock (see
			   README): the bound counts from the last SIGHUP. */
			for (;;) {
				due = atomic_load(&g_hup_ms) > t_stall ?
				    atomic_load(&g_hup_ms) : t_stall;
				due += 10000 + 4000;
				if (th_now_ms() >= due)
					break;
				if (peer_closes(fd, 500)) {
					closed = true;
					break;
				}
			}
			if (closed) {
				S.st.idle_closed++;
				if (th_now_ms() - t_stall > 14000)
					S.st.idle_after_hup++;
			} else if (running()) {
				S.st.bad++;
				failf("slow client: stalled mid-frame for %.1f s, "
				    "not closed (idle timeout 10 s)",
				    (double)(th_now_ms() - t_stall) / 1000.0);
			}
			goto reconnect;
		}
		if (mode == 0) {	/* byte by byte both ways */
			n = adu_read_req(req, ++tid, 1, 4, 0, 10);
			for (i = 0; i < (int)n && running(); i++) {
				if (th_send_all(fd, req + i, 1) == -1)
					break;
				th_sleep_ms(rng_range(&S.r, 5, 60));
			}
			if (i < (int)n)
				goto reconnect;
			t0 = th_now_us();
			k = th_readable(fd, 5000);
			slow_account(t0, k == 1, "byte by byte");
			len = adu_read(fd, rsp, sizeof(rsp), 5000, true, 2);
			if (!adu_ok_read(rsp, len, tid, 10)) {
				S.st.bad++;
				failf("slow client: byte-by-byte response bad "
				    "(%d bytes)", len);
				goto reconnect;
			}
		} else if (mode == 1) {	/* stall mid-frame */
			n = adu_read_req(req, ++tid, 1, 4, 7000, 10);
			k = (int)rng_range(&S.r, 1, 11);
			if (th_send_all(fd, req, (size_t)k) == -1)
				goto reconnect;
			th_sleep_ms(rng_range(&S.r, 500, 3000));
			if (th_send_all(fd, req + k, n - (size_t)k) == -1)
				goto reconnect;
			t0 = th_now_us();
			len = adu_read(fd, rsp, sizeof(rsp), 5000, false, 0);
			slow_account(t0, adu_ok_read(rsp, len, tid, 10),
			    "stalled mid-frame");
			if (!adu_ok_read(rsp, len, tid, 10))
				goto reconnect;
		} else {	/* pipeline 20 requests, read them later */
			uint16_t first = (uint16_t)(tid + 1);

			for (i = 0; i < 20; i++)
				adu_read_req(req + 12 * i, ++tid, 1, 4,
				    (uint16_t)(i * 50), 100);
			if (th_send_all(fd, req, sizeof(req)) == -1)
				goto reconnect;
			th_sleep_ms(rng_range(&S.r, 200, 2000));
			for (i = 0; i < 20; i++) {
				t0 = th_now_us();
				len = adu_read(fd, rsp, sizeof(rsp), 5000, false,
				    0);
				if (!adu_ok_read(rsp, len,
				    (uint16_t)(first + i), 100)) {
					S.st.bad++;
					failf("slow client: pipelined response "
					    "%d bad (%d bytes)", i, len);
					goto reconnect;
				}
				slow_account(t0, true, "pipelined");
			}
		}
		th_sleep_ms(rng_range(&S.r, 50, 300));
		continue;
reconnect:
		close(fd);
		fd = -1;
	}
	if (fd != -1)
		close(fd);
	return NULL;
}

/* ---- the slowloris share ---------------------------------------------------- */

/*
 * LORIS_HOSTS[i] opens LORIS_CONNS[i] connections. The first tries more
 * than modbus.max_clients_per_host (LORIS_CAP), so that the cap refuses
 * some; together they stay below max_clients with the good clients, so
 * that a good client is never evicted (eviction has its own tests).
 */
static const char *const loris_hosts[] = {"127.0.0.2", "127.0.0.3"};
static const unsigned loris_conns[] = {LORIS_CAP + 4, LORIS_N - LORIS_CAP - 4};
#define LORIS_GAP_MS	400	/* one byte this often */

static struct loris {
	pthread_t th;
	struct rng r;
	uint64_t connects, closed, bytes;
} L;

static void *
loris_main(void *arg)
{
	/* The attack: a header announcing 254 bytes, then a byte
	   at a time (the frame would take 100 s at this pace). */
	static const uint8_t hdr[7] = {0, 1, 0, 0, 0, 0xfe, 1};
	static const uint8_t zero;
	struct {
		int fd;
		const char *src;
		unsigned sent;
		uint64_t next_ms;
	} c[LORIS_N];
	size_t i, h, k = 0;
	uint64_t now;

	(void)arg;
	for (h = 0; h < sizeof(loris_conns) / sizeof(loris_conns[0]); h++)
		for (i = 0; i < loris_conns[h]; i++, k++) {
			c[k].fd = -1;
			c[k].src = loris_hosts[h];
			/* Staggered, so that the daemon's descriptor count
			   does not swing with the frame timeouts. */
			c[k].next_ms = th_now_ms() + rng_range(&L.r, 0,
			    LORIS_FRAME_MS);
		}
	while (running()) {
		now = th_now_ms();
		for (k = 0; k < LORIS_N; k++) {
			if (c[k].fd != -1 && th_readable(c[k].fd, 0) == 1) {
				uint8_t junk[64];

				if (recv(c[k].fd, junk, sizeof(junk),
				    MSG_DONTWAIT) <= 0) {
					/* Closed: refused by the cap, or
					   the frame timeout. */
					L.closed++;
					close(c[k].fd);
					c[k].fd = -1;
					c[k].next_ms = now + rng_range(&L.r, 50,
					    300);
				}
			}
			if (now < c[k].next_ms)
				continue;
			if (c[k].fd == -1) {
				c[k].fd = th_connect_from(c[k].src, g_mb_port,
				    1000);
				c[k].sent = 0;
				if (c[k].fd == -1) {
					c[k].next_ms = now + 200;
					continue;
				}
				L.connects++;
			}
			if (send(c[k].fd, c[k].sent < sizeof(hdr) ?
			    hdr + c[k].sent : &zero, 1, MSG_NOSIGNAL) == 1) {
				c[k].sent++;
				L.bytes++;
			}
			c[k].next_ms = now + LORIS_GAP_MS;
		}
		th_sleep_ms(20);
	}
	for (k = 0; k < LORIS_N; k++)
		if (c[k].fd != -1)
			close(c[k].fd);
	return NULL;
}

/* ---- the malformed client -------------------------------------------------- */

static struct bad {
	pthread_t th;
	struct rng r;
	struct rawstats st;
} B;

/* Sends a well-formed FC 4 request on fd and checks its answer. */
static bool
bad_still_serves(int fd, uint16_t tid)
{
	uint8_t req[12], rsp[64];
	int len;

	adu_read_req(req, tid, 1, 4, 0, 4);
	if (th_send_all(fd, req, 12) == -1)
		return false;
	len = adu_read(fd, rsp, sizeof(rsp), (int)O.latency_ms, false, 0);
	if (!adu_ok_read(rsp, len, tid, 4))
		return false;
	B.st.answered++;
	return true;
}

/* Sends req and expects exception exc to function fc. */
static void
bad_expect_exception(int fd, const uint8_t *req, size_t n, uint8_t fc,
    uint8_t exc, const char *what)
{
	uint8_t rsp[64];
	uint64_t t0 = th_now_us();
	int len;

	if (th_send_all(fd, req, n) == -1) {
		B.st.bad++;
		failf("malformed client: %s: send failed", what);
		return;
	}
	len = adu_read(fd, rsp, sizeof(rsp), (int)O.latency_ms, false, 0);
	if (len == 9 && rsp[0] == req[0] && rsp[1] == req[1] &&
	    rsp[7] == (fc | 0x80) && rsp[8] == exc) {
		B.st.exceptions_ok++;
		B.st.answered++;
		if (th_now_us() - t0 > B.st.max_us)
			B.st.max_us = th_now_us() - t0;
		if (!bad_still_serves(fd, (uint16_t)((req[0] << 8 | req[1]) +
		    1))) {
			B.st.bad++;
			failf("malformed client: %s: no answer to a good "
			    "request after the exception", what);
		}
		return;
	}
	B.st.bad++;
	failf("malformed client: %s: expected exception %u to FC %u, got "
	    "%d bytes (fc %u code %u)", what, exc, fc, len, len > 7 ? rsp[7] : 0,
	    len > 8 ? rsp[8] : 0);
}

static void
bad_expect_close(int fd, const char *what)
{
	if (peer_closes(fd, 2000))
		B.st.closed_ok++;
	else {
		B.st.not_closed++;
		failf("malformed client: %s: connection not closed", what);
	}
}

static void *
bad_main(void *arg)
{
	uint8_t buf[600];
	uint16_t tid;
	size_t n, i;
	int fd, kind;

	(void)arg;
	while (running()) {
		fd = th_connect_from(NULL, g_mb_port, 2000);
		if (fd == -1) {
			B.st.refused++;
			th_sleep_ms(100);
			continue;
		}
		B.st.connections++;
		tid = (uint16_t)rng_next(&B.r);
		kind = (int)(rng_next(&B.r) % 10);
		switch (kind) {
		case 0:	/* random bytes */
			n = rng_range(&B.r, 20, sizeof(buf));
			for (i = 0; i < n; i++)
				buf[i] = (uint8_t)rng_next(&B.r);
			buf[2] = (uint8_t)(buf[2] | 1);	/* not protocol 0 */
			th_send_all(fd, buf, n);
			B.st.garbage++;
			bad_expect_close(fd, "random bytes");
			break;
		case 1:	/* protocol identifier not 0 */
			adu_read_req(buf, tid, 1, 4, 0, 10);
			buf[2] = 0x12;
			buf[3] = 0x34;
			th_send_all(fd, buf, 12);
			bad_expect_close(fd, "protocol id 0x1234");
			break;
		case 2:	/* MBAP length out of range */
			adu_read_req(buf, tid, 1, 4, 0, 10);
			n = rng_range(&B.r, 0, 3);
			buf[4] = n == 0 ? 0 : n == 1 ? 0 : n == 2 ? 0x01 : 0xff;
			buf[5] = n == 0 ? 0 : n == 1 ? 1 : n == 2 ? 0x00 : 0xff;
			th_send_all(fd, buf, 12);
			bad_expect_close(fd, "MBAP length out of range");
			break;
		case 3:	/* a frame cut short, then gone */
			adu_read_req(buf, tid, 1, 4, 0, 10);
			buf[5] = 200;
			th_send_all(fd, buf, rng_range(&B.r, 1, 12));
			B.st.truncated++;
			break;
		case 4:	/* unknown function */
			adu_read_req(buf, tid, 1, 0x2B, 0, 0);
			buf[5] = 2;
			bad_expect_exception(fd, buf, 8, 0x2B, 1,
			    "unknown function 0x2B");
			break;
		case 5:	/* quantity 0 */
			adu_read_req(buf, tid, 1, 3, 0, 0);
			bad_expect_exception(fd, buf, 12, 3, 3, "FC 3 qty 0");
			break;
		case 6:	/* quantity above the limit */
			adu_read_req(buf, tid, 1, 4, 0, 126);
			bad_expect_exception(fd, buf, 12, 4, 3, "FC 4 qty 126");
			break;
		case 7:	/* past the end of the table */
			adu_read_req(buf, tid, 1, 4, 11995, 10);
			bad_expect_exception(fd, buf, 12, 4, 2,
			    "FC 4 past the table");
			break;
		case 8:	/* a write to a read-only row */
			adu_read_req(buf, tid, 1, 6, 0, 0);
			buf[7] = 6;
			buf[8] = 0x10;	/* holding 4096 lies in a hole */
			buf[9] = 0x00;
			bad_expect_exception(fd, buf, 12, 6, 2,
			    "FC 6 to a hole");
			break;
		default: /* connect and leave */
			break;
		}
		close(fd);
		th_sleep_ms(rng_range(&B.r, 10, 100));
	}
	return NULL;
}

/* ---- the three together --------------------------------------------------- */

void
slow_start(void)
{
	rng_seed(&S.r, O.seed + 3);
	rng_seed(&B.r, O.seed + 4);
	rng_seed(&L.r, O.seed + 5);
	pthread_create(&S.th, NULL, slow_main, NULL);
	pthread_create(&B.th, NULL, bad_main, NULL);
	pthread_create(&L.th, NULL, loris_main, NULL);
}

void
slow_join(void)
{
	pthread_join(S.th, NULL);
	pthread_join(B.th, NULL);
	pthread_join(L.th, NULL);
}

/* Requests answered to the slow and to the malformed client. */
void
slow_answered(uint64_t *slow, uint64_t *bad)
{
	*slow = S.st.answered;
	*bad = B.st.answered;
}

/*
 * The slow, malformed and slowloris lines; lreg holds the daemon's
 * evictions, frame timeouts and host refusals (u32 each). A run long
 * enough must have hit both limits, and never evicted anyone.
 */
void
slow_report(const uint16_t lreg[6], bool check)
{
	unsigned long ev = (unsigned long)lreg[0] << 16 | lreg[1];
	unsigned long ft = (unsigned long)lreg[2] << 16 | lreg[3];
	unsigned long hr = (unsigned long)lreg[4] << 16 | lreg[5];

	printf("slow:      %llu connections, %llu answered (max first "
	    "byte %.1f ms), %llu bad, %llu late, %llu dropped for "
	    "idling mid-frame (%llu only after a reload restarted the "
	    "idle clock)\n", (unsigned long long)S.st.connections,
	    (unsigned long long)S.st.answered,
	    (double)S.st.max_us / 1000.0,
	    (unsigned long long)S.st.bad,
	    (unsigned long long)S.st.late,
	    (unsigned long long)S.st.idle_closed,
	    (unsigned long long)S.st.idle_after_hup);
	printf("malformed: %llu connections: %llu closed as expected, "
	    "%llu not closed, %llu exceptions as expected, %llu bad, "
	    "%llu garbage, %llu cut short, %llu refused\n",
	    (unsigned long long)B.st.connections,
	    (unsigned long long)B.st.closed_ok,
	    (unsigned long long)B.st.not_closed,
	    (unsigned long long)B.st.exceptions_ok,
	    (unsigned long long)B.st.bad,
	    (unsigned long long)B.st.garbage,
	    (unsigned long long)B.st.truncated,
	    (unsigned long long)B.st.refused);
	printf("slowloris: %llu connections from %zu hosts (%u "
	    "at once, cap %u a host), %llu bytes, %llu closed; "
	    "daemon counted %lu frame timeouts, %lu host cap "
	    "refusals, %lu evictions\n",
	    (unsigned long long)L.connects,
	    sizeof(loris_hosts) / sizeof(loris_hosts[0]),
	    LORIS_N, LORIS_CAP, (unsigned long long)L.bytes,
	    (unsigned long long)L.closed, ft, hr, ev);
	if (!check)
		return;
	if (ft == 0)
		failf("slowloris: no frame timeout in %u s", O.seconds);
	if (hr == 0)
		failf("slowloris: no host cap refusal");
	if (ev != 0)
		failf("slowloris: %lu evictions, the table should never fill",
		    ev);
}
