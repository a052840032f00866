/*
 * freeport.c: prints N free TCP ports of 127.0.0.1, one a line, for the
 * driver's configuration files. All N are held open together so that
 * they differ; the kernel does not hand a port just released back out
 * at once, so the window before the daemon binds it is harmless here.
 *
 *   freeport [N]
 */
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "bench.h"

int
main(int argc, char **argv)
{
	int n = argc > 1 ? atoi(argv[1]) : 1, fds[64], i;
	uint16_t ports[64];

	if (n < 1 || n > 64) {
		fprintf(stderr, "usage: freeport [1..64]\n");
		return 64;
	}
	for (i = 0; i < n; i++) {
		ports[i] = 0;
		fds[i] = th_listen(&ports[i]);
		if (fds[i] == -1) {
			perror("freeport");
			return 1;
		}
	}
	for (i = 0; i < n; i++) {
		printf("%u\n", ports[i]);
		close(fds[i]);
	}
	return 0;
}
