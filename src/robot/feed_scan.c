/*
 * feed_scan.c: one port-10000 frame (JSON text) -> struct feed_snapshot,
 * read straight from the text (see the comment below); feed_decode.c's
 * functions decode whatever the scan leaves to cJSON.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "feed.h"
#include "feed_decode_int.h"
#include "json_wire.h"

/*
 * The scan: the frame decoded straight from its text, without a cJSON
 * tree. Building and freeing the tree (some 3800 allocations for a full
 * frame) was 80 % of the daemon's instructions per frame, and with the
 * feed at 8 ms most of what the feed costs at all. The scan reads what
 * nearly every frame is made of, numbers and arrays of numbers, itself;
 * any other value (the structured fields, strings, an array with a
 * non-number in it or longer than its field) is parsed on its own by cJSON
 * and decoded by the same functions as before, so that what a value
 * decodes to has one definition. Whatever the scan does not recognise as
 * well-formed sends the whole frame to the cJSON path (fd_full), which
 * decides: the scan never accepts a frame cJSON would refuse, nor reads a
 * value differently (tests/test_feed_decode.c compares the two on
 * mutated frames).
 */
struct fd_scan {
	const char *p, *end;
};

enum { FD_OK, FD_BAIL, FD_BAD };

static void
fd_ws(struct fd_scan *c)
{
	/* cJSON's whitespace: every byte up to the space. */
	while (c->p < c->end && (unsigned char)*c->p <= ' ')
		c->p++;
}

static bool
fd_digit(char ch)
{
	return ch >= '0' && ch <= '9';
}

/* What cJSON takes into a number. */
static bool
fd_numch(char ch)
{
	return fd_digit(ch) || ch == '+' || ch == '-' || ch == '.' ||
	    ch == 'e' || ch == 'E';
}

/* Powers of ten a double holds exactly. */
static const double fd_p10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7,
    1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19,
    1e20, 1e21, 1e22};

/*
 * A number at c->p, with the value cJSON gives it (strtod's, correctly
 * rounded). cJSON takes the longest run of [0-9+-.eE] and lets strtod read
 * it; the scan accepts only a run that is one JSON number, whole, and
 * leaves anything else to fd_full. Up to 15 significant digits and a
 * power of ten up to 22, m / 10^k or m * 10^k is one correctly rounded
 * operation on exact operands, the same double as strtod's (Clinger's
 * fast path); longer numbers go to strtod itself.
 */
static int
fd_scan_number(struct fd_scan *c, double *out)
{
	const char *s = c->p, *q = s, *end;
	uint64_t m = 0;
	int nd = 0, frac = 0, ex = 0, exs = 1;
	bool neg = false, big = false;
	char buf[64];
	size_t len;

	/* One digit alone, the IO arrays' 0 and 1: most numbers of a frame. */
	if (fd_digit(*s) && (s + 1 == c->end || !fd_numch(s[1]))) {
		*out = *s - '0';
		c->p = s + 1;
		return FD_OK;
	}
	for (end = s; end < c->end && fd_numch(*end); end++)
		;
	len = (size_t)(end - s);
	if (len == 0 || len >= sizeof(buf))
		return FD_BAD;
	if (*q == '-') {
		neg = true;
		q++;
	}
	if (q == end || !fd_digit(*q))
		return FD_BAD;
	for (; q < end && fd_digit(*q); q++)
		if (m != 0 || *q != '0') {
			if (nd < 15)
				m = m * 10 + (uint64_t)(*q - '0');
			else
				big = true;
			nd++;
		}
	if (q < end && *q == '.') {
		q++;
		if (q == end || !fd_digit(*q))
			return FD_BAD;
		for (; q < end && fd_digit(*q); q++)
			if (m != 0 || *q != '0') {
				if (nd < 15) {
					m = m * 10 + (uint64_t)(*q - '0');
					frac++;
				} else
					big = true;
				nd++;
			} else
				frac++;
	}
	if (q < end && (*q == 'e' || *q == 'E')) {
		q++;
		if (q < end && (*q == '+' || *q == '-'))
			exs = *q++ == '-' ? -1 : 1;
		if (q == end || !fd_digit(*q))
			return FD_BAD;
		for (; q < end && fd_digit(*q); q++)
			if (ex < 10000)
				ex = ex * 10 + (*q - '0');
	}
	if (q != end)
		return FD_BAD;
	c->p = end;
	ex = exs * ex - frac;
	if (m == 0 && !big) {
		*out = neg ? -0.0 : 0.0;
		return FD_OK;
	}
	if (!big && ex >= -22 && ex <= 22) {
		double d = (double)m;

		d = ex < 0 ? d / fd_p10[-ex] : d * fd_p10[ex];
		*out = neg ? -d : d;
		return FD_OK;
	}
	memcpy(buf, s, len);
	buf[len] = '\0';
	*out = strtod(buf, NULL);
	return FD_OK;
}

