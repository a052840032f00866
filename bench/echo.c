/*
 * echo.c: the minimal TCP echo server whose round trip is the baseline of
 * the command latency. One blocking thread per client, read() and write()
 * back what came, TCP_NODELAY: the least a loopback round trip between
 * two processes can cost on this machine.
 *
 *   echo [--port N] [--ports-file FILE]
 *
 * Runs until SIGTERM or SIGINT.
 */
#include <sys/socket.h>

#include <netinet/in.h>
#include <netinet/tcp.h>

#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"

static void *
echo_client(void *arg)
{
	int fd = (int)(intptr_t)arg, one = 1;
	char buf[4096];
	ssize_t n;

	setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
	for (;;) {
		n = read(fd, buf, sizeof(buf));
		if (n == -1 && errno == EINTR)
			continue;
		if (n <= 0 || th_write_full(fd, buf, (size_t)n) == -1)
			break;
	}
	close(fd);
	return NULL;
}

int
main(int argc, char **argv)
{
	const char *ports_file = NULL;
	uint16_t port = 0;
	pthread_t th;
	int lfd, fd, i;

	for (i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--port") == 0 && i + 1 < argc)
			port = (uint16_t)atoi(argv[++i]);
		else if (strcmp(argv[i], "--ports-file") == 0 && i + 1 < argc)
			ports_file = argv[++i];
		else {
			fprintf(stderr, "usage: echo [--port N] "
			    "[--ports-file FILE]\n");
			return 64;
		}
	}
	signal(SIGPIPE, SIG_IGN);
	lfd = th_listen(&port);
	if (lfd == -1) {
		perror("echo: listen");
		return 1;
	}
	if (ports_file != NULL) {
		FILE *f = fopen(ports_file, "w");

		if (f == NULL) {
			perror(ports_file);
			return 1;
		}
		fprintf(f, "%u\n", port);
		fclose(f);
	}
	for (;;) {
		fd = accept(lfd, NULL, NULL);
		if (fd == -1) {
			if (errno == EINTR)
				continue;
			perror("echo: accept");
			return 1;
		}
		if (pthread_create(&th, NULL, echo_client,
		    (void *)(intptr_t)fd) != 0)
			close(fd);
		else
			pthread_detach(th);
	}
}
