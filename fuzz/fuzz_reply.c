/*
 * fuzz_reply.c: the envelope of a port-10001 reply (src/robot/reply.c), parsed
 * as the command link does: cJSON_ParseWithLength on the frame, then
 * reply_decode.
 *
 * Checks: reply_decode answers 0 or -1, -1 for anything but an object;
 * its strings are terminated and cmdName has no leading blanks; a reply
 * it accepts has an errorCode it could read.
 *
 * Also built into tests/test_fuzz_replay.c with LLVMFuzzerTestOneInput
 * renamed: helpers are static and named fr_*.
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "reply.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FR_CHECK(cond)                                                         \
	do {                                                                   \
		if (!(cond))                                                   \
			__builtin_trap();                                      \
	} while (0)

static void
fr_check(const cJSON *root, const struct robot_reply *r, int rc)
{
	const cJSON *ec = cJSON_GetObjectItemCaseSensitive(root, "errorCode");
	const cJSON *cn = cJSON_GetObjectItemCaseSensitive(root, "cmdName");

	FR_CHECK(rc == 0 || rc == -1);
	FR_CHECK(memchr(r->cmdname, '\0', sizeof(r->cmdname)) != NULL);
	FR_CHECK(memchr(r->error_msg, '\0', sizeof(r->error_msg)) != NULL);
	FR_CHECK(r->cmdname[0] != ' ');
	FR_CHECK(r->has_cmdname == cJSON_IsString(cn));
	if (!cJSON_IsObject(root))
		FR_CHECK(rc == -1 && !r->has_cmdname);
	if (rc == 0) {
		FR_CHECK(cJSON_IsNumber(ec) || cJSON_IsString(ec));
		if (cJSON_IsNumber(ec))
			FR_CHECK(ec->valuedouble == (double)r->error_code);
	}
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct robot_reply r;
	cJSON *root;
	int rc;

	rc = reply_decode(NULL, &r);
	FR_CHECK(rc == -1);
	root = cJSON_ParseWithLength((const char *)data, size);
	rc = reply_decode(root, &r);
	fr_check(root, &r, rc);
	/* Decoding again gives the same answer. */
	{
		struct robot_reply r2;

		FR_CHECK(reply_decode(root, &r2) == rc);
		FR_CHECK(memcmp(&r, &r2, sizeof(r)) == 0);
	}
	cJSON_Delete(root);
	return 0;
}
