/* options.c: the command line, its defaults and the usage. */
#include "soak_int.h"

struct opts O = {
	.seconds = 60,
	.clients = 4,
	.feed_period_ms = 40,
	.latency_ms = 1000,
	.recover_ms = 3000,
	.readback_ms = 1000,
	.stop_ms = 5000,
	.ready_ms = 10000,
	.pace_ms = 3,
	.gap_min_ms = 300,
	.gap_max_ms = 1500,
	.hold_min_ms = 500,
	.hold_max_ms = 2000,
	.sample_ms = 2000,
	.progress_s = 10,
	.rss_tol_kb = 2048,
	.fd_tol = 4,
	.command_timeout_ms = 2000,
	.queue_length = 8,
	.motion_timeout_ms = 15000,
	.log_level = "info",
	.tls_clients = 2,
	.pki_helper = "scripts/mbaps-pki",
};
static void
usage(FILE *f)
{
	fprintf(f,
	    "usage: soak [options]\n"
	    "  --seconds N          run time (env SOAK_SECONDS, default 60)\n"
	    "  --daemon PATH        jakabridged (env JAKABRIDGED, default "
	    "$BUILD/jakabridged)\n"
	    "  --mock PATH          jaka-mock (env JAKA_MOCK, default "
	    "$BUILD/jaka-mock)\n"
	    "  --daemon-wrapper CMD run the daemon under CMD, split at blanks "
	    "(e.g. valgrind ...)\n"
	    "  --valgrind-log FILE  after the run, fail unless FILE shows no "
	    "errors and no leaks\n"
	    "  --clients N          normal clients, 4..16 (4)\n"
	    "  --feed-period MS     mock feed period, 20..50 (40)\n"
	    "  --latency-ms MS      a normal request answered later is late "
	    "(1000)\n"
	    "  --recover-ms MS      bound of a recovery after a fault (3000)\n"
	    "  --readback-ms MS     bound of a DO read-back (1000)\n"
	    "  --stop-ms MS         bound of the daemon's exit on SIGTERM "
	    "(5000)\n"
	    "  --ready-ms MS        bound of the start (10000)\n"
	    "  --pace-ms MS         pause between a client's requests (3)\n"
	    "  --gap-ms MIN,MAX     healthy time between faults (300,1500)\n"
	    "  --hold-ms MIN,MAX    how long a fault stays (500,2000)\n"
	    "  --faults LIST        fault kinds to use, comma-separated "
	    "(all)\n"
	    "  --without LIST       fault kinds to leave out\n"
	    "  --min-requests N     fail unless this many requests were "
	    "answered\n"
	    "  --rss-tol-kb N       allowed RSS growth, second half (2048)\n"
	    "  --fd-tol N           allowed fd growth, second half (4)\n"
	    "  --sample-ms MS       resource sample period (2000)\n"
	    "  --log-level LEVEL    the daemon's log.level (info)\n"
	    "  --seed N             random seed (time)\n"
	    "  --workdir DIR        keep config and logs there\n"
	    "  --keep               keep the work directory after a PASS\n"
	    "  --tls-clients N      Modbus/TCP Security clients, 0..8 (2)\n"
	    "  --pki-helper PATH    scripts/mbaps-pki, for their certificates\n"
	    "  -v                   narrate faults (-vv: more)\n"
	    "fault kinds:");
	faults_usage(f);
}

static void
parse_pair(const char *s, unsigned *a, unsigned *b)
{
	char *end;

	*a = (unsigned)strtoul(s, &end, 10);
	*b = *end == ',' ? (unsigned)strtoul(end + 1, NULL, 10) : *a;
	if (*b < *a)
		*b = *a;
}

