/* sbuf.h: a growable, NUL-terminated text buffer. */
#ifndef JB_SBUF_H
#define JB_SBUF_H

#include <stdbool.h>
#include <stddef.h>

struct sbuf {
	char *p;
	size_t len;
	size_t cap;
	bool oom;		/* an append failed; the text is incomplete */
};

void sbuf_init(struct sbuf *b);
void sbuf_free(struct sbuf *b);
void sbuf_add(struct sbuf *b, const char *s, size_t n);
void sbuf_adds(struct sbuf *b, const char *s);
void sbuf_printf(struct sbuf *b, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* Hands the NUL-terminated text to the caller; the buffer is reset. */
char *sbuf_take(struct sbuf *b, size_t *len);

#endif
