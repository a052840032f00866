/* mock_ctl.h: jaka-mock's control port (faults and state, one line each). */
#ifndef JB_MOCK_CTL_H
#define JB_MOCK_CTL_H

#include <stdint.h>

struct mock;
struct mock_ctl;

/* Listens on 127.0.0.1:port (0 picks one). */
struct mock_ctl *mock_ctl_new(struct mock *m, uint16_t port);
uint16_t mock_ctl_port(const struct mock_ctl *c);
void mock_ctl_free(struct mock_ctl *c);

#endif
