/*
 * bench_feed.c: the daemon's cost per feed frame, against parsing alone.
 *
 * For each frame (the two real captures and a small frame made from the
 * 3208-byte one by removing every IO array, monitor_data, torqsensor and
 * funcdi), and with the daemon's own objects (libjb.a, the Makefile's
 * flags):
 *
 *   parse     cJSON_ParseWithLength + cJSON_Delete of the bytes (baseline)
 *   split     jsplit_feed of the frame in one chunk, callback empty
 *   decode    feed_decode (it parses, walks, deletes)
 *   regmap    regmap_apply_feed + regmap_set_fresh of a decoded snapshot
 *   pipeline  jsplit_feed -> feed_decode -> regmap_apply_feed +
 *             regmap_set_fresh: what the daemon does per frame (as in
 *             robot_feed.c and bridge.c), frame in one chunk
 *   pipeline_4k  the same with the bytes handed in 4096-byte chunks, as
 *             they can arrive from the socket; jsplit then copies them
 *
 * Each measurement is ITER calls timed together; each repetition runs
 * every measurement in turn; a figure is the median over repetitions in
 * microseconds per frame, its ratio to parse of the same frame. cJSON's
 * allocations per frame are counted through cJSON_InitHooks.
 *
 *   bench_feed [--iter N] [--repeat R] [--only MEASUREMENT] [--no-small]
 *       FRAME.json ...
 *
 * --only runs one measurement alone (for a profiler); ratios are then "-".
 * --no-small leaves the small frame out.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "bench.h"
#include "feed.h"
#include "jsplit.h"
#include "regmap.h"

#define MAX_FRAMES 4
#define MAX_REPEAT 64

static unsigned long n_malloc, n_free;
static unsigned long long malloc_bytes;

static void *
count_malloc(size_t n)
{
	n_malloc++;
	malloc_bytes += n;
	return malloc(n);
}

static void
count_free(void *p)
{
	if (p != NULL)
		n_free++;
	free(p);
}

struct frame {
	char name[32];
	char *text;
	size_t len;
};

static struct feed_snapshot snap;
static struct feed_decode_stats dstats;
static struct regmap *rm;
static volatile size_t sink;

static bool
cb_empty(const char *f, size_t len, void *arg)
{
	(void)arg;
	sink += len + (size_t)f[0];
	return true;
}

static bool
cb_pipeline(const char *f, size_t len, void *arg)
{
	(void)arg;
	if (feed_decode(&snap, f, len, &dstats) == 0) {
		regmap_apply_feed(rm, &snap);
		regmap_set_fresh(rm, true);
	}
	return true;
}

enum meas {
	M_PARSE,
	M_SPLIT,
	M_DECODE,
	M_REGMAP,
	M_PIPELINE,
	M_PIPELINE_4K,
	M__COUNT
};
static const char *const meas_name[M__COUNT] = {"parse", "split", "decode",
    "regmap", "pipeline", "pipeline_4k"};

/* Runs one measurement iter times; returns microseconds per frame. */
static double
run(enum meas m, const struct frame *f, unsigned iter, struct jsplit *js)
{
	uint64_t t0 = th_now_ns();
	unsigned i;
	size_t off;

	for (i = 0; i < iter; i++) {
		switch (m) {
		case M_PARSE: {
			cJSON *root = cJSON_ParseWithLength(f->text, f->len);

			sink += root != NULL;
			cJSON_Delete(root);
			break;
		}
		case M_SPLIT:
			jsplit_feed(js, f->text, f->len, cb_empty, NULL);
			break;
		case M_DECODE:
			feed_decode(&snap, f->text, f->len, &dstats);
			break;
		case M_REGMAP:
			regmap_apply_feed(rm, &snap);
			regmap_set_fresh(rm, true);
			break;
		case M_PIPELINE:
			jsplit_feed(js, f->text, f->len, cb_pipeline, NULL);
			break;
		case M_PIPELINE_4K:
			for (off = 0; off < f->len; off += 4096) {
				size_t n = f->len - off < 4096 ? f->len - off :
				    4096;

				jsplit_feed(js, f->text + off, n, cb_pipeline,
				    NULL);
			}
			break;
		case M__COUNT:
			break;
		}
	}
	return (double)(th_now_ns() - t0) / 1e3 / iter;
}

static char *
read_file(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *buf;
	long n;

	if (f == NULL) {
		perror(path);
		exit(1);
	}
	fseek(f, 0, SEEK_END);
	n = ftell(f);
	fseek(f, 0, SEEK_SET);
	buf = malloc((size_t)n + 1);
	if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
		fprintf(stderr, "%s: read error\n", path);
		exit(1);
	}
	fclose(f);
	/* the captures end in a newline; the frame is the object */
	while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == '\r'))
		n--;
	buf[n] = '\0';
	*len = (size_t)n;
	return buf;
}

/*
 * The small frame: the 3208-byte capture without its IO arrays,
 * monitor_data, torqsensor, funcdi, homed and drag_near_limit, with
 * "len" set to its new size.
 */
