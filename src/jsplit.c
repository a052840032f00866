/*
 * jsplit.c: split a byte stream into top-level JSON objects.
 *
 * The scanner tracks only what decides where an object ends: brace depth,
 * whether it is inside a string, and escapes inside strings. Whole objects
 * that lie inside one input chunk are handed out in place; only an object
 * that spans chunks is copied into the splitter's buffer.
 */
#include <stdlib.h>
#include <string.h>

#include "jsplit.h"

void
jsplit_init(struct jsplit *js, size_t max_frame)
{
	memset(js, 0, sizeof(*js));
	js->max_frame = max_frame > 0 ? max_frame : JSPLIT_DEFAULT_MAX;
	js->mode = JSPLIT_IDLE;
}

void
jsplit_set_resync(struct jsplit *js, const char *prefix)
{
	/* A resync prefix must open an object, or it could never match. */
	if (prefix == NULL || prefix[0] != '{' || strlen(prefix) < 2) {
		js->resync = NULL;
		js->resync_len = 0;
		return;
	}
	js->resync = prefix;
	js->resync_len = strlen(prefix);
}

void
jsplit_reset(struct jsplit *js)
{
	js->mode = JSPLIT_IDLE;
	js->depth = 0;
	js->in_str = false;
	js->esc = false;
	js->match = 0;
	js->frame_bytes = 0;
	js->len = 0;
}

void
jsplit_free(struct jsplit *js)
{
	free(js->buf);
	js->buf = NULL;
	js->len = js->cap = 0;
}

/* Appends to the partial-frame buffer; the caller bounds n by max_frame. */
static void
jsplit_append(struct jsplit *js, const char *data, size_t n)
{
	size_t need = js->len + n;
	char *nbuf;

	if (n == 0)
		return;
	if (need > js->cap) {
		size_t ncap = js->cap > 0 ? js->cap : 4096;

		while (ncap < need)
			ncap *= 2;
		nbuf = realloc(js->buf, ncap);
		if (nbuf == NULL) {
			/* Out of memory: drop the frame rather than crash. */
			js->mode = JSPLIT_SKIP;
			js->len = 0;
			js->st.oversize++;
			return;
		}
		js->buf = nbuf;
		js->cap = ncap;
	}
	memcpy(js->buf + js->len, data, n);
	js->len = need;
}

long
jsplit_claimed_len(const char *frame, size_t len)
{
	static const char key[] = "{\"len\":";
	size_t i = sizeof(key) - 1;
	long v = 0;

	if (len < i || memcmp(frame, key, i) != 0)
		return -1;
	while (i < len && (frame[i] == ' ' || frame[i] == '\t'))
		i++;
	if (i >= len || frame[i] < '0' || frame[i] > '9')
		return -1;
	while (i < len && frame[i] >= '0' && frame[i] <= '9') {
		if (v > 100000000L)
			return -1;
		v = v * 10 + (frame[i] - '0');
		i++;
	}
	return v;
}

/* Hands one complete object to the caller, checking its "len". */
static bool
jsplit_emit(struct jsplit *js, const char *frame, size_t len,
    jsplit_frame_fn *fn, void *arg)
{
	long claimed = jsplit_claimed_len(frame, len);

	js->st.frames++;
	if (claimed >= 0 && (size_t)claimed != len) {
		js->st.len_mismatch++;
		js->last_len_claimed = (size_t)claimed;
		js->last_len_actual = len;
	}
	/* Leave the splitter ready for the next object before calling out. */
	js->mode = JSPLIT_IDLE;
	return fn(frame, len, arg);
}

size_t
jsplit_feed(struct jsplit *js, const char *data, size_t n, jsplit_frame_fn *fn,
    void *arg)
{
	size_t i, start = 0, emitted = 0;

	for (i = 0; i < n; i++) {
		char c = data[i];

		if (js->mode == JSPLIT_IDLE) {
			if (c == '{') {
				js->mode = JSPLIT_FRAME;
				js->depth = 1;
				js->in_str = js->esc = false;
				js->match = 0;
				js->frame_bytes = 1;
				js->len = 0;
				start = i;
			} else if (c != ' ' && c != '\t' && c != '\r' &&
			    c != '\n')
				js->st.garbage_bytes++;
			continue;
		}

		/* Inside an object: track strings, escapes and depth. */
		if (js->in_str) {
			if (js->esc)
				js->esc = false;
			else if (c == '\\')
				js->esc = true;
			else if (c == '"')
				js->in_str = false;
		} else if (c == '"')
			js->in_str = true;
		else if (c == '{')
			js->depth++;
		else if (c == '}')
			js->depth--;
		js->frame_bytes++;

		if (js->resync != NULL) {
			if (js->match > 0) {
				if (c == js->resync[js->match])
					js->match++;
				else
					js->match = 0;
			}
			if (js->match == js->resync_len) {
				/* A new object began inside the old one. */
				js->st.resyncs++;
				js->st.garbage_bytes +=
				    js->frame_bytes - js->resync_len;
				js->mode = JSPLIT_FRAME;
				js->depth = 1;
				js->in_str = js->esc = false;
				js->match = 0;
				js->frame_bytes = js->resync_len;
				js->len = 0;
				if (i + 1 >= js->resync_len)
					start = i + 1 - js->resync_len;
				else {
					/* Its first bytes came in the last feed. */
					jsplit_append(js, js->resync,
					    js->resync_len - (i + 1));
					start = 0;
				}
				continue;
			}
			/*
			 * Any '{' after the frame's first byte may start the
			 * prefix, even one that looks as if inside a string: a
			 * cut-off frame can leave a string open, and a valid
			 * string cannot hold the prefix's unescaped quote.
			 */
			if (js->match == 0 && c == '{')
				js->match = 1;
		}

		if (js->mode == JSPLIT_FRAME && js->frame_bytes > js->max_frame) {
			js->st.oversize++;
			js->mode = JSPLIT_SKIP;
			js->len = 0;
		}
		if (js->depth != 0)
			continue;

		/* The object is complete. */
		if (js->mode == JSPLIT_FRAME) {
			bool go = true;

			if (js->len == 0)
				go = jsplit_emit(js, data + start, i + 1 - start,
				    fn, arg);
			else {
				jsplit_append(js, data + start, i + 1 - start);
				if (js->mode == JSPLIT_FRAME) {
					size_t flen = js->len;

					/* buf stays valid until the next append */
					js->len = 0;
					go = jsplit_emit(js, js->buf, flen, fn,
					    arg);
				}
			}
			if (!go)
				return JSPLIT_STOPPED;
			emitted++;
		}
		js->mode = JSPLIT_IDLE;
		js->len = 0;
	}
	if (js->mode == JSPLIT_FRAME)
		jsplit_append(js, data + start, n - start);
	return emitted;
}
