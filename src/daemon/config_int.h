/*
 * config_int.h: what the files of the configuration module share; the
 * rest of the daemon sees config.h only.
 *
 * config_keys.c	the key table, config_defaults(), the keys' docs
 * config.c		config_load/parse: sections, keys, rules between keys
 * config_text.c	positions in the file's text (lines, keys, mistakes)
 * config_set.c		one key's JSON value checked and stored, by type
 * config_tls.c		modbus.tls: defaults, its own keys, printed
 * config_print.c	the effective configuration as JSON
 * config_reload.c	what a SIGHUP may change
 */
#ifndef JB_CONFIG_INT_H
#define JB_CONFIG_INT_H

#include <cjson/cJSON.h>

#include "config.h"
#include "json_wire.h"

/* A parse: the file's name and text, and where its error goes. */
struct config_ctx {
	const char *name;
	const char *text;
	char *err;
	size_t errlen;
};

/* config.c */
int config_fail(struct config_ctx *x, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* config_keys.c */
const char *config_key_range(const struct config_key *k);

/* config_text.c */
void config_linecol(const char *text, size_t off, unsigned *line,
    unsigned *col);
unsigned config_locate(const char *text, const char *path);
bool config_written_as_integer(const char *text, const char *path,
    char *shown, size_t len);
int config_check_nul(const char *name, const char *text, size_t len,
    char *err, size_t errlen);
int config_syntax_mistake(const char *text, size_t *off, const char **hint);

/* config_set.c */
const char *config_type_of(const cJSON *v);
bool config_is_address(const char *s);
const char *config_output_block(size_t i);
int config_set(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c);

/* config_tls.c */
void config_tls_defaults(struct config_tls *t);
int config_set_tls(struct config_ctx *x, const struct config_key *k,
    const cJSON *v, struct config *c);
void config_tls_value(const struct config_tls *t, struct sbuf *b);

/* config_print.c */
void config_value(const struct config *c, const struct config_key *k,
    struct sbuf *b);

#endif
