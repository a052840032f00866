/*
 * robot_link.c: a TCP client to the controller that keeps itself up.
 *
 * States: DISCONNECTED -> CONNECTING -> UP; a failure in CONNECTING or UP
 * goes to BACKOFF, whose timer leads back to CONNECTING. Every transition
 * happens in robot_link_set_state(), which logs it once.
 */
#include <sys/socket.h>

#include <netinet/in.h>
#include <netinet/tcp.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include <event2/buffer.h>
#include <event2/bufferevent.h>
#include <event2/dns.h>
#include <event2/event.h>
#include <event2/util.h>

#include "clock.h"
#include "log.h"
#include "robot_link.h"

/* A link that stayed up this long starts its next backoff from the floor. */
#define LINK_STABLE_MS 5000
/* One recv() takes a whole feed frame (8-9 KB) and then some. */
#define LINK_RECV_BUF 32768

struct robot_link {
	struct event_base *base;
	struct evdns_base *dns;
	char name[16];
	char host[256];
	uint16_t port;
	unsigned connect_timeout_ms, backoff_min_ms, backoff_max_ms;

	enum link_state state;
	struct bufferevent *bev;	/* connect, writes, write errors */
	struct event *rd_ev;		/* reads, once up: see robot_link_recv_cb */
	char *rbuf;			/* LINK_RECV_BUF bytes */
	struct event *timer;		/* connect timeout or backoff */
	struct jsplit js;
	unsigned failures;		/* consecutive, for the backoff */
	uint64_t up_since_ms;
	unsigned generation;		/* bumped on every close */

	struct robot_link_cbs cbs;
	void *arg;
	struct robot_link_stats st;
	struct log_ratelimit rl_fail;
};

const char *
link_state_name(enum link_state s)
{
	switch (s) {
	case LINK_DISCONNECTED:
		return "disconnected";
	case LINK_CONNECTING:
		return "connecting";
	case LINK_UP:
		return "up";
	case LINK_BACKOFF:
		return "backoff";
	}
	return "?";
}

unsigned
robot_link_backoff_ms(unsigned min_ms, unsigned max_ms, unsigned failures,
    uint32_t rnd)
{
	uint64_t d = min_ms;
	unsigned i, jitter;

	for (i = 1; i < failures && d < max_ms; i++)
		d *= 2;
	if (d > max_ms)
		d = max_ms;
	/* +-20% so that many bridges do not reconnect in step. */
	jitter = (unsigned)(d / 5);
	if (jitter > 0)
		d = d - jitter + (rnd % (2u * jitter + 1u));
	return (unsigned)d;
}

static void
robot_link_set_state(struct robot_link *l, enum link_state s)
{
	if (l->state == s)
		return;
	log_debug("robot %s link: %s -> %s", l->name,
	    link_state_name(l->state), link_state_name(s));
	l->state = s;
}

static void
robot_link_arm_timer(struct robot_link *l, unsigned ms)
{
	struct timeval tv = {(time_t)(ms / 1000),
	    (suseconds_t)((ms % 1000) * 1000)};

	evtimer_add(l->timer, &tv);
}

/* Frees the connection; the state is the caller's to set. */
static void
robot_link_close(struct robot_link *l)
{
	evtimer_del(l->timer);
	if (l->rd_ev != NULL) {
		event_free(l->rd_ev);
		l->rd_ev = NULL;
	}
	if (l->bev != NULL) {
		bufferevent_free(l->bev);
		l->bev = NULL;
	}
	jsplit_reset(&l->js);
	l->generation++;
}

/* Closes and schedules the next attempt; tells the owner why. */
static void
robot_link_fail(struct robot_link *l, const char *why)
{
	bool was_up = l->state == LINK_UP;
	unsigned delay;

	if (was_up) {
		l->st.drops++;
		if (now_ms() - l->up_since_ms >= LINK_STABLE_MS)
			l->failures = 0;
		log_warnx("robot %s link to %s:%u lost: %s", l->name, l->host,
		    l->port, why);
	} else {
		l->st.failures++;
		log_limited(&l->rl_fail, LOG_LVL_WARN, "robot %s link: cannot "
		    "connect to %s:%u: %s", l->name, l->host, l->port, why);
	}
	robot_link_close(l);
	l->failures++;
	delay = robot_link_backoff_ms(l->backoff_min_ms, l->backoff_max_ms,
	    l->failures, (uint32_t)random());
	log_info("robot %s link: attempt %u in %u ms", l->name,
	    l->failures + 1, delay);
	robot_link_set_state(l, LINK_BACKOFF);
	robot_link_arm_timer(l, delay);
	if (l->cbs.down != NULL)
		l->cbs.down(l, why, was_up, l->arg);
}

