/*
 * json_wire.h: JSON text in the JAKA controller's wire form (", " and ": "
 * separators, Python-style floats) into an sbuf, and numbers read the way
 * the controller sends them.
 */
#ifndef JB_JSON_WIRE_H
#define JB_JSON_WIRE_H

#include <stdbool.h>
#include <stddef.h>

#include "sbuf.h"		/* the buffer every printer writes to */

struct cJSON;


/* A double as the controller (and Python) prints a float: shortest round
   trip, ".0" when whole, an exponent only below 1e-4 or from 1e16. */
void json_wire_float(struct sbuf *b, double v);
/*
 * Number items that json_wire_print writes as floats even when whole
 * (90.0, not 90): the controller keeps ints and floats apart, cJSON not.
 */
struct cJSON *json_wire_float_item(double v);
struct cJSON *json_wire_float_array(const double *v, int n);
bool json_wire_is_float(const struct cJSON *item);
/* cJSON_ParseWithLength, with the numbers written as floats (with a point
   or an exponent) marked as such, so that they print back the same way. */
struct cJSON *json_wire_parse(const char *text, size_t len);
/* A JSON string literal with escapes. */
void json_wire_string(struct sbuf *b, const char *s);
/* Any cJSON value; integral numbers print as integers unless marked as
   floats (json_wire_float_item, json_wire_parse). */
void json_wire_print(struct sbuf *b, const struct cJSON *item);

/*
 * A value as a number: JSON numbers, true/false (1/0) and numeric strings
 * ("0", " 12.5 ": the controller sends some numbers as strings). False,
 * and *out untouched, for anything else and for NaN or infinities.
 */
bool json_number(const struct cJSON *v, double *out);

#endif
