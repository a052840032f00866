/*
 * points.c: the point store. Each point owns its elements (int64_t, or a
 * string); a set that changes nothing calls no hook, so a view that
 * follows the hooks does work only for what moved.
 */
#include <stdlib.h>
#include <string.h>

#include "points.h"

const struct point_def point_defs[P__COUNT] = {
#define JB_POINT_DEF(id, n, t, c, u) [P_##id] = {n, t, c, u},
	JB_POINTS(JB_POINT_DEF)
#undef JB_POINT_DEF
};

#define POINTS_MAX_HOOKS 4

struct point {
	bool valid;
	int64_t *v;		/* count elements; NULL for a string */
	char *s;		/* count + 1 bytes */
	size_t len;
};

struct points {
	struct point p[P__COUNT];
	struct {
		point_hook_fn fn;
		void *arg;
	} hooks[POINTS_MAX_HOOKS];
	size_t n_hooks;
};

int
point_find(const char *name)
{
	int i;

	for (i = 0; i < P__COUNT; i++)
		if (strcmp(point_defs[i].name, name) == 0)
			return i;
	return -1;
}

const char *
point_type_name(enum point_type t)
{
	switch (t) {
	case PT_BOOL:
		return "bool";
	case PT_U16:
		return "u16";
	case PT_I32:
		return "i32";
	case PT_U32:
		return "u32";
	case PT_STR:
		return "string";
	}
	return "?";
}

struct points *
points_new(void)
{
	struct points *ps;
	size_t i;

	if ((ps = calloc(1, sizeof(*ps))) == NULL)
		return NULL;
	for (i = 0; i < P__COUNT; i++) {
		const struct point_def *d = &point_defs[i];
		struct point *pt = &ps->p[i];

		if (d->type == PT_STR)
			pt->s = calloc(1, (size_t)d->count + 1);
		else
			pt->v = calloc(d->count, sizeof(*pt->v));
		if (pt->s == NULL && pt->v == NULL) {
			points_free(ps);
			return NULL;
		}
	}
	return ps;
}

void
points_free(struct points *ps)
{
	size_t i;

	if (ps == NULL)
		return;
	for (i = 0; i < P__COUNT; i++) {
		free(ps->p[i].v);
		free(ps->p[i].s);
	}
	free(ps);
}

int
points_watch(struct points *ps, point_hook_fn fn, void *arg)
{
	if (ps->n_hooks == POINTS_MAX_HOOKS)
		return -1;
	ps->hooks[ps->n_hooks].fn = fn;
	ps->hooks[ps->n_hooks++].arg = arg;
	return 0;
}

static void
points_changed(struct points *ps, enum point_id p, unsigned i)
{
	size_t h;

	for (h = 0; h < ps->n_hooks; h++)
		ps->hooks[h].fn(ps->hooks[h].arg, p, i);
}

/* A value in the range of the point's type (a bool is 0 or 1). */
static int64_t
point_clamp(enum point_type t, int64_t v)
{
	switch (t) {
	case PT_BOOL:
		return v != 0;
	case PT_U16:
		return (int64_t)(uint16_t)v;
	case PT_I32:
		return (int64_t)(int32_t)v;
	case PT_U32:
		return (int64_t)(uint32_t)v;
	case PT_STR:
		break;
	}
	return v;
}

void
points_set(struct points *ps, enum point_id p, unsigned i, int64_t v)
{
	struct point *pt = &ps->p[p];
	bool was = pt->valid;

	if (pt->v == NULL || i >= point_defs[p].count)
		return;
	v = point_clamp(point_defs[p].type, v);
	if (was && pt->v[i] == v)
		return;
	pt->v[i] = v;
	pt->valid = true;
	if (!was) {		/* every element became known */
		unsigned k;

		for (k = 0; k < point_defs[p].count; k++)
			points_changed(ps, p, k);
	} else
		points_changed(ps, p, i);
}

void
points_set_str(struct points *ps, enum point_id p, const char *s, size_t len)
{
	struct point *pt = &ps->p[p];

	if (pt->s == NULL)
		return;
	if (len > point_defs[p].count)
		len = point_defs[p].count;
	if (pt->valid && pt->len == len && memcmp(pt->s, s, len) == 0)
		return;
	memcpy(pt->s, s, len);
	pt->s[len] = '\0';
	pt->len = len;
	pt->valid = true;
	points_changed(ps, p, 0);
}

void
points_invalidate(struct points *ps, enum point_id p)
{
	struct point *pt = &ps->p[p];
	unsigned k;

	if (!pt->valid)
		return;
	pt->valid = false;
	if (pt->v != NULL)
		for (k = 0; k < point_defs[p].count; k++) {
			pt->v[k] = 0;
			points_changed(ps, p, k);
		}
	else {
		pt->s[0] = '\0';
		pt->len = 0;
		points_changed(ps, p, 0);
	}
}

bool
points_valid(const struct points *ps, enum point_id p)
{
	return ps->p[p].valid;
}

int64_t
points_get(const struct points *ps, enum point_id p, unsigned i)
{
	const struct point *pt = &ps->p[p];

	if (!pt->valid || pt->v == NULL || i >= point_defs[p].count)
		return 0;
	return pt->v[i];
}

const char *
points_get_str(const struct points *ps, enum point_id p, size_t *len)
{
	const struct point *pt = &ps->p[p];

	if (pt->s == NULL) {
		if (len != NULL)
			*len = 0;
		return "";
	}
	if (len != NULL)
		*len = pt->len;
	return pt->s;
}
