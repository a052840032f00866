/*
 * fuzz_jsplit.c: the JSON stream splitter (src/robot/jsplit.c).
 *
 * Input: byte 0 flags (bit 0: resync prefix "{\"len\"", bits 1-3:
 * max_frame, bit 4: chunk sizes x 64), byte 1 the number of chunk-size
 * bytes that follow (1..8), then those bytes, then the stream.
 *
 * The stream goes through three splitters: fed in chunks of the sizes the
 * input gives, fed at once, fed byte by byte. Every frame must start with
 * '{', end with '}', be one balanced object no longer than max_frame (with
 * a resync prefix: holding the prefix only at its start); the three must
 * hand out the same frames and keep the same counters (with a resync
 * prefix, oversize and garbage may depend on the cuts); a one-pass model
 * of the documented behaviour must hand out the same frames; and frames +
 * oversize + resyncs must add up with the objects the stream begins.
 *
 * Also built into tests/test_fuzz_replay.c with LLVMFuzzerTestOneInput
 * renamed: helpers are static and named fj_*.
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "jsplit.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FJ_CHECK(cond)                                                         \
	do {                                                                   \
		if (!(cond))                                                   \
			__builtin_trap();                                      \
	} while (0)

static const char fj_prefix[] = "{\"len\"";
#define FJ_PREFIX_LEN (sizeof(fj_prefix) - 1)

/*
 * max_frame by bits 1-3 of the flags; 0 means the default (64 KiB). With
 * the resync prefix, none below twice its length (the daemon's least is
 * 1024): how a frame begun by a prefix longer than max_frame is counted
 * is not worth pinning down.
 */
static const size_t fj_max_tab[8] = {2, 7, 8, 32, 100, 1024, 4096, 0};
static const size_t fj_max_tab_rs[8] = {12, 13, 16, 32, 100, 1024, 4096, 0};

/* The frames one splitter handed out, back to back, and their lengths. */
struct fj_out {
	char *bytes;
	size_t nbytes, cap;
	size_t *lens;
	size_t nframes, lcap;
	size_t max_frame;
	const char *prefix;	/* resync prefix, or NULL */
	uint64_t len_mismatch;	/* recounted from the frames */
	size_t last_claimed, last_actual;
};

static void
fj_out_free(struct fj_out *o)
{
	free(o->bytes);
	free(o->lens);
	memset(o, 0, sizeof(*o));
}

static void
fj_out_add(struct fj_out *o, const char *frame, size_t len)
{
	if (o->nbytes + len > o->cap) {
		size_t ncap = o->cap > 0 ? o->cap : 256;

		while (ncap < o->nbytes + len)
			ncap *= 2;
		o->bytes = realloc(o->bytes, ncap);
		FJ_CHECK(o->bytes != NULL);
		o->cap = ncap;
	}
	if (o->nframes == o->lcap) {
		o->lcap = o->lcap > 0 ? 2 * o->lcap : 16;
		o->lens = realloc(o->lens, o->lcap * sizeof(o->lens[0]));
		FJ_CHECK(o->lens != NULL);
	}
	memcpy(o->bytes + o->nbytes, frame, len);
	o->nbytes += len;
	o->lens[o->nframes++] = len;
}

/*
 * A frame on its own must be exactly one object: depth returns to 0 at its
 * last byte and not before. With a resync prefix, the prefix appears
 * nowhere in it but at its start: the splitter starts a new frame at any
 * prefix inside an object, in a string or not (a frame cut off inside a
 * string leaves it open; a valid string cannot hold the prefix's quote).
 */
