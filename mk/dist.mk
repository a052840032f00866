# mk/dist.mk: `make dist`, the release tarball (included by the Makefile).
#
#   make dist     $(BUILD)/jakabridge-$(VERSION).tar.gz: the tracked files
#                 (scripts/dist-files) under jakabridge-$(VERSION)/, for a
#                 machine without git: unpack, then make run / make test /
#                 make deb as in the README
#
# Owner, group and order are fixed, so that the same tree gives the same
# list of members.

DIST_NAME := jakabridge-$(VERSION)
DIST_TARBALL := $(BUILD)/$(DIST_NAME).tar.gz

.PHONY: dist

dist:
	@mkdir -p $(BUILD)
	@scripts/dist-files >$(BUILD)/dist-files.txt
	@# Every file named must exist: a deleted tracked file is an error.
	@while read -r f; do [ -e "$$f" ] || { \
	    echo "dist: $$f is tracked but missing" >&2; exit 1; }; \
	    done <$(BUILD)/dist-files.txt
	$(Q)tar --create --gzip --file=$(DIST_TARBALL).tmp --sort=name \
	    --owner=0 --group=0 --numeric-owner \
	    --transform='s|^|$(DIST_NAME)/|' --files-from=$(BUILD)/dist-files.txt
	@mv -f $(DIST_TARBALL).tmp $(DIST_TARBALL)
	@echo "dist: $(DIST_TARBALL) ($$(wc -l <$(BUILD)/dist-files.txt) files)"
