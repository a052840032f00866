/*
 * syscost.c: what the system calls on the daemon's request path cost on
 * this machine, each alone in a tight loop (microseconds per call or per
 * pair). bench/profile uses it to turn "N fewer syscalls per request"
 * into time.
 *
 *   syscost [N]
 */
#include <sys/epoll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "bench.h"

int
main(int argc, char **argv)
{
	struct epoll_event ev, out[4];
	char buf[300] = {0};
	int n = argc > 1 ? atoi(argv[1]) : 200000, sp[2], ep, i, avail;
	uint64_t t;

	if (n < 1 || socketpair(AF_UNIX, SOCK_STREAM, 0, sp) == -1 ||
	    (ep = epoll_create1(0)) == -1) {
		perror("syscost");
		return 1;
	}
	fcntl(sp[1], F_SETFL, O_NONBLOCK);
	ev.events = EPOLLIN;
	ev.data.fd = sp[1];
	epoll_ctl(ep, EPOLL_CTL_ADD, sp[1], &ev);

	t = th_now_ns();
	for (i = 0; i < n; i++)
		(void)getppid();
	bn_figure("syscall_getppid", (double)(th_now_ns() - t) / 1e3 / n,
	    "us", -1);

	t = th_now_ns();
	for (i = 0; i < n; i++)
		(void)recv(sp[1], buf, sizeof(buf), MSG_DONTWAIT);
	bn_figure("syscall_recv_eagain", (double)(th_now_ns() - t) / 1e3 / n,
	    "us", -1);

	t = th_now_ns();
	for (i = 0; i < n; i++) {
		(void)send(sp[0], buf, 259, 0);
		(void)recv(sp[1], buf, sizeof(buf), MSG_DONTWAIT);
	}
	bn_figure("syscall_socketpair_send_recv_259B",
	    (double)(th_now_ns() - t) / 1e3 / n, "us", -1);

	t = th_now_ns();
	for (i = 0; i < n; i++) {
		ev.events = EPOLLIN | EPOLLOUT;
		epoll_ctl(ep, EPOLL_CTL_MOD, sp[1], &ev);
		ev.events = EPOLLIN;
		epoll_ctl(ep, EPOLL_CTL_MOD, sp[1], &ev);
	}
	bn_figure("syscall_epoll_ctl_pair", (double)(th_now_ns() - t) / 1e3 / n,
	    "us", -1);

	t = th_now_ns();
	for (i = 0; i < n; i++)
		(void)epoll_wait(ep, out, 4, 0);
	bn_figure("syscall_epoll_wait_0", (double)(th_now_ns() - t) / 1e3 / n,
	    "us", -1);

	t = th_now_ns();
	for (i = 0; i < n; i++)
		(void)ioctl(sp[1], FIONREAD, &avail);
	bn_figure("syscall_ioctl_fionread", (double)(th_now_ns() - t) / 1e3 / n,
	    "us", -1);
	close(sp[0]);
	close(sp[1]);
	close(ep);
	return 0;
}
