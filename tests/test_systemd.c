/*
 * test_systemd.c: the unit files. Where systemd-analyze exists (it works
 * offline, without systemd running), `systemd-analyze verify` passes on
 * both units and `systemd-analyze security --offline=yes` rates them
 * well; the units carry the settings the daemon relies on; and
 * `make install DESTDIR=...` stages them with ExecStart rewritten,
 * keeping an existing configuration.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>

#include <cmocka.h>

#include <sys/stat.h>

#include <errno.h>
#include <limits.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "util.h"

#define UNIT "systemd/jakabridge.service"
#define TEMPLATE "systemd/jakabridge@.service"
#define SHIPPED "etc/jakabridge.json"
/* `systemd-analyze security` exposure above this fails (0 best, 10). */
#define MAX_EXPOSURE 2.5

static char analyze[PATH_MAX];	/* "" when systemd-analyze is absent */

/*
 * Skips the case, saying why on a line of its own: scripts/run-test puts
 * the reasons of the skipped cases in make test's summary line.
 */
#define skip_because(why)                                                 \
	do {                                                              \
		printf("skip reason: %s\n", (why));                       \
		fflush(stdout);                                           \
		skip();                                                   \
	} while (0)
#define NO_ANALYZE "systemd-analyze missing"

/* Looks name up in PATH (and the usual sbin directories). */
static bool
find_program(const char *name, char *out, size_t len)
{
	const char *path = getenv("PATH");
	char buf[4096], *dir, *save = NULL;

	snprintf(buf, sizeof(buf), "%s:/usr/bin:/bin:/usr/sbin:/sbin",
	    path != NULL ? path : "");
	for (dir = strtok_r(buf, ":", &save); dir != NULL;
	    dir = strtok_r(NULL, ":", &save)) {
		snprintf(out, len, "%s/%s", *dir != '\0' ? dir : ".", name);
		if (access(out, X_OK) == 0)
			return true;
	}
	out[0] = '\0';
	return false;
}

/*
 * Runs argv (stdin /dev/null) with stdout+stderr into one buffer; returns
 * the exit status, -1 when killed (after timeout_ms).
 */
static int
run(char *const argv[], char **output, unsigned timeout_ms)
{
	/* Plain output; no pager, no colours; a make of its own. */
	static const char *const env[] = {"SYSTEMD_PAGER=cat",
	    "SYSTEMD_COLORS=0", "SYSTEMD_LOG_COLOR=0",
	    "SYSTEMD_LOG_LEVEL=notice", "MAKEFLAGS", "MFLAGS", "MAKELEVEL",
	    NULL};
	char out_path[128];
	int st;

	snprintf(out_path, sizeof(out_path), "%s/output", pt_tmpdir());
	st = pt_run(argv, out_path, NULL, env, timeout_ms);
	*output = pt_read_file(out_path);
	assert_non_null(*output);
	return st;
}

static int
group_setup(void **state)
{
	(void)state;
	if (pt_tmpdir_make("systemd") == -1)
		return -1;
	if (!find_program("systemd-analyze", analyze, sizeof(analyze)))
		fprintf(stderr, "systemd-analyze not found (Debian package "
		    "systemd): the verify and security tests are skipped\n");
	return 0;
}

/*
 * Copies a unit into dir under its own name, with ExecStart pointing at
 * the built daemon (verify wants the binary to exist); returns the path.
 */
static void
copy_unit(const char *src, const char *dir, char *out, size_t len)
{
	static const char from[] = "ExecStart=/usr/local/bin/jakabridged ";
	char daemon[PATH_MAX], rel[PATH_MAX], *text, *at, *p;
	FILE *f;

	snprintf(rel, sizeof(rel), "%s/jakabridged", pt_build_dir());
	if (realpath(rel, daemon) == NULL)
		fail_msg("%s: %s (build it first)", rel, strerror(errno));
	text = pt_read_file(src);
	assert_non_null(text);
	at = strstr(text, from);
	if (at == NULL)
		fail_msg("%s: no line starting \"%s\"", src, from);
	p = strrchr(src, '/');
	snprintf(out, len, "%s/%s", dir, p != NULL ? p + 1 : src);
	f = fopen(out, "w");
	assert_non_null(f);
	fprintf(f, "%.*sExecStart=%s %s", (int)(at - text), text, daemon,
	    at + strlen(from));
	assert_int_equal(fclose(f), 0);
	free(text);
}

