/*
 * robot_link.h: one TCP connection to the controller that stays up. It
 * connects with a timeout, frames what arrives into JSON objects, and
 * reconnects with exponential backoff and jitter when the link fails.
 * The command link and the feed link are each one of these.
 */
#ifndef JB_ROBOT_LINK_H
#define JB_ROBOT_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jsplit.h"

struct event_base;
struct evdns_base;
struct robot_link;

enum link_state {
	LINK_DISCONNECTED,	/* stopped, or not started */
	LINK_CONNECTING,
	LINK_UP,
	LINK_BACKOFF,		/* waiting before the next attempt */
};

const char *link_state_name(enum link_state s);

struct robot_link_opts {
	const char *name;	/* "command", "feed": for the log */
	const char *host;
	uint16_t port;
	unsigned connect_timeout_ms;
	unsigned backoff_min_ms;
	unsigned backoff_max_ms;
	size_t max_frame;
	const char *resync;	/* jsplit resync prefix, or NULL */
};

struct robot_link_cbs {
	void (*up)(struct robot_link *l, void *arg);
	/* The link went down (or a connect failed); why is for the log. */
	void (*down)(struct robot_link *l, const char *why, bool was_up,
	    void *arg);
	/* One JSON object arrived. Return false if the callback closed or
	   reset the link, so that no more frames are handed out. */
	bool (*frame)(struct robot_link *l, const char *frame, size_t len,
	    void *arg);
	/* Everything written so far has left the output buffer. */
	void (*drained)(struct robot_link *l, void *arg);
};

struct robot_link_stats {
	uint64_t connects;	/* connections established */
	uint64_t failures;	/* attempts that failed */
	uint64_t drops;		/* established links that went down */
	uint64_t bytes_in, bytes_out;
	struct jsplit_stats split;
};

struct robot_link *robot_link_new(struct event_base *base,
    struct evdns_base *dns, const struct robot_link_opts *o,
    const struct robot_link_cbs *cbs, void *arg);
void robot_link_free(struct robot_link *l);
/* Starts connecting (now) and keeps the link up until stopped. */
void robot_link_start(struct robot_link *l);
/* Closes the link and stays disconnected. */
void robot_link_stop(struct robot_link *l, const char *why);
/* Closes the link now and reconnects after the backoff. */
void robot_link_reset(struct robot_link *l, const char *why);
/* Changes timeouts and backoff bounds (reload); host/port stay. */
void robot_link_set_timing(struct robot_link *l, unsigned connect_timeout_ms,
    unsigned backoff_min_ms, unsigned backoff_max_ms);
/* Queues bytes for the controller; -1 when the link is not up. */
int robot_link_send(struct robot_link *l, const void *data, size_t len);
enum link_state robot_link_state(const struct robot_link *l);
const struct robot_link_stats *robot_link_stats(const struct robot_link *l);
/* The next backoff delay for a given number of failures (for tests). */
unsigned robot_link_backoff_ms(unsigned min_ms, unsigned max_ms,
    unsigned failures, uint32_t rnd);

#endif