static bool
robot_link_frame_cb(const char *frame, size_t len, void *arg)
{
	struct robot_link *l = arg;
	unsigned gen = l->generation;

	if (l->cbs.frame == NULL)
		return true;
	return l->cbs.frame(l, frame, len, l->arg) && gen == l->generation;
}

static void
robot_link_read_cb(struct bufferevent *bev, void *arg)
{
	struct robot_link *l = arg;
	struct evbuffer *in = bufferevent_get_input(bev);
	struct evbuffer_iovec v[4];
	int n, i;

	while (evbuffer_get_length(in) > 0) {
		n = evbuffer_peek(in, -1, NULL, v, 4);
		if (n > 4)
			n = 4;
		for (i = 0; i < n; i++) {
			size_t len = v[i].iov_len;

			l->st.bytes_in += len;
			if (jsplit_feed(&l->js, v[i].iov_base, len,
			    robot_link_frame_cb, l) == JSPLIT_STOPPED)
				return;	/* the owner closed or reset us */
			l->st.split = l->js.st;
			evbuffer_drain(in, len);
		}
	}
	l->st.split = l->js.st;
}

/*
 * Reads once the link is up: one recv() into a buffer of the link's own,
 * split in place. The bufferevent's read path costs an ioctl(FIONREAD)
 * and a readv per read and reads at most 4096 bytes, so a feed frame of
 * 8-9 KB took three wakeups and six system calls; this takes one of each.
 */
static void
robot_link_recv_cb(evutil_socket_t fd, short what, void *arg)
{
	struct robot_link *l = arg;
	char why[320];
	ssize_t n;

	(void)what;
	n = recv(fd, l->rbuf, LINK_RECV_BUF, 0);
	if (n > 0) {
		l->st.bytes_in += (uint64_t)n;
		if (jsplit_feed(&l->js, l->rbuf, (size_t)n, robot_link_frame_cb,
		    l) == JSPLIT_STOPPED)
			return;	/* the owner closed or reset us */
		l->st.split = l->js.st;
		return;
	}
	if (n == 0) {
		robot_link_fail(l, "connection closed by the controller");
		return;
	}
	if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
		return;
	snprintf(why, sizeof(why), "%s", strerror(errno));
	robot_link_fail(l, why);
}

/* From the bufferevent's reading to robot_link_recv_cb. */
static void
robot_link_take_reads(struct robot_link *l)
{
	evutil_socket_t fd = bufferevent_getfd(l->bev);

	bufferevent_disable(l->bev, EV_READ);
	l->rd_ev = event_new(l->base, fd, EV_READ | EV_PERSIST,
	    robot_link_recv_cb, l);
	if (l->rd_ev == NULL || event_add(l->rd_ev, NULL) == -1) {
		/* Out of memory: the bufferevent reads, as it can. */
		if (l->rd_ev != NULL)
			event_free(l->rd_ev);
		l->rd_ev = NULL;
		bufferevent_enable(l->bev, EV_READ);
	}
}

static void
robot_link_write_cb(struct bufferevent *bev, void *arg)
{
	struct robot_link *l = arg;

	(void)bev;
	if (l->cbs.drained != NULL)
		l->cbs.drained(l, l->arg);
}

/* Keepalive, so that a robot that vanished is noticed within seconds. */
static void
robot_link_tune_socket(evutil_socket_t fd)
{
	int one = 1, idle = 5, intvl = 2, cnt = 3;

	setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
	setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &one, sizeof(one));
	setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle, sizeof(idle));
	setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &intvl, sizeof(intvl));
	setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &cnt, sizeof(cnt));
}

static void
robot_link_event_cb(struct bufferevent *bev, short what, void *arg)
{
	struct robot_link *l = arg;
	char why[320];
	int err;

	if (what & BEV_EVENT_CONNECTED) {
		evtimer_del(l->timer);
		robot_link_tune_socket(bufferevent_getfd(bev));
		robot_link_take_reads(l);
		l->up_since_ms = now_ms();
		l->st.connects++;
		robot_link_set_state(l, LINK_UP);
		if (l->failures > 0)
			log_notice("robot %s link to %s:%u up again (attempt "
			    "%u)", l->name, l->host, l->port, l->failures + 1);
		else
			log_notice("robot %s link to %s:%u up", l->name, l->host,
			    l->port);
		l->rl_fail.used = false;
		l->rl_fail.suppressed = 0;
		if (l->cbs.up != NULL)
			l->cbs.up(l, l->arg);
		return;
	}
	if (what & BEV_EVENT_EOF)
		snprintf(why, sizeof(why), "connection closed by the controller");
	else if ((err = bufferevent_socket_get_dns_error(bev)) != 0)
		snprintf(why, sizeof(why), "cannot resolve %s: %s", l->host,
		    evutil_gai_strerror(err));
	else if (what & BEV_EVENT_TIMEOUT)
		snprintf(why, sizeof(why), "timeout");
	else
		snprintf(why, sizeof(why), "%s",
		    evutil_socket_error_to_string(EVUTIL_SOCKET_ERROR()));
	robot_link_fail(l, why);
}

