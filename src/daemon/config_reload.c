/*
 * config_reload.c: what a SIGHUP may change. The table marks each key
 * reloadable or not; a reload takes the first kind and names the others
 * that differ (they wait for a restart).
 */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "acl.h"
#include "config_int.h"
#include "json_wire.h"

size_t
config_restart_keys(const struct config *a, const struct config *b,
    char *buf, size_t len)
{
	const struct config_key *k;
	struct sbuf va, vb;
	size_t i, n = 0;

	buf[0] = '\0';
	for (i = 0; (k = config_key_at(i)) != NULL; i++) {
		if (k->reloadable)
			continue;
		sbuf_init(&va);
		sbuf_init(&vb);
		config_value(a, k, &va);
		config_value(b, k, &vb);
		if (va.p != NULL && vb.p != NULL && strcmp(va.p, vb.p) != 0) {
			if (n++ > 0)
				strncat(buf, ", ", len - strlen(buf) - 1);
			strncat(buf, k->path, len - strlen(buf) - 1);
		}
		sbuf_free(&va);
		sbuf_free(&vb);
	}
	return n;
}

void
config_take_reloadable(struct config *run, const struct config *c)
{
	const struct config_key *k;
	size_t i;

	for (i = 0; (k = config_key_at(i)) != NULL; i++) {
		char *dst = (char *)run + k->off;
		const char *src = (const char *)c + k->off;

		if (!k->reloadable)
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
