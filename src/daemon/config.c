/*
 * config.c: load, validate and print the configuration file.
 *
 * Every key lives in one table (config_keys) with its type, range, default
 * and whether a reload can change it. Errors name the file, the line and
 * the key path, so that a bad deployment is refused with a message a
 * controls engineer can act on.
 */
#include <sys/socket.h>
#include <sys/stat.h>

#include <arpa/inet.h>

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cmd_table.h"
#include "config.h"
#include "json_wire.h"
#include "log.h"
#include "regmap.h"

#define CONFIG_MAX_BYTES (1024 * 1024)

enum ck_type {
	CK_STR,		/* char[size] */
	CK_UINT,	/* unsigned in min..max */
	CK_BOOL,
	CK_ENUM,	/* a string among choices, stored as unsigned/enum */
	CK_LEVEL,	/* a log level name, stored as int */
	CK_UNITS,	/* "any" or a list of unit ids */
	CK_CIDRS,	/* a list of networks, stored as struct acl */
	CK_DENY,	/* a list of cmdNames */
	CK_PROGRAMS,	/* an object: program number -> program name */
	CK_OUTPUTS,	/* an object: output feed key -> count */
	CK_TLS,		/* modbus.tls: an object of its own keys */
};

static const char *const wo_names[] = {"ABCD", "CDAB", "BADC", "DCBA", NULL};
static const char *const ssrc_names[] = {"auto", "feed", "get_data", NULL};
static const char *const hb_names[] = {"stop_program", "pause_program",
    "disable_robot", "none", NULL};
static const char *const fl_names[] = {"stop", "wait", NULL};

/* A key: how to read it into struct config, and its documentation. */
struct ck {
	enum ck_type type;
	size_t off;
	size_t size;
	long min, max;
	const char *const *choices;
	struct config_key_doc doc;	/* path, default, range, reloadable */
};

#define OFF(m) offsetof(struct config, m)
#define SZ(m) sizeof(((struct config *)0)->m)

/* The documented keys, in the order of the shipped file. */
static const struct ck config_keys[] = {
	{CK_STR, OFF(robot.host), SZ(robot.host), 0, 0, NULL, {"robot.host", "string", "\"127.0.0.1\"", "hostname or IP",
	    false, "Controller address (resolved with DNS when a name)."}},
	{CK_UINT, OFF(robot.command_port), 0, 1, 65535,
	    NULL, {"robot.command_port", "integer", "10001", "1..65535",
	    false, "Controller command port."}},
	{CK_UINT, OFF(robot.feed_port), 0, 1, 65535, NULL, {"robot.feed_port", "integer", "10000", "1..65535", false,
	    "Controller status feed port."}},
	{CK_UINT, OFF(robot.connect_timeout_ms), 0,
	    100, 60000, NULL, {"robot.connect_timeout_ms", "integer",
	    "3000", "100..60000", true,
	    "Give up a connection attempt after this long."}},
	{CK_UINT, OFF(robot.command_timeout_ms), 0,
	    100, 120000, NULL, {"robot.command_timeout_ms", "integer",
	    "3000", "100..120000", true,
	    "A command without a reply after this long fails with timeout; "
	    "the link is then reset to keep replies in step."}},
	{CK_UINT, OFF(robot.backoff_min_ms), 0, 10,
	    60000, NULL, {"robot.backoff_min_ms", "integer", "200",
	    "10..60000", true, "First reconnect delay; doubles per failure."}},
	{CK_UINT, OFF(robot.backoff_max_ms), 0, 10,
	    600000, NULL, {"robot.backoff_max_ms", "integer", "10000",
	    "10..600000", true, "Longest reconnect delay (with 20% jitter)."}},
	{CK_UINT, OFF(robot.feed_period_ms), 0, 0,
	    60000, NULL, {"robot.feed_period_ms", "integer", "100",
	    "0, 8..60000", true, "Feed period set on every connect "
	    "(set_port10000_delay_ms); 0 leaves the controller's."}},
	{CK_UINT, OFF(robot.feed_stale_ms), 0, 20,
	    600000, NULL, {"robot.feed_stale_ms", "integer", "1000",
	    "20..600000", true, "No feed frame for this long: the feed is "
	    "stale and every status validity bit clears."}},
	{CK_ENUM, OFF(robot.status_source), 0, 0, 0, ssrc_names,
	    {"robot.status_source", "string", "\"auto\"",
	    "auto, feed, get_data", false, "Where the status registers come "
	    "from: the port-10000 feed, get_data polled on port 10001 at "
	    "robot.feed_period_ms, or auto (the feed, and get_data while the "
	    "feed cannot connect or stays silent)."}},
	{CK_OUTPUTS, 0, 0, 0, 256, NULL, {"robot.outputs", "object", "{}",
	    "\"dout\", \"tio_dout\", \"mb_slave_dout\", \"pn_dev_dout\", "
	    "\"eip_adpt_dout\", \"aout\", \"mb_slave_aout\", \"pn_dev_aout\", "
	    "\"eip_adpt_aout\" -> 0..256", true,
	    "How many outputs of each block the robot has, for writes while "
	    "the feed does not report that block; where the feed reports it, "
	    "the feed's count wins. Writes past the count get exception 02."}},
	{CK_UINT, OFF(robot.max_frame_bytes), 0, 1024,
	    1048576, NULL, {"robot.max_frame_bytes", "integer", "65536",
	    "1024..1048576", false, "Largest JSON frame accepted from the "
	    "controller; bigger ones are dropped and counted."}},
	{CK_UINT, OFF(robot.queue_length), 0, 1, 1024,
	    NULL, {"robot.queue_length", "integer", "32", "1..1024",
	    false, "Commands waiting for the link; more fail with queue full."}},
	{CK_STR, OFF(modbus.listen), SZ(modbus.listen), 0, 0,
	    NULL, {"modbus.listen", "string", "\"0.0.0.0\"",
	    "IPv4 or IPv6 address", false, "Address the Modbus server binds."}},
	{CK_UINT, OFF(modbus.port), 0, 0, 65535, NULL, {"modbus.port", "integer", "502", "0..65535", false,
	    "Modbus TCP port (502 needs CAP_NET_BIND_SERVICE); 0 switches "
	    "plain Modbus TCP off (TLS only, needs modbus.tls)."}},
	{CK_UNITS, 0, 0, 0, 255, NULL, {"modbus.unit_ids", "\"any\" or list", "\"any\"", "0..255", true,
	    "Unit ids answered; others get exception 0x0B."}},
	{CK_UINT, OFF(modbus.max_clients), 0, 1, 1000,
	    NULL, {"modbus.max_clients", "integer", "16", "1..1000", true,
	    "Connections served at once; when full, a new one evicts the "
	    "client that never completed a request, or else asked least "
	    "recently."}},
	{CK_UINT, OFF(modbus.max_clients_per_host), 0, 1, 1000,
	    NULL, {"modbus.max_clients_per_host", "integer", "4", "1..1000",
	    true, "Connections from one address; more are refused (one host "
	    "cannot take the table)."}},
	{CK_UINT, OFF(modbus.idle_timeout_s), 0, 1,
	    86400, NULL, {"modbus.idle_timeout_s", "integer", "60",
	    "1..86400", true, "Close a client that completed no request for "
	    "this long (bytes alone do not count)."}},
	{CK_UINT, OFF(modbus.frame_timeout_ms), 0, 100, 60000,
	    NULL, {"modbus.frame_timeout_ms", "integer", "3000", "100..60000",
	    true, "A request must be whole this long after its first byte; "
	    "else the client is closed (slowloris)."}},
	{CK_CIDRS, OFF(modbus.allow), 0, 0, 0, NULL, {"modbus.allow", "list of CIDR", "[]", "up to 64 networks", true,
	    "Hosts allowed to connect; empty allows every host."}},
	{CK_CIDRS, OFF(modbus.read_only), 0, 0, 0, NULL, {"modbus.read_only", "list of CIDR", "[]", "up to 64 networks",
	    true, "Hosts that may read but not write (writes get exception "
	    "01)."}},
	{CK_ENUM, OFF(modbus.float_word_order), 0, 0,
	    0, wo_names, {"modbus.float_word_order", "string", "\"ABCD\"",
	    "ABCD, CDAB, BADC, DCBA", true,
	    "Register layout of every 32-bit value (float and integer)."}},
	{CK_TLS, OFF(modbus.tls), 0, 0, 0, NULL, {"modbus.tls", "object",
	    "{\"listen\": \"\", \"port\": 802, \"cert\": \"\", \"key\": \"\", "
	    "\"ca\": \"\", \"crl\": \"\", \"min_version\": \"1.2\", "
	    "\"roles\": {\"operator\": \"rw\", \"viewer\": \"r\"}, "
	    "\"require_role\": true}", "see Modbus/TCP Security", true,
	    "Modbus/TCP Security (mbaps) listener: listen, port (802), cert, "
	    "key, ca, crl, min_version (\"1.2\", \"1.3\"), roles (role -> "
	    "\"r\" or \"rw\"), require_role. On when cert is given. The "
	    "files are read again on every reload; listen and port need a "
	    "restart."}},
	{CK_DENY, 0, 0, 0, 0, NULL, {"commands.deny",
	    "list of cmdName", "[\"shutdown\"]", "cmdNames of the protocol",
	    true, "Commands the bridge refuses: the mailbox rejects them (error denied), an action coil reports them failed."}},
	{CK_UINT, OFF(commands.motion_timeout_ms),
	    0, 0, 3600000, NULL, {"commands.motion_timeout_ms", "integer",
	    "300000", "0..3600000", true, "A motion command not finished after "
	    "this long ends in error; 0 waits for ever."}},
	{CK_PROGRAMS, 0, 0, 1, 65535, NULL, {"commands.programs", "object",
	    "{}", "\"1\".. \"65535\" -> program name, up to 64", true,
	    "Programs a PLC selects by number (program.number, then the "
	    "program.load coil sends load_program with the name)."}},
	{CK_UINT,
	    OFF(safety.heartbeat_timeout_ms), 0, 0, 600000, NULL, {"safety.heartbeat_timeout_ms", "integer", "0", "0, 50..600000",
	    true, "PLC heartbeat watchdog; 0 switches it off."}},
	{CK_ENUM, OFF(safety.heartbeat_action), 0, 0,
	    0, hb_names, {"safety.heartbeat_action", "string",
	    "\"stop_program\"", "stop_program, pause_program, disable_robot, "
	    "none", true, "Command sent when the heartbeat stops."}},
	{CK_BOOL, OFF(safety.require_arm), 0, 0, 0, NULL, {"safety.require_arm", "boolean", "false", "true, false", true,
	    "Motion only while the arm coil is 1; dropping it stops motion."}},
	{CK_ENUM, OFF(safety.on_feed_loss), 0, 0, 0, fl_names,
	    {"safety.on_feed_loss", "string", "\"stop\"", "stop, wait", true,
	    "When the feed drops or goes stale during a motion: \"stop\" "
	    "stops the robot and ends the command once the stop was answered; "
	    "\"wait\" sends no stop. Either way no new motion starts until "
	    "the feed is fresh and shows the arm at rest."}},
	{CK_LEVEL, OFF(log.level), 0, 0, 0, NULL, {"log.level", "string", "\"notice\"",
	    "error, warning, notice, info, debug", true,
	    "Least severe level logged; each -v raises it one step."}},
};
#define N_KEYS (sizeof(config_keys) / sizeof(config_keys[0]))
static const char *const config_sections[] = {"robot", "modbus", "commands",
    "safety", "log"};