static void
make_small(const struct frame *src, struct frame *dst)
{
	static const char *const drop[] = {"monitor_data", "torqsensor",
	    "din", "dout", "ain", "aout", "tio_din", "tio_dout", "tio_ain",
	    "homed", "drag_near_limit", "funcdi", "extio", "mb_slave_din",
	    "mb_slave_dout", "mb_slave_ain", "mb_slave_aout", "pn_dev_din",
	    "pn_dev_dout", "pn_dev_ain", "pn_dev_aout", "eip_adpt_din",
	    "eip_adpt_dout", "eip_adpt_ain", "eip_adpt_aout",
	    "tio_rs_signals"};
	cJSON *root = cJSON_ParseWithLength(src->text, src->len), *len;
	size_t i, prev = 0;
	char *s = NULL;

	if (root == NULL) {
		fprintf(stderr, "bench_feed: %s is not JSON\n", src->name);
		exit(1);
	}
	for (i = 0; i < sizeof(drop) / sizeof(drop[0]); i++)
		cJSON_DeleteItemFromObjectCaseSensitive(root, drop[i]);
	len = cJSON_GetObjectItemCaseSensitive(root, "len");
	for (i = 0; i < 4; i++) {
		if (len != NULL)
			cJSON_SetNumberValue(len, (double)prev);
		free(s);
		s = cJSON_PrintUnformatted(root);
		if (strlen(s) == prev)
			break;
		prev = strlen(s);
	}
	cJSON_Delete(root);
	dst->text = s;
	dst->len = strlen(s);
	snprintf(dst->name, sizeof(dst->name), "small%zu", dst->len);
}

int
main(int argc, char **argv)
{
	struct frame fr[MAX_FRAMES];
	double res[M__COUNT][MAX_REPEAT];
	unsigned iter = 2000, repeat = 5, r;
	size_t nf = 0, k, m;
	struct jsplit js;
	cJSON_Hooks hooks = {count_malloc, count_free};
	char name[256];
	int i, only = -1;
	bool small = true;

	for (i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--iter") == 0 && i + 1 < argc)
			iter = (unsigned)atoi(argv[++i]);
		else if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc)
			repeat = (unsigned)atoi(argv[++i]);
		else if (strcmp(argv[i], "--no-small") == 0)
			small = false;
		else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
			i++;
			for (m = 0; m < M__COUNT; m++)
				if (strcmp(argv[i], meas_name[m]) == 0)
					only = (int)m;
			if (only < 0) {
				fprintf(stderr, "bench_feed: no measurement "
				    "%s\n", argv[i]);
				return 64;
			}
		}
		else if (nf < MAX_FRAMES - 1) {
			const char *base = strrchr(argv[i], '/');
			size_t len;

			fr[nf].text = read_file(argv[i], &len);
			fr[nf].len = len;
			snprintf(fr[nf].name, sizeof(fr[nf].name), "frame%zu",
			    len);
			(void)base;
			nf++;
		}
	}
	if (nf == 0 || iter < 1 || repeat < 1 || repeat > MAX_REPEAT) {
		fprintf(stderr, "usage: bench_feed [--iter N] [--repeat R] "
		    "FRAME.json ...\n");
		return 64;
	}
	/* the small frame comes from the smallest capture */
	if (small) {
		size_t smallest = 0;

		for (k = 1; k < nf; k++)
			if (fr[k].len < fr[smallest].len)
				smallest = k;
		make_small(&fr[smallest], &fr[nf]);
		nf++;
	}
	cJSON_InitHooks(&hooks);
	rm = regmap_new(WO_ABCD);
	jsplit_init(&js, 0);
	jsplit_set_resync(&js, "{\"len\"");

	for (k = 0; k < nf; k++) {
		unsigned long a0, f0;
		unsigned long long b0;
		struct feed_decode_stats before;

		/* warm up, and check that the frame decodes */
		before = dstats;
		for (m = 0; m < M__COUNT; m++)
			if (only < 0 || (int)m == only ||
			    (m == M_DECODE && only == M_REGMAP))
				run((enum meas)m, &fr[k], iter / 10 + 1, &js);
		if (dstats.bad_json != before.bad_json) {
			fprintf(stderr, "bench_feed: %s does not decode\n",
			    fr[k].name);
			return 1;
		}
		for (r = 0; r < repeat; r++)
			for (m = 0; m < M__COUNT; m++)
				if (only < 0 || (int)m == only)
					res[m][r] = run((enum meas)m, &fr[k],
					    iter, &js);
		{
			double parse = only < 0 ?
			    bn_median(res[M_PARSE], repeat) : -1.0;

			for (m = 0; m < M__COUNT; m++) {
				double v;

				if (only >= 0 && (int)m != only)
					continue;
				v = bn_median(res[m], repeat);
				snprintf(name, sizeof(name), "feed_%s_%s",
				    fr[k].name, meas_name[m]);
				bn_figure(name, v, "us",
				    parse > 0 ? v / parse : -1.0);
			}
		}
		/* allocations of one frame through the daemon's path */
		a0 = n_malloc;
		f0 = n_free;
		b0 = malloc_bytes;
		jsplit_feed(&js, fr[k].text, fr[k].len, cb_pipeline, NULL);
		snprintf(name, sizeof(name), "feed_%s_allocs", fr[k].name);
		bn_figure(name, (double)(n_malloc - a0), "mallocs", -1);
		snprintf(name, sizeof(name), "feed_%s_alloc_bytes", fr[k].name);
		bn_figure(name, (double)(malloc_bytes - b0), "bytes",
		    (double)(malloc_bytes - b0) / (double)fr[k].len);
		if (n_free - f0 != n_malloc - a0)
			fprintf(stderr, "bench_feed: %s: %lu mallocs, %lu "
			    "frees\n", fr[k].name, n_malloc - a0,
			    n_free - f0);
	}
	if (dstats.bad_json > 0 || js.st.garbage_bytes > 0 ||
	    js.st.oversize > 0) {
		fprintf(stderr, "bench_feed: the splitter or decoder saw bad "
		    "input\n");
		return 1;
	}
	jsplit_free(&js);
	regmap_free(rm);
	return 0;
}