/*
 * The end of the value at c->p, structurally (strings, brackets), for
 * cJSON to parse and check; FD_BAD when the frame ends first or the
 * nesting is deeper than any feed's.
 */
static int
fd_scan_span(struct fd_scan *c)
{
	char stack[32];
	int depth = 0;
	const char *p = c->p;

	do {
		if (p >= c->end)
			return FD_BAD;
		if (*p == '"') {
			for (p++; p < c->end && *p != '"'; p++)
				if (*p == '\\')
					p++;
			if (p >= c->end)
				return FD_BAD;
			p++;
		} else if (*p == '[' || *p == '{') {
			if (depth == (int)sizeof(stack))
				return FD_BAD;
			stack[depth++] = *p == '[' ? ']' : '}';
			p++;
		} else if (*p == ']' || *p == '}') {
			if (depth == 0 || stack[depth - 1] != *p)
				return FD_BAD;
			depth--;
			p++;
		} else if (depth > 0)
			p++;
		else {
			/* A scalar: up to the next delimiter. */
			while (p < c->end && (unsigned char)*p > ' ' &&
			    *p != ',' && *p != ']' && *p != '}')
				p++;
		}
	} while (depth > 0);
	c->p = p;
	return FD_OK;
}

/* Parses the value at c->p on its own and decodes it as before. */
static int
fd_scan_parsed(struct fd_scan *c, struct feed_snapshot *s, const char *name,
    struct feed_decode_stats *st)
{
	const char *v = c->p, *pe = NULL;
	cJSON *item;

	if (fd_scan_span(c) != FD_OK)
		return FD_BAD;
	item = cJSON_ParseWithLengthOpts(v, (size_t)(c->p - v), &pe, false);
	if (item == NULL || pe != c->p) {
		cJSON_Delete(item);
		return FD_BAD;
	}
	feed_decode_member(s, name, item, st);
	cJSON_Delete(item);
	return FD_OK;
}

/* A number where an array element goes: FD_BAIL for a non-number or one
   beyond float32, which the table's functions judge and count. */
static int
fd_scan_element(struct fd_scan *c, double *d)
{
	if (!fd_digit(*c->p) && *c->p != '-')
		return FD_BAIL;
	if (fd_scan_number(c, d) != FD_OK)
		return FD_BAD;
	return fabs(*d) > FLT_MAX ? FD_BAIL : FD_OK;
}

/* After an element: FD_OK and *more for ',', FD_OK at ']' (taken). */
static int
fd_scan_next(struct fd_scan *c, bool *more)
{
	fd_ws(c);
	if (c->p >= c->end)
		return FD_BAD;
	*more = *c->p == ',';
	if (*c->p != ',' && *c->p != ']')
		return FD_BAD;
	c->p++;
	fd_ws(c);
	return c->p < c->end || !*more ? FD_OK : FD_BAD;
}

/*
 * An array of numbers at c->p into dst (doubles, or 0/1 bytes with u8):
 * *n of them. FD_BAIL, nothing counted, for anything the table's
 * functions must judge: a non-number, one more than max, a value beyond
 * float32.
 */
