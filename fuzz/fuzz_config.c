/*
 * fuzz_config.c: the configuration loader (src/daemon/config.c) on any text:
 * config_parse on the input, NUL-terminated as config_load does it.
 *
 * Checks: the answer is 0 or -1; a refusal leaves a message; an accepted
 * file prints (config_print, what --print-config shows) as JSON that loads
 * again and prints the same, with no key that would need a restart.
 *
 * Also built into tests/test_fuzz_replay.c with LLVMFuzzerTestOneInput
 * renamed: helpers are static and named fc_*.
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FC_CHECK(cond)                                                         \
	do {                                                                   \
		if (!(cond))                                                   \
			__builtin_trap();                                      \
	} while (0)

/* config_print into a malloc'd string. */
static char *
fc_print(const struct config *c)
{
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);

	FC_CHECK(f != NULL);
	config_print(c, f);
	FC_CHECK(fclose(f) == 0);
	FC_CHECK(text != NULL && strlen(text) == len);
	return text;
}

static void
fc_check_loaded(const struct config *c)
{
	struct config *again = malloc(sizeof(*again));
	char err[512], keys[512], *p1, *p2;
	unsigned u;

	FC_CHECK(again != NULL);
	FC_CHECK(memchr(c->robot.host, '\0', sizeof(c->robot.host)) != NULL);
	FC_CHECK(memchr(c->modbus.listen, '\0', sizeof(c->modbus.listen)) !=
	    NULL);
	FC_CHECK(c->robot.host[0] != '\0' && c->modbus.listen[0] != '\0');
	FC_CHECK(c->commands.n_deny <= CONFIG_MAX_DENY);
	FC_CHECK(c->modbus.allow.n <= ACL_MAX && c->modbus.read_only.n <= ACL_MAX);
	FC_CHECK(c->modbus.float_word_order <= WO_DCBA);
	FC_CHECK(c->safety.heartbeat_action <= HB_NONE);
	FC_CHECK(c->robot.backoff_min_ms <= c->robot.backoff_max_ms);
	FC_CHECK(c->robot.command_port != c->robot.feed_port);
	for (u = 0; u < 256; u++)
		(void)config_unit_allowed(c, (uint8_t)u);
	(void)config_denied(c, "shutdown");

	p1 = fc_print(c);
	err[0] = '\0';
	FC_CHECK(config_parse("printed", p1, again, err, sizeof(err)) == 0);
	p2 = fc_print(again);
	FC_CHECK(strcmp(p1, p2) == 0);
	FC_CHECK(config_restart_keys(c, again, keys, sizeof(keys)) == 0);
	free(p1);
	free(p2);
	free(again);
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct config *c;
	char *text, err[512];
	int rc;

	text = malloc(size + 1);
	c = malloc(sizeof(*c));
	FC_CHECK(text != NULL && c != NULL);
	if (size > 0)
		memcpy(text, data, size);
	text[size] = '\0';
	memset(err, 0x55, sizeof(err));
	err[sizeof(err) - 1] = '\0';
	rc = config_parse("fuzz.json", text, c, err, sizeof(err));
	FC_CHECK(rc == 0 || rc == -1);
	if (rc == -1) {
		FC_CHECK(memchr(err, '\0', sizeof(err)) != NULL);
		FC_CHECK(strncmp(err, "fuzz.json", 9) == 0);
	} else
		fc_check_loaded(c);
	free(text);
	free(c);
	return 0;
}
