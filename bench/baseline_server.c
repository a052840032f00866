/*
 * baseline_server.c: the reference Modbus TCP server for the throughput
 * ratio. It is libmodbus' own documented blocking loop, as in libmodbus'
 * tests/bandwidth-server-many-up.c: modbus_tcp_listen, select() over the
 * listening socket and every client, modbus_receive + modbus_reply on a
 * modbus_mapping_t. The mapping has the daemon's table sizes (regmap_size)
 * so that the same requests are legal on both. Accepted sockets get
 * TCP_NODELAY, as the daemon's do, so that only the serving differs.
 *
 *   baseline_server [--port N] [--ports-file FILE]
 *
 * Port 0 (the default) picks a free one; the ports file then gets it.
 * Runs until SIGTERM or SIGINT.
 */
#include <sys/select.h>
#include <sys/socket.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <modbus.h>

#include "regmap.h"

static volatile sig_atomic_t stop;

static void
on_signal(int sig)
{
	(void)sig;
	stop = 1;
}

int
main(int argc, char **argv)
{
	uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
	const char *ports_file = NULL;
	struct sockaddr_in sin;
	socklen_t slen;
	modbus_mapping_t *mb;
	modbus_t *ctx;
	fd_set refset, rdset;
	int server, fdmax, fd, i, one = 1, port = 0;
	struct sigaction sa;

	for (i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--port") == 0 && i + 1 < argc)
			port = atoi(argv[++i]);
		else if (strcmp(argv[i], "--ports-file") == 0 && i + 1 < argc)
			ports_file = argv[++i];
		else {
			fprintf(stderr, "usage: baseline_server [--port N] "
			    "[--ports-file FILE]\n");
			return 64;
		}
	}
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;	/* no SA_RESTART: select returns */
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);

	ctx = modbus_new_tcp("127.0.0.1", port);
	mb = modbus_mapping_new_start_address(0, regmap_size[MT_COIL], 0,
	    regmap_size[MT_DISCRETE], 0, regmap_size[MT_HOLDING], 0,
	    regmap_size[MT_INPUT]);
	if (ctx == NULL || mb == NULL) {
		fprintf(stderr, "baseline_server: %s\n", modbus_strerror(errno));
		return 1;
	}
	server = modbus_tcp_listen(ctx, 32);
	if (server == -1) {
		fprintf(stderr, "baseline_server: listen: %s\n",
		    modbus_strerror(errno));
		return 1;
	}
	slen = sizeof(sin);
	getsockname(server, (struct sockaddr *)&sin, &slen);
	if (ports_file != NULL) {
		FILE *f = fopen(ports_file, "w");

		if (f == NULL) {
			perror(ports_file);
			return 1;
		}
		fprintf(f, "%u\n", ntohs(sin.sin_port));
		fclose(f);
	}

	FD_ZERO(&refset);
	FD_SET(server, &refset);
	fdmax = server;
	while (!stop) {
		rdset = refset;
		if (select(fdmax + 1, &rdset, NULL, NULL, NULL) == -1) {
			if (errno == EINTR)
				continue;
			perror("select");
			break;
		}
		for (fd = 0; fd <= fdmax; fd++) {
			int rc;

			if (!FD_ISSET(fd, &rdset))
				continue;
			if (fd == server) {
				int nfd = accept(server, NULL, NULL);

				if (nfd == -1)
					continue;
				if (nfd >= FD_SETSIZE) {
					close(nfd);
					continue;
				}
				setsockopt(nfd, IPPROTO_TCP, TCP_NODELAY, &one,
				    sizeof(one));
				FD_SET(nfd, &refset);
				if (nfd > fdmax)
					fdmax = nfd;
				continue;
			}
			modbus_set_socket(ctx, fd);
			rc = modbus_receive(ctx, query);
			if (rc > 0)
				modbus_reply(ctx, query, rc, mb);
			else if (rc == -1) {
				close(fd);
				FD_CLR(fd, &refset);
				while (fdmax > server && !FD_ISSET(fdmax, &refset))
					fdmax--;
			}
		}
	}
	close(server);
	modbus_mapping_free(mb);
	modbus_free(ctx);
	return 0;
}
