/* log.h: the one logging module of jakabridge (daemon, mock and tests). */
#ifndef JB_LOG_H
#define JB_LOG_H

#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>

/* Levels are syslog priorities, so that journald records them as such. */
enum log_level {
	LOG_LVL_ERR = 3,
	LOG_LVL_WARN = 4,
	LOG_LVL_NOTICE = 5,
	LOG_LVL_INFO = 6,
	LOG_LVL_DEBUG = 7,
};

void log_init(const char *progname, int level);
void log_set_level(int level);
int log_level_from_name(const char *name);
const char *log_level_name(int level);
void log_route_libevent(void);
/* A hook sees every line that passes the level filter (test_mbaps reads
   the identity lines with it). */
typedef void log_hook_fn(int level, const char *line, void *arg);
void log_set_hook(log_hook_fn *fn, void *arg);

#define LOG_PRINTF(a, b) __attribute__((format(printf, a, b)))

void log_msg(int level, const char *fmt, ...) LOG_PRINTF(2, 3);
void log_vmsg(int level, const char *fmt, va_list ap) LOG_PRINTF(2, 0);
/* log_warn adds strerror(errno); log_warnx does not. */
void log_warn(const char *fmt, ...) LOG_PRINTF(1, 2);
void log_warnx(const char *fmt, ...) LOG_PRINTF(1, 2);
void log_notice(const char *fmt, ...) LOG_PRINTF(1, 2);
void log_info(const char *fmt, ...) LOG_PRINTF(1, 2);
void log_debug(const char *fmt, ...) LOG_PRINTF(1, 2);
/* Only for start-up and the impossible. */
void fatal(const char *fmt, ...) LOG_PRINTF(1, 2) __attribute__((noreturn));
void fatalx(const char *fmt, ...) LOG_PRINTF(1, 2) __attribute__((noreturn));

/*
 * Rate limit for a failure that can repeat in a loop (a robot refusing
 * connections): the first line passes, then at most one per interval, and
 * the next line that passes says how many were suppressed.
 */
struct log_ratelimit {
	uint32_t interval_ms;
	uint64_t last_ms;
	uint32_t suppressed;
	bool used;
};
#define LOG_RATELIMIT_INIT(ms) {(ms), 0, 0, false}

void log_limited(struct log_ratelimit *rl, int level, const char *fmt, ...)
    LOG_PRINTF(3, 4);

#endif