static void
config_tls_defaults(struct config_tls *t)
{
	t->port = 802;
	t->require_role = true;
	snprintf(t->roles[0].name, sizeof(t->roles[0].name), "operator");
	t->roles[0].write_groups = REG_GROUPS_ALL;
	snprintf(t->roles[1].name, sizeof(t->roles[1].name), "viewer");
	t->n_roles = 2;
}

void
config_defaults(struct config *c)
{
	memset(c, 0, sizeof(*c));
	snprintf(c->robot.host, sizeof(c->robot.host), "127.0.0.1");
	c->robot.command_port = 10001;
	c->robot.feed_port = 10000;
	c->robot.connect_timeout_ms = 3000;
	c->robot.command_timeout_ms = 3000;
	c->robot.backoff_min_ms = 200;
	c->robot.backoff_max_ms = 10000;
	c->robot.feed_period_ms = 100;
	c->robot.feed_stale_ms = 1000;
	c->robot.max_frame_bytes = 65536;
	c->robot.queue_length = 32;
	snprintf(c->modbus.listen, sizeof(c->modbus.listen), "0.0.0.0");
	c->modbus.port = 502;
	c->modbus.any_unit = true;
	c->modbus.max_clients = 16;
	c->modbus.idle_timeout_s = 60;
	c->modbus.max_clients_per_host = 4;
	c->modbus.frame_timeout_ms = 3000;
	c->modbus.float_word_order = WO_ABCD;
	c->modbus.plain = true;
	config_tls_defaults(&c->modbus.tls);
	snprintf(c->commands.deny[0], sizeof(c->commands.deny[0]), "shutdown");
	c->commands.n_deny = 1;
	c->commands.motion_timeout_ms = 300000;
	c->safety.heartbeat_timeout_ms = 0;
	c->safety.heartbeat_action = HB_STOP_PROGRAM;
	c->safety.require_arm = false;
	c->safety.on_feed_loss = FL_STOP;
	c->log.level = LOG_LVL_NOTICE;
}

/* 1-based line and column of a byte offset. */
static void
config_linecol(const char *text, size_t off, unsigned *line, unsigned *col)
{
	size_t i;

	*line = 1;
	*col = 1;
	for (i = 0; i < off && text[i] != '\0'; i++) {
		if (text[i] == '\n') {
			(*line)++;
			*col = 1;
		} else
			(*col)++;
	}
}

/* Skips a JSON string starting at p[0] == '"'; returns the byte after. */
static const char *
config_skip_string(const char *p)
{
	for (p++; *p != '\0' && *p != '"'; p++)
		if (*p == '\\' && p[1] != '\0')
			p++;
	return *p == '"' ? p + 1 : p;
}

/*
 * Finds the line of the key `path` (dotted) in text, by walking the text's
 * objects; 0 when it is not there. cJSON keeps no positions, so this is
 * how an error message can point at the line.
 */
static const char *
config_find(const char *text, const char *path)
{
	char stack[8][64];
	int depth = 0;
	bool expect_key[9] = {false};
	const char *p = text, *key_at[8] = {NULL};
	char cur[512];
	int i;

	while (*p != '\0') {
		if (*p == '{') {
			if (depth >= 8)
				return 0;
			expect_key[++depth] = true;
			p++;
		} else if (*p == '}') {
			if (depth > 0)
				depth--;
			p++;
		} else if (*p == '[') {
			/* Arrays: skip whole, keys inside do not matter. */
			int d = 0;

			do {
				if (*p == '"')
					p = config_skip_string(p);
				else {
					if (*p == '[')
						d++;
					else if (*p == ']')
						d--;
					p++;
				}
			} while (*p != '\0' && d > 0);
		} else if (*p == '"') {
			const char *end = config_skip_string(p);

			if (depth > 0 && expect_key[depth]) {
				size_t n = (size_t)(end - p) - 2;

				if (n >= sizeof(stack[0]))
					n = sizeof(stack[0]) - 1;
				memcpy(stack[depth - 1], p + 1, n);
				stack[depth - 1][n] = '\0';
				key_at[depth - 1] = p;
				cur[0] = '\0';
				for (i = 0; i < depth; i++) {
					if (i > 0)
						strcat(cur, ".");
					strncat(cur, stack[i], 63);
				}
				if (strcmp(cur, path) == 0)
					return key_at[depth - 1];
				expect_key[depth] = false;
			}
			p = end;
		} else if (*p == ',') {
			expect_key[depth] = true;
			p++;
		} else
			p++;
	}
	return NULL;
}

