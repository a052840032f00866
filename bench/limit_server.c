/*
 * limit_server.c: the physical limit for the Modbus throughput figures. A
 * minimal single-thread epoll server that answers every request with a
 * canned response of the right shape (zeros, the request's transaction
 * id): one recv() and one send() per request, no register map, no checks.
 * Nothing that serves real registers can be cheaper on this machine, so
 * the daemon's figures as ratios to it say how close to the limit it is.
 *
 *   limit_server [--ports-file FILE]
 *
 * Picks a free loopback port and writes it to the ports file. Runs until
 * SIGTERM or SIGINT.
 */
#include <sys/epoll.h>
#include <sys/socket.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>

#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"

#define LIM_MAX_FD 4096
#define LIM_BUF	   2048

struct conn {
	size_t len;
	uint8_t in[LIM_BUF];
};

static volatile sig_atomic_t stop;
static struct conn *conns[LIM_MAX_FD];

static void
on_signal(int sig)
{
	(void)sig;
	stop = 1;
}

/* The canned answer to one request: its length, 0 to drop the client. */
static size_t
lim_answer(const uint8_t *req, size_t len, uint8_t *rsp)
{
	unsigned qty = len >= 12 ? (unsigned)(req[10] << 8 | req[11]) : 0;
	size_t pdu;

	memcpy(rsp, req, 8);	/* tid, protocol, length (fixed below), unit, fc */
	switch (req[7]) {
	case 1:
	case 2:
		rsp[8] = (uint8_t)((qty + 7) / 8);
		memset(rsp + 9, 0, rsp[8]);
		pdu = 2 + rsp[8];
		break;
	case 3:
	case 4:
		rsp[8] = (uint8_t)(2 * qty);
		memset(rsp + 9, 0, rsp[8]);
		pdu = 2 + rsp[8];
		break;
	case 5:
	case 6:
	case 15:
	case 16:
		memcpy(rsp + 8, req + 8, 4);	/* address and quantity/value */
		pdu = 5;
		break;
	default:
		return 0;
	}
	rsp[4] = (uint8_t)((pdu + 1) >> 8);
	rsp[5] = (uint8_t)(pdu + 1);
	return 7 + pdu;
}

/* One recv, then an answer per whole frame. -1: close the client. */
static int
lim_read(int fd)
{
	struct conn *c = conns[fd];
	uint8_t rsp[300];
	size_t off = 0, flen, rlen;
	ssize_t n;

	n = recv(fd, c->in + c->len, sizeof(c->in) - c->len, 0);
	if (n == 0 || (n == -1 && errno != EAGAIN && errno != EINTR))
		return -1;
	if (n == -1)
		return 0;
	c->len += (size_t)n;
	while (c->len - off >= 7) {
		flen = 6 + (size_t)(c->in[off + 4] << 8 | c->in[off + 5]);
		if (flen < 8 || flen > 260)
			return -1;
		if (c->len - off < flen)
			break;
		rlen = lim_answer(c->in + off, flen, rsp);
		if (rlen == 0 || send(fd, rsp, rlen, MSG_NOSIGNAL) !=
		    (ssize_t)rlen)
			return -1;
		off += flen;
	}
	c->len -= off;
	memmove(c->in, c->in + off, c->len);
	return 0;
}

int
main(int argc, char **argv)
{
	const char *ports_file = NULL;
	struct epoll_event ev, evs[64];
	uint16_t port = 0;
	int lfd, ep, i, n, fd, one = 1;
	FILE *pf;

	for (i = 1; i < argc; i++)
		if (strcmp(argv[i], "--ports-file") == 0 && i + 1 < argc)
			ports_file = argv[++i];
		else {
			fprintf(stderr, "usage: limit_server [--ports-file "
			    "FILE]\n");
			return 2;
		}
	signal(SIGTERM, on_signal);
	signal(SIGINT, on_signal);
	signal(SIGPIPE, SIG_IGN);
	lfd = th_listen(&port);
	ep = epoll_create1(EPOLL_CLOEXEC);
	if (lfd == -1 || ep == -1) {
		perror("limit_server");
		return 1;
	}
	ev.events = EPOLLIN;
	ev.data.fd = lfd;
	epoll_ctl(ep, EPOLL_CTL_ADD, lfd, &ev);
	if (ports_file != NULL) {
		if ((pf = fopen(ports_file, "w")) == NULL) {
			perror(ports_file);
			return 1;
		}
		fprintf(pf, "%u\n", port);
		fclose(pf);
	}
	while (!stop) {
		n = epoll_wait(ep, evs, 64, 500);
		for (i = 0; i < n; i++) {
			fd = evs[i].data.fd;
			if (fd == lfd) {
				fd = accept4(lfd, NULL, NULL, SOCK_NONBLOCK |
				    SOCK_CLOEXEC);
				if (fd < 0 || fd >= LIM_MAX_FD) {
					if (fd >= 0)
						close(fd);
					continue;
				}
				setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one,
				    sizeof(one));
				conns[fd] = calloc(1, sizeof(struct conn));
				ev.events = EPOLLIN;
				ev.data.fd = fd;
				if (conns[fd] == NULL ||
				    epoll_ctl(ep, EPOLL_CTL_ADD, fd, &ev) == -1) {
					free(conns[fd]);
					conns[fd] = NULL;
					close(fd);
				}
				continue;
			}
			if (lim_read(fd) == -1) {
				epoll_ctl(ep, EPOLL_CTL_DEL, fd, NULL);
				close(fd);
				free(conns[fd]);
				conns[fd] = NULL;
			}
		}
	}
	return 0;
}
