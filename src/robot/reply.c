/*
 * reply.c: the errorCode / errorMsg / cmdName envelope of a reply, and
 * reply values in whichever form the controller's firmware wrote them.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "json_wire.h"
#include "log.h"
#include "reply.h"

/*
 * Reply values whose form varies with the firmware: the document's form
 * is a number or a bool (json_number reads those, and numeric strings
 * such as protective_stop_status's "0"); older firmware writes words.
 * docs/MOCK.md says where each comes from.
 */
static const struct reply_word {
	const char *cmdname, *key, *word;
	double value;
} reply_words[] = {
	/* 1.5.x: {"enable": "robot_enabled", "power": "powered_on"} */
	{"get_robot_state", "enable", "robot_enabled", 1.0},
	{"get_robot_state", "enable", "robot_disabled", 0.0},
	{"get_robot_state", "power", "powered_on", 1.0},
	{"get_robot_state", "power", "powered_off", 0.0},
};

static struct log_ratelimit reply_rl = {.interval_ms = 10000};

bool
reply_number(const char *cmdname, const char *key, const cJSON *v,
    double *out)
{
	bool known_key = false;
	size_t i;

	if (json_number(v, out))
		return true;
	for (i = 0; i < sizeof(reply_words) / sizeof(reply_words[0]); i++) {
		const struct reply_word *w = &reply_words[i];

		if (strcmp(w->cmdname, cmdname) != 0 || strcmp(w->key, key) != 0)
			continue;
		known_key = true;
		if (cJSON_IsString(v) && strcmp(v->valuestring, w->word) == 0) {
			*out = w->value;
			return true;
		}
	}
	if (known_key && cJSON_IsString(v))
		log_limited(&reply_rl, LOG_LVL_WARN, "robot reply: %s %s is "
		    "\"%.40s\", in no form known to the bridge: read as 0",
		    cmdname, key, v->valuestring);
	return false;
}

int
reply_decode(const cJSON *root, struct robot_reply *r)
{
	const cJSON *ec, *em, *cn;
	double d;

	memset(r, 0, sizeof(*r));
	if (!cJSON_IsObject(root))
		return -1;
	cn = cJSON_GetObjectItemCaseSensitive(root, "cmdName");
	if (cJSON_IsString(cn)) {
		r->has_cmdname = true;
		/* A real controller once sent " get_tcp_pos": trim blanks. */
		snprintf(r->cmdname, sizeof(r->cmdname), "%s",
		    cn->valuestring + strspn(cn->valuestring, " "));
	}
	em = cJSON_GetObjectItemCaseSensitive(root, "errorMsg");
	if (cJSON_IsString(em))
		snprintf(r->error_msg, sizeof(r->error_msg), "%s",
		    em->valuestring);
	/* A string ("0") in practice, an integer as the protocol allows. */
	ec = cJSON_GetObjectItemCaseSensitive(root, "errorCode");
	if (cJSON_IsBool(ec) || !json_number(ec, &d) || d < -2147483648.0 ||
	    d > 2147483647.0 || d != floor(d))
		return -1;
	r->error_code = (int32_t)d;
	return 0;
}
