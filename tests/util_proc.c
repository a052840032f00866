/* util_proc.c: helpers that run the built programs as processes (util.h). */
#include <sys/stat.h>
#include <sys/wait.h>

#include <ftw.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "util.h"

/* Process helpers. */
const char *
pt_build_dir(void)
{
	const char *b = getenv("BUILD");

	return b != NULL && *b != '\0' ? b : "build";
}

void
pt_write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "wb");

	assert_non_null(f);
	assert_int_equal(fwrite(text, 1, strlen(text), f), strlen(text));
	assert_int_equal(fclose(f), 0);
}

static int
pt_rm_cb(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
	(void)sb;
	(void)flag;
	(void)ftw;
	remove(path);
	return 0;
}

void
pt_rm_tree(const char *dir)
{
	nftw(dir, pt_rm_cb, 8, FTW_DEPTH | FTW_PHYS);
}

static char pt_tmp[64];

int
pt_tmpdir_make(const char *name)
{
	snprintf(pt_tmp, sizeof(pt_tmp), "/tmp/jb-test-%s-XXXXXX", name);
	if (mkdtemp(pt_tmp) == NULL) {
		perror("mkdtemp");
		pt_tmp[0] = '\0';
		return -1;
	}
	return 0;
}

const char *
pt_tmpdir(void)
{
	return pt_tmp;
}

int
pt_tmpdir_teardown(void **state)
{
	(void)state;
	if (pt_tmp[0] != '\0')
		pt_rm_tree(pt_tmp);
	return 0;
}

pid_t
pt_spawn(char *const argv[], const char *out, const char *err, bool append,
    const char *const env[])
{
	struct th_spawn so = {.out = out, .err = err, .append = append,
	    .env = env};
	pid_t pid = th_spawn(argv, &so);

	assert_true(pid != -1);
	return pid;
}

int
pt_wait(pid_t pid, const char *what, unsigned timeout_ms)
{
	unsigned waited;	/* time slept: a loaded machine waits longer */
	int st;

	for (waited = 0; th_wait_exit(pid, 0, &st) == -1; waited += 5) {
		if (waited >= timeout_ms) {
			kill(pid, SIGKILL);
			waitpid(pid, &st, 0);
			fail_msg("%s did not finish within %u ms", what,
			    timeout_ms);
		}
		tu_sleep_ms(5);
	}
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int
pt_run(char *const argv[], const char *out, const char *err,
    const char *const env[], unsigned timeout_ms)
{
	return pt_wait(pt_spawn(argv, out, err, false, env), argv[0],
	    timeout_ms);
}