/* Starts one connection attempt. */
static void
robot_link_connect(struct robot_link *l)
{
	robot_link_close(l);
	robot_link_set_state(l, LINK_CONNECTING);
	l->bev = bufferevent_socket_new(l->base, -1, BEV_OPT_CLOSE_ON_FREE);
	if (l->bev == NULL) {
		robot_link_fail(l, "cannot create a socket");
		return;
	}
	bufferevent_setcb(l->bev, robot_link_read_cb, robot_link_write_cb,
	    robot_link_event_cb, l);
	bufferevent_enable(l->bev, EV_READ | EV_WRITE);
	robot_link_arm_timer(l, l->connect_timeout_ms);
	/* Numeric hosts resolve at once; names go through evdns. */
	if (bufferevent_socket_connect_hostname(l->bev, l->dns, AF_UNSPEC,
	    l->host, l->port) == -1 && l->state == LINK_CONNECTING &&
	    l->bev != NULL)
		robot_link_fail(l, "connect failed");
}

static void
robot_link_timer_cb(evutil_socket_t fd, short what, void *arg)
{
	struct robot_link *l = arg;

	(void)fd;
	(void)what;
	if (l->state == LINK_CONNECTING)
		robot_link_fail(l, "connect timeout");
	else if (l->state == LINK_BACKOFF)
		robot_link_connect(l);
}

struct robot_link *
robot_link_new(struct event_base *base, struct evdns_base *dns,
    const struct robot_link_opts *o, const struct robot_link_cbs *cbs,
    void *arg)
{
	struct robot_link *l = calloc(1, sizeof(*l));

	if (l == NULL)
		return NULL;
	l->base = base;
	l->dns = dns;
	snprintf(l->name, sizeof(l->name), "%s", o->name);
	snprintf(l->host, sizeof(l->host), "%s", o->host);
	l->port = o->port;
	l->connect_timeout_ms = o->connect_timeout_ms;
	l->backoff_min_ms = o->backoff_min_ms;
	l->backoff_max_ms = o->backoff_max_ms;
	l->cbs = *cbs;
	l->arg = arg;
	l->rl_fail.interval_ms = 60000;
	jsplit_init(&l->js, o->max_frame);
	jsplit_set_resync(&l->js, o->resync);
	l->rbuf = malloc(LINK_RECV_BUF);
	l->timer = evtimer_new(base, robot_link_timer_cb, l);
	if (l->timer == NULL || l->rbuf == NULL) {
		if (l->timer != NULL)
			event_free(l->timer);
		free(l->rbuf);
		free(l);
		return NULL;
	}
	return l;
}

void
robot_link_free(struct robot_link *l)
{
	if (l == NULL)
		return;
	robot_link_close(l);
	event_free(l->timer);
	jsplit_free(&l->js);
	free(l->rbuf);
	free(l);
}

void
robot_link_start(struct robot_link *l)
{
	l->failures = 0;
	robot_link_connect(l);
}

void
robot_link_stop(struct robot_link *l, const char *why)
{
	bool was_up = l->state == LINK_UP;

	if (l->state == LINK_DISCONNECTED)
		return;
	log_info("robot %s link stopped: %s", l->name, why);
	robot_link_close(l);
	robot_link_set_state(l, LINK_DISCONNECTED);
	if (l->cbs.down != NULL)
		l->cbs.down(l, why, was_up, l->arg);
}

void
robot_link_reset(struct robot_link *l, const char *why)
{
	if (l->state == LINK_DISCONNECTED)
		return;
	robot_link_fail(l, why);
}

void
robot_link_set_timing(struct robot_link *l, unsigned connect_timeout_ms,
    unsigned backoff_min_ms, unsigned backoff_max_ms)
{
	l->connect_timeout_ms = connect_timeout_ms;
	l->backoff_min_ms = backoff_min_ms;
	l->backoff_max_ms = backoff_max_ms;
}

int
robot_link_send(struct robot_link *l, const void *data, size_t len)
{
	if (l->state != LINK_UP || l->bev == NULL)
		return -1;
	if (bufferevent_write(l->bev, data, len) == -1)
		return -1;
	l->st.bytes_out += len;
	return 0;
}

enum link_state
robot_link_state(const struct robot_link *l)
{
	return l->state;
}

const struct robot_link_stats *
robot_link_stats(const struct robot_link *l)
{
	return &l->st;
}

