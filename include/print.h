/* print.h: the register map and command table as Markdown, CSV, JSON. */
#ifndef JB_PRINT_H
#define JB_PRINT_H

#include <stdio.h>

/* fmt: md, csv or json; -1 for another fmt. */
int print_map(const char *fmt, FILE *f);
/* fmt: md or json; -1 for another fmt. */
int print_commands(const char *fmt, FILE *f);

#endif
