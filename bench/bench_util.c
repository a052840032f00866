/* bench_util.c: see bench.h. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"

static int
bn_cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y ? 1 : 0;
}

double
bn_quantile(double *v, size_t n, double p)
{
	size_t k;

	if (n == 0)
		return 0.0;
	qsort(v, n, sizeof(v[0]), bn_cmp_double);
	if (p >= 1.0)
		return v[n - 1];
	/* nearest rank: the smallest value with at least p*n at or below */
	k = (size_t)(p * (double)n + 0.999999);
	if (k < 1)
		k = 1;
	if (k > n)
		k = n;
	return v[k - 1];
}

double
bn_median(double *v, size_t n)
{
	if (n == 0)
		return 0.0;
	qsort(v, n, sizeof(v[0]), bn_cmp_double);
	if (n % 2 == 1)
		return v[n / 2];
	return (v[n / 2 - 1] + v[n / 2]) / 2.0;
}

uint64_t
bn_proc_cpu_ns(pid_t pid)
{
	char path[300];
	unsigned long long ns;
	uint64_t sum = 0;
	struct dirent *de;
	DIR *d;
	FILE *f;

	snprintf(path, sizeof(path), "/proc/%d/task", (int)pid);
	if ((d = opendir(path)) == NULL)
		return 0;
	while ((de = readdir(d)) != NULL) {
		if (de->d_name[0] == '.')
			continue;
		snprintf(path, sizeof(path), "/proc/%d/task/%.32s/schedstat",
		    (int)pid, de->d_name);
		if ((f = fopen(path, "r")) == NULL)
			continue;
		if (fscanf(f, "%llu", &ns) == 1)
			sum += ns;
		fclose(f);
	}
	closedir(d);
	return sum;
}

int
bn_proc_cpu_split(pid_t pid, double *user_s, double *sys_s)
{
	char path[64], buf[1024], *p;
	unsigned long ut = 0, st = 0;
	FILE *f;
	size_t n;
	int field;

	snprintf(path, sizeof(path), "/proc/%d/stat", (int)pid);
	if ((f = fopen(path, "r")) == NULL)
		return -1;
	n = fread(buf, 1, sizeof(buf) - 1, f);
	fclose(f);
	buf[n] = '\0';
	/* comm may hold spaces: count fields from the last ')' */
	if ((p = strrchr(buf, ')')) == NULL)
		return -1;
	p += 2;	/* state is field 3 */
	for (field = 3; field < 14 && p != NULL; field++) {
		p = strchr(p, ' ');
		if (p != NULL)
			p++;
	}
	if (p == NULL || sscanf(p, "%lu %lu", &ut, &st) != 2)
		return -1;
	*user_s = (double)ut / (double)sysconf(_SC_CLK_TCK);
	*sys_s = (double)st / (double)sysconf(_SC_CLK_TCK);
	return 0;
}

double
bn_proc_cpu_s(pid_t pid)
{
	double u, s;

	if (bn_proc_cpu_split(pid, &u, &s) == -1)
		return -1.0;
	return u + s;
}

size_t
bn_parse_list(const char *s, unsigned *out, size_t max)
{
	size_t n = 0;
	char *end;

	while (*s != '\0' && n < max) {
		unsigned long v = strtoul(s, &end, 10);

		if (end == s)
			break;
		out[n++] = (unsigned)v;
		s = *end == ',' ? end + 1 : end;
	}
	return n;
}

void
bn_figure(const char *name, double value, const char *unit, double ratio)
{
	if (ratio < 0)
		printf("%-40s %12.3f %-8s -\n", name, value, unit);
	else
		printf("%-40s %12.3f %-8s %.3f\n", name, value, unit, ratio);
	fflush(stdout);
}
