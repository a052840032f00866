/*
 * test_fuzz_replay.c: replays fuzz/regress/<target>/ through the fuzz
 * targets' own code (fuzz/fuzz_*.c, their LLVMFuzzerTestOneInput renamed),
 * built with the project's compiler and flags, so that `make test` and
 * `make check` (ASan + UBSan) catch a crash that once was found again.
 *
 * Every file must pass, except open-* files: inputs of bugs found and not
 * yet fixed (fuzz/README.md). Those run in a child process and are
 * expected to fail; one that passes is reported, to be renamed once its
 * fix is in. FUZZ_REGRESS_DIR overrides the directory (default
 * fuzz/regress, from the top of the tree, where make runs the tests).
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <sys/types.h>
#include <sys/wait.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

int fuzz_jsplit_one(const uint8_t *data, size_t size);
int fuzz_feed_decode_one(const uint8_t *data, size_t size);
int fuzz_reply_one(const uint8_t *data, size_t size);
int fuzz_modbus_one(const uint8_t *data, size_t size);
int fuzz_config_one(const uint8_t *data, size_t size);
int fuzz_codec_one(const uint8_t *data, size_t size);
int fuzz_tls_one(const uint8_t *data, size_t size);

#define LLVMFuzzerTestOneInput fuzz_jsplit_one
#include "../fuzz/fuzz_jsplit.c"
#undef LLVMFuzzerTestOneInput

#define LLVMFuzzerTestOneInput fuzz_feed_decode_one
#include "../fuzz/fuzz_feed_decode.c"
#undef LLVMFuzzerTestOneInput

#define LLVMFuzzerTestOneInput fuzz_reply_one
#include "../fuzz/fuzz_reply.c"
#undef LLVMFuzzerTestOneInput

#define LLVMFuzzerTestOneInput fuzz_modbus_one
#include "../fuzz/fuzz_modbus.c"
#undef LLVMFuzzerTestOneInput

#define LLVMFuzzerTestOneInput fuzz_config_one
#include "../fuzz/fuzz_config.c"
#undef LLVMFuzzerTestOneInput

#define LLVMFuzzerTestOneInput fuzz_codec_one
#include "../fuzz/fuzz_codec.c"
#undef LLVMFuzzerTestOneInput

/* The TLS path whole: a real server and handshake over loopback per
   input, certificates made in memory once (a few ms an input). */
#define LLVMFuzzerTestOneInput fuzz_tls_one
#include "../fuzz/fuzz_tls.c"
#undef LLVMFuzzerTestOneInput

struct replay_target {
	const char *name;
	int (*one)(const uint8_t *data, size_t size);
};

static const struct replay_target replay_targets[] = {
	{"jsplit", fuzz_jsplit_one},
	{"feed_decode", fuzz_feed_decode_one},
	{"reply", fuzz_reply_one},
	{"modbus", fuzz_modbus_one},
	{"config", fuzz_config_one},
	{"codec", fuzz_codec_one},
	{"tls", fuzz_tls_one},
};

#define REPLAY_MAX_FILES 512
#define REPLAY_CHILD_SECONDS 60

static const char *
replay_base(void)
{
	const char *d = getenv("FUZZ_REGRESS_DIR");

	return d != NULL && d[0] != '\0' ? d : "fuzz/regress";
}

/* A whole file in a buffer of exactly its size, as libFuzzer gives it. */
static uint8_t *
replay_read(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	uint8_t *buf = NULL;
	long n = -1;
	bool ok = false;

	if (f != NULL && fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 &&
	    fseek(f, 0, SEEK_SET) == 0) {
		buf = malloc(n > 0 ? (size_t)n : 1);
		ok = buf != NULL && fread(buf, 1, (size_t)n, f) == (size_t)n;
	}
	if (f != NULL)
		fclose(f);
	if (!ok) {
		free(buf);
		fail_msg("cannot read %s", path);
		return NULL;
	}
	*len = (size_t)n;
	return buf;
}

