/* json_wire.c: print JSON as the JAKA controller does. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "json_wire.h"

void
sbuf_init(struct sbuf *b)
{
	memset(b, 0, sizeof(*b));
}

void
sbuf_free(struct sbuf *b)
{
	free(b->p);
	sbuf_init(b);
}

/* Makes room for n more bytes plus a NUL; false when out of memory. */
static bool
sbuf_reserve(struct sbuf *b, size_t n)
{
	size_t cap;
	char *np;

	if (b->oom)
		return false;
	if (b->len + n + 1 <= b->cap)
		return true;
	cap = b->cap > 0 ? b->cap : 256;
	while (cap < b->len + n + 1)
		cap *= 2;
	np = realloc(b->p, cap);
	if (np == NULL) {
		b->oom = true;
		return false;
	}
	b->p = np;
	b->cap = cap;
	return true;
}

void
sbuf_add(struct sbuf *b, const char *s, size_t n)
{
	if (!sbuf_reserve(b, n))
		return;
	memcpy(b->p + b->len, s, n);
	b->len += n;
	b->p[b->len] = '\0';
}

void
sbuf_adds(struct sbuf *b, const char *s)
{
	sbuf_add(b, s, strlen(s));
}

void
sbuf_printf(struct sbuf *b, const char *fmt, ...)
{
	va_list ap;
	int n;

	va_start(ap, fmt);
	n = vsnprintf(NULL, 0, fmt, ap);
	va_end(ap);
	if (n < 0 || !sbuf_reserve(b, (size_t)n))
		return;
	va_start(ap, fmt);
	vsnprintf(b->p + b->len, (size_t)n + 1, fmt, ap);
	va_end(ap);
	b->len += (size_t)n;
}

char *
sbuf_take(struct sbuf *b, size_t *len)
{
	char *p;

	if (b->oom || !sbuf_reserve(b, 0)) {
		sbuf_free(b);
		return NULL;
	}
	p = b->p;
	if (len != NULL)
		*len = b->len;
	sbuf_init(b);
	return p;
}

/* Shortest "%.*g" that reads back as the same double. */
static void
json_wire_shortest(char *out, size_t sz, double v)
{
	int prec;

	for (prec = 1; prec <= 17; prec++) {
		snprintf(out, sz, "%.*g", prec, v);
		if (strtod(out, NULL) == v)
			return;
	}
}

void
json_wire_float(struct sbuf *b, double v)
{
	char num[40];

	if (!isfinite(v)) {
		sbuf_adds(b, "0.0");	/* JSON has no NaN; never send one */
		return;
	}
	json_wire_shortest(num, sizeof(num), v);
	sbuf_adds(b, num);
	if (strpbrk(num, ".eEn") == NULL)
		sbuf_adds(b, ".0");
}

void
json_wire_string(struct sbuf *b, const char *s)
{
	const unsigned char *p = (const unsigned char *)s;

	sbuf_add(b, "\"", 1);
	for (; *p != '\0'; p++) {
		switch (*p) {
		case '"':
			sbuf_add(b, "\\\"", 2);
			break;
		case '\\':
			sbuf_add(b, "\\\\", 2);
			break;
		case '\n':
			sbuf_add(b, "\\n", 2);
			break;
		case '\r':
			sbuf_add(b, "\\r", 2);
			break;
		case '\t':
			sbuf_add(b, "\\t", 2);
			break;
		default:
			if (*p < 0x20)
				sbuf_printf(b, "\\u%04x", *p);
			else
				sbuf_add(b, (const char *)p, 1);
		}
	}
	sbuf_add(b, "\"", 1);
}

void
json_wire_print(struct sbuf *b, const cJSON *item)
{
	const cJSON *c;
	double v;

	if (item == NULL) {
		sbuf_adds(b, "null");
		return;
	}
	switch (item->type & 0xff) {
	case cJSON_False:
		sbuf_adds(b, "false");
		break;
	case cJSON_True:
		sbuf_adds(b, "true");
		break;
	case cJSON_NULL:
		sbuf_adds(b, "null");
		break;
	case cJSON_Number:
		v = item->valuedouble;
		if (isfinite(v) && v == floor(v) && fabs(v) < 1e15)
			sbuf_printf(b, "%.0f", v);
		else
			json_wire_float(b, v);
		break;
	case cJSON_String:
		json_wire_string(b, item->valuestring);
		break;
	case cJSON_Raw:
		sbuf_adds(b, item->valuestring);
		break;
	case cJSON_Array:
		sbuf_add(b, "[", 1);
		for (c = item->child; c != NULL; c = c->next) {
			json_wire_print(b, c);
			if (c->next != NULL)
				sbuf_add(b, ", ", 2);
		}
		sbuf_add(b, "]", 1);
		break;
	case cJSON_Object:
		sbuf_add(b, "{", 1);
		for (c = item->child; c != NULL; c = c->next) {
			json_wire_string(b, c->string);
			sbuf_add(b, ": ", 2);
			json_wire_print(b, c);
			if (c->next != NULL)
				sbuf_add(b, ", ", 2);
		}
		sbuf_add(b, "}", 1);
		break;
	default:
		sbuf_adds(b, "null");
	}
}

bool
json_number(const cJSON *v, double *out)
{
	char *end;
	double d;

	if (cJSON_IsNumber(v))
		d = v->valuedouble;
	else if (cJSON_IsBool(v))
		d = cJSON_IsTrue(v) ? 1.0 : 0.0;
	else if (cJSON_IsString(v)) {
		d = strtod(v->valuestring, &end);
		if (end == v->valuestring)
			return false;
		while (*end == ' ')
			end++;
		if (*end != '\0')
			return false;
	} else
		return false;
	if (!isfinite(d))
		return false;
	*out = d;
	return true;
}
