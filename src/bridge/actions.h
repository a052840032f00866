/*
 * actions.h: the action coils, one command each (a 0 -> 1 change of what
 * the PLC writes runs it). A motion owner of the motion gate.
 */
#ifndef JB_ACTIONS_H
#define JB_ACTIONS_H

#include <stdbool.h>

#include "cmdq.h"
#include "config.h"
#include "motion.h"
#include "points.h"
#include "regmap.h"

struct actions_ctx {
	struct regmap *rm;		/* the coils the PLC writes */
	struct points *ps;		/* action.* status out */
	const struct cmdq *q;
	struct motion *mo;
	const struct config *cfg;	/* the running one */
};

/* An action coil: the level the PLC last wrote, and its command. */
enum action_level {
	AL_UNKNOWN,			/* no write since the bridge started */
	AL_LOW,
	AL_HIGH,
};
struct action_state {
	enum action_level level;
	unsigned in_flight;		/* commands sent, not yet answered */
	bool warned;			/* logged "held at 1 since start" */
};

struct actions {
	struct actions_ctx ctx;
	struct action_state act[N_ACTIONS];
};

/* Also registers with ctx->mo as a motion owner: -1 if it cannot. */
int actions_init(struct actions *a, const struct actions_ctx *ctx);
/* The PLC wrote the coil of row d. */
void actions_written(struct actions *a, const struct reg_def *d);

#endif
