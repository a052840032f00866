/*
 * config_print.c: the effective configuration as JSON, every key in the
 * table's order, laid out as the shipped file (what --check-config
 * prints; an empty object prints etc/jakabridge.json).
 */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "acl.h"
#include "config_int.h"
#include "json_wire.h"
#include "log.h"

/* One key's value as JSON text. */
void
config_value(const struct config *c, const struct config_key *k, struct sbuf *b)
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
	const struct config_key *k;
	const char *section = NULL;
	struct sbuf b;
	size_t i, sl;

	sbuf_init(&b);
	sbuf_adds(&b, "{\n");
	for (i = 0; (k = config_key_at(i)) != NULL; i++) {
		sl = (size_t)(strchr(k->path, '.') - k->path);
		if (section == NULL || strncmp(section, k->path, sl) != 0 ||
		    section[sl] != '.') {
			if (section != NULL)
				sbuf_adds(&b, "\n  },\n");
			sbuf_printf(&b, "  \"%.*s\": {\n", (int)sl, k->path);
		} else
			sbuf_adds(&b, ",\n");
		section = k->path;
		sbuf_printf(&b, "    \"%s\": ", k->path + sl + 1);
		config_value(c, k, &b);
	}
	sbuf_adds(&b, "\n  }\n}\n");
	if (b.p != NULL)
		fputs(b.p, f);
	sbuf_free(&b);
}