/* Runs one input in a child; true when the child came back normally. */
static bool
replay_in_child(const struct replay_target *t, const uint8_t *data,
    size_t len, int *how)
{
	pid_t pid;
	int status, null;

	fflush(stdout);
	fflush(stderr);
	pid = fork();
	assert_true(pid != -1);
	if (pid == 0) {
		null = open("/dev/null", O_WRONLY);
		if (null != -1) {
			dup2(null, STDOUT_FILENO);
			dup2(null, STDERR_FILENO);
		}
		/* cmocka catches these; the parent wants to see them. */
		signal(SIGILL, SIG_DFL);
		signal(SIGSEGV, SIG_DFL);
		signal(SIGBUS, SIG_DFL);
		signal(SIGFPE, SIG_DFL);
		signal(SIGABRT, SIG_DFL);
		alarm(REPLAY_CHILD_SECONDS);
		t->one(data, len);
		_exit(0);
	}
	assert_true(waitpid(pid, &status, 0) == pid);
	*how = status;
	return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

static int
replay_cmp(const void *a, const void *b)
{
	return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void
replay_target_dir(void **state)
{
	const struct replay_target *t = *state;
	char dir[512], path[1024];
	char *names[REPLAY_MAX_FILES];
	size_t n = 0, i, len = 0, passed = 0, open_failing = 0, open_fixed = 0;
	struct dirent *de;
	uint8_t *data;
	DIR *d;
	int how;

	snprintf(dir, sizeof(dir), "%s/%s", replay_base(), t->name);
	d = opendir(dir);
	if (d == NULL)
		fail_msg("cannot open %s (run from the top of the tree, or set "
		    "FUZZ_REGRESS_DIR)", dir);
	while ((de = readdir(d)) != NULL) {
		if (de->d_name[0] == '.')
			continue;
		assert_true(n < REPLAY_MAX_FILES);
		names[n] = strdup(de->d_name);
		assert_non_null(names[n]);
		n++;
	}
	closedir(d);
	/* The directory always holds a few seeds: an empty one is a mistake. */
	assert_true(n > 0);
	qsort(names, n, sizeof(names[0]), replay_cmp);

	for (i = 0; i < n; i++) {
		snprintf(path, sizeof(path), "%s/%s", dir, names[i]);
		data = replay_read(path, &len);
		if (strncmp(names[i], "open-", 5) == 0) {
			if (replay_in_child(t, data, len, &how)) {
				open_fixed++;
				print_message("%s: passes now: its bug looks fixed; "
				    "rename it without open- to keep it as a "
				    "regression input\n", path);
			} else {
				open_failing++;
				print_message("%s: open bug, still fails (%s %d)\n",
				    path, WIFSIGNALED(how) ? "signal" : "exit",
				    WIFSIGNALED(how) ? WTERMSIG(how) :
				    WEXITSTATUS(how));
			}
		} else {
			/* In this process, so that a crash names the file. */
			fprintf(stderr, "replay %s\n", path);
			t->one(data, len);
			passed++;
		}
		free(data);
		free(names[i]);
	}
	print_message("%s: %zu inputs passed, %zu open bugs still failing, "
	    "%zu open bugs passing\n", t->name, passed, open_failing,
	    open_fixed);
}

#define REPLAY_TEST(i, name)                                                   \
	{"replay_" name, replay_target_dir, NULL, NULL,                        \
	    (void *)(uintptr_t)&replay_targets[i]}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		REPLAY_TEST(0, "jsplit"),
		REPLAY_TEST(1, "feed_decode"),
		REPLAY_TEST(2, "reply"),
		REPLAY_TEST(3, "modbus"),
		REPLAY_TEST(4, "config"),
		REPLAY_TEST(5, "codec"),
		REPLAY_TEST(6, "tls"),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
