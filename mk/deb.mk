# mk/deb.mk: the Debian package (included by the Makefile).
#
#   make deb        $(BUILD)/deb/jakabridge_$(VERSION)_ARCH.deb, built with
#                   dpkg-buildpackage and debian/ (debhelper 13) from the
#                   `make dist` tarball unpacked in $(BUILD)/deb, then
#                   checked with lintian (fails on errors; warnings shown).
#                   Installs the build tools first (install-deps --deb).
#                   DEB_BUILD_OPTIONS=nocheck skips the test suite there.
#   make deb-test   as root, on a Debian machine it may change: installs the
#                   package with apt-get, runs it, removes and purges it,
#                   and checks each step (scripts/deb-cycle)
#
# debian/changelog's version must be the Makefile's VERSION.

DEB_DIR := $(BUILD)/deb
DEB_ARCH = $(shell dpkg --print-architecture 2>/dev/null)
DEB_FILE = $(DEB_DIR)/jakabridge_$(VERSION)_$(DEB_ARCH).deb

.PHONY: deb deb-test

deb: dist
	@scripts/install-deps --deb
	@v=$$(dpkg-parsechangelog -S Version); [ "$$v" = "$(VERSION)" ] || { \
	    echo "deb: debian/changelog says $$v, the Makefile $(VERSION)" >&2; \
	    exit 1; }
	rm -rf $(DEB_DIR)
	mkdir -p $(DEB_DIR)
	tar -C $(DEB_DIR) -xzf $(DIST_TARBALL)
	cd $(DEB_DIR)/$(DIST_NAME) && dpkg-buildpackage -b --no-sign
	lintian --fail-on error $(DEB_DIR)/jakabridge_$(VERSION)_$(DEB_ARCH).changes
	@echo "deb: $(DEB_FILE)"

deb-test:
	@[ -f $(DEB_FILE) ] || { echo "deb-test: no $(DEB_FILE): make deb" >&2; exit 1; }
	scripts/deb-cycle $(DEB_FILE)
