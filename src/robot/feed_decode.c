/*
 * feed_decode.c: one port-10000 frame (a cJSON tree) -> struct
 * feed_snapshot: what every value decodes to. feed_scan.c reads the text
 * and comes here for every value it does not read itself.
 *
 * Tolerant of shape, strict about values: real controllers send arrays of
 * other lengths than documented, leave fields out, and add keys of their
 * own, and that is fine. But a field with any value that is no number
 * (a string, null, true in an array, an object) or a number outside what
 * its registers hold (beyond float32's range, or int32's) is counted and
 * left out whole: it reads invalid, never as a plausible number. Nothing
 * in a frame can make the decoder fail beyond "this was not a JSON
 * object".
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "feed.h"
#include "feed_decode_int.h"
#include "json_wire.h"

static int32_t
fd_i32(double d)
{
	if (d >= 2147483647.0)
		return INT32_MAX;
	if (d <= -2147483648.0)
		return INT32_MIN;
	return (int32_t)lround(d);
}

/* A real value the registers can show: finite and within float32. */
static bool
fd_real(const cJSON *v, double *out)
{
	double d;

	if (!json_number(v, &d) || fabs(d) > FLT_MAX)
		return false;
	*out = d;
	return true;
}

/* An array element: a JSON number within float32 (no strings, no bools). */
static bool
fd_element(const cJSON *e, double *out)
{
	return cJSON_IsNumber(e) && fd_real(e, out);
}

/* An integer value within int32 (no saturation to a wrong number). */
static bool
fd_int(const cJSON *v, int32_t *out)
{
	double d;

	if (!json_number(v, &d) || d < -2147483648.5 || d >= 2147483647.5)
		return false;
	*out = (int32_t)lround(d);
	return true;
}

/* Reads up to max numbers of an array; returns the count, -1 for no
   array, -2 for an element that is no number (counted). */
static int
fd_f64_array(const cJSON *v, double *dst, size_t max,
    struct feed_decode_stats *st)
{
	const cJSON *e;
	size_t i = 0;

	if (!cJSON_IsArray(v))
		return -1;
	cJSON_ArrayForEach(e, v) {
		if (i >= max) {
			st->truncated++;
			break;
		}
		if (!fd_element(e, &dst[i])) {
			st->type_errors++;
			return -2;	/* the whole field is invalid */
		}
		i++;
	}
	return (int)i;
}

static int
fd_u8_array(const cJSON *v, uint8_t *dst, size_t max,
    struct feed_decode_stats *st)
{
	const cJSON *e;
	size_t i = 0;
	double d;

	if (!cJSON_IsArray(v))
		return -1;
	cJSON_ArrayForEach(e, v) {
		if (i >= max) {
			st->truncated++;
			break;
		}
		if (!fd_element(e, &d)) {
			st->type_errors++;
			return -2;
		}
		dst[i] = d != 0.0;
		i++;
	}
	return (int)i;
}

static void
fd_copy_str(char *dst, size_t sz, const char *src)
{
	size_t n = strlen(src);

	if (n >= sz)
		n = sz - 1;
	memcpy(dst, src, n);
	dst[n] = '\0';
}

/* funcdi: [[type, index(, module)], ...]; -1 marks an unused pin. */
static bool
fd_funcdi(struct feed_snapshot *s, const cJSON *v, struct feed_decode_stats *st)
{
	const cJSON *pin, *e;
	size_t i = 0, k;
	double d;

	if (!cJSON_IsArray(v))
		return false;
	cJSON_ArrayForEach(pin, v) {
		if (i >= FEED_MAX_FUNCDI) {
			st->truncated++;
			break;
		}
		s->funcdi[i][0] = s->funcdi[i][1] = s->funcdi[i][2] = -1;
		k = 0;
		if (cJSON_IsArray(pin))
			cJSON_ArrayForEach(e, pin) {
				if (k >= 3)
					break;
				if (!fd_element(e, &d) || d < -32768 ||
				    d > 32767) {
					st->type_errors++;
					return false;
				}
				s->funcdi[i][k] = (int16_t)lround(d);
				k++;
			}
		else {
			st->type_errors++;
			return false;
		}
		i++;
	}
	s->n[FF_FUNCDI] = (uint16_t)i;
	return true;
}

