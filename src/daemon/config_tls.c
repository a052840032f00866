/*
 * config_tls.c: modbus.tls, the Modbus/TCP Security listener's object of
 * keys: its defaults, each of its keys checked, and how it is printed.
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "config_int.h"
#include "json_wire.h"
#include "regmap.h"

/* The defaults of modbus.tls (off: no cert), and its default roles. */
void
config_tls_defaults(struct config_tls *t)
{
	t->port = 802;
	t->require_role = true;
	snprintf(t->roles[0].name, sizeof(t->roles[0].name), "operator");
	t->roles[0].write_groups = REG_GROUPS_ALL;
	snprintf(t->roles[1].name, sizeof(t->roles[1].name), "viewer");
	t->n_roles = 2;
}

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
int
config_set_tls(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c)
{
	static const char *const keys = "listen, port, cert, key, ca, crl, "
	    "min_version, roles, require_role";
	struct config_tls *t = &c->modbus.tls;
	const cJSON *e, *dup;
	char path[96];
	double d;

	if (!cJSON_IsObject(v))
		return config_fail(x, k->path, "expected an object (%s), "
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
		return config_fail(x, k->path, "cert, key and ca are all "
		    "needed (the server's certificate, its private key and the "
		    "CA clients are checked against)");
	if (t->listen[0] != '\0' && !config_is_address(t->listen))
		return config_fail(x, "modbus.tls.listen", "\"%s\" is not an "
		    "IPv4 or IPv6 address", t->listen);
	return 0;
}

/* modbus.tls as JSON text, one key a line (as the shipped file). */
void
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