void
parse_args(int argc, char **argv)
{
	static const struct option lo[] = {
		{"seconds", required_argument, NULL, 's'},
		{"daemon", required_argument, NULL, 'd'},
		{"mock", required_argument, NULL, 'm'},
		{"daemon-wrapper", required_argument, NULL, 'W'},
		{"valgrind-log", required_argument, NULL, 'G'},
		{"clients", required_argument, NULL, 'n'},
		{"feed-period", required_argument, NULL, 'p'},
		{"latency-ms", required_argument, NULL, 'l'},
		{"recover-ms", required_argument, NULL, 'r'},
		{"readback-ms", required_argument, NULL, 'b'},
		{"stop-ms", required_argument, NULL, 'S'},
		{"ready-ms", required_argument, NULL, 'R'},
		{"pace-ms", required_argument, NULL, 'P'},
		{"gap-ms", required_argument, NULL, 'g'},
		{"hold-ms", required_argument, NULL, 'H'},
		{"faults", required_argument, NULL, 'F'},
		{"without", required_argument, NULL, 'X'},
		{"min-requests", required_argument, NULL, 'q'},
		{"rss-tol-kb", required_argument, NULL, 'M'},
		{"fd-tol", required_argument, NULL, 'D'},
		{"sample-ms", required_argument, NULL, 'a'},
		{"log-level", required_argument, NULL, 'L'},
		{"seed", required_argument, NULL, 'e'},
		{"workdir", required_argument, NULL, 'w'},
		{"keep", no_argument, NULL, 'k'},
		{"tls-clients", required_argument, NULL, 'T'},
		{"pki-helper", required_argument, NULL, 'K'},
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0},
	};
	static char dpath[512], mpath[512];
	const char *build = getenv("BUILD"), *e;
	int ch;

	if (build == NULL || build[0] == '\0')
		build = "build";
	snprintf(dpath, sizeof(dpath), "%s/jakabridged", build);
	snprintf(mpath, sizeof(mpath), "%s/jaka-mock", build);
	O.daemon = (e = getenv("JAKABRIDGED")) != NULL && *e ? e : dpath;
	O.mock = (e = getenv("JAKA_MOCK")) != NULL && *e ? e : mpath;
	if ((e = getenv("SOAK_SECONDS")) != NULL && *e)
		O.seconds = (unsigned)strtoul(e, NULL, 10);
	if ((e = getenv("SOAK_DAEMON_WRAPPER")) != NULL && *e)
		O.wrapper = e;
	O.seed = (unsigned long)time(NULL) ^ (unsigned long)getpid();
	while ((ch = getopt_long(argc, argv, "vh", lo, NULL)) != -1) {
		switch (ch) {
		case 's':
			O.seconds = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'd':
			O.daemon = optarg;
			break;
		case 'm':
			O.mock = optarg;
			break;
		case 'W':
			O.wrapper = optarg;
			break;
		case 'G':
			O.valgrind_log = optarg;
			break;
		case 'n':
			O.clients = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'T':
			O.tls_clients = (unsigned)strtoul(optarg, NULL, 10);
			if (O.tls_clients > 8)
				O.tls_clients = 8;
			break;
		case 'K':
			O.pki_helper = optarg;
			break;
		case 'p':
			O.feed_period_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'l':
			O.latency_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'r':
			O.recover_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'b':
			O.readback_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'S':
			O.stop_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'R':
			O.ready_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'P':
			O.pace_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'g':
			parse_pair(optarg, &O.gap_min_ms, &O.gap_max_ms);
			break;
		case 'H':
			parse_pair(optarg, &O.hold_min_ms, &O.hold_max_ms);
			break;
		case 'F':
			O.faults = optarg;
			break;
		case 'X':
			O.without = optarg;
			break;
		case 'q':
			O.min_requests = strtoul(optarg, NULL, 10);
			break;
		case 'M':
			O.rss_tol_kb = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'D':
			O.fd_tol = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'a':
			O.sample_ms = (unsigned)strtoul(optarg, NULL, 10);
			break;
		case 'L':
			O.log_level = optarg;
			break;
		case 'e':
			O.seed = strtoul(optarg, NULL, 10);
			break;
		case 'w':
			O.workdir = optarg;
			break;
		case 'k':
			O.keep = true;
			break;
		case 'v':
			O.verbose++;
			break;
		case 'h':
			usage(stdout);
			exit(0);
		default:
			usage(stderr);
			exit(2);
		}
	}
	if (optind != argc || O.seconds == 0 || O.clients < 4 ||
	    O.clients > MAX_CLIENTS || O.feed_period_ms < 8 ||
	    O.sample_ms < 100) {
		usage(stderr);
		exit(2);
	}
	parse_faults(O.faults, O.without);
}

/* The samples' max over [from, to) of the run, in ms since the start. */