/* The line of the key `path` in text; 0 when it is not there. */
static unsigned
config_locate(const char *text, const char *path)
{
	const char *at = config_find(text, path);
	unsigned line, col;

	if (at == NULL)
		return 0;
	config_linecol(text, (size_t)(at - text), &line, &col);
	return line;
}

/* True for the bytes of a JSON number or literal (true, 1e3, -2.5). */
static bool
config_is_word(char c)
{
	return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') ||
	    (c >= 'A' && c <= 'Z') || c == '-' || c == '+' || c == '.';
}

/*
 * Whether the value of key `path`, as the file writes it, is an integer
 * in digits (or a list of such): cJSON reads 1e3 and 1000.0 as 1000, but
 * a port written so is a typo more often than not. The value's text
 * goes into shown. True when the key is not found (nothing to judge).
 */
static bool
config_written_as_integer(const char *text, const char *path, char *shown,
    size_t len)
{
	const char *p = config_find(text, path), *v;
	bool ok = true;
	int depth = 0;

	shown[0] = '\0';
	if (p == NULL)
		return true;
	p = config_skip_string(p);
	while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n' || *p == ':')
		p++;
	v = p;
	do {
		if (*p == '[')
			depth++;
		else if (*p == ']')
			depth--;
		else if (*p == '"')
			p = config_skip_string(p) - 1;
		else if (config_is_word(*p)) {
			const char *w = p;

			while (config_is_word(p[1]))
				p++;
			if (strcspn(w, ".eE") <= (size_t)(p - w))
				ok = false;
		}
		if (*p != '\0')
			p++;
	} while (*p != '\0' && depth > 0);
	snprintf(shown, len, "%.*s", (int)(p - v < 40 ? p - v : 40), v);
	return ok;
}

struct config_ctx {
	const char *name;
	const char *text;
	char *err;
	size_t errlen;
};

/* Formats "file:line: key: message" into the error buffer; returns -1. */
static int
config_fail(struct config_ctx *x, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static int
config_fail(struct config_ctx *x, const char *path, const char *fmt, ...)
{
	char msg[512];
	unsigned line = path != NULL ? config_locate(x->text, path) : 0;
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	if (line > 0)
		snprintf(x->err, x->errlen, "%s:%u: %s: %s", x->name, line,
		    path, msg);
	else if (path != NULL)
		snprintf(x->err, x->errlen, "%s: %s: %s", x->name, path, msg);
	else
		snprintf(x->err, x->errlen, "%s: %s", x->name, msg);
	return -1;
}

static const char *
config_type_of(const cJSON *v)
{
	if (cJSON_IsString(v))
		return "a string";
	if (cJSON_IsNumber(v))
		return "a number";
	if (cJSON_IsBool(v))
		return "a boolean";
	if (cJSON_IsArray(v))
		return "a list";
	if (cJSON_IsObject(v))
		return "an object";
	return "null";
}

static int
config_set_uint(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	char shown[48];
	double d;

	if (!cJSON_IsNumber(v))
		return config_fail(x, k->doc.path, "expected an integer, got %s",
		    config_type_of(v));
	d = v->valuedouble;
	if (d != floor(d))
		return config_fail(x, k->doc.path, "expected an integer, got %g", d);
	if (!config_written_as_integer(x->text, k->doc.path, shown,
	    sizeof(shown)))
		return config_fail(x, k->doc.path, "expected an integer, got %s "
		    "(write integers as plain digits, e.g. %.0f)", shown, d);
	if (d < (double)k->min || d > (double)k->max)
		return config_fail(x, k->doc.path, "%.0f is out of range (%s)", d,
		    k->doc.range);
	*(unsigned *)(void *)((char *)c + k->off) = (unsigned)d;
	return 0;
}

static int
config_set_enum(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	unsigned i;

	if (!cJSON_IsString(v))
		return config_fail(x, k->doc.path, "expected one of %s, got %s",
		    k->doc.range, config_type_of(v));
	for (i = 0; k->choices[i] != NULL; i++)
		if (strcmp(k->choices[i], v->valuestring) == 0) {
			*(unsigned *)(void *)((char *)c + k->off) = i;
			return 0;
		}
	return config_fail(x, k->doc.path, "\"%s\" is not one of %s",
	    v->valuestring, k->doc.range);
}

static int
config_set_units(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	char shown[48];
	const cJSON *e;

	if (cJSON_IsString(v) && strcmp(v->valuestring, "any") == 0) {
		c->modbus.any_unit = true;
		return 0;
	}
	if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) == 0)
		return config_fail(x, k->doc.path, "expected \"any\" or a non-empty "
		    "list of unit ids 0..255, got %s", config_type_of(v));
	c->modbus.any_unit = false;
	memset(c->modbus.unit_ids, 0, sizeof(c->modbus.unit_ids));
	cJSON_ArrayForEach(e, v) {
		int id;

		if (!cJSON_IsNumber(e) || e->valuedouble != floor(e->valuedouble)
		    || e->valuedouble < 0 || e->valuedouble > 255)
			return config_fail(x, k->doc.path, "unit ids are integers "
			    "0..255");
		id = (int)e->valuedouble;
		c->modbus.unit_ids[id / 8] |= (uint8_t)(1u << (id % 8));
	}
	if (!config_written_as_integer(x->text, k->doc.path, shown,
	    sizeof(shown)))
		return config_fail(x, k->doc.path, "unit ids are integers "
		    "0..255 in plain digits, got %s", shown);
	return 0;
}

static int
config_set_cidrs(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	struct acl *acl = (struct acl *)(void *)((char *)c + k->off);
	const cJSON *e;

	if (!cJSON_IsArray(v))
		return config_fail(x, k->doc.path, "expected a list of networks "
		    "such as \"192.168.10.0/24\", got %s", config_type_of(v));
	acl->n = 0;
	cJSON_ArrayForEach(e, v) {
		if (acl->n >= ACL_MAX)
			return config_fail(x, k->doc.path, "at most %d networks",
			    ACL_MAX);
		if (!cJSON_IsString(e) ||
		    acl_parse(e->valuestring, &acl->e[acl->n]) == -1)
			return config_fail(x, k->doc.path, "%s%s%s is not an address "
			    "or network (CIDR, e.g. \"10.0.0.0/8\")",
			    cJSON_IsString(e) ? "\"" : "",
			    cJSON_IsString(e) ? e->valuestring
					      : config_type_of(e),
			    cJSON_IsString(e) ? "\"" : "");
		acl->n++;
	}
	return 0;
}

static int
config_set_deny(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	const cJSON *e;

	if (!cJSON_IsArray(v))
		return config_fail(x, k->doc.path, "expected a list of cmdNames, "
		    "got %s", config_type_of(v));
	c->commands.n_deny = 0;
	cJSON_ArrayForEach(e, v) {
		if (!cJSON_IsString(e))
			return config_fail(x, k->doc.path, "expected cmdName "
			    "strings, got %s", config_type_of(e));
		if (cmd_by_name(e->valuestring) == NULL)
			return config_fail(x, k->doc.path, "\"%s\" is not a command "
			    "of the JAKA protocol", e->valuestring);
		if (c->commands.n_deny >= CONFIG_MAX_DENY)
			return config_fail(x, k->doc.path, "at most %d commands",
			    CONFIG_MAX_DENY);
		snprintf(c->commands.deny[c->commands.n_deny++],
		    sizeof(c->commands.deny[0]), "%s", e->valuestring);
	}
	return 0;
}

