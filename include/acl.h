/* acl.h: lists of IPv4/IPv6 networks in CIDR notation (allow, read-only). */
#ifndef JB_ACL_H
#define JB_ACL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct sockaddr;

#define ACL_MAX 64

struct acl_entry {
	int family;		/* AF_INET or AF_INET6 */
	uint8_t addr[16];
	uint8_t prefix;		/* bits */
};

struct acl {
	size_t n;
	struct acl_entry e[ACL_MAX];
};

/* Parses "10.0.0.0/8", "192.168.1.7", "fd00::/8"; -1 when malformed. */
int acl_parse(const char *text, struct acl_entry *out);
/* True when sa lies in one of the networks (IPv4-mapped IPv6 counts). */
bool acl_match(const struct acl *acl, const struct sockaddr *sa);
/* Formats an entry back to CIDR text. */
void acl_format(const struct acl_entry *e, char *buf, size_t len);

#endif
