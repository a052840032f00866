/*
 * logs.c: the logs as evidence after the run: the daemon's (replies
 * matched to the wrong command, links lost, timeouts) and valgrind's.
 */
#include "soak_int.h"

/* The last lines of a log, indented, on stderr. */
void
print_tail(const char *path, int lines)
{
	char cmd[400];

	snprintf(cmd, sizeof(cmd), "tail -n %d '%s' | sed 's/^/    /' >&2",
	    lines, path);
	if (system(cmd) == -1)
		fprintf(stderr, "soak: cannot show %s\n", path);
}

/* Adds the "(N similar messages suppressed)" of a rate-limited line. */
static unsigned long
log_count(const char *line)
{
	const char *p = strstr(line, " similar messages suppressed");
	const char *q;

	if (p == NULL)
		return 1;
	for (q = p; q > line && q[-1] >= '0' && q[-1] <= '9'; q--)
		;
	return 1 + strtoul(q, NULL, 10);
}

static struct logscan {
	unsigned long mismatched, unmatched, stale, cmd_lost, feed_lost,
	    timeouts, bad_json, warnings;
} LS;

/*
 * The daemon's log is evidence too: a reply it matched to a command
 * that the reply does not name, or a reply with no command waiting, is
 * a command that ended with another one's result, whichever client
 * sent it (the mailbox client sees only its own).
 */
void
check_daemon_log(const char *path)
{
	char line[1024];
	FILE *f = fopen(path, "r");

	if (f == NULL)
		return;
	while (fgets(line, sizeof(line), f) != NULL) {
		if (strstr(line, " warning: ") != NULL)
			LS.warnings++;
		if (strstr(line, ", taken for ") != NULL)
			LS.mismatched += log_count(line);
		else if (strstr(line, "reply with no command in flight") != NULL
		    || strstr(line, "dropped a reply naming") != NULL ||
		    strstr(line, "dropped a second reply") != NULL)
			LS.unmatched += log_count(line);
		else if (strstr(line, "robot feed: stale (no frame") != NULL)
			LS.stale++;
		else if (strstr(line, "got no reply within") != NULL &&
		    strstr(line, "link to") == NULL)
			LS.timeouts++;
		else if (strstr(line, "robot command link to") != NULL &&
		    strstr(line, " lost: ") != NULL)
			LS.cmd_lost++;
		else if (strstr(line, "robot feed link to") != NULL &&
		    strstr(line, " lost: ") != NULL)
			LS.feed_lost++;
		else if (strstr(line, "not a JSON object") != NULL)
			LS.bad_json += log_count(line);
	}
	fclose(f);
	if (LS.mismatched > 0)
		failf("daemon log: %lu replies taken for a command they do "
		    "not name (grep 'taken for' %s)",
		    LS.mismatched, path);
	if (LS.unmatched > 0)
		failf("daemon log: %lu replies dropped (none in flight, "
		    "naming a command not sent, or a second reply)",
		    LS.unmatched);
}

/* Parses valgrind's summary; false when it shows errors or leaks. */
bool
check_valgrind_log(const char *path)
{
	char line[512];
	long errors = -1, def = -1, ind = -1;
	bool freed = false;
	const char *p;
	FILE *f = fopen(path, "r");

	if (f == NULL) {
		failf("valgrind log %s: %s", path, strerror(errno));
		return false;
	}
	while (fgets(line, sizeof(line), f) != NULL) {
		if ((p = strstr(line, "ERROR SUMMARY:")) != NULL)
			errors = strtol(p + 14, NULL, 10);
		else if ((p = strstr(line, "definitely lost:")) != NULL)
			def = strtol(p + 16, NULL, 10);
		else if ((p = strstr(line, "indirectly lost:")) != NULL)
			ind = strtol(p + 16, NULL, 10);
		else if (strstr(line, "All heap blocks were freed") != NULL)
			freed = true;
	}
	fclose(f);
	if (freed) {
		def = def < 0 ? 0 : def;
		ind = ind < 0 ? 0 : ind;
	}
	printf("valgrind: %ld errors, definitely lost %ld bytes, indirectly "
	    "lost %ld bytes%s (%s)\n", errors, def, ind,
	    freed ? ", all heap blocks freed" : "", path);
	if (errors != 0 || def != 0 || ind != 0) {
		failf("valgrind reports %ld errors, %ld bytes definitely and "
		    "%ld indirectly lost (see %s)", errors, def, ind, path);
		return false;
	}
	return true;
}


/* The daemon log line. */
void
logs_report(void)
{
	printf("daemon log: %lu warnings; command link lost %lu, feed "
	    "link lost %lu, command timeouts %lu, feed stale %lu, "
	    "skipped non-JSON frames %lu; replies matched to another "
	    "command %lu, replies with none waiting %lu\n",
	    LS.warnings, LS.cmd_lost, LS.feed_lost, LS.timeouts,
	    LS.stale, LS.bad_json, LS.mismatched, LS.unmatched);
}