/* commands.programs: {"1": "track/test.jks", ...}. */
static int
config_set_programs(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	const cJSON *e;
	char *end;
	unsigned long n;
	size_t i;

	if (!cJSON_IsObject(v))
		return config_fail(x, k->doc.path, "expected an object of "
		    "number: program name, got %s", config_type_of(v));
	c->commands.n_programs = 0;
	cJSON_ArrayForEach(e, v) {
		struct config_program *p;

		n = strtoul(e->string, &end, 10);
		if (e->string[0] < '0' || e->string[0] > '9' || *end != '\0' ||
		    n < 1 || n > 65535)
			return config_fail(x, k->doc.path, "\"%s\" is not a "
			    "program number 1..65535", e->string);
		if (!cJSON_IsString(e) || e->valuestring[0] == '\0')
			return config_fail(x, k->doc.path, "program %lu: "
			    "expected a program name, got %s", n,
			    config_type_of(e));
		if (strlen(e->valuestring) >= sizeof(p->name))
			return config_fail(x, k->doc.path, "program %lu: name "
			    "longer than %zu characters", n,
			    sizeof(p->name) - 1);
		for (i = 0; i < c->commands.n_programs; i++)
			if (c->commands.programs[i].number == n)
				return config_fail(x, k->doc.path, "program "
				    "%lu given twice", n);
		if (c->commands.n_programs >= CONFIG_MAX_PROGRAMS)
			return config_fail(x, k->doc.path, "at most %d "
			    "programs", CONFIG_MAX_PROGRAMS);
		p = &c->commands.programs[c->commands.n_programs++];
		p->number = (uint16_t)n;
		snprintf(p->name, sizeof(p->name), "%s", e->valuestring);
	}
	return 0;
}

/* The output blocks a PLC can write: the feed keys of the output rows. */
static bool
config_output_key(const char *key)
{
	size_t i;

	for (i = 0; i < regmap_rows_len; i++)
		if ((regmap_rows[i].wr == RW_DOUT ||
		    regmap_rows[i].wr == RW_AOUT) &&
		    strcmp(regmap_rows[i].maps_to, key) == 0)
			return true;
	return false;
}

/* robot.outputs: {"dout": 16, "aout": 4, ...}. */
static int
config_set_outputs(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	const cJSON *e;
	double d;
	size_t i;

	if (!cJSON_IsObject(v))
		return config_fail(x, k->doc.path, "expected an object of "
		    "output block: count, got %s", config_type_of(v));
	c->robot.n_outputs = 0;
	cJSON_ArrayForEach(e, v) {
		struct config_outputs *o;

		if (!config_output_key(e->string))
			return config_fail(x, k->doc.path, "\"%.40s\" is not an "
			    "output block (%s)", e->string, k->doc.range);
		if (!cJSON_IsNumber(e) || !json_number(e, &d) ||
		    d != floor(d) || d < (double)k->min || d > (double)k->max)
			return config_fail(x, k->doc.path, "%s: expected an "
			    "integer 0..256, got %s", e->string,
			    config_type_of(e));
		for (i = 0; i < c->robot.n_outputs; i++)
			if (strcmp(c->robot.outputs[i].key, e->string) == 0)
				return config_fail(x, k->doc.path, "%s given "
				    "twice", e->string);
		if (c->robot.n_outputs >= CONFIG_MAX_OUTPUTS)
			return config_fail(x, k->doc.path, "at most %d blocks",
			    CONFIG_MAX_OUTPUTS);
		o = &c->robot.outputs[c->robot.n_outputs++];
		snprintf(o->key, sizeof(o->key), "%s", e->string);
		o->count = (unsigned)d;
	}
	return 0;
}

int
config_output_count(const struct config *c, const char *key)
{
	size_t i;

	for (i = 0; i < c->robot.n_outputs; i++)
		if (strcmp(c->robot.outputs[i].key, key) == 0)
			return (int)c->robot.outputs[i].count;
	return -1;
}

static bool config_is_address(const char *s);

/* A path key of modbus.tls: "" or a file name. */
static int
config_tls_path(struct config_ctx *x, const char *path, const cJSON *v,
    char *dst, size_t size)
{
	if (!cJSON_IsString(v))
		return config_fail(x, path, "expected a file name, got %s",
		    config_type_of(v));
	if (strlen(v->valuestring) >= size)
		return config_fail(x, path, "longer than %zu characters",
		    size - 1);
	snprintf(dst, size, "%s", v->valuestring);
	return 0;
}

/* The write groups' names, for messages: "mailbox, raw, ...". */
static void
config_group_names(char *buf, size_t len)
{
	unsigned g;
	size_t n = 0;

	buf[0] = '\0';
	for (g = RG_NONE + 1; g < RG__COUNT && n < len; g++)
		n += (size_t)snprintf(buf + n, len - n, "%s%s", n > 0 ? ", " : "",
		    regmap_group_name((enum reg_group)g));
}

/* A role's {"write": ["outputs", ...]}: the groups it may write. */
static int
config_tls_role_groups(struct config_ctx *x, const char *role,
    const cJSON *v, uint32_t *groups)
{
	char path[160], names[128];
	const cJSON *e, *w;
	enum reg_group g;

	config_group_names(names, sizeof(names));
	cJSON_ArrayForEach(e, v) {
		snprintf(path, sizeof(path), "modbus.tls.roles.%s.%.60s", role,
		    e->string);
		if (strcmp(e->string, "write") != 0)
			return config_fail(x, path, "unknown key (known: write)");
		if (cJSON_GetObjectItemCaseSensitive(v, e->string) != e)
			return config_fail(x, path, "key given twice");
	}
	w = cJSON_GetObjectItemCaseSensitive(v, "write");
	snprintf(path, sizeof(path), "modbus.tls.roles.%s%s", role,
	    w != NULL ? ".write" : "");
	if (!cJSON_IsArray(w))
		return config_fail(x, path, "expected {\"write\": [group, ...]}, "
		    "the groups one of: %s", names);
	*groups = 0;
	cJSON_ArrayForEach(e, w) {
		if (!cJSON_IsString(e))
			return config_fail(x, path, "expected group names (%s), "
			    "got %s", names, config_type_of(e));
		if ((g = regmap_group_find(e->valuestring)) == RG_NONE)
			return config_fail(x, path, "unknown group \"%s\" (known: "
			    "%s)", e->valuestring, names);
		if ((*groups & REG_GROUP_BIT(g)) != 0)
			return config_fail(x, path, "\"%s\" given twice",
			    e->valuestring);
		*groups |= REG_GROUP_BIT(g);
	}
	return 0;
}

/*
 * modbus.tls.roles: {"operator": "rw", "viewer": "r", "io": {"write":
 * ["outputs"]}}: a role reads only, writes every group, or writes the
 * groups named.
 */
static int
config_tls_roles(struct config_ctx *x, const cJSON *v, struct config_tls *t)
{
	const char *path = "modbus.tls.roles";
	const cJSON *e;

	if (!cJSON_IsObject(v))
		return config_fail(x, path, "expected an object of role: \"r\", "
		    "\"rw\" or {\"write\": [group, ...]}, got %s",
		    config_type_of(v));
	t->n_roles = 0;
	cJSON_ArrayForEach(e, v) {
		struct config_role *r;

		if (e->string[0] == '\0' ||
		    strlen(e->string) >= sizeof(r->name))
			return config_fail(x, path, "role names are 1..%zu "
			    "characters", sizeof(r->name) - 1);
		if (!cJSON_IsObject(e) && (!cJSON_IsString(e) ||
		    (strcmp(e->valuestring, "r") != 0 &&
		    strcmp(e->valuestring, "rw") != 0)))
			return config_fail(x, path, "%s: expected \"r\" (read "
			    "only), \"rw\" (read and write) or {\"write\": "
			    "[group, ...]}, got %s%s%s",
			    e->string, cJSON_IsString(e) ? "\"" : "",
			    cJSON_IsString(e) ? e->valuestring :
			    config_type_of(e), cJSON_IsString(e) ? "\"" : "");
		if (cJSON_GetObjectItemCaseSensitive(v, e->string) != e)
			return config_fail(x, path, "%s given twice", e->string);
		if (t->n_roles >= CONFIG_MAX_ROLES)
			return config_fail(x, path, "at most %d roles",
			    CONFIG_MAX_ROLES);
		r = &t->roles[t->n_roles++];
		snprintf(r->name, sizeof(r->name), "%s", e->string);
		if (cJSON_IsObject(e)) {
			if (config_tls_role_groups(x, r->name, e,
			    &r->write_groups) == -1)
				return -1;
		} else
			r->write_groups = strcmp(e->valuestring, "rw") == 0 ?
			    REG_GROUPS_ALL : 0;
	}
	return 0;
}

