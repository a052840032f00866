/*
 * children.c: jaka-mock and jakabridged as child processes on free
 * loopback ports (the daemon's configuration written here), and the
 * mock's control port.
 */
#include "soak_int.h"


char g_workdir[256];
uint16_t g_mb_port, g_cmd_port, g_feed_port, g_ctl_port;
pid_t g_daemon_pid = -1, g_mock_pid = -1;

/* The daemon's and the mock's: they die with the soak. */
static pid_t
spawn(char *const argv[], const char *logpath)
{
	struct th_spawn so = {.out = logpath, .die_with_parent = true};

	return th_spawn(argv, &so);
}

int
start_mock(void)
{
	struct th_mock_ports p;
	char ports[300], log[300];

	snprintf(ports, sizeof(ports), "%s/ports", g_workdir);
	snprintf(log, sizeof(log), "%s/mock.log", g_workdir);
	g_mock_pid = th_mock_start(O.mock, NULL, O.feed_period_ms, ports, log,
	    &p);
	if (g_mock_pid == -1) {
		fprintf(stderr, "soak: jaka-mock did not write %s (log %s)\n",
		    ports, log);
		return -1;
	}
	g_cmd_port = p.cmd;
	g_feed_port = p.feed;
	g_ctl_port = p.ctl;
	return 0;
}

/* The daemon's configuration: the mock's ports, the bounds of the
   options, the slowloris cap and frame timeout, the TLS share's port. */
static int
write_config(const char *path)
{
	FILE *f = fopen(path, "w");
	char tls_block[1536] = "";

	if (f == NULL)
		return -1;
	if (O.tls_clients > 0)
		snprintf(tls_block, sizeof(tls_block), ",\n"
		    "    \"tls\": {\"port\": %u, \"cert\": \"%s/pki/server.crt\", "
		    "\"key\": \"%s/pki/server.key\", \"ca\": \"%s/pki/ca.crt\", "
		    "\"crl\": \"%s/pki/ca.crl\"}", g_tls_port, g_workdir,
		    g_workdir, g_workdir, g_workdir);
	fprintf(f,
	    "{\n"
	    "  \"robot\": {\n"
	    "    \"host\": \"127.0.0.1\",\n"
	    "    \"command_port\": %u,\n"
	    "    \"feed_port\": %u,\n"
	    "    \"connect_timeout_ms\": 1000,\n"
	    "    \"command_timeout_ms\": %u,\n"
	    "    \"backoff_min_ms\": 100,\n"
	    "    \"backoff_max_ms\": 1000,\n"
	    "    \"feed_period_ms\": %u,\n"
	    "    \"feed_stale_ms\": %u,\n"
	    "    \"max_frame_bytes\": 65536,\n"
	    "    \"queue_length\": %u\n"
	    "  },\n"
	    "  \"modbus\": {\n"
	    "    \"listen\": \"127.0.0.1\",\n"
	    "    \"port\": %u,\n"
	    "    \"unit_ids\": \"any\",\n"
	    "    \"max_clients\": 64,\n"
	    "    \"max_clients_per_host\": %u,\n"
	    "    \"idle_timeout_s\": 10,\n"
	    "    \"frame_timeout_ms\": %u,\n"
	    "    \"allow\": [],\n"
	    "    \"read_only\": [],\n"
	    "    \"float_word_order\": \"ABCD\"%s\n"
	    "  },\n"
	    "  \"commands\": {\n"
	    "    \"deny\": [\"shutdown\"],\n"
	    "    \"motion_timeout_ms\": %u\n"
	    "  },\n"
	    "  \"safety\": {\n"
	    "    \"heartbeat_timeout_ms\": 0,\n"
	    "    \"heartbeat_action\": \"stop_program\",\n"
	    "    \"require_arm\": false\n"
	    "  },\n"
	    "  \"log\": {\n"
	    "    \"level\": \"%s\"\n"
	    "  }\n"
	    "}\n", g_cmd_port, g_feed_port, O.command_timeout_ms,
	    O.feed_period_ms, O.feed_period_ms * 10u < 500u ? 500u :
	    O.feed_period_ms * 10u, O.queue_length, g_mb_port,
	    LORIS_CAP, LORIS_FRAME_MS, tls_block, O.motion_timeout_ms,
	    O.log_level);
	return fclose(f) == 0 ? 0 : -1;
}

