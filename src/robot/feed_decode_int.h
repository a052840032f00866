/*
 * feed_decode_int.h: what the text scan (feed_scan.c) shares with the
 * tree decoder (feed_decode.c), so that a value has one decoding.
 */
#ifndef JB_FEED_DECODE_INT_H
#define JB_FEED_DECODE_INT_H

#include "feed.h"

struct cJSON;

/* A new frame: no field present, one more frame counted. */
void feed_decode_begin(struct feed_snapshot *s, struct feed_decode_stats *st);
/* One member of the frame's object, by its key (present, or counted). */
void feed_decode_member(struct feed_snapshot *s, const char *name,
    const struct cJSON *item, struct feed_decode_stats *st);

#endif
