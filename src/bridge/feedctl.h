/*
 * feedctl.h: the feed's period and fields, from the PLC.
 */
#ifndef JB_FEEDCTL_H
#define JB_FEEDCTL_H

#include <stdbool.h>
#include <stdint.h>


struct bridge;
struct feed_snapshot;
struct reg_def;

struct feedctl {
	int key;			/* readback position, -1 when idle */
	bool period_set;		/* robot.feed_period_ms sent this link */
};

void feedctl_init(struct bridge *b);
void feedctl_link_up(struct bridge *b);
void feedctl_set_period(struct bridge *b, unsigned ms);
void feedctl_period_written(struct bridge *b);
void feedctl_field_written(struct bridge *b, uint16_t addr, uint16_t n);
/* 0, or exception 03 when a period would make the feed look stale. */
unsigned feedctl_period_ok(const struct bridge *b, uint16_t ms);

#endif
