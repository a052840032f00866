/*
 * test_docs.c: docs/ is what the daemon prints from its own tables, and
 * the JSON exports carry the fields tools rely on.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <cjson/cJSON.h>

#include "cmd_table.h"
#include "regmap.h"
#include "util.h"

/* Runs the daemon with args and returns what it printed. */
static char *
run_daemon(const char *args)
{
	char cmd[256], *out = NULL;
	size_t len = 0, cap = 0, n;
	char buf[8192];
	FILE *p;

	snprintf(cmd, sizeof(cmd), "./build/jakabridged %s", args);
	if (getenv("BUILD") != NULL)
		snprintf(cmd, sizeof(cmd), "./%s/jakabridged %s",
		    getenv("BUILD"), args);
	p = popen(cmd, "r");
	assert_non_null(p);
	while ((n = fread(buf, 1, sizeof(buf), p)) > 0) {
		if (len + n + 1 > cap) {
			cap = (len + n + 1) * 2;
			out = realloc(out, cap);
		}
		memcpy(out + len, buf, n);
		len += n;
	}
	assert_int_equal(pclose(p), 0);
	assert_non_null(out);
	out[len] = '\0';
	return out;
}

static void
check_doc(const char *args, const char *path)
{
	char *want = run_daemon(args);
	char *have = tu_fixture(path, NULL);

	if (strcmp(want, have) != 0)
		fail_msg("%s is out of date: run `make docs` and commit it",
		    path);
	free(want);
	free(have);
}

static void
test_docs_up_to_date(void **state)
{
	(void)state;
	check_doc("--print-map md", "docs/register-map.md");
	check_doc("--print-commands md", "docs/commands.md");
}

static void
test_map_json(void **state)
{
	char *text = run_daemon("--print-map json");
	cJSON *root = cJSON_Parse(text), *o;
	static const char *keys[] = {"name", "table", "address", "type",
	    "count", "access", "unit", "description"};
	int n = 0;
	size_t k;

	(void)state;
	assert_true(cJSON_IsArray(root));
	cJSON_ArrayForEach(o, root) {
		for (k = 0; k < sizeof(keys) / sizeof(keys[0]); k++)
			assert_non_null(cJSON_GetObjectItem(o, keys[k]));
		assert_non_null(strstr("coil discrete input holding",
		    cJSON_GetObjectItem(o, "table")->valuestring));
		n++;
	}
	assert_int_equal(n, (int)regmap_rows_len);
	cJSON_Delete(root);
	free(text);
	text = run_daemon("--print-map csv");
	assert_non_null(strstr(text, "\"robot.joint_actual\",input,200,"));
	free(text);
}

static void
test_commands_json(void **state)
{
	char *text = run_daemon("--print-commands json");
	cJSON *root = cJSON_Parse(text), *o, *a;
	int n = 0;

	(void)state;
	assert_true(cJSON_IsArray(root));
	cJSON_ArrayForEach(o, root) {
		assert_true(cJSON_IsNumber(cJSON_GetObjectItem(o, "code")));
		assert_true(cJSON_IsString(cJSON_GetObjectItem(o, "cmdName")));
		assert_true(cJSON_IsArray(cJSON_GetObjectItem(o, "params")));
		assert_true(cJSON_IsArray(cJSON_GetObjectItem(o, "results")));
		cJSON_ArrayForEach(a, cJSON_GetObjectItem(o, "params")) {
			assert_non_null(cJSON_GetObjectItem(a, "name"));
			assert_non_null(cJSON_GetObjectItem(a, "type"));
			assert_true(cJSON_IsNumber(cJSON_GetObjectItem(a,
			    "address")));
			assert_non_null(cJSON_GetObjectItem(a, "count"));
		}
		n++;
	}
	assert_int_equal(n, 155);
	cJSON_Delete(root);
	free(text);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_docs_up_to_date),
		cmocka_unit_test(test_map_json),
		cmocka_unit_test(test_commands_json),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
