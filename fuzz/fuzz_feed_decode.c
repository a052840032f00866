/*
 * fuzz_feed_decode.c: one port-10000 frame -> struct feed_snapshot
 * (src/robot/feed_decode.c), then -> registers (regmap_apply_feed), as the feed
 * link does with every frame the splitter hands out.
 *
 * Checks: the return value agrees with the counters; every element count
 * n[] and every count of the structured fields stays within its capacity;
 * strings are terminated; the decoder's numbers are finite (it promises to
 * skip values it cannot use, and the registers show what it keeps).
 *
 * Also built into tests/test_fuzz_replay.c with LLVMFuzzerTestOneInput
 * renamed: helpers are static and named ffd_*.
 */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "feed.h"
#include "regmap.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FFD_CHECK(cond)                                                        \
	do {                                                                   \
		if (!(cond))                                                   \
			__builtin_trap();                                      \
	} while (0)

static struct feed_snapshot ffd_snap;
static struct regmap *ffd_rm;

static void
ffd_check_str(const char *s, size_t size)
{
	FFD_CHECK(memchr(s, '\0', size) != NULL);
}

static void
ffd_check_finite(const double *v, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++)
		FFD_CHECK(isfinite(v[i]));
}

/* The fields a frame carried: counts within capacity, values usable. */
static void
ffd_check_snapshot(const struct feed_snapshot *s)
{
	const struct feed_monitor *md = &s->monitor;
	const struct feed_extio *x = &s->extio;
	size_t f, i;

	FFD_CHECK(FF_COUNT >= 64 || (s->present >> FF_COUNT) == 0);
	for (f = 0; f < FF_COUNT; f++) {
		const struct feed_field_def *d = &feed_fields[f];
		const char *base = (const char *)s + d->offset;

		FFD_CHECK((size_t)d->field == f);
		switch (d->kind) {
		case FK_F64_ARRAY:
			FFD_CHECK(s->n[f] <= d->max);
			if (feed_has(s, (enum feed_field)f))
				ffd_check_finite((const double *)(const void *)
				    base, s->n[f]);
			break;
		case FK_U8_ARRAY:
			FFD_CHECK(s->n[f] <= d->max);
			if (feed_has(s, (enum feed_field)f))
				for (i = 0; i < s->n[f]; i++)
					FFD_CHECK(base[i] == 0 || base[i] == 1);
			break;
		case FK_F64:
			FFD_CHECK(s->n[f] == 0);
			if (feed_has(s, (enum feed_field)f))
				ffd_check_finite((const double *)(const void *)
				    base, 1);
			break;
		case FK_BOOL:
			FFD_CHECK(s->n[f] == 0);
			if (feed_has(s, (enum feed_field)f))
				FFD_CHECK(base[0] == 0 || base[0] == 1);
			break;
		case FK_I32:
			FFD_CHECK(s->n[f] == 0);
			break;
		case FK_SPECIAL:
			break;
		}
	}
	FFD_CHECK(s->n[FF_FUNCDI] <= FEED_MAX_FUNCDI);
	FFD_CHECK(s->n[FF_TIO_RS_SIGNALS] <= FEED_RS_SIGNALS);
	FFD_CHECK(s->n[FF_ERRCODE] == 0 && s->n[FF_ERRMSG] == 0);
	FFD_CHECK(s->n[FF_MONITOR_DATA] == 0 && s->n[FF_TORQSENSOR] == 0);
	FFD_CHECK(s->n[FF_EXTIO] == 0);
	if (feed_has(s, FF_ERRMSG))
		ffd_check_str(s->errmsg, sizeof(s->errmsg));
	if (feed_has(s, FF_MONITOR_DATA)) {
		FFD_CHECK(md->joint_n <= FEED_MD_JOINTS);
		FFD_CHECK(md->jval_n <= FEED_MD_JVALS);
		FFD_CHECK(md->extra_n <= FEED_MD_EXTRA);
		ffd_check_finite(&md->scb_major, 1);
		ffd_check_finite(&md->scb_minor, 1);
		ffd_check_finite(&md->cab_temp, 1);
		ffd_check_finite(&md->cab_power, 1);
		ffd_check_finite(&md->cab_current, 1);
		ffd_check_finite(md->extra, md->extra_n);
		for (i = 0; i < md->joint_n; i++)
			ffd_check_finite(md->joint[i], md->jval_n);
	}
	if (feed_has(s, FF_TORQSENSOR)) {
		ffd_check_str(s->torq.ip, sizeof(s->torq.ip));
		ffd_check_finite(&s->torq.payload_mass, 1);
		ffd_check_finite(s->torq.payload_centroid, 3);
		ffd_check_finite(s->torq.force, 6);
		ffd_check_finite(s->torq.raw, 6);
		ffd_check_finite(s->torq.extra, 6);
	}
	if (feed_has(s, FF_EXTIO)) {
		FFD_CHECK(x->di_n <= FEED_EXTIO_DIO);
		FFD_CHECK(x->dout_n <= FEED_EXTIO_DIO);
		FFD_CHECK(x->ai_n <= FEED_EXTIO_AIO);
		FFD_CHECK(x->ao_n <= FEED_EXTIO_AIO);
		FFD_CHECK(x->setup_n >= 0);
		ffd_check_finite(x->ai, x->ai_n);
		ffd_check_finite(x->ao, x->ao_n);
	}
	if (feed_has(s, FF_TIO_RS_SIGNALS))
		for (i = 0; i < s->n[FF_TIO_RS_SIGNALS]; i++) {
			ffd_check_str(s->rs[i].name, sizeof(s->rs[i].name));
			ffd_check_finite(&s->rs[i].frequency, 1);
		}
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct feed_decode_stats st;
	int rc;

	if (ffd_rm == NULL) {
		ffd_rm = regmap_new(WO_ABCD);
		FFD_CHECK(ffd_rm != NULL);
	}
	/* What the feed link's snapshot holds before: zeros (calloc). */
	memset(&ffd_snap, 0, sizeof(ffd_snap));
	memset(&st, 0, sizeof(st));
	rc = feed_decode(&ffd_snap, (const char *)data, size, &st);
	FFD_CHECK(rc == 0 || rc == -1);
	if (rc == -1) {
		FFD_CHECK(st.bad_json == 1 && st.frames == 0);
		return 0;
	}
	FFD_CHECK(st.bad_json == 0 && st.frames == 1);
	ffd_check_snapshot(&ffd_snap);

	/* The registers the PLC reads, in one of the four word orders. */
	regmap_set_word_order(ffd_rm, (enum word_order)(size & 3u));
	regmap_apply_feed(ffd_rm, &ffd_snap);
	regmap_set_fresh(ffd_rm, (size & 4u) == 0);
	FFD_CHECK(regmap_field_valid(ffd_rm, FF_DIN) ==
	    ((size & 4u) == 0 && feed_has(&ffd_snap, FF_DIN)));

	/* A second frame decoded over the first (the link reuses slots). */
	rc = feed_decode(&ffd_snap, (const char *)data, size, &st);
	FFD_CHECK(rc == 0 && st.frames == 2);
	ffd_check_snapshot(&ffd_snap);
	return 0;
}