/* verify must exit 0 and say nothing about the unit (unknown keys are
   only warnings, with exit 0). */
static void
verify(const char *unit_path)
{
	const char *name = strrchr(unit_path, '/') + 1;
	char *argv[] = {analyze, (char *)(uintptr_t)"verify",
	    (char *)(uintptr_t)"--man=no", (char *)(uintptr_t)unit_path, NULL};
	char *out = NULL, stem[128];
	int rc;

	rc = run(argv, &out, 60000);
	/* "jakabridge@.service" is checked as an instance "jakabridge@i". */
	snprintf(stem, sizeof(stem), "%.*s", (int)strcspn(name, "@."), name);
	if (rc != 0 || strstr(out, stem) != NULL ||
	    strstr(out, pt_tmpdir()) != NULL)
		fail_msg("systemd-analyze verify %s: exit %d:\n%s", unit_path,
		    rc, out);
	free(out);
}

static void
test_verify_service(void **state)
{
	char dir[128], path[256];

	(void)state;
	if (analyze[0] == '\0')
		skip_because(NO_ANALYZE);
	snprintf(dir, sizeof(dir), "%s/verify-service", pt_tmpdir());
	assert_int_equal(mkdir(dir, 0700), 0);
	copy_unit(UNIT, dir, path, sizeof(path));
	verify(path);
}

static void
test_verify_template(void **state)
{
	char dir[128], path[256], instance[256];

	(void)state;
	if (analyze[0] == '\0')
		skip_because(NO_ANALYZE);
	snprintf(dir, sizeof(dir), "%s/verify-template", pt_tmpdir());
	assert_int_equal(mkdir(dir, 0700), 0);
	copy_unit(TEMPLATE, dir, path, sizeof(path));
	verify(path);
	/* An instance, loaded from the template next to it. */
	snprintf(instance, sizeof(instance), "%s/jakabridge@robot1.service",
	    dir);
	verify(instance);
}

/* A broken unit must fail: the check above is not vacuous. */
static void
test_verify_catches_errors(void **state)
{
	char dir[128], path[256], *text, *p;
	char *argv[] = {analyze, (char *)(uintptr_t)"verify",
	    (char *)(uintptr_t)"--man=no", path, NULL};
	char *out = NULL;
	int rc;

	(void)state;
	if (analyze[0] == '\0')
		skip_because(NO_ANALYZE);
	snprintf(dir, sizeof(dir), "%s/verify-broken", pt_tmpdir());
	assert_int_equal(mkdir(dir, 0700), 0);
	snprintf(path, sizeof(path), "%s/jakabridge.service", dir);
	text = pt_read_file(UNIT);	/* ExecStart not rewritten... */
	assert_non_null(text);
	p = strstr(text, "ExecStart=/usr/local/bin/jakabridged");
	assert_non_null(p);
	memcpy(p + strlen("ExecStart="), "/nonexistent/", 13);
	pt_write_file(path, text);	/* ...and pointing nowhere */
	free(text);
	rc = run(argv, &out, 60000);
	assert_int_not_equal(rc, 0);
	assert_non_null(strstr(out, "/nonexistent/"));
	free(out);
}

/* `systemd-analyze security --offline=yes`: the overall exposure. */
static double
exposure(const char *unit_path, char **report)
{
	char *argv[] = {analyze, (char *)(uintptr_t)"security",
	    (char *)(uintptr_t)"--offline=yes", (char *)(uintptr_t)"--no-pager",
	    (char *)(uintptr_t)unit_path, NULL};
	const char *p;
	double level;
	int rc;

	rc = run(argv, report, 60000);
	p = strstr(*report, "Overall exposure level for ");
	if (p == NULL) {
		if (strstr(*report, "offline") != NULL &&
		    strstr(*report, "Overall") == NULL) {
			fprintf(stderr, "this systemd-analyze has no "
			    "--offline: %s\n", *report);
			return -1.0;
		}
		fail_msg("security %s: exit %d, no rating:\n%s", unit_path, rc,
		    *report);
	}
	p = strchr(p, ':');
	assert_non_null(p);
	level = strtod(p + 1, NULL);
	fprintf(stderr, "%s: %.*s\n", unit_path, (int)strcspn(p + 2, "\n"),
	    p + 2);
	return level;
}

