/* clock.h: the one clock every module times with. */
#ifndef JB_CLOCK_H
#define JB_CLOCK_H

#include <stdint.h>

/* Monotonic milliseconds (CLOCK_MONOTONIC): never jumps with the date. */
uint64_t now_ms(void);

#endif