/* modbus.tls: an object of its own keys, each checked here. */
static int
config_set_tls(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	static const char *const keys = "listen, port, cert, key, ca, crl, "
	    "min_version, roles, require_role";
	struct config_tls *t = &c->modbus.tls;
	const cJSON *e, *dup;
	char path[96];
	double d;

	if (!cJSON_IsObject(v))
		return config_fail(x, k->doc.path, "expected an object (%s), "
		    "got %s", keys, config_type_of(v));
	cJSON_ArrayForEach(e, v) {
		snprintf(path, sizeof(path), "modbus.tls.%.60s", e->string);
		for (dup = e->next; dup != NULL; dup = dup->next)
			if (strcmp(dup->string, e->string) == 0)
				return config_fail(x, path, "key given twice");
		if (strcmp(e->string, "listen") == 0) {
			if (config_tls_path(x, path, e, t->listen,
			    sizeof(t->listen)) == -1)
				return -1;
		} else if (strcmp(e->string, "port") == 0) {
			if (!cJSON_IsNumber(e) || !json_number(e, &d) ||
			    d != floor(d) || d < 1 || d > 65535)
				return config_fail(x, path, "expected an integer "
				    "1..65535");
			t->port = (unsigned)d;
		} else if (strcmp(e->string, "cert") == 0) {
			if (config_tls_path(x, path, e, t->cert,
			    sizeof(t->cert)) == -1)
				return -1;
		} else if (strcmp(e->string, "key") == 0) {
			if (config_tls_path(x, path, e, t->key,
			    sizeof(t->key)) == -1)
				return -1;
		} else if (strcmp(e->string, "ca") == 0) {
			if (config_tls_path(x, path, e, t->ca,
			    sizeof(t->ca)) == -1)
				return -1;
		} else if (strcmp(e->string, "crl") == 0) {
			if (config_tls_path(x, path, e, t->crl,
			    sizeof(t->crl)) == -1)
				return -1;
		} else if (strcmp(e->string, "min_version") == 0) {
			if (!cJSON_IsString(e) ||
			    (strcmp(e->valuestring, "1.2") != 0 &&
			    strcmp(e->valuestring, "1.3") != 0))
				return config_fail(x, path, "expected \"1.2\" or "
				    "\"1.3\" (TLS versions before 1.2 are not "
				    "allowed by Modbus/TCP Security)");
			t->tls13 = strcmp(e->valuestring, "1.3") == 0;
		} else if (strcmp(e->string, "roles") == 0) {
			if (config_tls_roles(x, e, t) == -1)
				return -1;
		} else if (strcmp(e->string, "require_role") == 0) {
			if (!cJSON_IsBool(e))
				return config_fail(x, path, "expected true or "
				    "false, got %s", config_type_of(e));
			t->require_role = cJSON_IsTrue(e);
		} else
			return config_fail(x, path, "unknown key (known in "
			    "modbus.tls: %s)", keys);
	}
	if (t->cert[0] == '\0' && t->key[0] == '\0' && t->ca[0] == '\0')
		return 0;	/* off */
	if (t->cert[0] == '\0' || t->key[0] == '\0' || t->ca[0] == '\0')
		return config_fail(x, k->doc.path, "cert, key and ca are all "
		    "needed (the server's certificate, its private key and the "
		    "CA clients are checked against)");
	if (t->listen[0] != '\0' && !config_is_address(t->listen))
		return config_fail(x, "modbus.tls.listen", "\"%s\" is not an "
		    "IPv4 or IPv6 address", t->listen);
	return 0;
}

/* Applies one key's JSON value after checking its type and range. */
static int
config_set(struct config_ctx *x, const struct ck *k, const cJSON *v,
    struct config *c)
{
	int level;

	switch (k->type) {
	case CK_STR:
		if (!cJSON_IsString(v) || v->valuestring[0] == '\0')
			return config_fail(x, k->doc.path, "expected a non-empty "
			    "string (%s), got %s", k->doc.range,
			    cJSON_IsString(v) ? "\"\"" : config_type_of(v));
		if (strlen(v->valuestring) >= k->size)
			return config_fail(x, k->doc.path, "longer than %zu "
			    "characters", k->size - 1);
		memcpy((char *)c + k->off, v->valuestring,
		    strlen(v->valuestring) + 1);
		return 0;
	case CK_UINT:
		return config_set_uint(x, k, v, c);
	case CK_BOOL:
		if (!cJSON_IsBool(v))
			return config_fail(x, k->doc.path, "expected true or false, "
			    "got %s", config_type_of(v));
		*(bool *)((char *)c + k->off) = cJSON_IsTrue(v);
		return 0;
	case CK_ENUM:
		return config_set_enum(x, k, v, c);
	case CK_LEVEL:
		level = cJSON_IsString(v) ? log_level_from_name(v->valuestring)
					  : -1;
		if (level < 0)
			return config_fail(x, k->doc.path, "expected one of %s",
			    k->doc.range);
		/* log_level_from_name takes "warn" and any case; the file
		   takes the names as documented, one spelling each. */
		if (strcmp(v->valuestring, log_level_name(level)) != 0)
			return config_fail(x, k->doc.path, "\"%s\" is not one "
			    "of %s (did you mean \"%s\"?)", v->valuestring,
			    k->doc.range, log_level_name(level));
		*(int *)(void *)((char *)c + k->off) = level;
		return 0;
	case CK_UNITS:
		return config_set_units(x, k, v, c);
	case CK_CIDRS:
		return config_set_cidrs(x, k, v, c);
	case CK_DENY:
		return config_set_deny(x, k, v, c);
	case CK_PROGRAMS:
		return config_set_programs(x, k, v, c);
	case CK_OUTPUTS:
		return config_set_outputs(x, k, v, c);
	case CK_TLS:
		return config_set_tls(x, k, v, c);
	}
	return -1;
}

static bool
config_is_address(const char *s)
{
	struct sockaddr_in6 sin6;

	return inet_pton(AF_INET, s, &sin6) == 1 ||
	    inet_pton(AF_INET6, s, &sin6) == 1;
}

/* Of two keys a rule concerns, the one the file gives (for its line). */
static const char *
config_either(struct config_ctx *x, const char *a, const char *b)
{
	return config_locate(x->text, a) > 0 ? a : b;
}