static int
fd_scan_nums(struct fd_scan *c, void *dst, bool u8, size_t max, size_t *n)
{
	bool more = true;
	size_t i = 0;
	double d;
	int r;

	c->p++;		/* '[' */
	fd_ws(c);
	if (c->p >= c->end)
		return FD_BAD;
	if (*c->p == ']') {
		c->p++;
		*n = 0;
		return FD_OK;
	}
	while (more) {
		if (i >= max)
			return FD_BAIL;
		if ((r = fd_scan_element(c, &d)) != FD_OK)
			return r;
		if (u8)
			((uint8_t *)dst)[i] = d != 0.0;
		else
			((double *)dst)[i] = d;
		i++;
		if (fd_scan_next(c, &more) != FD_OK)
			return FD_BAD;
	}
	*n = i;
	return FD_OK;
}

static int
fd_scan_array(struct fd_scan *c, struct feed_snapshot *s,
    const struct feed_field_def *def)
{
	size_t n;
	int r = fd_scan_nums(c, (char *)s + def->offset,
	    def->kind == FK_U8_ARRAY, def->max, &n);

	if (r == FD_OK)
		s->n[def->field] = (uint16_t)n;
	return r;
}

/* monitor_data as fd_monitor reads it, for the shape every controller
   sends; FD_BAIL for fd_monitor to judge any other. */
static int
fd_scan_monitor(struct fd_scan *c, struct feed_snapshot *s)
{
	struct feed_monitor *md = &s->monitor;
	double *cab[5] = {&md->scb_major, &md->scb_minor, &md->cab_temp,
	    &md->cab_power, &md->cab_current};
	bool more = true, row_more;
	size_t i = 0, n;
	int r;

	memset(md, 0, sizeof(*md));
	c->p++;		/* '[' */
	fd_ws(c);
	if (c->p >= c->end)
		return FD_BAD;
	if (*c->p == ']') {
		c->p++;
		return FD_OK;
	}
	for (; more; i++) {
		if (i == 5) {
			if (*c->p != '[')
				return FD_BAIL;
			c->p++;
			fd_ws(c);
			if (c->p >= c->end)
				return FD_BAD;
			row_more = *c->p != ']';
			if (!row_more)
				c->p++;
			while (row_more) {
				if (c->p >= c->end)
					return FD_BAD;
				if (*c->p != '[' || md->joint_n >= FEED_MD_JOINTS)
					return FD_BAIL;
				r = fd_scan_nums(c, md->joint[md->joint_n],
				    false, FEED_MD_JVALS, &n);
				if (r != FD_OK)
					return r;
				if (md->joint_n == 0 || (uint8_t)n < md->jval_n)
					md->jval_n = (uint8_t)n;
				md->joint_n++;
				if (fd_scan_next(c, &row_more) != FD_OK)
					return FD_BAD;
			}
		} else if (i < 5) {
			if ((r = fd_scan_element(c, cab[i])) != FD_OK)
				return r;
		} else {
			if (md->extra_n >= FEED_MD_EXTRA)
				return FD_BAIL;
			r = fd_scan_element(c, &md->extra[md->extra_n]);
			if (r != FD_OK)
				return r;
			md->extra_n++;
		}
		if (fd_scan_next(c, &more) != FD_OK)
			return FD_BAD;
	}
	return FD_OK;
}

/* One member's value at c->p. */
static int
fd_scan_value(struct fd_scan *c, struct feed_snapshot *s, const char *name,
    struct feed_decode_stats *st)
{
	const struct feed_field_def *def;
	const char *v = c->p, *k;
	char str[FEED_ERRMSG_MAX + 2];
	cJSON item;
	int r;