/* errcode is a hex string ("0x10f0005"); accept a plain number too. */
static bool
fd_errcode(struct feed_snapshot *s, const cJSON *v)
{
	char *end;
	unsigned long code;

	if (cJSON_IsNumber(v) && v->valuedouble >= 0 &&
	    v->valuedouble <= 4294967295.0) {
		s->errcode = (uint32_t)v->valuedouble;
		return true;
	}
	if (!cJSON_IsString(v) || v->valuestring[0] == '\0')
		return false;
	code = strtoul(v->valuestring, &end, 16);
	if (*end != '\0' || code > 0xffffffffUL)
		return false;
	s->errcode = (uint32_t)code;
	return true;
}

/*
 * monitor_data: [scb major, scb minor, cabinet temperature, bus power, bus
 * current, [[per-joint values] x6], further cabinet values...].
 */
static bool
fd_monitor(struct feed_snapshot *s, const cJSON *v,
    struct feed_decode_stats *st)
{
	struct feed_monitor *md = &s->monitor;
	double *cab[5] = {&md->scb_major, &md->scb_minor, &md->cab_temp,
	    &md->cab_power, &md->cab_current};
	const cJSON *e, *j;
	size_t i = 0;
	int n;

	if (!cJSON_IsArray(v))
		return false;
	memset(md, 0, sizeof(*md));
	cJSON_ArrayForEach(e, v) {
		if (i < 5) {
			if (!fd_element(e, cab[i])) {
				st->type_errors++;
				return false;
			}
		} else if (i == 5) {
			if (!cJSON_IsArray(e)) {
				st->type_errors++;
				return false;
			}
			cJSON_ArrayForEach(j, e) {
				if (md->joint_n >= FEED_MD_JOINTS) {
					st->truncated++;
					break;
				}
				n = fd_f64_array(j, md->joint[md->joint_n],
				    FEED_MD_JVALS, st);
				if (n < 0) {
					st->type_errors++;
					return false;
				}
				if (md->joint_n == 0 || (uint8_t)n < md->jval_n)
					md->jval_n = (uint8_t)n;
				md->joint_n++;
			}
		} else if (md->extra_n < FEED_MD_EXTRA) {
			if (!fd_element(e, &md->extra[md->extra_n])) {
				st->type_errors++;
				return false;
			}
			md->extra_n++;
		}
		i++;
	}
	return true;
}

/* torqsensor: [[id, [ip, port], [mass, [x, y, z]]], [status, errcode,
   [force x6], [raw x6], ([extra x6])]]. */
static bool
fd_torqsensor(struct feed_snapshot *s, const cJSON *v,
    struct feed_decode_stats *st)
{
	struct feed_torqsensor *t = &s->torq;
	const cJSON *cfg, *sts, *e;
	double d;
	int n;

	if (!cJSON_IsArray(v))
		return false;
	memset(t, 0, sizeof(*t));
	cfg = cJSON_GetArrayItem(v, 0);
	sts = cJSON_GetArrayItem(v, 1);
	if (cJSON_IsArray(cfg)) {
		if (json_number(cJSON_GetArrayItem(cfg, 0), &d))
			t->config_id = fd_i32(d);
		e = cJSON_GetArrayItem(cfg, 1);
		if (cJSON_IsArray(e)) {
			if (cJSON_IsString(cJSON_GetArrayItem(e, 0)))
				fd_copy_str(t->ip, sizeof(t->ip),
				    cJSON_GetArrayItem(e, 0)->valuestring);
			if (json_number(cJSON_GetArrayItem(e, 1), &d))
				t->port = fd_i32(d);
		}
		e = cJSON_GetArrayItem(cfg, 2);
		if (cJSON_IsArray(e)) {
			if (fd_real(cJSON_GetArrayItem(e, 0), &d))
				t->payload_mass = d;
			else if (cJSON_GetArrayItem(e, 0) != NULL)
				return false;
			if (fd_f64_array(cJSON_GetArrayItem(e, 1),
			    t->payload_centroid, 3, st) == -2)
				return false;
		}
	} else
		st->type_errors++;
	if (cJSON_IsArray(sts)) {
		if (json_number(cJSON_GetArrayItem(sts, 0), &d))
			t->status = fd_i32(d);
		if (json_number(cJSON_GetArrayItem(sts, 1), &d))
			t->errcode = fd_i32(d);
		if (fd_f64_array(cJSON_GetArrayItem(sts, 2), t->force, 6,
		    st) == -2 || fd_f64_array(cJSON_GetArrayItem(sts, 3), t->raw,
		    6, st) == -2)
			return false;
		n = fd_f64_array(cJSON_GetArrayItem(sts, 4), t->extra, 6, st);
		if (n == -2)
			return false;
		t->has_extra = n > 0;
	} else
		st->type_errors++;
	return true;
}