static void
fj_check_frame(const char *f, size_t len, const char *prefix)
{
	uint32_t depth = 0;
	bool in_str = false, esc = false;
	size_t i;

	FJ_CHECK(len >= 2);
	FJ_CHECK(f[0] == '{');
	FJ_CHECK(f[len - 1] == '}');
	for (i = 0; i < len; i++) {
		char c = f[i];

		if (prefix != NULL && i > 0 && c == '{' &&
		    i + FJ_PREFIX_LEN <= len &&
		    memcmp(f + i, prefix, FJ_PREFIX_LEN) == 0)
			__builtin_trap();
		if (in_str) {
			if (esc)
				esc = false;
			else if (c == '\\')
				esc = true;
			else if (c == '"')
				in_str = false;
		} else if (c == '"')
			in_str = true;
		else if (c == '{')
			depth++;
		else if (c == '}') {
			FJ_CHECK(depth > 0);
			depth--;
			FJ_CHECK(depth > 0 || i == len - 1);
		}
	}
	FJ_CHECK(depth == 0 && !in_str);
}

static bool
fj_collect(const char *frame, size_t len, void *arg)
{
	struct fj_out *o = arg;
	long claimed;

	FJ_CHECK(frame != NULL);
	FJ_CHECK(len <= o->max_frame);
	fj_check_frame(frame, len, o->prefix);
	claimed = jsplit_claimed_len(frame, len);
	FJ_CHECK(claimed >= -1);
	if (claimed >= 0 && (size_t)claimed != len) {
		o->len_mismatch++;
		o->last_claimed = (size_t)claimed;
		o->last_actual = len;
	}
	fj_out_add(o, frame, len);
	return true;
}

/* Feeds one chunk and checks the count it returns. */
static void
fj_feed(struct jsplit *js, struct fj_out *o, const char *p, size_t n)
{
	size_t before = o->nframes, got;

	got = jsplit_feed(js, p, n, fj_collect, o);
	FJ_CHECK(got != JSPLIT_STOPPED);
	FJ_CHECK(got == o->nframes - before);
}

/* Counters the splitter must keep in line with what it handed out. */
static void
fj_check_stats(const struct jsplit *js, const struct fj_out *o)
{
	FJ_CHECK(js->st.frames == o->nframes);
	FJ_CHECK(js->st.len_mismatch == o->len_mismatch);
	if (o->len_mismatch > 0) {
		FJ_CHECK(js->last_len_claimed == o->last_claimed);
		FJ_CHECK(js->last_len_actual == o->last_actual);
	}
	if (js->resync == NULL)
		FJ_CHECK(js->st.resyncs == 0);
	FJ_CHECK(js->mode == JSPLIT_IDLE || js->mode == JSPLIT_FRAME ||
	    js->mode == JSPLIT_SKIP);
	FJ_CHECK(js->len <= js->cap);
	/* The partial frame stays within max_frame (a frame begun by a
	   resync holds at least the prefix, even with a tiny max_frame). */
	FJ_CHECK(js->len <= js->max_frame || js->len <= js->resync_len);
}

/*
 * Two splitters fed the same bytes cut differently: the same frames, the
 * same counters and the same mode at the end. With a resync prefix the
 * oversize and garbage counters may depend on where the cuts fall (an
 * object past max_frame and then abandoned at a prefix may be counted
 * either way), so they are left to the checks against the model.
 */
static bool
fj_same(const struct fj_out *a, const struct jsplit *ja,
    const struct fj_out *b, const struct jsplit *jb)
{
	bool counters = ja->st.frames == jb->st.frames &&
	    ja->st.resyncs == jb->st.resyncs &&
	    ja->st.len_mismatch == jb->st.len_mismatch;

	if (ja->resync == NULL)
		counters = counters && ja->st.oversize == jb->st.oversize &&
		    ja->st.garbage_bytes == jb->st.garbage_bytes;
	return a->nframes == b->nframes && a->nbytes == b->nbytes &&
	    (a->nframes == 0 ||
	    memcmp(a->lens, b->lens, a->nframes * sizeof(a->lens[0])) == 0) &&
	    (a->nbytes == 0 || memcmp(a->bytes, b->bytes, a->nbytes) == 0) &&
	    counters && ja->mode == jb->mode;
}

