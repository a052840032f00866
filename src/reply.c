/* reply.c: the errorCode / errorMsg / cmdName envelope of a reply. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "json_wire.h"
#include "reply.h"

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
