/*
 * mock_cmds_io.c: the mock's handlers of the IO commands (digital and
 * analog IO of every type, the extension module, function inputs) and of
 * the tool IO (TIO) and its RS485 channels and signals.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mock_cmds.h"

/* --- IO ----------------------------------------------------------------- */

/* type (default cabinet), 1-based index and the ignored submod. */
static int
io_args(const cJSON *req, cJSON *reply, int *type, int *idx)
{
	double d;

	if (mc_req_int(req, reply, "type", 0.0, 0, 6, type) == -1 ||
	    mc_req_int(req, reply, "index", REQ, -100000, 100000, idx) == -1 ||
	    mc_req_num(req, reply, "submod", 0.0, -BIG, BIG, &d) == -1)
		return -1;
	return 0;
}

HANDLER(set_digital_output)
{
	const char *msg = NULL;
	int type, idx, v;

	if (io_args(req, reply, &type, &idx) == -1 ||
	    mc_req_int(req, reply, "value", REQ, 0, 1, &v) == -1)
		return;
	if (mock_set_dout(m, type, idx, v, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(get_digital_output)
{
	const char *msg = NULL;
	int type, idx, v;

	if (io_args(req, reply, &type, &idx) == -1)
		return;
	if (mock_get_dout(m, type, idx, &v, &msg) == -1)
		mc_model_fail(reply, msg);
	else
		cJSON_AddNumberToObject(reply, "value", v);
}

HANDLER(get_digital_input)
{
	const char *msg = NULL;
	int type, idx, v;

	if (io_args(req, reply, &type, &idx) == -1)
		return;
	if (mock_get_din(m, type, idx, &v, &msg) == -1)
		mc_model_fail(reply, msg);
	else
		cJSON_AddNumberToObject(reply, "value", v);
}

/*
 * Every input of one type: the cabinet's 16 physical inputs, or as many
 * as the model has of another type.
 */
HANDLER(get_digital_input_status)
{
	const char *msg = NULL;
	cJSON *a;
	double d;
	int type, i, v, n;

	if (mc_req_int(req, reply, "type", 0.0, 0, 6, &type) == -1 ||
	    mc_req_num(req, reply, "submod", 0.0, -BIG, BIG, &d) == -1)
		return;
	if (mock_get_din(m, type, 1, &v, &msg) == -1) {
		mc_model_fail(reply, msg);
		return;
	}
	if ((a = cJSON_CreateArray()) == NULL) {
		mc_oom(reply);
		return;
	}
	n = type == JAKA_IO_CABINET ? 16 : 256;
	for (i = 1; i <= n && mock_get_din(m, type, i, &v, &msg) == 0; i++)
		cJSON_AddItemToArray(a, cJSON_CreateNumber(v));
	mc_put(reply, "din_status", a);
}

HANDLER(set_analog_output)
{
	const char *msg = NULL;
	double v;
	int type, idx;

	if (io_args(req, reply, &type, &idx) == -1 ||
	    mc_req_num(req, reply, "value", REQ, -BIG, BIG, &v) == -1)
		return;
	if (mock_set_aout(m, type, idx, v, &msg) == -1)
		mc_model_fail(reply, msg);
}

HANDLER(get_analog_output)
{
	const char *msg = NULL;
	double v;
	int type, idx;

	if (io_args(req, reply, &type, &idx) == -1)
		return;
	if (mock_get_aout(m, type, idx, &v, &msg) == -1)
		mc_model_fail(reply, msg);
	else
		mc_put_float(reply, "value", v);
}

/* Appends "[v, v, ...]" of n values to a text buffer. */
static void
list_text(char *buf, size_t size, const double *v, size_t n, bool pairs)
{
	size_t i, len;

	len = strlen(buf);
	snprintf(buf + len, size - len, "[");
	for (i = 0; i < n; i++) {
		len = strlen(buf);
		if (pairs)
			snprintf(buf + len, size - len, "%s[0, %g]",
			    i > 0 ? ", " : "", v[i]);
		else
			snprintf(buf + len, size - len, "%s%g",
			    i > 0 ? ", " : "", v[i]);
	}
	len = strlen(buf);
	snprintf(buf + len, size - len, "]");
}

/*
 * The one extension module the mock's feed shows (Modbus TCP, 16 DI/DO,
 * 8 AI/AO); setup and status are JSON text inside strings, as on the
 * controller.
 */
HANDLER(get_extio_status)
{
	const struct mock_state *st = &m->st;
	char status[2048];
	double di[16], dout[16];
	cJSON *o;
	size_t i;

	for (i = 0; i < 16; i++) {
		di[i] = st->ext_din[i];
		dout[i] = st->ext_dout[i];
	}
	snprintf(status, sizeof(status), "[[1, 0, 0, ");
	list_text(status, sizeof(status), di, 16, false);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    ", ");
	list_text(status, sizeof(status), dout, 16, false);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    ", ");
	list_text(status, sizeof(status), st->ext_ain, 8, true);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    ", ");
	list_text(status, sizeof(status), st->ext_aout, 8, true);
	snprintf(status + strlen(status), sizeof(status) - strlen(status),
	    "]]");
	if ((o = cJSON_CreateObject()) == NULL) {
		mc_oom(reply);
		return;
	}
	cJSON_AddNumberToObject(o, "num", 1);
	mc_put(o, "mode", cJSON_Parse("[[1, 0, 0]]"));
	cJSON_AddStringToObject(o, "setup",
	    "[[1, \"MOCKIO\", [1, \"192.168.1.5\", 502], "
	    "[[0, 16], [0, 16], [0, 8], [0, 8]], \"ext_mock0001\", 1, "
	    "1000.0, 3, 1000, 1]]");
	cJSON_AddStringToObject(o, "status", status);
	mc_put(reply, "extio_status", o);
}

