# mk/soak.mk: the fault soak (soak/*.c, see soak/README.md).
#
#   make soak [SOAK_SECONDS=60] [SOAK_FLAGS=...]
#       the daemon against jaka-mock with faults injected, figures, PASS/FAIL
#   make valgrind [VALGRIND_SECONDS=60] [VALGRIND_SOAK_FLAGS=...]
#       the same scenario, slower paced, the daemon under valgrind; fails on
#       any valgrind error or definite/indirect leak
#
# Both build into $(BUILD) (make soak BUILD=build/x).

SOAK_SECONDS ?= 60
SOAK_FLAGS ?=
VALGRIND_SECONDS ?= 60
VALGRIND_SOAK_FLAGS ?=
SOAK_VALGRIND ?= valgrind
SOAK_VALGRIND_LOG = $(BUILD)/soak/valgrind.log
SOAK_VALGRIND_OPTS = --leak-check=full --show-leak-kinds=definite,indirect \
	--errors-for-leak-kinds=definite,indirect --error-exitcode=99 \
	--track-fds=no --log-file=$(SOAK_VALGRIND_LOG)

SOAK_BIN := $(BUILD)/soak/soak
SOAK_RUN = $(SOAK_BIN) --daemon $(BUILD)/jakabridged --mock $(BUILD)/jaka-mock

.PHONY: soak valgrind soak-bin

soak-bin: $(SOAK_BIN)

# One file per section (soak/soak_int.h); they compile with the project's
# flags ($(BUILD)/%.o: %.c) and link the tests' helper library.
SOAK_SRCS := soak/soak.c soak/options.c soak/run.c soak/hist.c soak/mbc.c \
	soak/readers.c soak/mailbox.c soak/slow.c soak/faults.c \
	soak/children.c soak/tls.c soak/resources.c soak/logs.c
SOAK_OBJS := $(SOAK_SRCS:%.c=$(BUILD)/%.o)

$(BUILD)/soak/%.o: CPPFLAGS += -Itests/lib

$(SOAK_BIN): $(SOAK_OBJS) $(LIBHARNESS) $(LIBJB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(LDFLAGS) -pthread -o $@ $^ $(LDLIBS) -lpthread

soak: $(BUILD)/jakabridged $(BUILD)/jaka-mock $(SOAK_BIN)
	$(SOAK_RUN) --seconds $(SOAK_SECONDS) $(SOAK_FLAGS)

# Under valgrind the daemon runs some 20-50 times slower: the clients pace
# themselves (15 ms between requests), faults come less often, and the
# latency, recovery, start and stop bounds are wider. RSS is not compared
# (valgrind's own memory grows); the leak check does that job.
valgrind: $(BUILD)/jakabridged $(BUILD)/jaka-mock $(SOAK_BIN)
	@command -v $(SOAK_VALGRIND) >/dev/null || \
	    { echo "valgrind: $(SOAK_VALGRIND) not found (apt-get install valgrind)"; exit 1; }
	@rm -f $(SOAK_VALGRIND_LOG)
	$(SOAK_RUN) --seconds $(VALGRIND_SECONDS) \
	    --daemon-wrapper "$(SOAK_VALGRIND) $(SOAK_VALGRIND_OPTS)" \
	    --valgrind-log $(SOAK_VALGRIND_LOG) \
	    --pace-ms 15 --gap-ms 1000,2500 --latency-ms 3000 \
	    --recover-ms 8000 --readback-ms 3000 --ready-ms 60000 \
	    --stop-ms 30000 --rss-tol-kb 1048576 --min-requests 3000 \
	    $(VALGRIND_SOAK_FLAGS)
