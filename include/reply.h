/* reply.h: decoding the envelope of a port-10001 reply. */
#ifndef JB_REPLY_H
#define JB_REPLY_H

#include <stdbool.h>
#include <stdint.h>

struct cJSON;

#define REPLY_NAME_MAX 64
#define REPLY_MSG_MAX  256

struct robot_reply {
	int32_t error_code;	/* 0 = success */
	bool has_cmdname;	/* some replies carry none */
	char cmdname[REPLY_NAME_MAX];
	char error_msg[REPLY_MSG_MAX];
};

/*
 * Reads errorCode (a string such as "0" or "-1", or an integer), errorMsg
 * and cmdName. Returns -1 when the reply has no usable errorCode, which
 * the protocol forbids (a missing or null errorCode is not success).
 */
int reply_decode(const struct cJSON *root, struct robot_reply *r);

/*
 * Value `key` (a result path) of cmdname's reply as a number, whatever
 * form the firmware gave it: a number, a bool, a numeric string, or one
 * of the words older firmware writes (get_robot_state's "robot_enabled",
 * "powered_on" ...). False, *out untouched, for anything else.
 */
bool reply_number(const char *cmdname, const char *key,
    const struct cJSON *v, double *out);

#endif
