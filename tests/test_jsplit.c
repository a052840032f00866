/* test_jsplit.c: the JSON stream splitter, against real controller frames. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jsplit.h"
#include "util.h"

#define MAX_OUT 4096

struct collected {
	size_t n;
	char *frame[MAX_OUT];
	size_t len[MAX_OUT];
	size_t stop_after;	/* 0 = never ask to stop */
};

static bool
collect(const char *frame, size_t len, void *arg)
{
	struct collected *c = arg;

	assert_true(c->n < MAX_OUT);
	c->frame[c->n] = malloc(len + 1);
	memcpy(c->frame[c->n], frame, len);
	c->frame[c->n][len] = '\0';
	c->len[c->n] = len;
	c->n++;
	return c->stop_after == 0 || c->n < c->stop_after;
}

static void
collected_free(struct collected *c)
{
	size_t i;

	for (i = 0; i < c->n; i++)
		free(c->frame[i]);
	c->n = 0;
}

static const char *fixtures[] = {
	"feed-frame-full-len8979.json",
	"feed-frame-v1.5-len3208.json",
	"get_data-reply-len6838.json",
};

/* Every real frame, cut in two at every byte, comes out whole, once. */
static void
test_every_boundary(void **state)
{
	size_t f, cut, len;

	(void)state;
	for (f = 0; f < 3; f++) {
		char *text = tu_fixture(fixtures[f], &len);

		for (cut = 0; cut <= len; cut++) {
			struct collected c = {0};
			struct jsplit js;

			jsplit_init(&js, JSPLIT_DEFAULT_MAX);
			jsplit_feed(&js, text, cut, collect, &c);
			jsplit_feed(&js, text + cut, len - cut, collect, &c);
			assert_int_equal(c.n, 1);
			assert_int_equal(c.len[0], len);
			assert_memory_equal(c.frame[0], text, len);
			assert_int_equal(js.st.len_mismatch, 0);
			assert_int_equal(js.st.garbage_bytes, 0);
			collected_free(&c);
			jsplit_free(&js);
		}
		free(text);
	}
}

/* The three frames stuck together, fed one byte at a time and in odd chunks. */
static void
test_stuck_and_bytewise(void **state)
{
	size_t lens[3], total = 0, i, off, chunk;
	char *texts[3], *all;

	(void)state;
	for (i = 0; i < 3; i++) {
		texts[i] = tu_fixture(fixtures[i], &lens[i]);
		total += lens[i];
	}
	all = malloc(total);
	for (i = 0, off = 0; i < 3; i++) {
		memcpy(all + off, texts[i], lens[i]);
		off += lens[i];
	}
	for (chunk = 1; chunk <= 4099; chunk = chunk * 3 + 1) {
		struct collected c = {0};
		struct jsplit js;

		jsplit_init(&js, JSPLIT_DEFAULT_MAX);
		for (off = 0; off < total; off += chunk)
			jsplit_feed(&js, all + off,
			    off + chunk > total ? total - off : chunk, collect,
			    &c);
		assert_int_equal(c.n, 3);
		for (i = 0; i < 3; i++) {
			assert_int_equal(c.len[i], lens[i]);
			assert_memory_equal(c.frame[i], texts[i], lens[i]);
		}
		assert_int_equal(js.st.frames, 3);
		collected_free(&c);
		jsplit_free(&js);
	}
	for (i = 0; i < 3; i++)
		free(texts[i]);
	free(all);
}

/* A thousand small frames in one read. */
static void
test_many_stuck(void **state)
{
	struct collected c = {0};
	struct jsplit js;
	char buf[64 * 1000 + 1], one[64];
	size_t off = 0, i;

	(void)state;
	for (i = 0; i < 1000; i++) {
		int n = snprintf(one, sizeof(one), "{\"errorCode\": \"0\", "
		    "\"n\": %zu}", i);
		memcpy(buf + off, one, (size_t)n);
		off += (size_t)n;
	}
	jsplit_init(&js, JSPLIT_DEFAULT_MAX);
	assert_int_equal(jsplit_feed(&js, buf, off, collect, &c), 1000);
	assert_int_equal(c.n, 1000);
	snprintf(one, sizeof(one), "{\"errorCode\": \"0\", \"n\": %d}", 999);
	assert_string_equal(c.frame[999], one);
	collected_free(&c);
	jsplit_free(&js);
}

