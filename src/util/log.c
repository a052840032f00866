/* log.c: levelled logging to stderr, journald-aware, with rate limits. */
#include <sys/stat.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

#include <event2/event.h>

#include "clock.h"
#include "log.h"

static const char *log_progname = "jakabridge";
static int log_level = LOG_LVL_NOTICE;
static bool log_journal;	/* stderr is the journal: print <N> prefixes */

static const struct {
	int level;
	const char *name;
} log_names[] = {
	{LOG_LVL_ERR, "error"},	  {LOG_LVL_WARN, "warning"},
	{LOG_LVL_NOTICE, "notice"}, {LOG_LVL_INFO, "info"},
	{LOG_LVL_DEBUG, "debug"},
};

/* True when systemd connected stderr to the journal (see systemd.exec(5)). */
static bool
log_stderr_is_journal(void)
{
	const char *js = getenv("JOURNAL_STREAM");
	unsigned long long dev, ino;
	struct stat st;

	if (js == NULL || sscanf(js, "%llu:%llu", &dev, &ino) != 2)
		return false;
	if (fstat(STDERR_FILENO, &st) == -1)
		return false;
	return (unsigned long long)st.st_dev == dev &&
	    (unsigned long long)st.st_ino == ino;
}

void
log_init(const char *progname, int level)
{
	if (progname != NULL)
		log_progname = progname;
	log_level = level;
	log_journal = log_stderr_is_journal();
}

void
log_set_level(int level)
{
	log_level = level;
}

int
log_level_from_name(const char *name)
{
	size_t i;

	for (i = 0; i < sizeof(log_names) / sizeof(log_names[0]); i++)
		if (strcasecmp(name, log_names[i].name) == 0)
			return log_names[i].level;
	if (strcasecmp(name, "warn") == 0)
		return LOG_LVL_WARN;
	return -1;
}

const char *
log_level_name(int level)
{
	size_t i;

	for (i = 0; i < sizeof(log_names) / sizeof(log_names[0]); i++)
		if (log_names[i].level == level)
			return log_names[i].name;
	return "?";
}

static log_hook_fn *log_hook;
static void *log_hook_arg;

void
log_set_hook(log_hook_fn *fn, void *arg)
{
	log_hook = fn;
	log_hook_arg = arg;
}

void
log_vmsg(int level, const char *fmt, va_list ap)
{
	char line[1024], stamp[32];
	struct timespec ts;
	struct tm tm;
	int saved = errno;

	if (level > log_level)
		return;
	vsnprintf(line, sizeof(line), fmt, ap);
	if (log_journal) {
		/* journald adds time and unit; the prefix carries the level. */
		fprintf(stderr, "<%d>%s\n", level, line);
	} else {
		clock_gettime(CLOCK_REALTIME, &ts);
		gmtime_r(&ts.tv_sec, &tm);
		strftime(stamp, sizeof(stamp), "%Y-%m-%dT%H:%M:%S", &tm);
		fprintf(stderr, "%s.%03ldZ %s[%ld] %s: %s\n", stamp,
		    ts.tv_nsec / 1000000L, log_progname, (long)getpid(),
		    log_level_name(level), line);
	}
	if (log_hook != NULL)
		log_hook(level, line, log_hook_arg);
	errno = saved;
}

void
log_msg(int level, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	log_vmsg(level, fmt, ap);
	va_end(ap);
}

/* Formats fmt and appends ": strerror(errno)". */
static void
log_vwarn_errno(int level, const char *fmt, va_list ap)
{
	char msg[900];
	int saved = errno;

	vsnprintf(msg, sizeof(msg), fmt, ap);
	log_msg(level, "%s: %s", msg, strerror(saved));
	errno = saved;
}

void
log_warn(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	log_vwarn_errno(LOG_LVL_WARN, fmt, ap);
	va_end(ap);
}

#define LOG_DEFINE(fn, lvl)                                                    \
	void fn(const char *fmt, ...)                                          \
	{                                                                      \
		va_list ap;                                                    \
		va_start(ap, fmt);                                             \
		log_vmsg(lvl, fmt, ap);                                        \
		va_end(ap);                                                    \
	}
LOG_DEFINE(log_warnx, LOG_LVL_WARN)
LOG_DEFINE(log_notice, LOG_LVL_NOTICE)
LOG_DEFINE(log_info, LOG_LVL_INFO)
LOG_DEFINE(log_debug, LOG_LVL_DEBUG)

void
fatal(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	log_vwarn_errno(LOG_LVL_ERR, fmt, ap);
	va_end(ap);
	exit(1);
}

void
fatalx(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	log_vmsg(LOG_LVL_ERR, fmt, ap);
	va_end(ap);
	exit(1);
}

void
log_limited(struct log_ratelimit *rl, int level, const char *fmt, ...)
{
	uint64_t now = now_ms();
	char msg[900];
	va_list ap;

	if (level > log_level)
		return;
	if (rl->used && now - rl->last_ms < rl->interval_ms) {
		rl->suppressed++;
		return;
	}
	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	if (rl->suppressed > 0)
		log_msg(level, "%s (%u similar messages suppressed)", msg,
		    rl->suppressed);
	else
		log_msg(level, "%s", msg);
	rl->used = true;
	rl->last_ms = now;
	rl->suppressed = 0;
}

/* libevent's own warnings go through our levels and format. */
static void
log_libevent_cb(int severity, const char *msg)
{
	int level;

	switch (severity) {
	case EVENT_LOG_DEBUG:
		level = LOG_LVL_DEBUG;
		break;
	case EVENT_LOG_MSG:
		level = LOG_LVL_INFO;
		break;
	case EVENT_LOG_WARN:
		level = LOG_LVL_WARN;
		break;
	default:
		level = LOG_LVL_ERR;
		break;
	}
	log_msg(level, "libevent: %s", msg);
}

void
log_route_libevent(void)
{
	event_set_log_callback(log_libevent_cb);
}
