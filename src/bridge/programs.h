/*
 * programs.h: speed override and programs by number (desired state).
 */
#ifndef JB_PROGRAMS_H
#define JB_PROGRAMS_H

#include <stdbool.h>
#include <stdint.h>

#include "log.h"

struct bridge;
struct feed_snapshot;
struct reg_def;

struct programs {
	bool ovr_known;			/* a value was written */
	bool ovr_inflight;
	uint16_t ovr_want, ovr_sent;	/* percent */
	bool coil[2];			/* load, start: as last written */
	bool coil_seen[2];		/* written since the bridge started */
	bool busy;			/* a load or start in flight */
	uint16_t loading;		/* number of the last load */
	struct log_ratelimit rl;
};

void programs_init(struct bridge *b);
void programs_override_written(struct bridge *b);
void programs_coil_written(struct bridge *b, const struct reg_def *d);
/* 0, or exception 03 for a number not in commands.programs. */
unsigned programs_number_ok(const struct bridge *b, uint16_t v);
void programs_link_down(struct bridge *b);

#endif