/* Rules between keys, checked once all keys are read. */
static int
config_cross_check(struct config_ctx *x, const struct config *c)
{
	struct sockaddr_in6 sin6;

	if (c->robot.backoff_min_ms > c->robot.backoff_max_ms)
		return config_fail(x, config_either(x, "robot.backoff_min_ms",
		    "robot.backoff_max_ms"), "robot.backoff_min_ms (%u) must not "
		    "exceed robot.backoff_max_ms (%u)", c->robot.backoff_min_ms,
		    c->robot.backoff_max_ms);
	if (c->robot.command_port == c->robot.feed_port)
		return config_fail(x, config_either(x, "robot.feed_port",
		    "robot.command_port"), "robot.command_port and "
		    "robot.feed_port must differ (both %u)",
		    c->robot.command_port);
	if (c->robot.feed_period_ms != 0 && c->robot.feed_period_ms < 8)
		return config_fail(x, "robot.feed_period_ms", "%u is out of "
		    "range (0, 8..60000): the controller cycle is 8 ms",
		    c->robot.feed_period_ms);
	if (c->robot.feed_period_ms != 0 &&
	    c->robot.feed_stale_ms <= c->robot.feed_period_ms)
		return config_fail(x, config_either(x, "robot.feed_stale_ms",
		    "robot.feed_period_ms"), "robot.feed_stale_ms (%u) must "
		    "exceed robot.feed_period_ms (%u)", c->robot.feed_stale_ms,
		    c->robot.feed_period_ms);
	if (c->safety.heartbeat_timeout_ms != 0 &&
	    c->safety.heartbeat_timeout_ms < 50)
		return config_fail(x, "safety.heartbeat_timeout_ms", "%u is out "
		    "of range (0, 50..600000)", c->safety.heartbeat_timeout_ms);
	if (inet_pton(AF_INET, c->modbus.listen, &sin6) != 1 &&
	    inet_pton(AF_INET6, c->modbus.listen, &sin6) != 1)
		return config_fail(x, "modbus.listen", "\"%s\" is not an IPv4 "
		    "or IPv6 address", c->modbus.listen);
	if (c->modbus.port == 0 && c->modbus.tls.cert[0] == '\0')
		return config_fail(x, "modbus.port", "0 switches plain Modbus "
		    "TCP off, and modbus.tls is off too: nothing would listen "
		    "(give modbus.tls cert, key and ca)");
	return 0;
}

/* Lists the keys of a section, for "unknown key" messages. */
static void
config_known_keys(const char *section, char *buf, size_t len)
{
	size_t i, sl = strlen(section);

	buf[0] = '\0';
	for (i = 0; i < N_KEYS; i++)
		if (strncmp(config_keys[i].doc.path, section, sl) == 0 &&
		    config_keys[i].doc.path[sl] == '.') {
			if (buf[0] != '\0')
				strncat(buf, ", ", len - strlen(buf) - 1);
			strncat(buf, config_keys[i].doc.path + sl + 1,
			    len - strlen(buf) - 1);
		}
}

static int config_check_nul(const char *name, const char *text, size_t len,
    char *err, size_t errlen);
/*
 * After cJSON refused text: looks for the two mistakes hand-edited files
 * make most, a trailing comma before } or ] and a missing comma between
 * two values, and places them where they are (cJSON's error offset points
 * past them, at the next line). Sets *off (the comma, or the end of the
 * value a comma should follow) and *hint; -1 when it is something else.
 */
static int
config_syntax_mistake(const char *text, size_t *off, const char **hint)
{
	enum { WANT_VALUE, WANT_KEY, WANT_COLON, WANT_NEXT } want = WANT_VALUE;
	char stack[64];
	int depth = 0;
	const char *p = text, *comma = NULL, *last = NULL;

	while (*p != '\0') {
		char ch = *p;

		if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') {
			p++;
			continue;
		}
		if ((ch == '}' || ch == ']') && comma != NULL &&
		    depth > 0 && stack[depth - 1] == (ch == '}' ? '{' : '[')) {
			*off = (size_t)(comma - text);
			*hint = ch == '}' ? "trailing comma before }: JSON "
			    "allows none after the last key"
					  : "trailing comma before ]: JSON "
			    "allows none after the last element";
			return 0;
		}
		switch (want) {
		case WANT_NEXT:
			if (depth == 0)
				return -1;
			if (ch == ',') {
				comma = p++;
				want = stack[depth - 1] == '{' ? WANT_KEY
							       : WANT_VALUE;
				continue;
			}
			if (ch == (stack[depth - 1] == '{' ? '}' : ']')) {
				depth--;
				last = p++;
				continue;
			}
			if (ch == '"' || ch == '{' || ch == '[' ||
			    config_is_word(ch)) {
				*off = (size_t)(last - text) + 1;
				*hint = "missing comma after this value, before "
				    "the next one";
				return 0;
			}
			return -1;
		case WANT_KEY:
			if (ch == '}' && comma == NULL) {	/* {} */
				depth--;
				last = p++;
				want = WANT_NEXT;
				continue;
			}
			if (ch != '"')
				return -1;
			p = config_skip_string(p);
			want = WANT_COLON;
			break;
		case WANT_COLON:
			if (ch != ':')
				return -1;
			p++;
			want = WANT_VALUE;
			break;
		case WANT_VALUE:
			if (ch == ']' && comma == NULL && depth > 0 &&
			    stack[depth - 1] == '[') {	/* [] */
				depth--;
				last = p++;
				want = WANT_NEXT;
				continue;
			}
			if (ch == '{' || ch == '[') {
				if (depth >= (int)sizeof(stack))
					return -1;
				stack[depth++] = ch;
				p++;
				want = ch == '{' ? WANT_KEY : WANT_VALUE;
				break;
			}
			if (ch == '"') {
				p = config_skip_string(p);
				if (p[-1] != '"')
					return -1;
			} else if (config_is_word(ch)) {
				while (config_is_word(*p))
					p++;
			} else
				return -1;
			last = p - 1;
			want = WANT_NEXT;
			break;
		}
		comma = NULL;
	}
	return -1;
}

int
config_parse(const char *name, const char *text, struct config *c, char *err,
    size_t errlen)
{
	struct config_ctx x = {name, text, err, errlen};
	const char *end = NULL;
	const cJSON *sec, *item, *dup;
	char path[160], known[512];
	unsigned line, col;
	cJSON *root;
	size_t i;
	int rc = -1;

	config_defaults(c);
	snprintf(c->path, sizeof(c->path), "%s", name);
	if (config_check_nul(name, text, strlen(text), err, errlen) == -1)
		return -1;
	root = cJSON_ParseWithOpts(text, &end, true);
	if (root == NULL) {
		size_t off = end != NULL ? (size_t)(end - text) : 0;
		/* Show what follows the error, on one line. */
		size_t n = strcspn(text + off, "\r\n");

		const char *hint = NULL;
		size_t at = 0;

		/* Only a mistake at or before where cJSON stopped: an earlier
		   error of another kind is reported as cJSON found it. */
		if (config_syntax_mistake(text, &at, &hint) == 0 && at <= off) {
			config_linecol(text, at, &line, &col);
			snprintf(err, errlen, "%s:%u:%u: syntax error: %s", name,
			    line, col, hint);
			return -1;
		}
		config_linecol(text, off, &line, &col);
		if (text[off] == '\0')
			snprintf(err, errlen, "%s:%u:%u: syntax error: invalid "
			    "JSON at the end of the file", name, line, col);
		else
			snprintf(err, errlen, "%s:%u:%u: syntax error: invalid "
			    "JSON near \"%.*s\"", name, line, col,
			    (int)(n < 20 ? n : 20), text + off);
		return -1;
	}
	if (!cJSON_IsObject(root)) {
		config_fail(&x, NULL, "the file must hold one JSON object");
		goto out;
	}
	cJSON_ArrayForEach(sec, root) {
		for (i = 0; i < 5; i++)
			if (strcmp(sec->string, config_sections[i]) == 0)
				break;
		if (i == 5) {
			config_fail(&x, sec->string, "unknown section (known: "
			    "robot, modbus, commands, safety, log)");
			goto out;
		}
		for (dup = sec->next; dup != NULL; dup = dup->next)
			if (strcmp(dup->string, sec->string) == 0) {
				config_fail(&x, sec->string, "section given "
				    "twice");
				goto out;
			}
		if (!cJSON_IsObject(sec)) {
			config_fail(&x, sec->string, "expected an object, got %s",
			    config_type_of(sec));
			goto out;
		}
		cJSON_ArrayForEach(item, sec) {
			snprintf(path, sizeof(path), "%s.%s", sec->string,
			    item->string);
			for (i = 0; i < N_KEYS; i++)
				if (strcmp(config_keys[i].doc.path, path) == 0)
					break;
			if (i == N_KEYS) {
				config_known_keys(sec->string, known,
				    sizeof(known));
				config_fail(&x, path, "unknown key (known in "
				    "%s: %s)", sec->string, known);
				goto out;
			}
			for (dup = item->next; dup != NULL; dup = dup->next)
				if (strcmp(dup->string, item->string) == 0) {
					config_fail(&x, path, "key given twice");
					goto out;
				}
			if (config_set(&x, &config_keys[i], item, c) == -1)
				goto out;
		}
	}
	rc = config_cross_check(&x, c);
	c->modbus.plain = c->modbus.port != 0;
out:
	cJSON_Delete(root);
	return rc;
}