/*
 * Some firmware sends extio parts as JSON text inside a string
 * ("status": "[[], [], [], []]"); parse those, and use arrays as they are.
 */
static cJSON *
fd_maybe_text(const cJSON *v, bool *owned)
{
	*owned = false;
	if (cJSON_IsString(v)) {
		*owned = true;
		return cJSON_Parse(v->valuestring);
	}
	return (cJSON *)(uintptr_t)v;
}

static bool
fd_extio(struct feed_snapshot *s, const cJSON *v, struct feed_decode_stats *st)
{
	struct feed_extio *x = &s->extio;
	const cJSON *e;
	cJSON *status, *setup;
	bool owned, bad = false;
	double d;
	int n;

	if (!cJSON_IsObject(v))
		return false;
	memset(x, 0, sizeof(*x));
	if (json_number(cJSON_GetObjectItemCaseSensitive(v, "num"), &d))
		x->num = fd_i32(d);
	e = cJSON_GetObjectItemCaseSensitive(v, "mode");
	if (json_number(e, &d))
		x->mode = fd_i32(d);
	status = fd_maybe_text(cJSON_GetObjectItemCaseSensitive(v, "status"),
	    &owned);
	if (cJSON_IsArray(status)) {
		n = fd_u8_array(cJSON_GetArrayItem(status, 0), x->di,
		    FEED_EXTIO_DIO, st);
		bad |= n == -2;
		x->di_n = (uint16_t)(n > 0 ? n : 0);
		n = fd_u8_array(cJSON_GetArrayItem(status, 1), x->dout,
		    FEED_EXTIO_DIO, st);
		bad |= n == -2;
		x->dout_n = (uint16_t)(n > 0 ? n : 0);
		n = fd_f64_array(cJSON_GetArrayItem(status, 2), x->ai,
		    FEED_EXTIO_AIO, st);
		bad |= n == -2;
		x->ai_n = (uint16_t)(n > 0 ? n : 0);
		n = fd_f64_array(cJSON_GetArrayItem(status, 3), x->ao,
		    FEED_EXTIO_AIO, st);
		bad |= n == -2;
		x->ao_n = (uint16_t)(n > 0 ? n : 0);
	}
	if (owned)
		cJSON_Delete(status);
	if (bad)
		return false;
	setup = fd_maybe_text(cJSON_GetObjectItemCaseSensitive(v, "setup"),
	    &owned);
	if (cJSON_IsArray(setup))
		x->setup_n = cJSON_GetArraySize(setup);
	if (owned)
		cJSON_Delete(setup);
	return true;
}

/* tio_rs_signals: [[name, chn_id, sig_type, sig_addr, value, freq] ...]. */
static bool
fd_rs_signals(struct feed_snapshot *s, const cJSON *v,
    struct feed_decode_stats *st)
{
	const cJSON *sig;
	size_t i = 0;
	double d;