static void
test_security_rating(void **state)
{
	static const char *const units[] = {UNIT, TEMPLATE};
	char dir[128], path[256], *report;
	size_t i;

	(void)state;
	if (analyze[0] == '\0')
		skip_because(NO_ANALYZE);
	snprintf(dir, sizeof(dir), "%s/security", pt_tmpdir());
	assert_int_equal(mkdir(dir, 0700), 0);
	for (i = 0; i < 2; i++) {
		double level;

		copy_unit(units[i], dir, path, sizeof(path));
		if (i == 1)	/* rate an instance of the template */
			snprintf(path, sizeof(path),
			    "%s/jakabridge@robot1.service", dir);
		report = NULL;
		level = exposure(path, &report);
		if (level < 0) {
			free(report);
			skip_because("systemd-analyze security --offline gave "
			    "no exposure level (systemd older than 252?)");
		}
		if (level > MAX_EXPOSURE)
			fail_msg("%s: exposure %.1f above %.1f:\n%s", units[i],
			    level, MAX_EXPOSURE, report);
		free(report);
	}
}

/* The value of key= in the [Service] section (the last one given). */
static bool
service_value(const char *text, const char *key, char *out, size_t len)
{
	const char *p = text, *sect = strstr(text, "\n[Service]");
	size_t kl = strlen(key);
	bool found = false;

	if (sect == NULL)
		return false;
	for (p = sect + 1; p != NULL && *p != '\0';) {
		const char *eol = strchr(p, '\n');
		size_t n = eol != NULL ? (size_t)(eol - p) : strlen(p);

		if (n > 0 && p[0] == '[' && strncmp(p, "[Service]", 9) != 0)
			break;
		if (n > kl && strncmp(p, key, kl) == 0 && p[kl] == '=') {
			snprintf(out, len, "%.*s", (int)(n - kl - 1), p + kl + 1);
			found = true;
		}
		p = eol != NULL ? eol + 1 : NULL;
	}
	return found;
}

static void
check_unit(const char *path, const char *config)
{
	static const struct {
		const char *key, *value;	/* value NULL: any */
	} want[] = {
		{"Type", "notify"},
		{"ExecReload", "/bin/kill -HUP $MAINPID"},
		{"Restart", "on-failure"},
		{"RestartSec", NULL},
		{"RestartPreventExitStatus", "78"},
		{"WatchdogSec", NULL},
		{"DynamicUser", "yes"},
		{"NoNewPrivileges", "yes"},
		{"ProtectSystem", "strict"},
		{"ProtectHome", "yes"},
		{"PrivateTmp", "yes"},
		{"PrivateDevices", "yes"},
		{"ProtectKernelTunables", "yes"},
		{"ProtectKernelModules", "yes"},
		{"ProtectKernelLogs", "yes"},
		{"ProtectControlGroups", "yes"},
		{"ProtectClock", "yes"},
		{"ProtectHostname", "yes"},
		{"ProtectProc", "invisible"},
		{"RestrictAddressFamilies", "AF_INET AF_INET6 AF_UNIX"},
		{"RestrictNamespaces", "yes"},
		{"RestrictRealtime", "yes"},
		{"RestrictSUIDSGID", "yes"},
		{"LockPersonality", "yes"},
		{"MemoryDenyWriteExecute", "yes"},
		{"SystemCallArchitectures", "native"},
		{"CapabilityBoundingSet", "CAP_NET_BIND_SERVICE"},
		{"AmbientCapabilities", "CAP_NET_BIND_SERVICE"},
		{"UMask", "0077"},
		{"DevicePolicy", "closed"},
		{"LimitNOFILE", NULL},
	};
	char *text = pt_read_file(path), v[256], exec[256];
	size_t i;

	assert_non_null(text);
	for (i = 0; i < sizeof(want) / sizeof(want[0]); i++) {
		if (!service_value(text, want[i].key, v, sizeof(v)))
			fail_msg("%s: no %s=", path, want[i].key);
		if (want[i].value != NULL && strcmp(v, want[i].value) != 0)
			fail_msg("%s: %s=%s, expected %s", path, want[i].key, v,
			    want[i].value);
	}
	assert_non_null(strstr(text, "\nSystemCallFilter=@system-service\n"));
	assert_non_null(strstr(text, "\nSystemCallFilter=~@privileged"));
	/* Allow lists are a site option, left commented. */
	assert_non_null(strstr(text, "\n#IPAddressDeny="));
	assert_false(service_value(text, "IPAddressDeny", v, sizeof(v)));
	assert_true(service_value(text, "WatchdogSec", v, sizeof(v)));
	assert_true(atoi(v) >= 10);
	snprintf(exec, sizeof(exec), "/usr/local/bin/jakabridged -c %s",
	    config);
	assert_true(service_value(text, "ExecStart", v, sizeof(v)));
	assert_string_equal(v, exec);
	free(text);
}