/* No input is a function input, as in the feed's funcdi. */
HANDLER(get_funcdi_status)
{
	cJSON *a = cJSON_CreateArray();
	int i;

	for (i = 0; a != NULL && i < 15; i++)
		cJSON_AddItemToArray(a, cJSON_Parse("[-1, -1]"));
	if (a == NULL)
		mc_oom(reply);
	else
		mc_put(reply, "funcdi_status", a);
}

/* --- TIO and RS485 ------------------------------------------------------ */

#define TIO_VOUT_DEF "{\"tio_vout_ena\": 0, \"tio_vout_vol\": 0}"

HANDLER(set_tio_vout_param)
{
	static const struct field f[] = {
		{"tio_vout_ena", F_INT, 0, 0, 1, false},
		{"tio_vout_vol", F_INT, 0, 0, 1, false},
	};

	mc_store(m, req, reply, "tio_vout", TIO_VOUT_DEF, FIELDS(f));
}

HANDLER(get_tio_vout_param)
{
	mc_show(m, reply, "tio_vout", TIO_VOUT_DEF);
}

#define RS_SIGNALS_MAX 8

/* Adds a signal, or changes the one of that name. */
HANDLER(add_tio_rs_signal)
{
	static const char *const reserved[] = {
		"cmdName", "errorCode", "errorMsg", "num",
	};
	const char *name;
	double freq;
	int chn, type, addr;
	cJSON *g, *s;
	size_t i;

	if ((name = mc_req_str(req, reply, "tio_signal_name", NULL, 20)) ==
	    NULL ||
	    mc_req_int(req, reply, "tio_signal_chnId", REQ, 0, 1, &chn) == -1 ||
	    mc_req_int(req, reply, "tio_signal_sigType", REQ, 0, 255,
	    &type) == -1 ||
	    mc_req_int(req, reply, "tio_signal_sigAddr", REQ, 0, 65535,
	    &addr) == -1 ||
	    mc_req_num(req, reply, "frequency", 1.0, 1e-3, 10.0, &freq) == -1)
		return;
	for (i = 0; i < nitems(reserved); i++)
		if (name[0] == '\0' || strcmp(name, reserved[i]) == 0) {
			mc_fail(reply, ERR_PARAM, "%s: bad signal name",
			    mc_rname(reply));
			return;
		}
	if ((g = mc_group(m, reply, "rs_signals", "{}")) == NULL)
		return;
	if (mc_member(g, name) == NULL &&
	    cJSON_GetArraySize(g) >= RS_SIGNALS_MAX) {
		mc_refuse(reply, "too many signals");
		return;
	}
	if ((s = cJSON_CreateObject()) == NULL) {
		mc_oom(reply);
		return;
	}
	mc_put_num(s, "sigType", type);
	mc_put_num(s, "sigAddr", addr);
	mc_put_num(s, "chnId", chn);
	mc_put_float(s, "frequency", freq);
	mc_put_num(s, "value", 0);
	mc_put(g, name, s);
}

