/*
 * config_set.c: one key's JSON value, checked against its row (type,
 * range, choices) and stored in struct config; a refusal names the key
 * and says what it takes.
 */
#include <sys/socket.h>

#include <arpa/inet.h>

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_table.h"
#include "config_int.h"
#include "json_wire.h"
#include "log.h"
#include "regmap.h"

/* What a JSON value is, for messages ("a string", "a list"...). */
const char *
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

/* An integer in the row's min..max, or 0 where 0 switches the key off. */
static int
config_set_uint(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	char shown[48];
	bool off, gap;
	double d;

	if (!cJSON_IsNumber(v))
		return config_fail(x, k->path, "expected an integer, got %s",
		    config_type_of(v));
	d = v->valuedouble;
	if (d != floor(d))
		return config_fail(x, k->path, "expected an integer, got %g", d);
	if (!config_written_as_integer(x->text, k->path, shown,
	    sizeof(shown)))
		return config_fail(x, k->path, "expected an integer, got %s "
		    "(write integers as plain digits, e.g. %.0f)", shown, d);
	off = k->zero_off && d == 0;
	gap = k->zero_off && d > 0 && d < (double)k->min &&
	    k->below_min != NULL;
	if (!off && (d < (double)k->min || d > (double)k->max))
		return config_fail(x, k->path, "%.0f is out of range (%s)%s%s",
		    d, config_key_range(k), gap ? ": " : "",
		    gap ? k->below_min : "");
	*(unsigned *)(void *)((char *)c + k->off) = (unsigned)d;
	return 0;
}

static int
config_set_enum(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	unsigned i;

	if (!cJSON_IsString(v))
		return config_fail(x, k->path, "expected one of %s, got %s",
		    config_key_range(k), config_type_of(v));
	for (i = 0; k->choices[i] != NULL; i++)
		if (strcmp(k->choices[i], v->valuestring) == 0) {
			*(unsigned *)(void *)((char *)c + k->off) = i;
			return 0;
		}
	return config_fail(x, k->path, "\"%s\" is not one of %s",
	    v->valuestring, config_key_range(k));
}

static int
config_set_units(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	char shown[48];
	const cJSON *e;

	if (cJSON_IsString(v) && strcmp(v->valuestring, "any") == 0) {
		c->modbus.any_unit = true;
		return 0;
	}
	if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) == 0)
		return config_fail(x, k->path, "expected \"any\" or a non-empty "
		    "list of unit ids %ld..%ld, got %s", k->min, k->max,
		    config_type_of(v));
	c->modbus.any_unit = false;
	memset(c->modbus.unit_ids, 0, sizeof(c->modbus.unit_ids));
	cJSON_ArrayForEach(e, v) {
		int id;

		if (!cJSON_IsNumber(e) || e->valuedouble != floor(e->valuedouble)
		    || e->valuedouble < (double)k->min ||
		    e->valuedouble > (double)k->max)
			return config_fail(x, k->path, "unit ids are integers "
			    "%ld..%ld", k->min, k->max);
		id = (int)e->valuedouble;
		c->modbus.unit_ids[id / 8] |= (uint8_t)(1u << (id % 8));
	}
	if (!config_written_as_integer(x->text, k->path, shown,
	    sizeof(shown)))
		return config_fail(x, k->path, "unit ids are integers "
		    "%ld..%ld in plain digits, got %s", k->min, k->max, shown);
	return 0;
}

