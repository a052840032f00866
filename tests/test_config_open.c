/*
 * test_config_open.c: how the config loader opens and reads its file.
 * A FIFO, a directory and a device at the config path are refused at
 * once (a FIFO used to block in fopen), and a NUL byte in the file or a
 * \u0000 in a string is an error naming the line and key (C strings end
 * there: the text after it was dropped without a word). In process
 * (config_load) and through the binary, for --check-config and start.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>

#include <cmocka.h>

#include <sys/stat.h>

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config.h"
#include "log.h"
#include "util.h"

/* Refused "promptly": well under the time a blocked open would show. */
#define PROMPT_MS 2000

/* One odd thing at the config path, and the message it must get. */
struct odd {
	const char *name;
	const char *want;	/* substring of the error */
};

/* Makes the odd file `o` at path. */
static void
odd_make(const struct odd *o, const char *path)
{
	FILE *f;

	(void)unlink(path);
	(void)rmdir(path);
	if (strcmp(o->name, "fifo") == 0)
		assert_int_equal(mkfifo(path, 0600), 0);
	else if (strcmp(o->name, "directory") == 0)
		assert_int_equal(mkdir(path, 0700), 0);
	else if (strcmp(o->name, "dev_zero") == 0)
		assert_int_equal(symlink("/dev/zero", path), 0);
	else if (strcmp(o->name, "dev_null") == 0)
		assert_int_equal(symlink("/dev/null", path), 0);
	else if (strcmp(o->name, "nul_byte") == 0) {
		f = fopen(path, "wb");
		assert_non_null(f);
		fputs("{\n  \"robot\": {\n    \"host\": \"10.0.0.1\"\n  }\n}\n",
		    f);
		fputc('\0', f);
		fputs("{\"modbus\": {\"port\": 1502}}\n", f);
		assert_int_equal(fclose(f), 0);
	} else if (strcmp(o->name, "nul_escape") == 0)
		pt_write_file(path, "{\n  \"robot\": {\n    \"host\": "
		    "\"a\\u0000b\"\n  }\n}\n");
	else
		fail_msg("unknown odd file %s", o->name);
}

static const struct odd odds[] = {
	{"fifo", "is a FIFO, not a regular file"},
	{"directory", "is a directory, not a regular file"},
	{"dev_zero", "is a character device, not a regular file"},
	{"dev_null", "is a character device, not a regular file"},
	{"nul_byte", ":6:1: a NUL byte in the file"},
	{"nul_escape", ":3:15: robot.host: a NUL character (\\u0000) in a "
	    "string"},
};
#define N_ODDS (sizeof(odds) / sizeof(odds[0]))

static void
odd_path(const struct odd *o, char *buf, size_t len)
{
	snprintf(buf, len, "%s/%s.json", pt_tmpdir(), o->name);
}

/* config_load refuses each, promptly, with the message. */
static void
test_load_refuses_odd_files(void **state)
{
	char path[256], err[512];
	struct config c;
	uint64_t t0;
	size_t i;

	(void)state;
	for (i = 0; i < N_ODDS; i++) {
		odd_path(&odds[i], path, sizeof(path));
		odd_make(&odds[i], path);
		t0 = tu_now_ms();
		err[0] = '\0';
		if (config_load(path, &c, err, sizeof(err)) != -1)
			fail_msg("%s: accepted", odds[i].name);
		if (tu_now_ms() - t0 > PROMPT_MS)
			fail_msg("%s: took %llu ms", odds[i].name,
			    (unsigned long long)(tu_now_ms() - t0));
		if (strncmp(err, path, strlen(path)) != 0 ||
		    strstr(err, odds[i].want) == NULL)
			fail_msg("%s: message \"%s\", expected %s and \"%s\"",
			    odds[i].name, err, path, odds[i].want);
	}
}

/* A FIFO with a writer that never writes must not block either. */
static void
test_load_fifo_with_writer(void **state)
{
	char path[256], err[512];
	struct config c;
	uint64_t t0;
	pid_t pid;
	int fd;

	(void)state;
	snprintf(path, sizeof(path), "%s/held.fifo", pt_tmpdir());
	(void)unlink(path);
	assert_int_equal(mkfifo(path, 0600), 0);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		fd = open(path, O_WRONLY);
		sleep(5);
		_exit(fd >= 0 ? 0 : 1);
	}
	tu_sleep_ms(100);
	t0 = tu_now_ms();
	assert_int_equal(config_load(path, &c, err, sizeof(err)), -1);
	assert_true(tu_now_ms() - t0 < PROMPT_MS);
	assert_non_null(strstr(err, "is a FIFO"));
	kill(pid, SIGKILL);
	(void)pt_wait(pid, "fifo writer", 5000);
}

