/* mock_main.c: build/jaka-mock, the mock JAKA controller as a program. */
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <event2/event.h>

#include "log.h"
#include "mock.h"
#include "mock_ctl.h"

/* sysexits.h EX_USAGE: a bad command line. */
#define MOCK_EX_USAGE 64

static void
usage(FILE *f)
{
	fprintf(f,
	    "usage: jaka-mock [options]\n"
	    "  --host ADDR           listen address (127.0.0.1)\n"
	    "  --command-port N      command port (10001; 0 picks one)\n"
	    "  --feed-port N         feed port (10000; 0 picks one)\n"
	    "  --feed-period MS      initial port10000_delay_ms (100)\n"
	    "  --ports-file FILE     write \"CMD FEED CTL\" ports there once "
	    "listening\n"
	    "  --control-port N      line-based control port on 127.0.0.1 "
	    "(0 picks one)\n"
	    "  --firmware doc|1.5    speak like the protocol document "
	    "(default) or 1.5.14\n"
	    "faults:\n"
	    "  --reply-delay MS      delay every reply\n"
	    "  --withhold N          withhold the next N replies (-1: all)\n"
	    "  --split N             write in chunks of N bytes\n"
	    "  --split-gap MS        pause between chunks (1)\n"
	    "  --stick N             send N feed frames in one write\n"
	    "  --garbage             garbage between frames\n"
	    "  --no-cmdname          replies without cmdName\n"
	    "  --int-errorcode       errorCode as an integer\n"
	    "  --feed-stopped        send no feed frames\n"
	    "  --bad-len             feed \"len\" that does not match\n"
	    "  -v                    more logging (repeat for debug)\n");
}

static long
num_arg(const char *opt, const char *s, long lo, long hi)
{
	char *end;
	long v = strtol(s, &end, 10);

	if (*s == '\0' || *end != '\0' || v < lo || v > hi) {
		fprintf(stderr, "jaka-mock: %s: expected a number in %ld..%ld, "
		    "got \"%s\"\n", opt, lo, hi, s);
		exit(64);
	}
	return v;
}

static void
on_signal(evutil_socket_t sig, short what, void *arg)
{
	(void)what;
	log_notice("mock: signal %d, stopping", (int)sig);
	event_base_loopbreak(arg);
}

int
main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{"host", required_argument, NULL, 'H'},
		{"command-port", required_argument, NULL, 'c'},
		{"feed-port", required_argument, NULL, 'f'},
		{"feed-period", required_argument, NULL, 'p'},
		{"ports-file", required_argument, NULL, 'P'},
		{"control-port", required_argument, NULL, 'C'},
		{"firmware", required_argument, NULL, 'F'},
		{"reply-delay", required_argument, NULL, 'd'},
		{"withhold", required_argument, NULL, 'w'},
		{"split", required_argument, NULL, 's'},
		{"split-gap", required_argument, NULL, 'g'},
		{"stick", required_argument, NULL, 'k'},
		{"garbage", no_argument, NULL, 'G'},
		{"no-cmdname", no_argument, NULL, 'n'},
		{"int-errorcode", no_argument, NULL, 'i'},
		{"feed-stopped", no_argument, NULL, 'S'},
		{"bad-len", no_argument, NULL, 'L'},
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0},
	};
	struct mock_opts o = {"127.0.0.1", 10001, 10000, 100, 8, MOCK_FW_DOC};
	struct mock_faults f;
	const char *ports_file = NULL;
	struct mock_ctl *ctl = NULL;
	long ctl_port = -1;
	struct event_base *base;
	struct event *sigint, *sigterm;
	struct mock *m;
	int ch, verbose = 0;

	memset(&f, 0, sizeof(f));
	f.split_gap_ms = 1;
	while ((ch = getopt_long(argc, argv, "vh", longopts, NULL)) != -1) {
		switch (ch) {
		case 'H':
			o.host = optarg;
			break;
		case 'c':
			o.command_port = (uint16_t)num_arg("--command-port",
			    optarg, 0, 65535);
			break;
		case 'f':
			o.feed_port = (uint16_t)num_arg("--feed-port", optarg, 0,
			    65535);
			break;
		case 'p':
			o.feed_period_ms = (unsigned)num_arg("--feed-period",
			    optarg, 1, 60000);
			break;
		case 'P':
			ports_file = optarg;
			break;
		case 'F':
			if (mock_firmware_parse(optarg, &o.firmware) == -1) {
				fprintf(stderr, "jaka-mock: --firmware: expected "
				    "doc or 1.5, got \"%s\"\n", optarg);
				return MOCK_EX_USAGE;
			}
			break;
		case 'C':
			ctl_port = num_arg("--control-port", optarg, 0, 65535);
			break;
		case 'd':
			f.reply_delay_ms = (unsigned)num_arg("--reply-delay",
			    optarg, 0, 600000);
			break;
		case 'w':
			f.withhold = (int)num_arg("--withhold", optarg, -1,
			    1000000);
			break;
		case 's':
			f.split_chunk = (size_t)num_arg("--split", optarg, 1,
			    65536);
			break;
		case 'g':
			f.split_gap_ms = (unsigned)num_arg("--split-gap", optarg,
			    1, 1000);
			break;
		case 'k':
			f.stick = (unsigned)num_arg("--stick", optarg, 1, 100);
			break;
		case 'G':
			f.garbage = true;
			break;
		case 'n':
			f.no_cmdname = true;
			break;
		case 'i':
			f.int_errorcode = true;
			break;
		case 'S':
			f.feed_stopped = true;
			break;
		case 'L':
			f.bad_len = true;
			break;
		case 'v':
			verbose++;
			break;
		case 'h':
			usage(stdout);
			return 0;
		default:
			usage(stderr);
			return MOCK_EX_USAGE;
		}
	}
	if (optind != argc) {
		usage(stderr);
		return MOCK_EX_USAGE;
	}
	log_init("jaka-mock", verbose >= 2   ? LOG_LVL_DEBUG
			      : verbose == 1 ? LOG_LVL_INFO
					     : LOG_LVL_NOTICE);
	log_route_libevent();
	signal(SIGPIPE, SIG_IGN);
	base = event_base_new();
	if (base == NULL)
		fatalx("cannot create the event base");
	m = mock_new(base, &o);
	if (m == NULL)
		fatalx("cannot start the mock on %s", o.host);
	mock_set_faults(m, &f);
	if (ctl_port >= 0 &&
	    (ctl = mock_ctl_new(m, (uint16_t)ctl_port)) == NULL)
		fatalx("cannot open the control port %ld", ctl_port);
	if (ports_file != NULL) {
		FILE *pf = fopen(ports_file, "w");

		if (pf == NULL)
			fatal("%s", ports_file);
		fprintf(pf, "%u %u %u\n", mock_command_port(m),
		    mock_feed_port(m), ctl != NULL ? mock_ctl_port(ctl) : 0);
		fclose(pf);
	}
	log_notice("jaka-mock listening on %s: commands %u, feed %u", o.host,
	    mock_command_port(m), mock_feed_port(m));
	sigint = evsignal_new(base, SIGINT, on_signal, base);
	sigterm = evsignal_new(base, SIGTERM, on_signal, base);
	event_add(sigint, NULL);
	event_add(sigterm, NULL);
	event_base_dispatch(base);
	event_free(sigint);
	event_free(sigterm);
	mock_ctl_free(ctl);
	mock_free(m);
	event_base_free(base);
	return 0;
}
