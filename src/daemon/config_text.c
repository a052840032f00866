/*
 * config_text.c: positions in the configuration file's text. cJSON keeps
 * none, so these walk the text itself: the line of a key, how a value was
 * written, where a NUL or a comma mistake is. Errors point at the line a
 * controls engineer has to edit.
 */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "config_int.h"

/* 1-based line and column of a byte offset. */
void
config_linecol(const char *text, size_t off, unsigned *line, unsigned *col)
{
	size_t i;

	*line = 1;
	*col = 1;
	for (i = 0; i < off && text[i] != '\0'; i++) {
		if (text[i] == '\n') {
			(*line)++;
			*col = 1;
		} else
			(*col)++;
	}
}

/* Skips a JSON string starting at p[0] == '"'; returns the byte after. */
static const char *
config_skip_string(const char *p)
{
	for (p++; *p != '\0' && *p != '"'; p++)
		if (*p == '\\' && p[1] != '\0')
			p++;
	return *p == '"' ? p + 1 : p;
}

/*
 * Finds the line of the key `path` (dotted) in text, by walking the text's
 * objects; 0 when it is not there. cJSON keeps no positions, so this is
 * how an error message can point at the line.
 */
static const char *
config_find(const char *text, const char *path)
{
	char stack[8][64];
	int depth = 0;
	bool expect_key[9] = {false};
	const char *p = text, *key_at[8] = {NULL};
	char cur[512];
	int i;

	while (*p != '\0') {
		if (*p == '{') {
			if (depth >= 8)
				return 0;
			expect_key[++depth] = true;
			p++;
		} else if (*p == '}') {
			if (depth > 0)
				depth--;
			p++;
		} else if (*p == '[') {
			/* Arrays: skip whole, keys inside do not matter. */
			int d = 0;

			do {
				if (*p == '"')
					p = config_skip_string(p);
				else {
					if (*p == '[')
						d++;
					else if (*p == ']')
						d--;
					p++;
				}
			} while (*p != '\0' && d > 0);
		} else if (*p == '"') {
			const char *end = config_skip_string(p);

			if (depth > 0 && expect_key[depth]) {
				size_t n = (size_t)(end - p) - 2;

				if (n >= sizeof(stack[0]))
					n = sizeof(stack[0]) - 1;
				memcpy(stack[depth - 1], p + 1, n);
				stack[depth - 1][n] = '\0';
				key_at[depth - 1] = p;
				cur[0] = '\0';
				for (i = 0; i < depth; i++) {
					if (i > 0)
						strcat(cur, ".");
					strncat(cur, stack[i], 63);
				}
				if (strcmp(cur, path) == 0)
					return key_at[depth - 1];
				expect_key[depth] = false;
			}
			p = end;
		} else if (*p == ',') {
			expect_key[depth] = true;
			p++;
		} else
			p++;
	}
	return NULL;
}

/* The line of the key `path` in text; 0 when it is not there. */
unsigned
config_locate(const char *text, const char *path)
{
	const char *at = config_find(text, path);
	unsigned line, col;

	if (at == NULL)
		return 0;
	config_linecol(text, (size_t)(at - text), &line, &col);
	return line;
}

/* True for the bytes of a JSON number or literal (true, 1e3, -2.5). */
static bool
config_is_word(char c)
{
	return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') ||
	    (c >= 'A' && c <= 'Z') || c == '-' || c == '+' || c == '.';
}

/*
 * Whether the value of key `path`, as the file writes it, is an integer
 * in digits (or a list of such): cJSON reads 1e3 and 1000.0 as 1000, but
 * a port written so is a typo more often than not. The value's text
 * goes into shown. True when the key is not found (nothing to judge).
 */
bool
config_written_as_integer(const char *text, const char *path, char *shown,
    size_t len)
{
	const char *p = config_find(text, path), *v;
	bool ok = true;
	int depth = 0;

	shown[0] = '\0';
	if (p == NULL)
		return true;
	p = config_skip_string(p);
	while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n' || *p == ':')
		p++;
	v = p;
	do {
		if (*p == '[')
			depth++;
		else if (*p == ']')
			depth--;
		else if (*p == '"')
			p = config_skip_string(p) - 1;
		else if (config_is_word(*p)) {
			const char *w = p;

			while (config_is_word(p[1]))
				p++;
			if (strcspn(w, ".eE") <= (size_t)(p - w))
				ok = false;
		}
		if (*p != '\0')
			p++;
	} while (*p != '\0' && depth > 0);
	snprintf(shown, len, "%.*s", (int)(p - v < 40 ? p - v : 40), v);
	return ok;
}

/*
 * After cJSON refused text: looks for the two mistakes hand-edited files
 * make most, a trailing comma before } or ] and a missing comma between
 * two values, and places them where they are (cJSON's error offset points
 * past them, at the next line). Sets *off (the comma, or the end of the
 * value a comma should follow) and *hint; -1 when it is something else.
 */