/* Braces, brackets and escaped quotes inside strings are data. */
static void
test_strings(void **state)
{
	static const char tricky[] =
	    "{\"a\": \"}{\\\"\\\\\", \"b\": {\"c\": \"{{{\"}, \"d\": \"\\\\\"}";
	struct collected c = {0};
	struct jsplit js;
	size_t i, n = sizeof(tricky) - 1;

	(void)state;
	jsplit_init(&js, JSPLIT_DEFAULT_MAX);
	for (i = 0; i < n; i++)
		jsplit_feed(&js, tricky + i, 1, collect, &c);
	jsplit_feed(&js, tricky, n, collect, &c);
	assert_int_equal(c.n, 2);
	assert_string_equal(c.frame[0], tricky);
	assert_string_equal(c.frame[1], tricky);
	collected_free(&c);
	jsplit_free(&js);
}

/* Garbage between frames is counted and skipped; blanks are not garbage. */
static void
test_garbage(void **state)
{
	static const char in[] = " \r\n]]xx}{\"a\": 1}\n\t#!?{\"b\": 2}  zz";
	struct collected c = {0};
	struct jsplit js;

	(void)state;
	jsplit_init(&js, JSPLIT_DEFAULT_MAX);
	jsplit_feed(&js, in, sizeof(in) - 1, collect, &c);
	assert_int_equal(c.n, 2);
	assert_string_equal(c.frame[0], "{\"a\": 1}");
	assert_string_equal(c.frame[1], "{\"b\": 2}");
	assert_int_equal(js.st.garbage_bytes, 5 + 3 + 2);
	collected_free(&c);
	jsplit_free(&js);
}

/* An oversize frame is dropped; the frames after it are not lost. */
static void
test_oversize(void **state)
{
	struct collected c = {0};
	struct jsplit js;
	char big[400];
	size_t i;

	(void)state;
	memset(big, 0, sizeof(big));
	strcpy(big, "{\"x\": \"");
	for (i = strlen(big); i < 300; i++)
		big[i] = i % 7 == 0 ? '}' : 'a';	/* braces inside a string */
	strcat(big, "\", \"y\": {\"z\": 1}}");
	jsplit_init(&js, 100);
	jsplit_feed(&js, "{\"a\": 1}", 8, collect, &c);
	for (i = 0; i < strlen(big); i += 13)
		jsplit_feed(&js, big + i,
		    i + 13 > strlen(big) ? strlen(big) - i : 13, collect, &c);
	jsplit_feed(&js, "{\"b\": 2}", 8, collect, &c);
	assert_int_equal(c.n, 2);
	assert_string_equal(c.frame[1], "{\"b\": 2}");
	assert_int_equal(js.st.oversize, 1);
	collected_free(&c);
	jsplit_free(&js);
}

/* A cut-off feed frame is abandoned where the next "{\"len\"" begins. */
static void
test_resync(void **state)
{
	static const char cut[] = "{\"len\": 77, \"joint\": [1.0, {\"x\": ";
	static const char good[] = "{\"len\": 21, \"a\": [1]}";
	struct collected c = {0};
	struct jsplit js;
	size_t split;

	(void)state;
	/* The resync prefix may itself straddle two reads. */
	for (split = 0; split <= sizeof(good) - 1; split++) {
		jsplit_init(&js, JSPLIT_DEFAULT_MAX);
		jsplit_set_resync(&js, "{\"len\"");
		jsplit_feed(&js, cut, sizeof(cut) - 1, collect, &c);
		jsplit_feed(&js, good, split, collect, &c);
		jsplit_feed(&js, good + split, sizeof(good) - 1 - split, collect,
		    &c);
		jsplit_feed(&js, good, sizeof(good) - 1, collect, &c);
		assert_int_equal(c.n, 2);
		assert_string_equal(c.frame[0], good);
		assert_string_equal(c.frame[1], good);
		assert_int_equal(js.st.resyncs, 1);
		assert_int_equal(js.st.len_mismatch, 0);
		collected_free(&c);
		jsplit_free(&js);
	}
	/* Without a resync prefix the same stream swallows the good frame. */
	jsplit_init(&js, JSPLIT_DEFAULT_MAX);
	jsplit_feed(&js, cut, sizeof(cut) - 1, collect, &c);
	jsplit_feed(&js, good, sizeof(good) - 1, collect, &c);
	assert_int_equal(c.n, 0);
	jsplit_free(&js);
}

