/* json_wire.c: print JSON as the JAKA controller does. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "json_wire.h"


/*
 * The shortest decimal digits that read back as v (|v| > 0, finite), as
 * "%.*e" gives them: digits without the point into dig, the decimal
 * exponent of the first digit into *exp10.
 */
static void
json_wire_digits(double v, char *dig, size_t sz, int *exp10)
{
	char buf[48], *e;
	size_t n = 0, i;
	int prec;

	for (prec = 0; prec <= 16; prec++) {
		snprintf(buf, sizeof(buf), "%.*e", prec, v);
		if (strtod(buf, NULL) == v)
			break;
	}
	e = strchr(buf, 'e');
	*exp10 = e != NULL ? atoi(e + 1) : 0;
	for (i = 0; buf[i] != '\0' && &buf[i] != e && n + 1 < sz; i++)
		if (buf[i] >= '0' && buf[i] <= '9')
			dig[n++] = buf[i];
	while (n > 1 && dig[n - 1] == '0')
		n--;		/* 1.50e+00 -> "15" */
	dig[n] = '\0';
}

/*
 * A double as the controller writes it, which is how Python prints a
 * float (repr): the shortest digits that round-trip, positional with a
 * ".0" when whole (90.0, 2888860.0, 0.00022839989420031515), and an
 * exponent only below 1e-4 or from 1e16 on (1e-05, 1.5e+16), which no
 * capture contains but Python would write so.
 */
void
json_wire_float(struct sbuf *b, double v)
{
	char dig[24];
	int e, nd, i;

	if (!isfinite(v)) {
		sbuf_adds(b, "0.0");	/* JSON has no NaN; never send one */
		return;
	}
	if (signbit(v))
		sbuf_add(b, "-", 1);
	v = fabs(v);
	if (v == 0.0) {
		sbuf_adds(b, "0.0");
		return;
	}
	json_wire_digits(v, dig, sizeof(dig), &e);
	nd = (int)strlen(dig);
	if (e < -4 || e >= 16) {
		sbuf_add(b, dig, 1);
		if (nd > 1) {
			sbuf_add(b, ".", 1);
			sbuf_add(b, dig + 1, (size_t)(nd - 1));
		}
		sbuf_printf(b, "e%c%02d", e < 0 ? '-' : '+', e < 0 ? -e : e);
	} else if (e < 0) {
		sbuf_adds(b, "0.");
		for (i = -1; i > e; i--)
			sbuf_add(b, "0", 1);
		sbuf_add(b, dig, (size_t)nd);
	} else {
		for (i = 0; i <= e; i++)
			sbuf_add(b, i < nd ? &dig[i] : "0", 1);
		sbuf_add(b, ".", 1);
		if (nd > e + 1)
			sbuf_add(b, dig + e + 1, (size_t)(nd - e - 1));
		else
			sbuf_add(b, "0", 1);
	}
}

/*
 * cJSON keeps no difference between 90 and 90.0, the controller does: a
 * number item that must print as a float carries this mark in its
 * otherwise unused valuestring, which cJSON_Duplicate copies and
 * cJSON_Delete frees like any string.
 */
static const char json_wire_float_mark[] = "float";

bool
json_wire_is_float(const cJSON *item)
{
	return cJSON_IsNumber(item) && item->valuestring != NULL &&
	    strcmp(item->valuestring, json_wire_float_mark) == 0;
}

/* Marks a number item as a float; false when out of memory. */
static bool
json_wire_mark(cJSON *item)
{
	char *mark;

	if (json_wire_is_float(item))
		return true;
	if ((mark = strdup(json_wire_float_mark)) == NULL)
		return false;
	free(item->valuestring);
	item->valuestring = mark;
	return true;
}

cJSON *
json_wire_float_item(double v)
{
	cJSON *item = cJSON_CreateNumber(v);

	if (item != NULL && !json_wire_mark(item)) {
		cJSON_Delete(item);
		return NULL;
	}
	return item;
}

cJSON *
json_wire_float_array(const double *v, int n)
{
	cJSON *a = cJSON_CreateArray(), *e;
	int i;

	if (a == NULL)
		return NULL;
	for (i = 0; i < n; i++) {
		if ((e = json_wire_float_item(v[i])) == NULL ||
		    !cJSON_AddItemToArray(a, e)) {
			cJSON_Delete(e);
			cJSON_Delete(a);
			return NULL;
		}
	}
	return a;
}

/* Marks the numbers of a parsed tree, in document order, from the flags
   the text gave (1: written with a point or an exponent). */
static void
json_wire_mark_tree(cJSON *item, const char *flags, size_t n, size_t *i)
{
	cJSON *c;

	if (cJSON_IsNumber(item)) {
		if (*i < n && flags[*i])
			json_wire_mark(item);
		(*i)++;
	}
	for (c = item->child; c != NULL; c = c->next)
		json_wire_mark_tree(c, flags, n, i);
}

cJSON *
json_wire_parse(const char *text, size_t len)
{
	cJSON *root = cJSON_ParseWithLength(text, len);
	char *flags;
	size_t i, n = 0, k = 0;

	if (root == NULL || (flags = malloc(len + 1)) == NULL)
		return root;
	/* The number tokens, in order: outside strings, a '-' or a digit
	   starts one (true, false and null hold neither). */
	for (i = 0; i < len; i++) {
		if (text[i] == '"') {
			for (i++; i < len && text[i] != '"'; i++)
				if (text[i] == '\\')
					i++;
			continue;
		}
		if (text[i] != '-' && (text[i] < '0' || text[i] > '9'))
			continue;
		flags[n] = 0;
		for (; i < len && strchr("+-.0123456789eE", text[i]) != NULL &&
		    text[i] != '\0'; i++)
			if (strchr(".eE", text[i]) != NULL)
				flags[n] = 1;
		n++;
		i--;
	}
	json_wire_mark_tree(root, flags, n, &k);
	free(flags);
	return root;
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
		if (!json_wire_is_float(item) && isfinite(v) && v == floor(v) &&
		    fabs(v) < 1e15)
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
