/* acl.c: CIDR network lists, for the Modbus allow and read-only lists. */
#include <sys/socket.h>

#include <arpa/inet.h>
#include <netinet/in.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "acl.h"

int
acl_parse(const char *text, struct acl_entry *out)
{
	char host[64], *slash, *end;
	long bits;
	size_t maxbits;

	if (strlen(text) >= sizeof(host))
		return -1;
	memset(out, 0, sizeof(*out));
	strcpy(host, text);
	slash = strchr(host, '/');
	if (slash != NULL)
		*slash++ = '\0';
	if (inet_pton(AF_INET, host, out->addr) == 1) {
		out->family = AF_INET;
		maxbits = 32;
	} else if (inet_pton(AF_INET6, host, out->addr) == 1) {
		out->family = AF_INET6;
		maxbits = 128;
	} else
		return -1;
	if (slash == NULL)
		bits = (long)maxbits;
	else {
		if (*slash == '\0')
			return -1;
		bits = strtol(slash, &end, 10);
		if (*end != '\0' || bits < 0 || bits > (long)maxbits)
			return -1;
	}
	out->prefix = (uint8_t)bits;
	return 0;
}

/* Compares the first `bits` bits of two addresses. */
static bool
acl_prefix_eq(const uint8_t *a, const uint8_t *b, unsigned bits)
{
	unsigned full = bits / 8, rest = bits % 8;
	uint8_t mask;

	if (memcmp(a, b, full) != 0)
		return false;
	if (rest == 0)
		return true;
	mask = (uint8_t)(0xffu << (8 - rest));
	return (a[full] & mask) == (b[full] & mask);
}

bool
acl_match(const struct acl *acl, const struct sockaddr *sa)
{
	const struct sockaddr_in *sin = (const struct sockaddr_in *)sa;
	const struct sockaddr_in6 *sin6 = (const struct sockaddr_in6 *)sa;
	static const uint8_t v4mapped[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
	    0xff, 0xff};
	uint8_t v4[4], v6[16];
	bool has4 = false, has6 = false;
	size_t i;

	if (sa->sa_family == AF_INET) {
		memcpy(v4, &sin->sin_addr, 4);
		has4 = true;
	} else if (sa->sa_family == AF_INET6) {
		memcpy(v6, &sin6->sin6_addr, 16);
		has6 = true;
		if (memcmp(v6, v4mapped, 12) == 0) {
			memcpy(v4, v6 + 12, 4);
			has4 = true;
		}
	}
	for (i = 0; i < acl->n; i++) {
		const struct acl_entry *e = &acl->e[i];

		if (e->family == AF_INET && has4 &&
		    acl_prefix_eq(e->addr, v4, e->prefix))
			return true;
		if (e->family == AF_INET6 && has6 &&
		    acl_prefix_eq(e->addr, v6, e->prefix))
			return true;
	}
	return false;
}

void
acl_format(const struct acl_entry *e, char *buf, size_t len)
{
	char host[INET6_ADDRSTRLEN];

	inet_ntop(e->family, e->addr, host, sizeof(host));
	snprintf(buf, len, "%s/%u", host, e->prefix);
}