	if (!cJSON_IsArray(v))
		return false;
	cJSON_ArrayForEach(sig, v) {
		struct feed_rs_signal *r;

		if (i >= FEED_RS_SIGNALS) {
			st->truncated++;
			break;
		}
		r = &s->rs[i++];
		memset(r, 0, sizeof(*r));
		if (!cJSON_IsArray(sig)) {
			st->type_errors++;
			continue;
		}
		if (cJSON_IsString(cJSON_GetArrayItem(sig, 0)))
			fd_copy_str(r->name, sizeof(r->name),
			    cJSON_GetArrayItem(sig, 0)->valuestring);
		if (json_number(cJSON_GetArrayItem(sig, 1), &d))
			r->chn_id = fd_i32(d);
		if (json_number(cJSON_GetArrayItem(sig, 2), &d))
			r->sig_type = fd_i32(d);
		if (json_number(cJSON_GetArrayItem(sig, 3), &d))
			r->sig_addr = fd_i32(d);
		if (json_number(cJSON_GetArrayItem(sig, 4), &d))
			r->value = fd_i32(d);
		if (json_number(cJSON_GetArrayItem(sig, 5), &d))
			r->frequency = d;
	}
	s->n[FF_TIO_RS_SIGNALS] = (uint16_t)i;
	return true;
}

static bool
fd_special(struct feed_snapshot *s, enum feed_field f, const cJSON *v,
    struct feed_decode_stats *st)
{
	switch (f) {
	case FF_FUNCDI:
		return fd_funcdi(s, v, st);
	case FF_ERRCODE:
		return fd_errcode(s, v);
	case FF_ERRMSG:
		if (!cJSON_IsString(v))
			return false;
		fd_copy_str(s->errmsg, sizeof(s->errmsg), v->valuestring);
		return true;
	case FF_MONITOR_DATA:
		return fd_monitor(s, v, st);
	case FF_TORQSENSOR:
		return fd_torqsensor(s, v, st);
	case FF_EXTIO:
		return fd_extio(s, v, st);
	case FF_TIO_RS_SIGNALS:
		return fd_rs_signals(s, v, st);
	default:
		return false;
	}
}

/* Decodes one member by the kind its table row gives. */
static bool
fd_member(struct feed_snapshot *s, const struct feed_field_def *def,
    const cJSON *v, struct feed_decode_stats *st)
{
	char *base = (char *)s + def->offset;
	double d;
	int n;

	switch (def->kind) {
	case FK_F64_ARRAY:
		n = fd_f64_array(v, (double *)(void *)base, def->max, st);
		if (n < 0)
			return false;
		s->n[def->field] = (uint16_t)n;
		return true;
	case FK_U8_ARRAY:
		n = fd_u8_array(v, (uint8_t *)base, def->max, st);
		if (n < 0)
			return false;
		s->n[def->field] = (uint16_t)n;
		return true;
	case FK_I32:
		return fd_int(v, (int32_t *)(void *)base);
	case FK_BOOL:
		if (!json_number(v, &d))
			return false;
		*(uint8_t *)base = d != 0.0;
		return true;
	case FK_F64:
		if (!fd_real(v, &d))
			return false;
		*(double *)(void *)base = d;
		return true;
	case FK_SPECIAL:
		return fd_special(s, def->field, v, st);
	}
	return false;
}

/* One member of the frame's object, by its key. */
void
feed_decode_member(struct feed_snapshot *s, const char *name, const cJSON *item,
    struct feed_decode_stats *st)
{
	const struct feed_field_def *def = feed_field_by_name(name);
	double d;

	if (def == NULL) {
		if (strcmp(name, "len") == 0) {
			if (json_number(item, &d) && d >= 0 && d < 1e9)
				s->claimed_len = (uint32_t)d;
		} else
			st->unknown_keys++;
		return;
	}
	if (fd_member(s, def, item, st))
		s->present |= 1ull << (unsigned)def->field;
	else {
		s->present &= ~(1ull << (unsigned)def->field);
		st->type_errors++;
	}
}

void
feed_decode_begin(struct feed_snapshot *s, struct feed_decode_stats *st)
{
	s->present = 0;
	s->claimed_len = 0;
	memset(s->n, 0, sizeof(s->n));
	st->frames++;
}

void
feed_decode_object(struct feed_snapshot *s, const cJSON *root,
    struct feed_decode_stats *st)
{
	const cJSON *item;

	feed_decode_begin(s, st);
	cJSON_ArrayForEach(item, root) {
		if (item->string != NULL)
			feed_decode_member(s, item->string, item, st);
	}
}

