/* hist.c: latency histograms, 10 us buckets below 100 ms, 1 ms above. */
#include "soak_int.h"


void
hist_add(struct hist *h, uint64_t us)
{
	size_t i;

	if (us < 100000u)
		i = (size_t)(us / 10u);
	else if (us < 10000000u)
		i = H_FINE + (size_t)((us - 100000u) / 1000u);
	else
		i = H_N - 1;
	h->b[i]++;
	h->n++;
	h->sum_us += us;
	if (us > h->max_us)
		h->max_us = us;
}

void
hist_merge(struct hist *dst, const struct hist *src)
{
	size_t i;

	for (i = 0; i < H_N; i++)
		dst->b[i] += src->b[i];
	dst->n += src->n;
	dst->sum_us += src->sum_us;
	if (src->max_us > dst->max_us)
		dst->max_us = src->max_us;
}

/* The upper edge of the bucket holding quantile q, in microseconds. */
uint64_t
hist_quantile(const struct hist *h, double q)
{
	uint64_t want, seen = 0;
	size_t i;

	if (h->n == 0)
		return 0;
	want = (uint64_t)ceil(q * (double)h->n);
	if (want == 0)
		want = 1;
	for (i = 0; i < H_N; i++) {
		seen += h->b[i];
		if (seen >= want)
			break;
	}
	if (i < H_FINE)
		return (uint64_t)(i + 1) * 10u;
	if (i < H_N - 1)
		return 100000u + (uint64_t)(i - H_FINE + 1) * 1000u;
	return h->max_us;
}