/* What a splitter should do with the whole stream, in one plain pass. */
struct fj_model {
	uint64_t frames, oversize, resyncs, garbage;
	/* Objects that ended (or are open at the end) past max_frame, which
	   any splitter counts as oversize; objects past it when a prefix
	   abandoned them, which a splitter may count or not. */
	uint64_t oversize_sure, oversize_maybe;
	uint64_t starts;	/* objects begun between objects */
	int mode;		/* at the end, as enum jsplit_mode */
};

static void
fj_model_run(const char *d, size_t n, size_t max, const char *prefix,
    struct fj_out *out, struct fj_model *m)
{
	enum jsplit_mode mode = JSPLIT_IDLE;
	uint32_t depth = 0;
	bool in_str = false, esc = false;
	size_t i, start = 0, pend = SIZE_MAX;
	uint64_t abandoned_skip = 0;

	memset(m, 0, sizeof(*m));
	for (i = 0; i < n; i++) {
		char c = d[i];

		if (mode == JSPLIT_IDLE) {
			if (c == '{') {
				mode = JSPLIT_FRAME;
				depth = 1;
				in_str = esc = false;
				start = i;
				pend = SIZE_MAX;
				m->starts++;
			} else if (c != ' ' && c != '\t' && c != '\r' &&
			    c != '\n')
				m->garbage++;
			continue;
		}
		if (in_str) {
			if (esc)
				esc = false;
			else if (c == '\\')
				esc = true;
			else if (c == '"')
				in_str = false;
		} else if (c == '"')
			in_str = true;
		else if (c == '{')
			depth++;
		else if (c == '}')
			depth--;
		/* A prefix anywhere inside an object (after its first byte)
		   starts a new frame at the prefix's last byte. */
		if (prefix != NULL && pend == SIZE_MAX && c == '{' &&
		    i + FJ_PREFIX_LEN <= n &&
		    memcmp(d + i, prefix, FJ_PREFIX_LEN) == 0)
			pend = i + FJ_PREFIX_LEN - 1;
		if (i == pend) {
			if (mode == JSPLIT_SKIP)
				abandoned_skip++;
			if (mode == JSPLIT_SKIP || i + 1 - start > max)
				m->oversize_maybe++;
			m->resyncs++;
			m->garbage += (i + 1 - start) - FJ_PREFIX_LEN;
			mode = JSPLIT_FRAME;
			depth = 1;
			in_str = esc = false;
			start = i + 1 - FJ_PREFIX_LEN;
			pend = SIZE_MAX;
			continue;
		}
		if (mode == JSPLIT_FRAME && i + 1 - start > max) {
			m->oversize++;
			mode = JSPLIT_SKIP;
		}
		if (depth != 0)
			continue;
		if (mode == JSPLIT_FRAME) {
			m->frames++;
			fj_out_add(out, d + start, i + 1 - start);
		}
		mode = JSPLIT_IDLE;
	}
	m->mode = (int)mode;
	m->oversize_sure = m->oversize - abandoned_skip;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct jsplit ja, jb, jc;
	struct fj_out oa, ob, oc, od, om;
	struct fj_model m;
	const uint8_t *sizes;
	const char *stream, *prefix;
	size_t nsizes, len, max, off, k, i;
	uint8_t flags;
	uint64_t overlap, open_frame;
	bool all_zero;

	if (size < 2)
		return 0;
	flags = data[0];
	nsizes = (size_t)(data[1] % 8u) + 1;
	if (size < 2 + nsizes)
		return 0;
	sizes = data + 2;
	stream = (const char *)(data + 2 + nsizes);
	len = size - 2 - nsizes;
	prefix = (flags & 1u) ? fj_prefix : NULL;

	memset(&oa, 0, sizeof(oa));
	memset(&ob, 0, sizeof(ob));
	memset(&oc, 0, sizeof(oc));
	memset(&om, 0, sizeof(om));
	max = (prefix != NULL ? fj_max_tab_rs : fj_max_tab)[(flags >> 1) & 7u];
	jsplit_init(&ja, max);
	jsplit_init(&jb, max);
	jsplit_init(&jc, max);
	jsplit_set_resync(&ja, prefix);
	jsplit_set_resync(&jb, prefix);
	jsplit_set_resync(&jc, prefix);
	max = ja.max_frame;
	FJ_CHECK(max > 0);
	FJ_CHECK((ja.resync != NULL) == (prefix != NULL));
	oa.max_frame = ob.max_frame = oc.max_frame = om.max_frame = max;
	oa.prefix = ob.prefix = oc.prefix = om.prefix = prefix;

