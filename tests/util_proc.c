/* util_proc.c: helpers that run the built programs as processes (util.h). */
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <event2/dns.h>
#include <event2/event.h>
#include <event2/thread.h>

#include <modbus.h>

#include "bridge.h"
#include "cmd_table.h"
#include "config.h"
#include "jsplit.h"
#include "log.h"
#include "mock.h"
#include "regmap.h"
#include "robot_cmd.h"
#include "robot_link.h"
#include "util.h"

/* Process helpers. */
const char *
pt_build_dir(void)
{
	const char *b = getenv("BUILD");

	return b != NULL && *b != '\0' ? b : "build";
}

char *
pt_read_file(const char *path)
{
	FILE *f = fopen(path, "rb");
	char *buf = NULL, chunk[4096];
	size_t len = 0, n;

	if (f == NULL)
		return NULL;
	while ((n = fread(chunk, 1, sizeof(chunk), f)) > 0) {
		char *p = realloc(buf, len + n + 1);

		if (p == NULL)
			abort();
		buf = p;
		memcpy(buf + len, chunk, n);
		len += n;
	}
	fclose(f);
	if (buf == NULL)
		buf = calloc(1, 1);
	else
		buf[len] = '\0';
	return buf;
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
	int flags = O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC);
	pid_t pid;

	fflush(NULL);
	pid = fork();
	assert_true(pid != -1);
	if (pid == 0) {
		int in = open("/dev/null", O_RDONLY);
		int o = open(out, flags, 0600);
		int e = err != NULL ? open(err, flags, 0600) : o;
		size_t i;

		if (in == -1 || o == -1 || e == -1)
			_exit(127);
		dup2(in, 0);
		dup2(o, 1);
		dup2(e, 2);
		for (i = 0; env != NULL && env[i] != NULL; i++) {
			char name[128];
			const char *eq = strchr(env[i], '=');

			if (eq == NULL) {
				unsetenv(env[i]);
				continue;
			}
			snprintf(name, sizeof(name), "%.*s",
			    (int)(eq - env[i]), env[i]);
			setenv(name, eq + 1, 1);
		}
		execvp(argv[0], argv);
		_exit(127);
	}
	return pid;
}

int
pt_wait(pid_t pid, const char *what, unsigned timeout_ms)
{
	unsigned waited = 0;	/* time slept: a loaded machine waits longer */
	pid_t w;
	int st;

	for (;;) {
		w = waitpid(pid, &st, WNOHANG);
		if (w == pid)
			break;
		assert_int_equal(w, 0);
		if (waited >= timeout_ms) {
			kill(pid, SIGKILL);
			waitpid(pid, &st, 0);
			fail_msg("%s did not finish within %u ms", what,
			    timeout_ms);
		}
		tu_sleep_ms(5);
		waited += 5;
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