/*
 * The dotted key path at byte `at` of text (the key whose value, or list
 * of values, holds it), for NUL messages; "" outside every key.
 */
static void
config_path_at(const char *text, size_t at, char *out, size_t outlen)
{
	char keys[8][64];
	bool is_obj[9] = {false}, expect_key[9] = {false};
	int depth = 0, i;
	size_t p = 0, n, used;
	int w;

	memset(keys, 0, sizeof(keys));
	while (p < at) {
		char ch = text[p];

		if (ch == '{' || ch == '[') {
			if (depth >= 8)
				break;
			depth++;
			is_obj[depth] = ch == '{';
			expect_key[depth] = ch == '{';
			if (depth <= 8)
				keys[depth - 1][0] = '\0';
			p++;
		} else if (ch == '}' || ch == ']') {
			if (depth > 0)
				depth--;
			if (depth > 0)
				keys[depth - 1][0] = '\0';	/* its value ended */
			p++;
		} else if (ch == ',') {
			expect_key[depth] = is_obj[depth];
			p++;
		} else if (ch == '"') {
			size_t q = p + 1;

			while (q < at && text[q] != '"')
				q += text[q] == '\\' ? 2 : 1;
			if (depth > 0 && is_obj[depth] && expect_key[depth]) {
				n = q - p - 1;
				if (n >= sizeof(keys[0]))
					n = sizeof(keys[0]) - 1;
				memcpy(keys[depth - 1], text + p + 1, n);
				keys[depth - 1][n] = '\0';
				expect_key[depth] = false;
			}
			p = q + 1;
		} else
			p++;
	}
	out[0] = '\0';
	for (i = 0, used = 0; i < depth && i < 8 && used < outlen; i++) {
		if (!is_obj[i + 1] || keys[i][0] == '\0')
			continue;
		w = snprintf(out + used, outlen - used, "%s%s",
		    used > 0 ? "." : "", keys[i]);
		if (w < 0)
			break;
		used += (size_t)w;
	}
}

/*
 * Refuses a NUL byte anywhere in the file and a \u0000 escape in any
 * string: C strings end there, so the text after it would be dropped
 * without a word ("a\u0000b" read as "a"). Returns -1 with the line and
 * key in err.
 */
static int
config_check_nul(const char *name, const char *text, size_t len, char *err,
    size_t errlen)
{
	size_t i, at = len;
	bool in_str = false, escape = false;
	unsigned line, col;
	char key[160];

	for (i = 0; i < len && at == len; i++) {
		if (text[i] == '\0')
			at = i;
		else if (escape) {
			escape = false;
			if (text[i] == 'u' && i + 4 < len &&
			    strncmp(text + i + 1, "0000", 4) == 0)
				at = i - 1;
		} else if (in_str && text[i] == '\\')
			escape = true;
		else if (text[i] == '"')
			in_str = !in_str;
	}
	if (at == len)
		return 0;
	config_linecol(text, at, &line, &col);
	config_path_at(text, at, key, sizeof(key));
	snprintf(err, errlen, "%s:%u:%u: %s%s%s", name, line, col, key,
	    key[0] != '\0' ? ": " : "", text[at] == '\0' ?
	    "a NUL byte in the file (is it a text file?)" :
	    "a NUL character (\\u0000) in a string; text after it would "
	    "be lost");
	return -1;
}

/*
 * Reads the file without ever blocking the event loop: opened with
 * O_NONBLOCK (a FIFO with no writer would block in open), then refused
 * unless it is a regular file (a FIFO, directory or device would block or
 * never end in read), then read whole.
 */
static char *
config_read_file(const char *path, size_t *lenp, char *err, size_t errlen)
{
	struct stat st;
	char *text = NULL;
	size_t got = 0;
	ssize_t r;
	int fd;

	fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
	if (fd == -1) {
		snprintf(err, errlen, "%s: cannot open: %s", path,
		    strerror(errno));
		return NULL;
	}
	if (fstat(fd, &st) == -1) {
		snprintf(err, errlen, "%s: cannot read: %s", path,
		    strerror(errno));
		goto fail;
	}
	if (!S_ISREG(st.st_mode)) {
		snprintf(err, errlen, "%s: is %s, not a regular file", path,
		    S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ?
		    "a FIFO" : S_ISCHR(st.st_mode) ? "a character device" :
		    S_ISBLK(st.st_mode) ? "a block device" : S_ISSOCK(st.st_mode)
		    ? "a socket" : "not a file");
		goto fail;
	}
	if (st.st_size > CONFIG_MAX_BYTES) {
		snprintf(err, errlen, "%s: larger than 1 MiB", path);
		goto fail;
	}
	/* One byte more than the limit: a file that grew is still caught. */
	text = malloc(CONFIG_MAX_BYTES + 2);
	if (text == NULL) {
		snprintf(err, errlen, "%s: out of memory", path);
		goto fail;
	}
	while (got <= CONFIG_MAX_BYTES) {
		r = read(fd, text + got, CONFIG_MAX_BYTES + 1 - got);
		if (r == -1 && errno == EINTR)
			continue;
		if (r == -1) {
			snprintf(err, errlen, "%s: cannot read: %s", path,
			    strerror(errno));
			goto fail;
		}
		if (r == 0)
			break;
		got += (size_t)r;
	}
	if (got > CONFIG_MAX_BYTES) {
		snprintf(err, errlen, "%s: larger than 1 MiB", path);
		goto fail;
	}
	close(fd);
	text[got] = '\0';
	*lenp = got;
	return text;
fail:
	free(text);
	close(fd);
	return NULL;
}

int
config_load(const char *path, struct config *c, char *err, size_t errlen)
{
	size_t len;
	char *text;
	int rc;

	text = config_read_file(path, &len, err, errlen);
	if (text == NULL)
		return -1;
	rc = config_check_nul(path, text, len, err, errlen);
	if (rc == 0)
		rc = config_parse(path, text, c, err, errlen);
	free(text);
	return rc;
}

/* modbus.tls as JSON text, one key a line (as the shipped file). */
static void
config_tls_value(const struct config_tls *t, struct sbuf *b)
{
	size_t i;

	sbuf_adds(b, "{\n      \"listen\": ");
	json_wire_string(b, t->listen);
	sbuf_printf(b, ",\n      \"port\": %u,\n      \"cert\": ", t->port);
	json_wire_string(b, t->cert);
	sbuf_adds(b, ",\n      \"key\": ");
	json_wire_string(b, t->key);
	sbuf_adds(b, ",\n      \"ca\": ");
	json_wire_string(b, t->ca);
	sbuf_adds(b, ",\n      \"crl\": ");
	json_wire_string(b, t->crl);
	sbuf_printf(b, ",\n      \"min_version\": \"%s\",\n      "
	    "\"roles\": {", t->tls13 ? "1.3" : "1.2");
	for (i = 0; i < t->n_roles; i++) {
		uint32_t w = t->roles[i].write_groups;
		unsigned g;
		bool first = true;

		sbuf_adds(b, i > 0 ? ", " : "");
		json_wire_string(b, t->roles[i].name);
		if (w == 0 || w == REG_GROUPS_ALL) {
			sbuf_adds(b, w != 0 ? ": \"rw\"" : ": \"r\"");
			continue;
		}
		/* Some groups: named in enum reg_group's order. */
		sbuf_adds(b, ": {\"write\": [");
		for (g = RG_NONE + 1; g < RG__COUNT; g++) {
			if ((w & REG_GROUP_BIT(g)) == 0)
				continue;
			sbuf_adds(b, first ? "" : ", ");
			json_wire_string(b, regmap_group_name((enum reg_group)g));
			first = false;
		}
		sbuf_adds(b, "]}");
	}
	sbuf_printf(b, "},\n      \"require_role\": %s\n    }",
	    t->require_role ? "true" : "false");
}