static int
config_set_cidrs(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	struct acl *acl = (struct acl *)(void *)((char *)c + k->off);
	const cJSON *e;

	if (!cJSON_IsArray(v))
		return config_fail(x, k->path, "expected a list of networks "
		    "such as \"192.168.10.0/24\", got %s", config_type_of(v));
	acl->n = 0;
	cJSON_ArrayForEach(e, v) {
		if (acl->n >= ACL_MAX)
			return config_fail(x, k->path, "at most %d networks",
			    ACL_MAX);
		if (!cJSON_IsString(e) ||
		    acl_parse(e->valuestring, &acl->e[acl->n]) == -1)
			return config_fail(x, k->path, "%s%s%s is not an address "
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
config_set_deny(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	const cJSON *e;

	if (!cJSON_IsArray(v))
		return config_fail(x, k->path, "expected a list of cmdNames, "
		    "got %s", config_type_of(v));
	c->commands.n_deny = 0;
	cJSON_ArrayForEach(e, v) {
		if (!cJSON_IsString(e))
			return config_fail(x, k->path, "expected cmdName "
			    "strings, got %s", config_type_of(e));
		if (cmd_by_name(e->valuestring) == NULL)
			return config_fail(x, k->path, "\"%s\" is not a command "
			    "of the JAKA protocol", e->valuestring);
		if (c->commands.n_deny >= CONFIG_MAX_DENY)
			return config_fail(x, k->path, "at most %d commands",
			    CONFIG_MAX_DENY);
		snprintf(c->commands.deny[c->commands.n_deny++],
		    sizeof(c->commands.deny[0]), "%s", e->valuestring);
	}
	return 0;
}

/* commands.programs: {"1": "track/test.jks", ...}. */
static int
config_set_programs(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	const cJSON *e;
	char *end;
	unsigned long n;
	size_t i;

	if (!cJSON_IsObject(v))
		return config_fail(x, k->path, "expected an object of "
		    "number: program name, got %s", config_type_of(v));
	c->commands.n_programs = 0;
	cJSON_ArrayForEach(e, v) {
		struct config_program *p;

		n = strtoul(e->string, &end, 10);
		if (e->string[0] < '0' || e->string[0] > '9' || *end != '\0' ||
		    n < (unsigned long)k->min || n > (unsigned long)k->max)
			return config_fail(x, k->path, "\"%s\" is not a "
			    "program number %ld..%ld", e->string, k->min,
			    k->max);
		if (!cJSON_IsString(e) || e->valuestring[0] == '\0')
			return config_fail(x, k->path, "program %lu: "
			    "expected a program name, got %s", n,
			    config_type_of(e));
		if (strlen(e->valuestring) >= sizeof(p->name))
			return config_fail(x, k->path, "program %lu: name "
			    "longer than %zu characters", n,
			    sizeof(p->name) - 1);
		for (i = 0; i < c->commands.n_programs; i++)
			if (c->commands.programs[i].number == n)
				return config_fail(x, k->path, "program "
				    "%lu given twice", n);
		if (c->commands.n_programs >= CONFIG_MAX_PROGRAMS)
			return config_fail(x, k->path, "at most %d "
			    "programs", CONFIG_MAX_PROGRAMS);
		p = &c->commands.programs[c->commands.n_programs++];
		p->number = (uint16_t)n;
		snprintf(p->name, sizeof(p->name), "%s", e->valuestring);
	}
	return 0;
}

/*
 * The i-th output block a PLC can write, in the register map's order: the
 * feed keys of the output rows, each once; NULL past the last.
 */
const char *
config_output_block(size_t i)
{
	size_t r, seen, n = 0;

	for (r = 0; r < regmap_rows_len; r++) {
		if (regmap_rows[r].wr != RW_DOUT && regmap_rows[r].wr != RW_AOUT)
			continue;
		for (seen = 0; seen < r; seen++)
			if ((regmap_rows[seen].wr == RW_DOUT ||
			    regmap_rows[seen].wr == RW_AOUT) &&
			    strcmp(regmap_rows[seen].maps_to,
			    regmap_rows[r].maps_to) == 0)
				break;
		if (seen == r && n++ == i)
			return regmap_rows[r].maps_to;
	}
	return NULL;
}

/* Whether key names an output block. */
static bool
config_output_key(const char *key)
{
	const char *block;
	size_t i;

	for (i = 0; (block = config_output_block(i)) != NULL; i++)
		if (strcmp(block, key) == 0)
			return true;
	return false;
}

/* robot.outputs: {"dout": 16, "aout": 4, ...}. */
static int
config_set_outputs(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	const cJSON *e;
	double d;
	size_t i;

	if (!cJSON_IsObject(v))
		return config_fail(x, k->path, "expected an object of "
		    "output block: count, got %s", config_type_of(v));
	c->robot.n_outputs = 0;
	cJSON_ArrayForEach(e, v) {
		struct config_outputs *o;

		if (!config_output_key(e->string))
			return config_fail(x, k->path, "\"%.40s\" is not an "
			    "output block (%s)", e->string,
			    config_key_range(k));
		if (!cJSON_IsNumber(e) || !json_number(e, &d) ||
		    d != floor(d) || d < (double)k->min || d > (double)k->max)
			return config_fail(x, k->path, "%s: expected an "
			    "integer %ld..%ld, got %s", e->string, k->min,
			    k->max, config_type_of(e));
		for (i = 0; i < c->robot.n_outputs; i++)
			if (strcmp(c->robot.outputs[i].key, e->string) == 0)
				return config_fail(x, k->path, "%s given "
				    "twice", e->string);
		if (c->robot.n_outputs >= CONFIG_MAX_OUTPUTS)
			return config_fail(x, k->path, "at most %d blocks",
			    CONFIG_MAX_OUTPUTS);
		o = &c->robot.outputs[c->robot.n_outputs++];
		snprintf(o->key, sizeof(o->key), "%s", e->string);
		o->count = (unsigned)d;
	}
	return 0;
}

/* Applies one key's JSON value after checking its type and range. */
int
config_set(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	int level;

	switch (k->type) {
	case CK_STR:
		/* "" only where it is the default: "none" (status.socket). */
		if (!cJSON_IsString(v) || (v->valuestring[0] == '\0' &&
		    k->def.s[0] != '\0'))
			return config_fail(x, k->path, "expected a non-empty "
			    "string (%s), got %s", config_key_range(k),
			    cJSON_IsString(v) ? "\"\"" : config_type_of(v));
		if (strlen(v->valuestring) >= k->size)
			return config_fail(x, k->path, "longer than %zu "
			    "characters", k->size - 1);
		memcpy((char *)c + k->off, v->valuestring,
		    strlen(v->valuestring) + 1);
		return 0;
	case CK_UINT:
		return config_set_uint(x, k, v, c);
	case CK_BOOL:
		if (!cJSON_IsBool(v))
			return config_fail(x, k->path, "expected true or false, "
			    "got %s", config_type_of(v));
		*(bool *)((char *)c + k->off) = cJSON_IsTrue(v);
		return 0;
	case CK_ENUM:
		return config_set_enum(x, k, v, c);
	case CK_LEVEL:
		level = cJSON_IsString(v) ? log_level_from_name(v->valuestring)
					  : -1;
		if (level < 0)
			return config_fail(x, k->path, "expected one of %s",
			    config_key_range(k));
		/* log_level_from_name takes "warn" and any case; the file
		   takes the names as documented, one spelling each. */
		if (strcmp(v->valuestring, log_level_name(level)) != 0)
			return config_fail(x, k->path, "\"%s\" is not one "
			    "of %s (did you mean \"%s\"?)", v->valuestring,
			    config_key_range(k), log_level_name(level));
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

/* Whether s is an IPv4 or IPv6 address (no name: nothing to resolve). */
bool
config_is_address(const char *s)
{
	struct sockaddr_in6 sin6;

	return inet_pton(AF_INET, s, &sin6) == 1 ||
	    inet_pton(AF_INET6, s, &sin6) == 1;
}