	/* A: chunks of the sizes the input gives, cycled; a size of 0 feeds
	   nothing (once), and when every size is 0 the rest goes at once. */
	for (k = 0, all_zero = true; k < nsizes; k++)
		if (sizes[k] != 0)
			all_zero = false;
	for (off = 0, k = 0; off < len; k++) {
		size_t n = sizes[k % nsizes];

		if (flags & 0x10u)
			n *= 64;
		if (all_zero && k > 0)
			n = len - off;
		if (n > len - off)
			n = len - off;
		fj_feed(&ja, &oa, stream + off, n);
		off += n;
	}
	/* B: at once. */
	fj_feed(&jb, &ob, stream, len);
	/* C: byte by byte. */
	for (i = 0; i < len; i++)
		fj_feed(&jc, &oc, stream + i, 1);

	fj_check_stats(&ja, &oa);
	fj_check_stats(&jb, &ob);
	fj_check_stats(&jc, &oc);
	/* How the stream is cut must not matter. */
	FJ_CHECK(fj_same(&oa, &ja, &ob, &jb));
	FJ_CHECK(fj_same(&oc, &jc, &ob, &jb));

	/* The model, and the counters against the objects begun. */
	fj_model_run(stream, len, max, prefix, &om, &m);
	FJ_CHECK(om.nframes == ob.nframes && om.nbytes == ob.nbytes);
	FJ_CHECK(om.nframes == 0 ||
	    memcmp(om.lens, ob.lens, om.nframes * sizeof(om.lens[0])) == 0);
	FJ_CHECK(om.nbytes == 0 || memcmp(om.bytes, ob.bytes, om.nbytes) == 0);
	FJ_CHECK(jb.st.frames == m.frames);
	FJ_CHECK(jb.st.resyncs == m.resyncs);
	FJ_CHECK((int)jb.mode == m.mode);
	if (prefix == NULL) {
		FJ_CHECK(jb.st.oversize == m.oversize);
		FJ_CHECK(jb.st.garbage_bytes == m.garbage);
	} else
		FJ_CHECK(jb.st.oversize >= m.oversize_sure &&
		    jb.st.oversize <= m.oversize_sure + m.oversize_maybe);
	/*
	 * Each object begun between objects ends handed out, dropped as
	 * oversize, or is still open at the end (counted once: an open one
	 * already over max_frame is in oversize). A resync abandons an
	 * object and begins another; only an abandoned object that was
	 * already oversize is counted twice (in oversize and in resyncs).
	 */
	open_frame = jb.mode == JSPLIT_FRAME ? 1u : 0u;
	FJ_CHECK(jb.st.frames + jb.st.oversize + open_frame >= m.starts);
	overlap = jb.st.frames + jb.st.oversize + open_frame - m.starts;
	FJ_CHECK(overlap <= jb.st.oversize && overlap <= jb.st.resyncs);
	if (prefix == NULL)
		FJ_CHECK(overlap == 0);

	/* A reset splitter starts clean. */
	jsplit_reset(&ja);
	FJ_CHECK(ja.mode == JSPLIT_IDLE && ja.len == 0);
	memset(&od, 0, sizeof(od));
	od.max_frame = max;
	od.prefix = prefix;
	fj_feed(&ja, &od, "{}", 2);
	FJ_CHECK(od.nframes == 1);
	fj_out_free(&od);

	jsplit_free(&ja);
	jsplit_free(&jb);
	jsplit_free(&jc);
	fj_out_free(&oa);
	fj_out_free(&ob);
	fj_out_free(&oc);
	fj_out_free(&om);
	return 0;
}