int
start_daemon(void)
{
	char cfg[300], log[300], *wrap = NULL, *tok, *save = NULL;
	char *argv[64];
	int n = 0;

	snprintf(cfg, sizeof(cfg), "%s/jakabridge.json", g_workdir);
	snprintf(log, sizeof(log), "%s/daemon.log", g_workdir);
	g_mb_port = th_free_port();
	if (O.tls_clients > 0 && (tls_make_pki() == -1 ||
	    (g_tls_port = th_free_port()) == 0))
		return -1;
	if (g_mb_port == 0 || write_config(cfg) == -1) {
		fprintf(stderr, "soak: cannot write %s\n", cfg);
		return -1;
	}
	if (O.wrapper != NULL && O.wrapper[0] != '\0') {
		wrap = strdup(O.wrapper);
		for (tok = strtok_r(wrap, " \t", &save); tok != NULL && n < 58;
		    tok = strtok_r(NULL, " \t", &save))
			argv[n++] = tok;
	}
	argv[n++] = (char *)(uintptr_t)O.daemon;
	argv[n++] = (char *)(uintptr_t)"-c";
	argv[n++] = cfg;
	argv[n] = NULL;
	g_daemon_pid = spawn(argv, log);
	free(wrap);
	return g_daemon_pid == -1 ? -1 : 0;
}

/* Waits until the bridge answers and has both links up and a fresh feed. */
int
wait_ready(void)
{
	bool gone;

	if (th_wait_bridge_ready(g_daemon_pid, g_mb_port, O.ready_ms,
	    &gone) == 0)
		return 0;
	if (gone) {
		g_daemon_pid = -1;
		fprintf(stderr, "soak: jakabridged exited at start\n");
	}
	return -1;
}

/* ---- the mock's control port --------------------------------------------- */

/* A command that must answer "ok". */
int
ctl_ok(struct th_ctl *c, const char *fmt, ...)
{
	char cmd[200], ans[200];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(cmd, sizeof(cmd), fmt, ap);
	va_end(ap);
	if (th_ctl_cmd(c, cmd, ans, sizeof(ans)) == -1) {
		failf("mock control: \"%s\": no answer", cmd);
		return -1;
	}
	if (strcmp(ans, "ok") != 0) {
		failf("mock control: \"%s\": %s", cmd, ans);
		return -1;
	}
	return 0;
}

bool
joints_equal(const double *a, const double *b, double eps, double *maxd)
{
	double d, m = 0.0;
	int i;

	for (i = 0; i < 6; i++) {
		d = fabs(a[i] - b[i]);
		if (d > m)
			m = d;
	}
	if (maxd != NULL)
		*maxd = m;
	return m <= eps;
}

void
regs_to_joints(const uint16_t *regs, double *j)
{
	int i;

	for (i = 0; i < 6; i++)
		j[i] = th_f32(&regs[2 * i]);
}

/* The addresses soak_int.h names, each checked against its row. */
static const struct {
	int addr;
	const char *row;
} soak_addrs[] = {
	{IR_MAP_VERSION, "bridge.map_version"},
	{IR_HEARTBEAT, "bridge.heartbeat"},
	{IR_CMD_LINK, "bridge.cmd_link"},
	{IR_FEED_LINK, "bridge.feed_link"},
	{IR_FEED_FRESH, "bridge.feed_fresh"},
	{IR_CLIENTS, "bridge.clients"},
	{IR_MB_REQUESTS, "bridge.modbus_requests"},
	{IR_EVICTIONS, "bridge.evictions"},
	{IR_FRAME_TIMEOUTS, "bridge.frame_timeouts"},
	{IR_HOST_REFUSALS, "bridge.host_cap_refusals"},
	{IR_JOINTS, "robot.joint_actual"},
	{DI_POWERED, "robot.powered_on"},
	{DI_PSTOP, "robot.protective_stop"},
	{CO_POWER_ON, "action.power_on"},
	{CO_ENABLE, "action.enable_robot"},
	{CO_STOP_PROGRAM, "action.stop_program"},
	{CO_CLEAR_ERROR, "action.clear_error"},
};

/* -1 (naming the first) when an address moved in the register map. */
int
soak_addrs_check(void)
{
	size_t i;

	for (i = 0; i < sizeof(soak_addrs) / sizeof(soak_addrs[0]); i++)
		if (th_addr(soak_addrs[i].row) != soak_addrs[i].addr) {
			fprintf(stderr, "soak: %s is at %d in the register "
			    "map, soak_int.h says %d\n", soak_addrs[i].row,
			    th_addr(soak_addrs[i].row), soak_addrs[i].addr);
			return -1;
		}
	return 0;
}
