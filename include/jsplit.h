/*
 * jsplit.h: incremental splitter for a stream of JSON objects sent back to
 * back with no delimiter (both JAKA ports). Bytes in, whole top-level
 * objects out; no I/O, no allocation beyond the partial-frame buffer.
 */
#ifndef JB_JSPLIT_H
#define JB_JSPLIT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define JSPLIT_DEFAULT_MAX (64u * 1024u)

struct jsplit_stats {
	uint64_t frames;	/* complete objects handed out */
	uint64_t garbage_bytes; /* non-blank bytes outside any object */
	uint64_t oversize;	/* objects dropped for exceeding max_frame */
	uint64_t resyncs;	/* partial objects abandoned at a resync prefix */
	uint64_t len_mismatch;	/* objects whose "len" differs from their size */
};

/*
 * Called once per complete object; frame is not NUL-terminated. Returning
 * false stops jsplit_feed at once without touching the splitter again, so
 * the callback may tear down the connection that owns it.
 */
typedef bool jsplit_frame_fn(const char *frame, size_t len, void *arg);

enum jsplit_mode {
	JSPLIT_IDLE,	/* between objects: skip blanks, count garbage */
	JSPLIT_FRAME,	/* inside an object, keeping its bytes */
	JSPLIT_SKIP,	/* inside an oversize object, dropping its bytes */
};

struct jsplit {
	size_t max_frame;
	const char *resync;	/* e.g. "{\"len\"": a new frame starts here */
	size_t resync_len;

	enum jsplit_mode mode;
	uint32_t depth;
	bool in_str;
	bool esc;
	size_t match;		/* bytes of resync matched so far */

	char *buf;		/* bytes of an object that spans feeds */
	size_t len;
	size_t cap;

	struct jsplit_stats st;
	size_t last_len_claimed; /* the last "len" mismatch, for the log */
	size_t last_len_actual;
};

void jsplit_init(struct jsplit *js, size_t max_frame);
/* Treat prefix, seen inside an object, as the start of a new object. */
void jsplit_set_resync(struct jsplit *js, const char *prefix);
/* Forget any partial object (the connection was replaced). */
void jsplit_reset(struct jsplit *js);
void jsplit_free(struct jsplit *js);
/*
 * Consumes data; returns the number of objects handed to fn, or
 * JSPLIT_STOPPED when fn asked to stop (the rest of data is not consumed).
 */
#define JSPLIT_STOPPED ((size_t)-1)
size_t jsplit_feed(struct jsplit *js, const char *data, size_t len,
    jsplit_frame_fn *fn, void *arg);
/* The "len" a frame claims (-1 when it has none). */
long jsplit_claimed_len(const char *frame, size_t len);

#endif