HANDLER(get_rs485_signal_list)
{
	const cJSON *g = mc_group(m, reply, "rs_signals", "{}"), *s;

	if (g == NULL)
		return;
	cJSON_AddNumberToObject(reply, "num", cJSON_GetArraySize(g));
	cJSON_ArrayForEach(s, g)
		mc_put(reply, s->string, cJSON_Duplicate(s, 1));
}

HANDLER(del_tio_rs_signal)
{
	const char *name;
	cJSON *g;

	if ((name = mc_req_str(req, reply, "tio_signal_name", NULL,
	    0)) == NULL ||
	    (g = mc_group(m, reply, "rs_signals", "{}")) == NULL)
		return;
	if (mc_member(g, name) == NULL) {
		mc_refuse(reply, "no such signal");
		return;
	}
	cJSON_DeleteItemFromObjectCaseSensitive(g, name);
}

/*
 * pinMode by pinType: DI two nibbles of 0 (NPN) or 1 (PNP), reported as
 * 0..3; DO two nibbles of 0, 1, 2 or 0xF; AI 0 (analog) or 1 (RS485).
 */
HANDLER(set_tio_pin_mode)
{
	char key[8];
	int type, mode, lo, hi;
	cJSON *g;
	bool ok;

	if (mc_req_int(req, reply, "pinType", REQ, 0, 2, &type) == -1 ||
	    mc_req_int(req, reply, "pinMode", REQ, 0, 255, &mode) == -1)
		return;
	lo = mode & 0xf;
	hi = mode >> 4;
	if (type == 0)
		ok = lo <= 1 && hi <= 1;
	else if (type == 1)
		ok = (lo <= 2 || lo == 0xf) && (hi <= 2 || hi == 0xf);
	else
		ok = mode <= 1;
	if (!ok) {
		mc_fail(reply, ERR_PARAM, "%s: pinMode 0x%x not valid for "
		    "pinType %d", mc_rname(reply), (unsigned)mode, type);
		return;
	}
	if ((g = mc_group(m, reply, "tio_pin_mode", "{}")) == NULL)
		return;
	snprintf(key, sizeof(key), "%d", type);
	mc_put_num(g, key, type == 0 ? (hi << 1) | lo : mode);
}

HANDLER(get_tio_pin_mode)
{
	char key[8];
	int type;

	if (mc_req_int(req, reply, "pinType", REQ, 0, 2, &type) == -1)
		return;
	snprintf(key, sizeof(key), "%d", type);
	cJSON_AddNumberToObject(reply, "pinMode",
	    mc_gnum(m, reply, "tio_pin_mode", "{}", key, 0.0));
}

#define RS485_COMM_DEF							\
	"{\"parity\": 78, \"baudrate\": 115200, \"stopbit\": 1, "	\
	"\"databit\": 8, \"slaveId\": 0}"

