/*
 * th_child.c: jaka-mock and jakabridged as child processes, and the
 * mock's control port (harness.h).
 */
#include <sys/socket.h>
#include <sys/wait.h>

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <modbus.h>

#include "harness.h"
#include "robot_link.h"

int
th_read_ports(const char *path, struct th_mock_ports *p)
{
	unsigned c, f, k;
	FILE *pf = fopen(path, "r");
	int n;

	if (pf == NULL)
		return -1;
	n = fscanf(pf, "%u %u %u", &c, &f, &k);
	fclose(pf);
	if (n != 3 || c == 0 || f == 0 || k == 0 || c > 65535 || f > 65535 ||
	    k > 65535)
		return -1;
	p->cmd = (uint16_t)c;
	p->feed = (uint16_t)f;
	p->ctl = (uint16_t)k;
	return 0;
}

int
th_wait_ports(pid_t pid, const char *path, unsigned ms,
    struct th_mock_ports *p)
{
	uint64_t end = th_now_ms() + ms;

	for (;;) {
		if (th_read_ports(path, p) == 0)
			return 0;
		if (waitpid(pid, NULL, WNOHANG) == pid || th_now_ms() >= end)
			return -1;
		th_sleep_ms(20);
	}
}

pid_t
th_mock_start(const char *mock, const char *const args[],
    unsigned feed_period_ms, const char *ports_file, const char *log,
    struct th_mock_ports *p)
{
	struct th_spawn so = {.out = log, .die_with_parent = true};
	char period[16];
	char *argv[40];
	int n = 0;
	size_t i;
	pid_t pid;

	snprintf(period, sizeof(period), "%u", feed_period_ms);
	argv[n++] = (char *)(uintptr_t)mock;
	argv[n++] = (char *)(uintptr_t)"--command-port";
	argv[n++] = (char *)(uintptr_t)"0";
	argv[n++] = (char *)(uintptr_t)"--feed-port";
	argv[n++] = (char *)(uintptr_t)"0";
	argv[n++] = (char *)(uintptr_t)"--control-port";
	argv[n++] = (char *)(uintptr_t)"0";
	argv[n++] = (char *)(uintptr_t)"--ports-file";
	argv[n++] = (char *)(uintptr_t)ports_file;
	argv[n++] = (char *)(uintptr_t)"--feed-period";
	argv[n++] = period;
	for (i = 0; args != NULL && args[i] != NULL && n < 39; i++)
		argv[n++] = (char *)(uintptr_t)args[i];
	argv[n] = NULL;
	unlink(ports_file);	/* a reused directory has the last run's */
	if ((pid = th_spawn(argv, &so)) == -1)
		return -1;
	if (th_wait_ports(pid, ports_file, 5000, p) == -1) {
		th_stop(pid, 1000);
		return -1;
	}
	return pid;
}

int
th_wait_bridge_ready(pid_t pid, uint16_t mb_port, unsigned ms, bool *gone)
{
	uint64_t end = th_now_ms() + ms;
	int link = th_addr("bridge.cmd_link");
	modbus_t *ctx = th_modbus_new(mb_port, 2000);
	uint16_t r[3];
	int ok = -1;

	*gone = false;
	if (ctx == NULL || link == -1) {
		th_modbus_free(ctx);
		return -1;
	}
	/* bridge.cmd_link, bridge.feed_link and bridge.feed_fresh follow
	   each other: one read. */
	while (th_now_ms() < end) {
		if (waitpid(pid, NULL, WNOHANG) == pid) {
			*gone = true;
			break;
		}
		if (modbus_connect(ctx) == 0) {
			if (modbus_read_input_registers(ctx, link, 3, r) == 3 &&
			    r[0] == LINK_UP && r[1] == LINK_UP && r[2] == 1) {
				ok = 0;
				modbus_close(ctx);
				break;
			}
			modbus_close(ctx);
		}
		th_sleep_ms(100);
	}
	modbus_free(ctx);
	return ok;
}

int
th_ctl_open(struct th_ctl *c, uint16_t port)
{
	c->port = port;
	c->len = 0;
	c->fd = th_connect_from(NULL, port, 2000);
	return c->fd == -1 ? -1 : 0;
}

void
th_ctl_close(struct th_ctl *c)
{
	if (c->fd != -1)
		close(c->fd);
	c->fd = -1;
}

/* The next whole line of c->buf to out; false when there is none yet. */
static bool
th_ctl_line(struct th_ctl *c, char *out, size_t outlen)
{
	char *nl = memchr(c->buf, '\n', c->len);
	size_t n, k;

	if (nl == NULL)
		return false;
	n = (size_t)(nl - c->buf);
	if (out != NULL && outlen > 0) {
		k = n < outlen - 1 ? n : outlen - 1;
		memcpy(out, c->buf, k);
		out[k] = '\0';
	}
	memmove(c->buf, nl + 1, c->len - n - 1);
	c->len -= n + 1;
	return true;
}

int
th_ctl_cmd(struct th_ctl *c, const char *cmd, char *out, size_t outlen)
{
	uint64_t deadline = th_now_ms() + 3000;
	char line[256];
	ssize_t r;
	int attempt;

	for (attempt = 0; attempt < 2; attempt++) {
		if (c->fd == -1 && th_ctl_open(c, c->port) == -1)
			continue;
		snprintf(line, sizeof(line), "%s\n", cmd);
		if (th_send_all(c->fd, line, strlen(line)) == -1) {
			th_ctl_close(c);
			continue;
		}
		for (;;) {
			if (th_ctl_line(c, out, outlen))
				return 0;
			if (c->len == sizeof(c->buf) ||
			    th_now_ms() > deadline ||
			    th_readable(c->fd, 500) < 0)
				break;
			r = recv(c->fd, c->buf + c->len,
			    sizeof(c->buf) - c->len, MSG_DONTWAIT);
			if (r == 0)
				break;
			if (r > 0)
				c->len += (size_t)r;
		}
		th_ctl_close(c);
	}
	return -1;
}

static int
th_json_int(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

	return cJSON_IsNumber(v) ? v->valueint : -1;
}

int
th_ctl_state(struct th_ctl *c, struct th_mock_state *s)
{
	char ans[1024];
	cJSON *o, *j;
	int i;

	if (th_ctl_cmd(c, "state", ans, sizeof(ans)) == -1)
		return -1;
	o = cJSON_Parse(ans);
	j = cJSON_GetObjectItemCaseSensitive(o, "joint");
	if (!cJSON_IsArray(j) || cJSON_GetArraySize(j) != 6) {
		cJSON_Delete(o);
		return -1;
	}
	s->powered = th_json_int(o, "powered");
	s->enabled = th_json_int(o, "enabled");
	s->moving = th_json_int(o, "moving");
	s->pstop = th_json_int(o, "protective_stop");
	s->estop = th_json_int(o, "estop");
	for (i = 0; i < 6; i++)
		s->joint[i] = cJSON_GetArrayItem(j, i)->valuedouble;
	cJSON_Delete(o);
	return 0;
}
