/*
 * bench.h: what only the benchmark programs of bench/ need (quantiles,
 * CPU time, the figure lines). Time, sockets and libmodbus clients come
 * from the tests' helper library, tests/lib/harness.h, so that bench,
 * soak and tests measure and connect the same way. Loopback only; every
 * loop is bounded by a count or a time.
 */
#ifndef JB_BENCH_H
#define JB_BENCH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "harness.h"

/* Sorts v in place and returns its p-th quantile (0..1, nearest rank). */
double bn_quantile(double *v, size_t n, double p);
double bn_median(double *v, size_t n);

/* utime + stime of a process in clock ticks' seconds; -1 when gone. */
double bn_proc_cpu_s(pid_t pid);
/* CPU time of every thread of a process from schedstat, in ns; 0 if gone. */
uint64_t bn_proc_cpu_ns(pid_t pid);
/* utime and stime separately, in seconds; -1 when gone. */
int bn_proc_cpu_split(pid_t pid, double *user_s, double *sys_s);

/* Parses "a,b,c" into up to max unsigned values; returns the count. */
size_t bn_parse_list(const char *s, unsigned *out, size_t max);

/* Prints one figure: "name value unit ratio". ratio < 0 prints "-". */
void bn_figure(const char *name, double value, const char *unit,
    double ratio);

#endif
