/*
 * devid.h: the robot's identity from get_version (Modbus FC 43/14).
 */
#ifndef JB_DEVID_H
#define JB_DEVID_H

#include <stdbool.h>
#include <stdint.h>


struct bridge;
struct feed_snapshot;
struct reg_def;

struct devid {
	char name[33], version[33], serial[33];
};

void devid_link_up(struct bridge *b);
/* The text of device identification object id, or NULL (mb_engine). */
const char *devid_object(void *arg, uint8_t id);

#endif
