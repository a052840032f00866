/*
 * mb_server.h: the Modbus TCP server's sockets. Accepts clients with
 * libevent, applies the allow and read-only lists and the client limit,
 * frames requests by their MBAP header, and hands each whole request to
 * the engine. Never blocks: a half-sent frame waits in its client's buffer.
 */
#ifndef JB_MB_SERVER_H
#define JB_MB_SERVER_H

#include <stdbool.h>
#include <stdint.h>

#include "acl.h"

struct event_base;
struct mb_engine;
struct mb_server;

struct mb_server_opts {
	const char *listen;		/* IPv4 or IPv6 address */
	uint16_t port;			/* 0 picks a free port (tests) */
	unsigned max_clients;
	unsigned idle_timeout_s;
	const struct acl *allow;	/* empty: every host */
	const struct acl *read_only;
	/* Told when a client closes, with the id mb_server_current_client()
	   gave while its requests were answered (may be NULL). */
	void (*closed)(void *arg, uint64_t client);
	void *closed_arg;
};

struct mb_server_stats {
	uint64_t accepted;
	uint64_t refused_acl;		/* not on the allow list */
	uint64_t refused_full;		/* max_clients reached */
	uint64_t closed_idle;
	uint64_t closed_slow;		/* did not read its responses */
	uint64_t closed_bad_frame;	/* broken MBAP header */
	uint64_t accept_paused;		/* out of file descriptors */
};

struct mb_server *mb_server_new(struct event_base *base,
    struct mb_engine *engine, const struct mb_server_opts *o);
void mb_server_free(struct mb_server *s);
/* Stops accepting (shutdown); existing clients stay until closed. */
void mb_server_stop_accepting(struct mb_server *s);
/* Applies new limits and lists to new and existing clients (reload). */
void mb_server_reconfigure(struct mb_server *s, const struct mb_server_opts *o);
/* The id of the client whose request is being answered, 0 outside. */
uint64_t mb_server_current_client(const struct mb_server *s);
uint16_t mb_server_port(const struct mb_server *s);
unsigned mb_server_clients(const struct mb_server *s);
const struct mb_server_stats *mb_server_stats(const struct mb_server *s);

#endif