/* The settings the daemon relies on, with or without systemd-analyze. */
static void
test_unit_settings(void **state)
{
	(void)state;
	check_unit(UNIT, "/etc/jakabridge/jakabridge.json");
	check_unit(TEMPLATE, "/etc/jakabridge/%i.json");
}

static bool
exists(const char *dir, const char *rel, mode_t *mode)
{
	char path[512];
	struct stat sb;

	snprintf(path, sizeof(path), "%s%s", dir, rel);
	if (stat(path, &sb) != 0)
		return false;
	if (mode != NULL)
		*mode = sb.st_mode & 07777;
	return true;
}

static char *
read_at(const char *dir, const char *rel)
{
	char path[512];

	snprintf(path, sizeof(path), "%s%s", dir, rel);
	return pt_read_file(path);
}

/* make install/uninstall into a staging directory. */
static void
test_make_install(void **state)
{
	static const char *const files[] = {
		"/opt/jb/bin/jakabridged",
		"/opt/jb/bin/jaka-mock",
		"/etc/jakabridge/jakabridge.json",
		"/lib/systemd/system/jakabridge.service",
		"/lib/systemd/system/jakabridge@.service",
		"/opt/jb/share/man/man8/jakabridged.8",
		"/opt/jb/share/man/man1/jaka-mock.1",
		/* README.md links to docs/...: the same layout. */
		"/opt/jb/share/doc/jakabridge/README.md",
		"/opt/jb/share/doc/jakabridge/docs/register-map.md",
		"/opt/jb/share/doc/jakabridge/docs/commands.md",
		"/opt/jb/share/doc/jakabridge/docs/RELIABILITY.md",
		"/opt/jb/share/doc/jakabridge/docs/PERFORMANCE.md",
	};
	char dest[128], destdir[160], build[300], *out = NULL, *text, *shipped;
	/* -o all: the test uses what `make test` built, never rebuilds. */
	char *inst[] = {(char *)(uintptr_t)"make", (char *)(uintptr_t)"-s",
	    (char *)(uintptr_t)"--no-print-directory", (char *)(uintptr_t)"-o",
	    (char *)(uintptr_t)"all", build, destdir,
	    (char *)(uintptr_t)"PREFIX=/opt/jb", (char *)(uintptr_t)"install",
	    NULL};
	char *uninst[] = {(char *)(uintptr_t)"make", (char *)(uintptr_t)"-s",
	    (char *)(uintptr_t)"--no-print-directory", build, destdir,
	    (char *)(uintptr_t)"PREFIX=/opt/jb", (char *)(uintptr_t)"uninstall",
	    NULL};
	char make[PATH_MAX];
	mode_t mode;
	size_t i;
	int rc;

	(void)state;
	if (!find_program("make", make, sizeof(make)))
		skip_because("make missing");
	snprintf(dest, sizeof(dest), "%s/stage", pt_tmpdir());
	snprintf(destdir, sizeof(destdir), "DESTDIR=%s", dest);
	snprintf(build, sizeof(build), "BUILD=%s", pt_build_dir());
	rc = run(inst, &out, 120000);
	if (rc != 0)
		fail_msg("make install: exit %d:\n%s", rc, out);
	free(out);
	for (i = 0; i < sizeof(files) / sizeof(files[0]); i++)
		if (!exists(dest, files[i], NULL))
			fail_msg("make install did not install %s", files[i]);
	/* Every docs/ link of the README resolves in the installed doc
	   directory (the README is installed beside docs/). */
	{
		char *readme = pt_read_file("README.md"), *p, path[256];
		size_t n;

		assert_non_null(readme);
		for (p = readme; (p = strstr(p, "](docs/")) != NULL; p += n) {
			p += 2;
			n = strcspn(p, ")#");
			snprintf(path, sizeof(path),
			    "/opt/jb/share/doc/jakabridge/%.*s", (int)n, p);
			if (!exists(dest, path, NULL))
				fail_msg("README links to %.*s; make install "
				    "did not install it", (int)n, p);
		}
		free(readme);
	}
	assert_true(exists(dest, "/opt/jb/bin/jakabridged", &mode));
	assert_int_equal(mode, 0755);
	/* A dynamic user reads the config: it must be world-readable. */
	assert_true(exists(dest, "/etc/jakabridge/jakabridge.json", &mode));
	assert_int_equal(mode, 0644);
	/* The TLS key's directory: not world-readable; the units run with
	   the group that may read it. */
	assert_true(exists(dest, "/etc/jakabridge/tls", &mode));
	assert_int_equal(mode, 0750);
	assert_true(exists(dest, "/opt/jb/bin/mbaps-pki", &mode));
	assert_int_equal(mode, 0755);
	text = read_at(dest, "/lib/systemd/system/jakabridge.service");
	assert_non_null(strstr(text, "\nGroup=jakabridge-tls\n"));
	free(text);
	text = read_at(dest, "/lib/systemd/system/jakabridge@.service");
	assert_non_null(strstr(text, "\nGroup=jakabridge-tls\n"));
	free(text);
	shipped = pt_read_file(SHIPPED);
	text = read_at(dest, "/etc/jakabridge/jakabridge.json");
	assert_string_equal(text, shipped);
	free(text);
	/* ExecStart follows PREFIX, in both units. */
	text = read_at(dest, "/lib/systemd/system/jakabridge.service");
	assert_non_null(strstr(text, "\nExecStart=/opt/jb/bin/jakabridged -c "
	    "/etc/jakabridge/jakabridge.json\n"));
	assert_null(strstr(text, "/usr/local/bin"));
	free(text);
	text = read_at(dest, "/lib/systemd/system/jakabridge@.service");
	assert_non_null(strstr(text, "\nExecStart=/opt/jb/bin/jakabridged -c "
	    "/etc/jakabridge/%i.json\n"));
	free(text);

	/* A second install keeps the site's config and adds .dist. */
	{
		char cfg[256];

		snprintf(cfg, sizeof(cfg), "%s/etc/jakabridge/jakabridge.json",
		    dest);
		pt_write_file(cfg,
		    "{\"robot\": {\"host\": \"192.168.10.20\"}}\n");
	}
	rc = run(inst, &out, 120000);
	if (rc != 0)
		fail_msg("make install (again): exit %d:\n%s", rc, out);
	assert_non_null(strstr(out, "kept"));
	free(out);
	text = read_at(dest, "/etc/jakabridge/jakabridge.json");
	assert_string_equal(text, "{\"robot\": {\"host\": \"192.168.10.20\"}}\n");
	free(text);
	text = read_at(dest, "/etc/jakabridge/jakabridge.json.dist");
	assert_non_null(text);
	assert_string_equal(text, shipped);
	free(text);

	rc = run(uninst, &out, 120000);
	if (rc != 0)
		fail_msg("make uninstall: exit %d:\n%s", rc, out);
	free(out);
	for (i = 0; i < sizeof(files) / sizeof(files[0]); i++)
		if (strcmp(files[i], "/etc/jakabridge/jakabridge.json") != 0 &&
		    exists(dest, files[i], NULL))
			fail_msg("make uninstall left %s", files[i]);
	assert_true(exists(dest, "/etc/jakabridge/jakabridge.json", NULL));
	assert_false(exists(dest, "/etc/jakabridge/jakabridge.json.dist",
	    NULL));
	free(shipped);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_unit_settings),
		cmocka_unit_test(test_verify_service),
		cmocka_unit_test(test_verify_template),
		cmocka_unit_test(test_verify_catches_errors),
		cmocka_unit_test(test_security_rating),
		cmocka_unit_test(test_make_install),
	};

	return cmocka_run_group_tests(tests, group_setup, pt_tmpdir_teardown);
}
