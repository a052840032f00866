/*
 * outputs.h: digital and analog robot outputs, written as desired state.
 */
#ifndef JB_OUTPUTS_H
#define JB_OUTPUTS_H

#include <stdbool.h>
#include <stdint.h>

#include "feed.h"


struct bridge;
struct feed_snapshot;
struct reg_def;

/* One robot output as the PLC wants it (outputs.c). */
struct output_state {
	bool known;			/* the PLC wrote it since start */
	bool busy;			/* a command for it is in flight */
	bool again;			/* changed while busy: send once done */
	double want;			/* 0/1 for digital outputs */
	double sent;
};
#define OUT_TYPES	JAKA_IO_TYPES	/* enum jaka_io_type, feed.h */
#define OUT_MAX		256

void outputs_dout_written(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
void outputs_aout_written(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
/* 0, or the Modbus exception for a write to outputs the robot lacks. */
unsigned outputs_write_check(struct bridge *b, const struct reg_def *d,
    uint16_t addr, uint16_t n);
/* A frame: the pending bits (does the robot show what the PLC wants?). */
void outputs_on_feed(struct bridge *b, const struct feed_snapshot *s);

#endif
