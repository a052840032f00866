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

/*
 * Bytes that can change the scanner's state, outside and inside strings.
 * Everything else (digits, commas, blanks, letters...) is skipped in a
 * tight loop: feed frames are mostly numbers.
 */
static const uint8_t jsplit_outside[256] = {['{'] = 1, ['}'] = 1, ['"'] = 1};
static const uint8_t jsplit_inside[256] = {['"'] = 1, ['\\'] = 1, ['{'] = 1};

/* Abandons the object in progress for a new one at a resync prefix that
   ends at data[i]; returns the new object's start in data. */
static size_t
jsplit_resync_at(struct jsplit *js, size_t i, size_t start)
{
	size_t had = js->len + (i + 1 - start);

	js->st.resyncs++;
	if (js->mode == JSPLIT_FRAME && had > js->resync_len)
		js->st.garbage_bytes += had - js->resync_len;
	js->mode = JSPLIT_FRAME;
	js->depth = 1;
	js->in_str = js->esc = false;
	js->match = 0;
	js->len = 0;
	if (i + 1 >= js->resync_len)
		return i + 1 - js->resync_len;
	/* Its first bytes came in the last feed. */
	jsplit_append(js, js->resync, js->resync_len - (i + 1));
	return 0;
}

/* Gives up an object grown past max_frame; its end is still looked for. */
static void
jsplit_oversize(struct jsplit *js)
{
	js->st.oversize++;
	js->mode = JSPLIT_SKIP;
	js->len = 0;
}

size_t
jsplit_feed(struct jsplit *js, const char *data, size_t n, jsplit_frame_fn *fn,
    void *arg)
{
	const uint8_t *u = (const uint8_t *)data;
	size_t i = 0, start = 0, emitted = 0;
	char c;

	while (i < n) {
		if (js->mode == JSPLIT_IDLE) {
			for (; i < n && u[i] != '{'; i++)
				if (u[i] != ' ' && u[i] != '\t' && u[i] != '\r' &&
				    u[i] != '\n')
					js->st.garbage_bytes++;
			if (i == n)
				break;
			js->mode = JSPLIT_FRAME;
			js->depth = 1;
			js->in_str = js->esc = false;
			js->match = 0;
			js->len = 0;
			start = i++;
			continue;
		}
		/* Skip what cannot matter, unless a prefix match runs. */
		if (js->match == 0 && !js->esc) {
			const uint8_t *tab = js->in_str ? jsplit_inside :
			    jsplit_outside;

			while (i < n && !tab[u[i]])
				i++;
			if (i == n)
				break;
		}
		c = data[i];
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

		if (js->resync != NULL) {
			if (js->match > 0)
				js->match = c == js->resync[js->match] ?
				    js->match + 1 : 0;
			if (js->match == js->resync_len) {
				start = jsplit_resync_at(js, i, start);
				i++;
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
		if (js->depth != 0) {
			i++;
			continue;
		}

		/* The object is complete. */
		if (js->mode == JSPLIT_FRAME &&
		    js->len + (i + 1 - start) > js->max_frame)
			jsplit_oversize(js);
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
		i++;
	}
	if (js->mode == JSPLIT_FRAME) {
		if (js->len + (n - start) > js->max_frame)
			jsplit_oversize(js);
		else
			jsplit_append(js, data + start, n - start);
	}
	return emitted;
}