/* NULs in strings, in keys, and escaped text that only looks like one. */
static void
test_nul_messages(void **state)
{
	static const struct {
		const char *text;
		const char *want;	/* NULL: accepted */
	} cases[] = {
		{"{\"modbus\": {\"allow\": [\"10.0.0.0/8\",\n \"10.\\u0000\"]}}",
		    "t.json:2:6: modbus.allow: a NUL character"},
		{"{\"commands\": {\n\"deny\": [\"shut\\u0000down\"]}}",
		    "t.json:2:15: commands.deny: a NUL character"},
		{"{\"robot\": {\"ho\\u0000st\": \"x\"}}",
		    "t.json:1:15: robot.ho: a NUL character"},
		{"{\"robot\": {\"host\": \"a\\\\u0000b\"}}", NULL},
		{"{\"robot\": {\"host\": \"a\\u00001\"}}",
		    "t.json:1:22: robot.host: a NUL character"},
	};
	char err[512];
	struct config c;
	size_t i;

	(void)state;
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		int rc = config_parse("t.json", cases[i].text, &c, err,
		    sizeof(err));

		if (cases[i].want == NULL) {
			if (rc != 0)
				fail_msg("case %zu refused: %s", i, err);
			assert_string_equal(c.robot.host, "a\\u0000b");
			continue;
		}
		if (rc != -1)
			fail_msg("case %zu accepted", i);
		if (strncmp(err, cases[i].want, strlen(cases[i].want)) != 0)
			fail_msg("case %zu: \"%s\", expected \"%s...\"", i, err,
			    cases[i].want);
	}
}

/* A regular file still loads, a symlink to one too. */
static void
test_regular_file_loads(void **state)
{
	char path[256], link[256], err[512];
	struct config c;

	(void)state;
	snprintf(path, sizeof(path), "%s/good.json", pt_tmpdir());
	snprintf(link, sizeof(link), "%s/link.json", pt_tmpdir());
	pt_write_file(path, "{\"robot\": {\"host\": \"10.1.2.3\"}}\n");
	(void)unlink(link);
	assert_int_equal(symlink(path, link), 0);
	if (config_load(link, &c, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_string_equal(c.robot.host, "10.1.2.3");
	pt_write_file(path, "");
	assert_int_equal(config_load(path, &c, err, sizeof(err)), -1);
}

/* The binary, --check-config and start alike: exit 78 at once. */
static void
test_binary_refuses_odd_files(void **state)
{
	char daemon[512], path[256], out[256], errp[256], *text;
	char *argv[5];
	uint64_t t0;
	size_t i;
	int mode, st;

	(void)state;
	snprintf(daemon, sizeof(daemon), "%s/jakabridged", pt_build_dir());
	snprintf(out, sizeof(out), "%s/stdout", pt_tmpdir());
	snprintf(errp, sizeof(errp), "%s/stderr", pt_tmpdir());
	for (mode = 0; mode < 2; mode++)
		for (i = 0; i < N_ODDS; i++) {
			odd_path(&odds[i], path, sizeof(path));
			odd_make(&odds[i], path);
			argv[0] = daemon;
			argv[1] = (char *)(uintptr_t)"-c";
			argv[2] = path;
			argv[3] = mode == 0 ? (char *)(uintptr_t)"--check-config"
			    : NULL;
			argv[4] = NULL;
			t0 = tu_now_ms();
			st = pt_run(argv, out, errp, NULL, PROMPT_MS + 3000);
			if (tu_now_ms() - t0 > PROMPT_MS)
				fail_msg("%s%s: took %llu ms", odds[i].name,
				    mode == 0 ? " --check-config" : "",
				    (unsigned long long)(tu_now_ms() - t0));
			if (st != CONFIG_EX_CONFIG)
				fail_msg("%s%s: exit %d, expected 78",
				    odds[i].name, mode == 0 ?
				    " --check-config" : "", st);
			text = pt_read_file(errp);
			assert_non_null(text);
			if (strstr(text, odds[i].want) == NULL)
				fail_msg("%s: stderr \"%s\", expected \"%s\"",
				    odds[i].name, text, odds[i].want);
			free(text);
		}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_load_refuses_odd_files),
		cmocka_unit_test(test_load_fifo_with_writer),
		cmocka_unit_test(test_nul_messages),
		cmocka_unit_test(test_regular_file_loads),
		cmocka_unit_test(test_binary_refuses_odd_files),
	};

	log_init("test_config_open", LOG_LVL_WARN);
	if (pt_tmpdir_make("config-open") == -1)
		return 1;
	return cmocka_run_group_tests(tests, NULL, pt_tmpdir_teardown);
}
