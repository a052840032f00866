/*
 * bench.h: helpers shared by the benchmark programs in bench/. Loopback
 * only; every loop is bounded by a count or a time.
 */
#ifndef JB_BENCH_H
#define JB_BENCH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

struct _modbus;

/* CLOCK_MONOTONIC in nanoseconds (the same clock in every process). */
uint64_t bn_now_ns(void);
void bn_sleep_ms(unsigned ms);

/* Sorts v in place and returns its p-th quantile (0..1, nearest rank). */
double bn_quantile(double *v, size_t n, double p);
double bn_median(double *v, size_t n);

/* A libmodbus client to 127.0.0.1:port with tmo_ms response timeout. */
struct _modbus *bn_modbus_connect(uint16_t port, unsigned tmo_ms);
/* Retries bn_modbus_connect for up to wait_ms; NULL when it never works. */
struct _modbus *bn_modbus_wait(uint16_t port, unsigned wait_ms);

/* A blocking TCP client with TCP_NODELAY; -1 on failure. */
int bn_tcp_connect(uint16_t port);
/* A listening socket on 127.0.0.1 (port 0 picks one); *port gets it. */
int bn_tcp_listen(uint16_t *port);
/* Reads or writes exactly n bytes; 0, or -1 on error or EOF. */
int bn_read_full(int fd, void *buf, size_t n);
int bn_write_full(int fd, const void *buf, size_t n);

/* utime + stime of a process in clock ticks' seconds; -1 when gone. */
double bn_proc_cpu_s(pid_t pid);
/* CPU time of every thread of a process from schedstat, in ns; 0 if gone. */
uint64_t bn_proc_cpu_ns(pid_t pid);
/* utime and stime separately, in seconds; -1 when gone. */
int bn_proc_cpu_split(pid_t pid, double *user_s, double *sys_s);
/* A "VmXXX:" line of /proc/PID/status in kB (VmHWM, VmRSS); -1 if none. */
long bn_proc_vm_kb(pid_t pid, const char *key);

/* Parses "a,b,c" into up to max unsigned values; returns the count. */
size_t bn_parse_list(const char *s, unsigned *out, size_t max);

/* Prints one figure: "name value unit ratio". ratio < 0 prints "-". */
void bn_figure(const char *name, double value, const char *unit,
    double ratio);

#endif
