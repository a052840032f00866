/* th_proc.c: child processes and what /proc says of them (harness.h). */
#include <sys/prctl.h>
#include <sys/wait.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"

/* In the child: the environment changes of o->env. */
static void
th_apply_env(const char *const *env)
{
	char name[128];
	const char *eq;
	size_t i;

	for (i = 0; env != NULL && env[i] != NULL; i++) {
		if ((eq = strchr(env[i], '=')) == NULL) {
			unsetenv(env[i]);
			continue;
		}
		snprintf(name, sizeof(name), "%.*s", (int)(eq - env[i]),
		    env[i]);
		setenv(name, eq + 1, 1);
	}
}

pid_t
th_spawn(char *const argv[], const struct th_spawn *o)
{
	int flags = O_WRONLY | O_CREAT | (o->append ? O_APPEND : O_TRUNC);
	int in, out, err;
	pid_t pid;

	fflush(NULL);	/* buffered output is not written twice */
	pid = fork();
	if (pid != 0)
		return pid;
	if (o->die_with_parent)
		prctl(PR_SET_PDEATHSIG, SIGTERM);
	signal(SIGPIPE, SIG_DFL);
	in = open("/dev/null", O_RDONLY);
	out = open(o->out != NULL ? o->out : "/dev/null", flags, 0644);
	err = o->err != NULL ? open(o->err, flags, 0644) : out;
	if (in == -1 || out == -1 || err == -1)
		_exit(127);
	dup2(in, 0);
	dup2(out, 1);
	dup2(err, 2);
	th_apply_env(o->env);
	execvp(argv[0], argv);
	fprintf(stderr, "exec %s: %s\n", argv[0], strerror(errno));
	_exit(127);
}

int
th_wait_exit(pid_t pid, unsigned ms, int *status)
{
	uint64_t end = th_now_ms() + ms;
	int st;
	pid_t r;

	for (;;) {
		r = waitpid(pid, &st, WNOHANG);
		if (r == pid) {
			if (status != NULL)
				*status = st;
			return 0;
		}
		if (r == -1 && errno != EINTR)
			return -1;
		if (th_now_ms() >= end)
			return -1;
		th_sleep_ms(5);
	}
}

int
th_stop(pid_t pid, unsigned ms)
{
	int st;

	if (pid <= 0)
		return -1;
	kill(pid, SIGTERM);
	if (th_wait_exit(pid, ms, &st) == 0)
		return st;
	kill(pid, SIGKILL);
	waitpid(pid, &st, 0);
	return -1;
}

long
th_proc_vm_kb(pid_t pid, const char *key)
{
	char path[64], line[256];
	size_t klen = strlen(key);
	long kb = -1;
	FILE *f;

	snprintf(path, sizeof(path), "/proc/%d/status", (int)pid);
	if ((f = fopen(path, "r")) == NULL)
		return -1;
	while (fgets(line, sizeof(line), f) != NULL)
		if (strncmp(line, key, klen) == 0 && line[klen] == ':') {
			kb = strtol(line + klen + 1, NULL, 10);
			break;
		}
	fclose(f);
	return kb;
}

long
th_proc_fds(pid_t pid)
{
	char path[64];
	struct dirent *de;
	long n = 0;
	DIR *d;

	snprintf(path, sizeof(path), "/proc/%d/fd", (int)pid);
	if ((d = opendir(path)) == NULL)
		return -1;
	while ((de = readdir(d)) != NULL)
		if (de->d_name[0] != '.')
			n++;
	closedir(d);
	return n;
}

char *
th_read_file(const char *path)
{
	FILE *f = fopen(path, "rb");
	char *buf = NULL, *p, chunk[4096];
	size_t len = 0, n;

	if (f == NULL)
		return NULL;
	while ((n = fread(chunk, 1, sizeof(chunk), f)) > 0) {
		if ((p = realloc(buf, len + n + 1)) == NULL) {
			free(buf);
			fclose(f);
			return NULL;
		}
		buf = p;
		memcpy(buf + len, chunk, n);
		len += n;
	}
	fclose(f);
	if (buf == NULL)
		return calloc(1, 1);
	buf[len] = '\0';
	return buf;
}
