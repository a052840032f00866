/*
 * tls.c: the TLS share: Modbus/TCP Security clients with certificates
 * made by scripts/mbaps-pki, polling over TLS from 127.0.0.5 and
 * handshaking anew every 100 requests; every request must be answered
 * within --latency-ms, SIGHUP faults included (the daemon re-reads its
 * certificates then).
 */
#include "soak_int.h"

uint16_t g_tls_port;

static struct tls_share {
	pthread_t th[8];
	SSL_CTX *ctx;
	atomic_ullong requests, answered, failed, handshakes, hs_failed;
	atomic_ullong max_us;
	pthread_mutex_t mu;
	struct hist h;
} T = {.mu = PTHREAD_MUTEX_INITIALIZER};

/* The CA, the bridge's certificate and an operator's, in the workdir. */
int
tls_make_pki(void)
{
	char cmd[1024];

	snprintf(cmd, sizeof(cmd), "%s ca '%s/pki' >/dev/null && %s server "
	    "'%s/pki' 127.0.0.1 >/dev/null && %s client '%s/pki' soak "
	    "operator >/dev/null", O.pki_helper, g_workdir, O.pki_helper,
	    g_workdir, O.pki_helper, g_workdir);
	if (system(cmd) != 0) {
		fprintf(stderr, "soak: %s failed (--tls-clients 0 runs "
		    "without the TLS share)\n", O.pki_helper);
		return -1;
	}
	return 0;
}

static SSL *
tls_open(int *fdp)
{
	struct timeval tv = {3, 0};
	SSL *ssl;
	int fd = th_connect_from("127.0.0.5", g_tls_port, 2000);

	atomic_fetch_add(&T.handshakes, 1);
	if (fd == -1) {
		atomic_fetch_add(&T.hs_failed, 1);
		return NULL;
	}
	setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
	setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
	ssl = SSL_new(T.ctx);
	if (ssl == NULL || SSL_set_fd(ssl, fd) != 1 || SSL_connect(ssl) != 1) {
		ERR_clear_error();
		SSL_free(ssl);
		close(fd);
		atomic_fetch_add(&T.hs_failed, 1);
		return NULL;
	}
	*fdp = fd;
	return ssl;
}

/* One FC 4 read of 2 registers at 76 (bridge.boot_id) over TLS. */
static bool
tls_request(SSL *ssl, uint16_t tid)
{
	uint8_t req[12] = {(uint8_t)(tid >> 8), (uint8_t)tid, 0, 0, 0, 6, 1, 4,
	    0, 76, 0, 2}, rsp[13];
	int got = 0, r;

	if (SSL_write(ssl, req, sizeof(req)) != (int)sizeof(req))
		return false;
	while (got < (int)sizeof(rsp)) {
		r = SSL_read(ssl, rsp + got, (int)sizeof(rsp) - got);
		if (r <= 0)
			return false;
		got += r;
	}
	return rsp[0] == req[0] && rsp[1] == req[1] && rsp[7] == 4 &&
	    rsp[8] == 4;
}

static void *
tls_main(void *arg)
{
	uintptr_t me = (uintptr_t)arg;
	SSL *ssl = NULL;
	int fd = -1;
	uint16_t tid = (uint16_t)(me << 12);
	unsigned n = 0;

	while (running()) {
		uint64_t t0, us;

		if (ssl == NULL && (ssl = tls_open(&fd)) == NULL) {
			if (running())
				failf("tls %lu: handshake with the bridge "
				    "failed", (unsigned long)me);
			th_sleep_ms(200);
			continue;
		}
		t0 = th_now_us();
		atomic_fetch_add(&T.requests, 1);
		if (!tls_request(ssl, ++tid)) {
			ERR_clear_error();
			if (running()) {
				atomic_fetch_add(&T.failed, 1);
				failf("tls %lu: request %u not answered",
				    (unsigned long)me, n);
			}
			SSL_free(ssl);
			close(fd);
			ssl = NULL;
			continue;
		}
		us = th_now_us() - t0;
		atomic_fetch_add(&T.answered, 1);
		pthread_mutex_lock(&T.mu);
		hist_add(&T.h, us);
		pthread_mutex_unlock(&T.mu);
		if (us > atomic_load(&T.max_us))
			atomic_store(&T.max_us, us);
		if (us > (uint64_t)O.latency_ms * 1000u)
			failf("tls %lu: answered after %llu ms", (unsigned long)me,
			    (unsigned long long)(us / 1000));
		if (++n % 100 == 0) {	/* handshake churn */
			SSL_shutdown(ssl);
			SSL_free(ssl);
			close(fd);
			ssl = NULL;
		}
		th_sleep_ms(O.pace_ms * 3);
	}
	if (ssl != NULL) {
		SSL_free(ssl);
		close(fd);
	}
	return NULL;
}

int
tls_start(void)
{
	char path[600];
	uintptr_t i;

	if (O.tls_clients == 0)
		return 0;
	T.ctx = SSL_CTX_new(TLS_client_method());
	if (T.ctx == NULL)
		return -1;
	snprintf(path, sizeof(path), "%s/pki/ca.crt", g_workdir);
	if (SSL_CTX_load_verify_locations(T.ctx, path, NULL) != 1)
		return -1;
	SSL_CTX_set_verify(T.ctx, SSL_VERIFY_PEER, NULL);
	snprintf(path, sizeof(path), "%s/pki/soak.crt", g_workdir);
	if (SSL_CTX_use_certificate_file(T.ctx, path, SSL_FILETYPE_PEM) != 1)
		return -1;
	snprintf(path, sizeof(path), "%s/pki/soak.key", g_workdir);
	if (SSL_CTX_use_PrivateKey_file(T.ctx, path, SSL_FILETYPE_PEM) != 1)
		return -1;
	for (i = 0; i < O.tls_clients; i++)
		pthread_create(&T.th[i], NULL, tls_main, (void *)i);
	return 0;
}

void
tls_join(void)
{
	unsigned i;

	for (i = 0; i < O.tls_clients; i++)
		pthread_join(T.th[i], NULL);
	SSL_CTX_free(T.ctx);
}

void
tls_report(void)
{
	if (O.tls_clients == 0)
		return;
	printf("tls:       %u clients, %llu requests, %llu answered, %llu "
	    "failed; %llu handshakes (%llu failed); p50 %.2f ms, p99 %.2f ms, "
	    "max %.2f ms\n", O.tls_clients,
	    (unsigned long long)atomic_load(&T.requests),
	    (unsigned long long)atomic_load(&T.answered),
	    (unsigned long long)atomic_load(&T.failed),
	    (unsigned long long)atomic_load(&T.handshakes),
	    (unsigned long long)atomic_load(&T.hs_failed),
	    (double)hist_quantile(&T.h, 0.5) / 1000.0,
	    (double)hist_quantile(&T.h, 0.99) / 1000.0,
	    (double)atomic_load(&T.max_us) / 1000.0);
	if (atomic_load(&T.answered) == 0)
		failf("tls: no request answered");
}