int
config_syntax_mistake(const char *text, size_t *off, const char **hint)
{
	enum { WANT_VALUE, WANT_KEY, WANT_COLON, WANT_NEXT } want = WANT_VALUE;
	char stack[64];
	int depth = 0;
	const char *p = text, *comma = NULL, *last = NULL;

	while (*p != '\0') {
		char ch = *p;

		if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') {
			p++;
			continue;
		}
		if ((ch == '}' || ch == ']') && comma != NULL &&
		    depth > 0 && stack[depth - 1] == (ch == '}' ? '{' : '[')) {
			*off = (size_t)(comma - text);
			*hint = ch == '}' ? "trailing comma before }: JSON "
			    "allows none after the last key"
					  : "trailing comma before ]: JSON "
			    "allows none after the last element";
			return 0;
		}
		switch (want) {
		case WANT_NEXT:
			if (depth == 0)
				return -1;
			if (ch == ',') {
				comma = p++;
				want = stack[depth - 1] == '{' ? WANT_KEY
							       : WANT_VALUE;
				continue;
			}
			if (ch == (stack[depth - 1] == '{' ? '}' : ']')) {
				depth--;
				last = p++;
				continue;
			}
			if (ch == '"' || ch == '{' || ch == '[' ||
			    config_is_word(ch)) {
				*off = (size_t)(last - text) + 1;
				*hint = "missing comma after this value, before "
				    "the next one";
				return 0;
			}
			return -1;
		case WANT_KEY:
			if (ch == '}' && comma == NULL) {	/* {} */
				depth--;
				last = p++;
				want = WANT_NEXT;
				continue;
			}
			if (ch != '"')
				return -1;
			p = config_skip_string(p);
			want = WANT_COLON;
			break;
		case WANT_COLON:
			if (ch != ':')
				return -1;
			p++;
			want = WANT_VALUE;
			break;
		case WANT_VALUE:
			if (ch == ']' && comma == NULL && depth > 0 &&
			    stack[depth - 1] == '[') {	/* [] */
				depth--;
				last = p++;
				want = WANT_NEXT;
				continue;
			}
			if (ch == '{' || ch == '[') {
				if (depth >= (int)sizeof(stack))
					return -1;
				stack[depth++] = ch;
				p++;
				want = ch == '{' ? WANT_KEY : WANT_VALUE;
				break;
			}
			if (ch == '"') {
				p = config_skip_string(p);
				if (p[-1] != '"')
					return -1;
			} else if (config_is_word(ch)) {
				while (config_is_word(*p))
					p++;
			} else
				return -1;
			last = p - 1;
			want = WANT_NEXT;
			break;
		}
		comma = NULL;
	}
	return -1;
}

/*
 * The dotted key path at byte `at` of text (the key whose value, or list
 * of values, holds it), for NUL messages; "" outside every key.
 */
static void
config_path_at(const char *text, size_t at, char *out, size_t outlen)
{
	char keys[8][64];
	bool is_obj[9] = {false}, expect_key[9] = {false};
	int depth = 0, i;
	size_t p = 0, n, used;
	int w;

	memset(keys, 0, sizeof(keys));
	while (p < at) {
		char ch = text[p];

		if (ch == '{' || ch == '[') {
			if (depth >= 8)
				break;
			depth++;
			is_obj[depth] = ch == '{';
			expect_key[depth] = ch == '{';
			if (depth <= 8)
				keys[depth - 1][0] = '\0';
			p++;
		} else if (ch == '}' || ch == ']') {
			if (depth > 0)
				depth--;
			if (depth > 0)
				keys[depth - 1][0] = '\0';	/* its value ended */
			p++;
		} else if (ch == ',') {
			expect_key[depth] = is_obj[depth];
			p++;
		} else if (ch == '"') {
			size_t q = p + 1;

			while (q < at && text[q] != '"')
				q += text[q] == '\\' ? 2 : 1;
			if (depth > 0 && is_obj[depth] && expect_key[depth]) {
				n = q - p - 1;
				if (n >= sizeof(keys[0]))
					n = sizeof(keys[0]) - 1;
				memcpy(keys[depth - 1], text + p + 1, n);
				keys[depth - 1][n] = '\0';
				expect_key[depth] = false;
			}
			p = q + 1;
		} else
			p++;
	}
	out[0] = '\0';
	for (i = 0, used = 0; i < depth && i < 8 && used < outlen; i++) {
		if (!is_obj[i + 1] || keys[i][0] == '\0')
			continue;
		w = snprintf(out + used, outlen - used, "%s%s",
		    used > 0 ? "." : "", keys[i]);
		if (w < 0)
			break;
		used += (size_t)w;
	}
}

/*
 * Refuses a NUL byte anywhere in the file and a \u0000 escape in any
 * string: C strings end there, so the text after it would be dropped
 * without a word ("a\u0000b" read as "a"). Returns -1 with the line and
 * key in err.
 */
int
config_check_nul(const char *name, const char *text, size_t len, char *err,
    size_t errlen)
{
	size_t i, at = len;
	bool in_str = false, escape = false;
	unsigned line, col;
	char key[160];

	for (i = 0; i < len && at == len; i++) {
		if (text[i] == '\0')
			at = i;
		else if (escape) {
			escape = false;
			if (text[i] == 'u' && i + 4 < len &&
			    strncmp(text + i + 1, "0000", 4) == 0)
				at = i - 1;
		} else if (in_str && text[i] == '\\')
			escape = true;
		else if (text[i] == '"')
			in_str = !in_str;
	}
	if (at == len)
		return 0;
	config_linecol(text, at, &line, &col);
	config_path_at(text, at, key, sizeof(key));
	snprintf(err, errlen, "%s:%u:%u: %s%s%s", name, line, col, key,
	    key[0] != '\0' ? ": " : "", text[at] == '\0' ?
	    "a NUL byte in the file (is it a text file?)" :
	    "a NUL character (\\u0000) in a string; text after it would "
	    "be lost");
	return -1;
}
