/*
 * config.h: the daemon's configuration, loaded from one JSON file and
 * validated against a table of keys (type, range, default, reloadable).
 */
#ifndef JB_CONFIG_H
#define JB_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "acl.h"

#define CONFIG_DEFAULT_PATH "/etc/jakabridge/jakabridge.json"
#define CONFIG_EX_CONFIG    78	/* sysexits.h EX_CONFIG */
#define CONFIG_MAX_DENY	    32
#define CONFIG_MAX_PROGRAMS 64	/* commands.programs entries */
#define CONFIG_MAX_OUTPUTS 16	/* robot.outputs entries */
#define CONFIG_MAX_ROLES 16	/* modbus.tls.roles entries */

/* How a 32-bit value is laid over two registers (A = most significant). */
enum word_order {
	WO_ABCD,	/* big-endian words and bytes (Modbus default) */
	WO_CDAB,	/* low word first */
	WO_BADC,	/* bytes swapped in each word */
	WO_DCBA,	/* fully little-endian */
};

/* Where the robot's status comes from (robot.status_source). */
enum status_source_cfg {
	SSRC_AUTO,	/* the feed; get_data polls while it is away */
	SSRC_FEED,	/* port 10000 only */
	SSRC_GET_DATA,	/* get_data polls on port 10001 only */
};

/* What the bridge sends when the PLC heartbeat stops. */
enum hb_action {
	HB_STOP_PROGRAM,
	HB_PAUSE_PROGRAM,
	HB_DISABLE_ROBOT,
	HB_NONE,
};

/* What the bridge does when the feed is lost while a motion runs. */
enum feed_loss {
	FL_STOP,	/* stop the robot; the command ends once stopped */
	FL_WAIT,	/* no stop; the command ends at once */
};

struct config {
	char path[512];

	struct {
		char host[256];
		unsigned command_port;
		unsigned feed_port;
		unsigned connect_timeout_ms;
		unsigned command_timeout_ms;
		unsigned backoff_min_ms;
		unsigned backoff_max_ms;
		unsigned feed_period_ms;	/* 0: leave the controller's */
		unsigned feed_stale_ms;
		enum status_source_cfg status_source;
		/* robot.outputs: outputs the robot has, per feed key ("dout",
		   "aout" ...), for when the feed does not report them. */
		struct config_outputs {
			char key[24];
			unsigned count;
		} outputs[CONFIG_MAX_OUTPUTS];
		size_t n_outputs;
		unsigned max_frame_bytes;
		unsigned queue_length;
	} robot;

	struct {
		char listen[64];
		unsigned port;
		bool any_unit;			/* unit_ids "any" */
		uint8_t unit_ids[32];		/* bitmap of 0..255 */
		unsigned max_clients;
		unsigned max_clients_per_host;
		unsigned idle_timeout_s;
		unsigned frame_timeout_ms;	/* first byte to whole request */
		struct acl allow;		/* empty: every host */
		struct acl read_only;
		enum word_order float_word_order;
		/* false when the file gives modbus.port 0: TLS only. */
		bool plain;
		/* modbus.tls: Modbus/TCP Security, on when cert is given. */
		struct config_tls {
			char listen[64];	/* "": modbus.listen */
			unsigned port;		/* 0 picks a free port (tests) */
			char cert[256], key[256], ca[256], crl[256];
			bool tls13;		/* min_version "1.3" */
			bool require_role;
			struct config_role {
				char name[64];
				/* Groups it may write, REG_GROUP_BIT()s of
				   regmap.h: 0 "r", REG_GROUPS_ALL "rw". */
				uint32_t write_groups;
			} roles[CONFIG_MAX_ROLES];
			size_t n_roles;
		} tls;
	} modbus;

	struct {
		char deny[CONFIG_MAX_DENY][48];
		size_t n_deny;
		unsigned motion_timeout_ms;	/* 0: no limit */
		struct config_program {
			uint16_t number;	/* 1..65535 */
			char name[128];		/* programName to load */
		} programs[CONFIG_MAX_PROGRAMS];
		size_t n_programs;
	} commands;

	struct {
		unsigned heartbeat_timeout_ms;	/* 0: off */
		enum hb_action heartbeat_action;
		bool require_arm;
		enum feed_loss on_feed_loss;
	} safety;

	struct {
		int level;			/* enum log_level */
	} log;
};

void config_defaults(struct config *c);
/*
 * Loads and validates path into c. On error returns -1 with a message in
 * err naming the file, line (and column for syntax errors) and key.
 */
int config_load(const char *path, struct config *c, char *err, size_t errlen);
/* Same, from text in memory; name is used in messages. */
int config_parse(const char *name, const char *text, struct config *c,
    char *err, size_t errlen);
/* Prints the effective configuration as JSON, every key. */
void config_print(const struct config *c, FILE *f);
/*
 * Names the keys that differ between a and b and cannot change while
 * running, comma-separated in buf; returns how many.
 */
size_t config_restart_keys(const struct config *a, const struct config *b,
    char *buf, size_t len);
/* Copies into run the keys of c that may change while running. */
void config_take_reloadable(struct config *run, const struct config *c);
bool config_unit_allowed(const struct config *c, uint8_t unit);
bool config_denied(const struct config *c, const char *cmdname);
/* robot.outputs' count for a feed key, or -1 when it names none. */
int config_output_count(const struct config *c, const char *key);
/* The program name of number n in commands.programs, or NULL. */
const char *config_program(const struct config *c, unsigned n);

/* The documented keys, for the README table and tests. */
struct config_key_doc {
	const char *path;
	const char *type;
	const char *def;
	const char *range;
	bool reloadable;
	const char *doc;
};
/* The i-th key, in the order of the shipped file; NULL past the last. */
const struct config_key_doc *config_key_doc(size_t i);

#endif