/* One key's value as JSON text. */
static void
config_value(const struct config *c, const struct ck *k, struct sbuf *b)
{
	const char *p = (const char *)c + k->off;
	char net[64];
	size_t i;
	bool first = true;

	switch (k->type) {
	case CK_STR:
		json_wire_string(b, p);
		break;
	case CK_UINT:
		sbuf_printf(b, "%u", *(const unsigned *)(const void *)p);
		break;
	case CK_BOOL:
		sbuf_adds(b, *(const bool *)p ? "true" : "false");
		break;
	case CK_ENUM:
		json_wire_string(b,
		    k->choices[*(const unsigned *)(const void *)p]);
		break;
	case CK_LEVEL:
		json_wire_string(b,
		    log_level_name(*(const int *)(const void *)p));
		break;
	case CK_UNITS:
		if (c->modbus.any_unit) {
			sbuf_adds(b, "\"any\"");
			break;
		}
		sbuf_adds(b, "[");
		for (i = 0; i < 256; i++)
			if (c->modbus.unit_ids[i / 8] & (1u << (i % 8))) {
				sbuf_printf(b, "%s%zu", first ? "" : ", ", i);
				first = false;
			}
		sbuf_adds(b, "]");
		break;
	case CK_CIDRS: {
		const struct acl *acl = (const struct acl *)(const void *)p;

		sbuf_adds(b, "[");
		for (i = 0; i < acl->n; i++) {
			acl_format(&acl->e[i], net, sizeof(net));
			if (i > 0)
				sbuf_adds(b, ", ");
			json_wire_string(b, net);
		}
		sbuf_adds(b, "]");
		break;
	}
	case CK_DENY:
		sbuf_adds(b, "[");
		for (i = 0; i < c->commands.n_deny; i++) {
			if (i > 0)
				sbuf_adds(b, ", ");
			json_wire_string(b, c->commands.deny[i]);
		}
		sbuf_adds(b, "]");
		break;
	case CK_OUTPUTS:
		sbuf_adds(b, "{");
		for (i = 0; i < c->robot.n_outputs; i++) {
			sbuf_adds(b, i > 0 ? ", " : "");
			json_wire_string(b, c->robot.outputs[i].key);
			sbuf_printf(b, ": %u", c->robot.outputs[i].count);
		}
		sbuf_adds(b, "}");
		break;
	case CK_TLS:
		config_tls_value(&c->modbus.tls, b);
		break;
	case CK_PROGRAMS:
		sbuf_adds(b, "{");
		for (i = 0; i < c->commands.n_programs; i++) {
			sbuf_printf(b, "%s\"%u\": ", i > 0 ? ", " : "",
			    c->commands.programs[i].number);
			json_wire_string(b, c->commands.programs[i].name);
		}
		sbuf_adds(b, "}");
		break;
	}
}

void
config_print(const struct config *c, FILE *f)
{
	const char *section = NULL;
	struct sbuf b;
	size_t i, sl;

	sbuf_init(&b);
	sbuf_adds(&b, "{\n");
	for (i = 0; i < N_KEYS; i++) {
		const struct ck *k = &config_keys[i];

		sl = (size_t)(strchr(k->doc.path, '.') - k->doc.path);
		if (section == NULL || strncmp(section, k->doc.path, sl) != 0 ||
		    section[sl] != '.') {
			if (section != NULL)
				sbuf_adds(&b, "\n  },\n");
			sbuf_printf(&b, "  \"%.*s\": {\n", (int)sl, k->doc.path);
		} else
			sbuf_adds(&b, ",\n");
		section = k->doc.path;
		sbuf_printf(&b, "    \"%s\": ", k->doc.path + sl + 1);
		config_value(c, k, &b);
	}
	sbuf_adds(&b, "\n  }\n}\n");
	if (b.p != NULL)
		fputs(b.p, f);
	sbuf_free(&b);
}

size_t
config_restart_keys(const struct config *a, const struct config *b,
    char *buf, size_t len)
{
	struct sbuf va, vb;
	size_t i, n = 0;

	buf[0] = '\0';
	for (i = 0; i < N_KEYS; i++) {
		if (config_keys[i].doc.reloadable)
			continue;
		sbuf_init(&va);
		sbuf_init(&vb);
		config_value(a, &config_keys[i], &va);
		config_value(b, &config_keys[i], &vb);
		if (va.p != NULL && vb.p != NULL && strcmp(va.p, vb.p) != 0) {
			if (n++ > 0)
				strncat(buf, ", ", len - strlen(buf) - 1);
			strncat(buf, config_keys[i].doc.path, len - strlen(buf) - 1);
		}
		sbuf_free(&va);
		sbuf_free(&vb);
	}
	return n;
}

void
config_take_reloadable(struct config *run, const struct config *c)
{
	size_t i;

	for (i = 0; i < N_KEYS; i++) {
		const struct ck *k = &config_keys[i];
		char *dst = (char *)run + k->off;
		const char *src = (const char *)c + k->off;

		if (!k->doc.reloadable)
			continue;
		switch (k->type) {
		case CK_STR:
			memcpy(dst, src, k->size);
			break;
		case CK_UINT:
		case CK_ENUM:
			memcpy(dst, src, sizeof(unsigned));
			break;
		case CK_BOOL:
			memcpy(dst, src, sizeof(bool));
			break;
		case CK_LEVEL:
			memcpy(dst, src, sizeof(int));
			break;
		case CK_CIDRS:
			memcpy(dst, src, sizeof(struct acl));
			break;
		case CK_UNITS:
			run->modbus.any_unit = c->modbus.any_unit;
			memcpy(run->modbus.unit_ids, c->modbus.unit_ids,
			    sizeof(run->modbus.unit_ids));
			break;
		case CK_DENY:
			memcpy(run->commands.deny, c->commands.deny,
			    sizeof(run->commands.deny));
			run->commands.n_deny = c->commands.n_deny;
			break;
		case CK_OUTPUTS:
			memcpy(run->robot.outputs, c->robot.outputs,
			    sizeof(run->robot.outputs));
			run->robot.n_outputs = c->robot.n_outputs;
			break;
		case CK_PROGRAMS:
			memcpy(run->commands.programs, c->commands.programs,
			    sizeof(run->commands.programs));
			run->commands.n_programs = c->commands.n_programs;
			break;
		case CK_TLS: {
			/* The listener's address and port stay (a restart
			   moves them): the rest, files included, reloads. */
			struct config_tls t = c->modbus.tls;

			if (run->modbus.tls.cert[0] == '\0' ||
			    t.cert[0] == '\0')
				break;	/* on or off: at a restart */
			memcpy(t.listen, run->modbus.tls.listen,
			    sizeof(t.listen));
			t.port = run->modbus.tls.port;
			run->modbus.tls = t;
			break;
		}
		}
	}
	snprintf(run->path, sizeof(run->path), "%s", c->path);
}

bool
config_unit_allowed(const struct config *c, uint8_t unit)
{
	return c->modbus.any_unit ||
	    (c->modbus.unit_ids[unit / 8] & (1u << (unit % 8))) != 0;
}

bool
config_denied(const struct config *c, const char *cmdname)
{
	size_t i;

	for (i = 0; i < c->commands.n_deny; i++)
		if (strcmp(c->commands.deny[i], cmdname) == 0)
			return true;
	return false;
}

const char *
config_program(const struct config *c, unsigned n)
{
	size_t i;

	for (i = 0; i < c->commands.n_programs; i++)
		if (c->commands.programs[i].number == n)
			return c->commands.programs[i].name;
	return NULL;
}

const struct config_key_doc *
config_key_doc(size_t i)
{
	return i < N_KEYS ? &config_keys[i].doc : NULL;
}
