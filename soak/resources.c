/*
 * resources.c: the daemon's VmRSS and open descriptors, sampled during
 * the run; the second half may not outgrow the first.
 */
#include "soak_int.h"

struct sample {
	uint64_t t_ms;
	long rss_kb;
	long fds;
};

static struct sample *samples;
static size_t n_samples, cap_samples;

void
take_sample(void)
{
	struct sample s;

	s.t_ms = th_now_ms() - t_start_us / 1000u;
	s.rss_kb = th_proc_vm_kb(g_daemon_pid, "VmRSS");
	s.fds = th_proc_fds(g_daemon_pid);
	if (s.rss_kb < 0 || s.fds < 0)
		return;
	if (n_samples == cap_samples) {
		size_t nc = cap_samples ? cap_samples * 2 : 64;
		struct sample *ns = realloc(samples, nc * sizeof(*ns));

		if (ns == NULL)
			return;
		samples = ns;
		cap_samples = nc;
	}
	samples[n_samples++] = s;
}

/* Whether a child still runs; reports it when it does not. */
bool
child_alive(pid_t pid, const char *name)
{
	int status;
	pid_t r = waitpid(pid, &status, WNOHANG);

	if (r == 0)
		return true;
	if (r == pid) {
		if (WIFSIGNALED(status))
			failf("%s died of signal %d", name, WTERMSIG(status));
		else
			failf("%s exited with status %d", name,
			    WEXITSTATUS(status));
	} else
		failf("%s: waitpid: %s", name, strerror(errno));
	return false;
}

/* The samples' max over [from, to) of the run, in ms since the start. */
static void
sample_max(uint64_t from, uint64_t to, long *rss, long *fds)
{
	size_t i;

	*rss = *fds = -1;
	for (i = 0; i < n_samples; i++) {
		if (samples[i].t_ms < from || samples[i].t_ms >= to)
			continue;
		if (samples[i].rss_kb > *rss)
			*rss = samples[i].rss_kb;
		if (samples[i].fds > *fds)
			*fds = samples[i].fds;
	}
}


/* The latest sample's RSS and descriptors, -1 before the first. */
void
resources_last(long *rss_kb, long *fds)
{
	*rss_kb = n_samples ? samples[n_samples - 1].rss_kb : -1L;
	*fds = n_samples ? samples[n_samples - 1].fds : -1L;
}

/* The memory and fds lines; a growth beyond the tolerances fails. */
void
resources_report(void)
{
	long rss1, fds1, rss2, fds2, rss_max = 0, fds_max = 0;
	uint64_t half;
	size_t s;

	if (n_samples == 0) {
		failf("no resource samples of the daemon");
		return;
	}
	half = (samples[0].t_ms + samples[n_samples - 1].t_ms) / 2u;
	for (s = 0; s < n_samples; s++) {
		if (samples[s].rss_kb > rss_max)
			rss_max = samples[s].rss_kb;
		if (samples[s].fds > fds_max)
			fds_max = samples[s].fds;
	}
	sample_max(0, half, &rss1, &fds1);
	sample_max(half, UINT64_MAX, &rss2, &fds2);
	printf("memory:    %zu samples; RSS first %ld, last %ld, "
	    "max %ld KiB; first-half max %ld, second-half max "
	    "%ld KiB (tolerance +%u)\n", n_samples,
	    samples[0].rss_kb, samples[n_samples - 1].rss_kb,
	    rss_max, rss1, rss2, O.rss_tol_kb);
	printf("fds:       first %ld, last %ld, max %ld; first-half "
	    "max %ld, second-half max %ld (tolerance +%u)\n",
	    samples[0].fds, samples[n_samples - 1].fds,
	    fds_max, fds1, fds2, O.fd_tol);
	if (rss1 >= 0 && rss2 > rss1 + (long)O.rss_tol_kb)
		failf("daemon RSS grew: first-half max %ld KiB, "
		    "second-half max %ld KiB", rss1, rss2);
	if (fds1 >= 0 && fds2 > fds1 + (long)O.fd_tol)
		failf("daemon fds grew: first-half max %ld, "
		    "second-half max %ld", fds1, fds2);
	if (rss1 < 0 || rss2 < 0)
		failf("too few resource samples to compare");
}

void
resources_free(void)
{
	free(samples);
	samples = NULL;
	n_samples = cap_samples = 0;
}