/*
 * A cut-off frame that leaves a string open inverts the scanner's idea of
 * what is a string; the next frame's prefix must still end it (the soak
 * found the feed wedged for good without this).
 */
static void
test_resync_open_string(void **state)
{
	static const char noise[] = "#!] noise {\"len\": 77, \"trunc";
	static const char good[] = "{\"len\": 37, \"s\": \"}{\", \"a\": {\"b\": 1}}";
	struct collected c = {0};
	struct jsplit js;
	int i, k;

	(void)state;
	assert_int_equal(jsplit_claimed_len(good, sizeof(good) - 1),
	    (long)(sizeof(good) - 1));
	for (k = 1; k <= 3; k++) {
		jsplit_init(&js, 256);
		jsplit_set_resync(&js, "{\"len\"");
		for (i = 0; i < 20; i++) {
			if (i % 5 == 0) {
				int j;

				for (j = 0; j < k; j++)
					jsplit_feed(&js, noise, sizeof(noise) - 1,
					    collect, &c);
			}
			jsplit_feed(&js, good, sizeof(good) - 1, collect, &c);
		}
		/* Each burst of noise may cost the frame right after it. */
		assert_true(c.n >= 16);
		assert_string_equal(c.frame[c.n - 1], good);
		assert_int_equal(js.st.len_mismatch, 0);
		collected_free(&c);
		jsplit_free(&js);
	}
}

/* A "len" that disagrees with the frame's size is counted, not fatal. */
static void
test_len_mismatch(void **state)
{
	static const char bad[] = "{\"len\": 99, \"a\": 1}";
	static const char ok[] = "{\"len\": 19, \"a\": 1}";
	struct collected c = {0};
	struct jsplit js;

	(void)state;
	jsplit_init(&js, JSPLIT_DEFAULT_MAX);
	jsplit_feed(&js, bad, sizeof(bad) - 1, collect, &c);
	jsplit_feed(&js, ok, sizeof(ok) - 1, collect, &c);
	assert_int_equal(c.n, 2);
	assert_int_equal(js.st.len_mismatch, 1);
	assert_int_equal(js.last_len_claimed, 99);
	assert_int_equal(js.last_len_actual, 19);
	assert_int_equal(jsplit_claimed_len(ok, sizeof(ok) - 1), 19);
	assert_int_equal(jsplit_claimed_len("{\"a\": 1}", 8), -1);
	collected_free(&c);
	jsplit_free(&js);
}

/* A callback may stop the splitter (its connection is going away). */
static void
test_stop(void **state)
{
	static const char in[] = "{\"a\": 1}{\"b\": 2}{\"c\": 3}";
	struct collected c = {0};
	struct jsplit js;

	(void)state;
	c.stop_after = 2;
	jsplit_init(&js, JSPLIT_DEFAULT_MAX);
	assert_true(jsplit_feed(&js, in, sizeof(in) - 1, collect, &c) ==
	    JSPLIT_STOPPED);
	assert_int_equal(c.n, 2);
	collected_free(&c);
	jsplit_free(&js);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_boundary),
		cmocka_unit_test(test_stuck_and_bytewise),
		cmocka_unit_test(test_many_stuck),
		cmocka_unit_test(test_strings),
		cmocka_unit_test(test_garbage),
		cmocka_unit_test(test_oversize),
		cmocka_unit_test(test_resync),
		cmocka_unit_test(test_resync_open_string),
		cmocka_unit_test(test_len_mismatch),
		cmocka_unit_test(test_stop),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
