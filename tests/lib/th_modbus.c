/* th_modbus.c: libmodbus clients and register values (harness.h). */
#include <string.h>
#include <unistd.h>

#include <modbus.h>

#include "harness.h"
#include "regmap.h"

modbus_t *
th_modbus_new(uint16_t port, unsigned tmo_ms)
{
	modbus_t *ctx = modbus_new_tcp("127.0.0.1", port);

	if (ctx == NULL)
		return NULL;
	modbus_set_response_timeout(ctx, tmo_ms / 1000,
	    (tmo_ms % 1000) * 1000);
	return ctx;
}

modbus_t *
th_modbus_connect(uint16_t port, unsigned tmo_ms)
{
	modbus_t *ctx = th_modbus_new(port, tmo_ms);

	if (ctx == NULL)
		return NULL;
	if (modbus_connect(ctx) == -1) {
		modbus_free(ctx);
		return NULL;
	}
	return ctx;
}

modbus_t *
th_modbus_wait(uint16_t port, unsigned wait_ms)
{
	uint64_t end = th_now_ms() + wait_ms;
	modbus_t *ctx;

	do {
		if ((ctx = th_modbus_connect(port, 2000)) != NULL)
			return ctx;
		th_sleep_ms(20);
	} while (th_now_ms() < end);
	return NULL;
}

modbus_t *
th_modbus_from(const char *src, uint16_t port, unsigned tmo_ms)
{
	int fd = th_connect_from(src, port, 2000);
	modbus_t *ctx;

	if (fd == -1)
		return NULL;
	if ((ctx = th_modbus_new(port, tmo_ms)) == NULL) {
		close(fd);
		return NULL;
	}
	modbus_set_socket(ctx, fd);
	return ctx;
}

void
th_modbus_free(modbus_t *ctx)
{
	if (ctx == NULL)
		return;
	modbus_close(ctx);
	modbus_free(ctx);
}

uint32_t
th_u32(const uint16_t *r)
{
	return (uint32_t)r[0] << 16 | r[1];
}

int32_t
th_i32(const uint16_t *r)
{
	return (int32_t)th_u32(r);
}

/* By hand, like th_put_f32: libmodbus 3.1.6's modbus_set_float_abcd
   swaps the bytes. */
double
th_f32(const uint16_t *r)
{
	uint32_t u = th_u32(r);
	float f;

	memcpy(&f, &u, sizeof(f));
	return (double)f;
}

void
th_put_f32(uint16_t *r, double v)
{
	float f = (float)v;
	uint32_t u;

	memcpy(&u, &f, sizeof(u));
	r[0] = (uint16_t)(u >> 16);
	r[1] = (uint16_t)u;
}

void
th_put_i32(uint16_t *r, int32_t v)
{
	uint32_t u = (uint32_t)v;

	r[0] = (uint16_t)(u >> 16);
	r[1] = (uint16_t)u;
}

int
th_put_str(uint16_t *r, const char *s, size_t len)
{
	size_t i, n = (len + 1) / 2;

	for (i = 0; i < n; i++) {
		uint8_t hi = (uint8_t)s[2 * i];
		uint8_t lo = 2 * i + 1 < len ? (uint8_t)s[2 * i + 1] : 0;

		r[i] = (uint16_t)(hi << 8 | lo);
	}
	return (int)n;
}

/* Over regmap_rows itself: the table is what the daemon answers from. */
int
th_addr(const char *name)
{
	int addr = -1;
	size_t i;

	for (i = 0; i < regmap_rows_len; i++)
		if (strcmp(regmap_rows[i].name, name) == 0) {
			if (addr != -1)
				return -1;	/* two rows: say which table */
			addr = regmap_rows[i].addr;
		}
	return addr;
}