HANDLER(set_rs485_chn_comm)
{
	static const struct field f[] = {
		{"slaveId", F_INT, 0, 0, 247, true},
		{"baudrate", F_INT, 0, 4800, 230400, false},
		{"databit", F_INT, 0, 7, 9, false},
		{"stopbit", F_INT, 0, 1, 2, false},
		{"parity", F_INT, 0, 69, 79, false},
	};
	static const int bauds[] = {
		4800, 9600, 14400, 19200, 38400, 57600, 115200, 230400,
	};
	char name[24];
	int chn, baud, parity;
	size_t i;

	if (mc_req_int(req, reply, "chn_id", REQ, 0, 1, &chn) == -1 ||
	    mc_req_int(req, reply, "baudrate", REQ, 0, 1000000, &baud) == -1 ||
	    mc_req_int(req, reply, "parity", REQ, 0, 255, &parity) == -1)
		return;
	for (i = 0; i < nitems(bauds) && bauds[i] != baud; i++)
		;
	if (i == nitems(bauds)) {
		mc_fail(reply, ERR_PARAM, "%s: unsupported baudrate %d",
		    mc_rname(reply), baud);
		return;
	}
	if (parity != 69 && parity != 78 && parity != 79) {
		mc_fail(reply, ERR_PARAM, "%s: parity must be 78, 79 or 69",
		    mc_rname(reply));
		return;
	}
	snprintf(name, sizeof(name), "rs485_comm.%d", chn);
	mc_store(m, req, reply, name, RS485_COMM_DEF, FIELDS(f));
}

HANDLER(get_rs485_chn_comm)
{
	char name[24];
	int chn;

	if (mc_req_int(req, reply, "chn_id", REQ, 0, 1, &chn) == -1)
		return;
	snprintf(name, sizeof(name), "rs485_comm.%d", chn);
	mc_show(m, reply, name, RS485_COMM_DEF);
}

/* Channel modes: 0 Modbus RTU, 1 raw RS485, 2 torque sensor. */
HANDLER(set_rs485_chn_mode)
{
	char key[8];
	int chn, mode;
	cJSON *g;

	if (mc_req_int(req, reply, "chnId", REQ, 0, 1, &chn) == -1 ||
	    mc_req_int(req, reply, "chnMode", REQ, 0, 2, &mode) == -1 ||
	    (g = mc_group(m, reply, "rs485_mode", "{}")) == NULL)
		return;
	snprintf(key, sizeof(key), "%d", chn);
	mc_put_num(g, key, mode);
}

static int
chn_mode(struct mock *m, cJSON *reply, int chn)
{
	char key[8];

	snprintf(key, sizeof(key), "%d", chn);
	return (int)mc_gnum(m, reply, "rs485_mode", "{}", key, 0.0);
}

HANDLER(get_rs485_chn_mode)
{
	int chn;

	if (mc_req_int(req, reply, "chnId", REQ, 0, 1, &chn) == 0)
		cJSON_AddNumberToObject(reply, "chnMode", chn_mode(m, reply,
		    chn));
}

/* Raw bytes go out only on a channel in raw RS485 mode. */
HANDLER(send_tio_rs_command)
{
	const cJSON *buf = mc_member(req, "cmdBuf");
	int chn;

	if (mc_req_int(req, reply, "chn_id", REQ, 0, 1, &chn) == -1)
		return;
	if (buf == NULL || cJSON_IsNull(buf)) {
		mc_fail(reply, ERR_PARAM, "%s: missing cmdBuf",
		    mc_rname(reply));
		return;
	}
	if (chn_mode(m, reply, chn) != 1)
		mc_refuse(reply, "channel is not in raw RS485 mode");
}

/* Each signal as [name, chnId, sigType, sigAddr, value, frequency]. */
HANDLER(get_tio_signals)
{
	static const char *const cols[] = {
		"chnId", "sigType", "sigAddr", "value", "frequency",
	};
	const cJSON *g = mc_group(m, reply, "rs_signals", "{}"), *s;
	cJSON *a, *e;
	double d;
	size_t i;

	if (g == NULL || (a = cJSON_CreateArray()) == NULL)
		return;
	cJSON_ArrayForEach(s, g) {
		if ((e = cJSON_CreateArray()) == NULL)
			break;
		cJSON_AddItemToArray(e, cJSON_CreateString(s->string));
		for (i = 0; i < nitems(cols); i++) {
			if (mc_json_num(mc_member(s, cols[i]), &d) == -1)
				d = 0.0;
			cJSON_AddItemToArray(e, strcmp(cols[i],
			    "frequency") == 0 ? json_wire_float_item(d) :
			    cJSON_CreateNumber(d));
		}
		cJSON_AddItemToArray(a, e);
	}
	mc_put(reply, "signals", a);
}