	if (c->p >= c->end)
		return FD_BAD;
	memset(&item, 0, sizeof(item));
	switch (*c->p) {
	case '[':
		def = feed_field_by_name(name);
		r = FD_BAIL;
		if (def != NULL && (def->kind == FK_F64_ARRAY ||
		    def->kind == FK_U8_ARRAY))
			r = fd_scan_array(c, s, def);
		else if (def != NULL && def->field == FF_MONITOR_DATA)
			r = fd_scan_monitor(c, s);
		if (r == FD_OK)
			s->present |= 1ull << (unsigned)def->field;
		if (r != FD_BAIL)
			return r;
		c->p = v;
		return fd_scan_parsed(c, s, name, st);
	case '"':
		/* A string without escapes is its bytes, as cJSON reads it. */
		for (k = v + 1; k < c->end && *k != '"' && *k != '\\' &&
		    k - v <= (ptrdiff_t)sizeof(str) - 1; k++)
			;
		if (k >= c->end || *k != '"')
			return fd_scan_parsed(c, s, name, st);
		memcpy(str, v + 1, (size_t)(k - v - 1));
		str[k - v - 1] = '\0';
		item.type = cJSON_String;
		item.valuestring = str;
		c->p = k + 1;
		break;
	case 't':
	case 'f':
	case 'n':
		if ((size_t)(c->end - v) >= 4 && memcmp(v, "true", 4) == 0) {
			item.type = cJSON_True;
			c->p += 4;
		} else if ((size_t)(c->end - v) >= 5 &&
		    memcmp(v, "false", 5) == 0) {
			item.type = cJSON_False;
			c->p += 5;
		} else if ((size_t)(c->end - v) >= 4 &&
		    memcmp(v, "null", 4) == 0) {
			item.type = cJSON_NULL;
			c->p += 4;
		} else
			return FD_BAD;
		break;
	default:
		if (!fd_digit(*c->p) && *c->p != '-')
			return fd_scan_parsed(c, s, name, st);
		if (fd_scan_number(c, &item.valuedouble) != FD_OK)
			return FD_BAD;
		item.type = cJSON_Number;
		break;
	}
	feed_decode_member(s, name, &item, st);
	return FD_OK;
}

/* The frame by the scan: FD_OK, or FD_BAD for fd_full to decide. */
static int
fd_scan(struct feed_snapshot *s, const char *json, size_t len,
    struct feed_decode_stats *st)
{
	struct fd_scan c = {json, json + len};
	char name[64];
	const char *k;
	size_t n;

	feed_decode_begin(s, st);
	fd_ws(&c);
	if (c.p >= c.end || *c.p != '{')
		return FD_BAD;
	c.p++;
	fd_ws(&c);
	if (c.p < c.end && *c.p == '}')
		return FD_OK;
	for (;;) {
		if (c.p >= c.end || *c.p != '"')
			return FD_BAD;
		k = ++c.p;
		/* Keys with escapes or control bytes: cJSON's to read. */
		while (c.p < c.end && *c.p != '"' && *c.p != '\\' &&
		    (unsigned char)*c.p >= ' ')
			c.p++;
		if (c.p >= c.end || *c.p != '"')
			return FD_BAD;
		n = (size_t)(c.p - k);
		c.p++;
		if (n >= sizeof(name))
			n = sizeof(name) - 1;	/* no field is named so long */
		memcpy(name, k, n);
		name[n] = '\0';
		fd_ws(&c);
		if (c.p >= c.end || *c.p != ':')
			return FD_BAD;
		c.p++;
		fd_ws(&c);
		if (fd_scan_value(&c, s, name, st) != FD_OK)
			return FD_BAD;
		fd_ws(&c);
		if (c.p >= c.end)
			return FD_BAD;
		if (*c.p == '}')
			return FD_OK;
		if (*c.p != ',')
			return FD_BAD;
		c.p++;
		fd_ws(&c);
	}
}

/* The frame through a cJSON tree: the reference, and the path for
   whatever the scan leaves. */
static int
fd_full(struct feed_snapshot *s, const char *json, size_t len,
    struct feed_decode_stats *st)
{
	cJSON *root = cJSON_ParseWithLength(json, len);

	if (root == NULL || !cJSON_IsObject(root)) {
		cJSON_Delete(root);
		st->bad_json++;
		return -1;
	}
	feed_decode_object(s, root, st);
	cJSON_Delete(root);
	return 0;
}

int
feed_decode(struct feed_snapshot *s, const char *json, size_t len,
    struct feed_decode_stats *st)
{
	/* The scan counts into a copy: a frame it hands on is counted once,
	   by the cJSON path. */
	struct feed_decode_stats tmp = *st;

	if (fd_scan(s, json, len, &tmp) == FD_OK) {
		*st = tmp;
		return 0;
	}
	return fd_full(s, json, len, st);
}
