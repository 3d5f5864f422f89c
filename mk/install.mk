# Installing zcal, and the test of every way a project gets it.
# Included by the top-level Makefile (after LIB64, LIB32 are set).
#
#   make install [PREFIX=/usr/local] [DESTDIR=]   headers into $(PREFIX)/include,
#                  libzcal.a and libzcal_f32.a into $(PREFIX)/lib, zcal.pc and
#                  zcal_f32.pc into $(PREFIX)/lib/pkgconfig
#   make uninstall [PREFIX=...] [DESTDIR=]        removes exactly those files
#   make consumer-test  a program built and run against add_subdirectory, the
#                  installed CMake package and pkg-config, natively, and
#                  add_subdirectory cross-built for the Cortex-M4F
#                  (tests/consumer/run.sh), in $(BUILD)/consumer/
#
# The version is the first line of VERSION (CMakeLists.txt reads it too); the
# pkg-config files come from cmake/zcal.pc.in, the template CMake's install uses.

PREFIX       ?= /usr/local
LIBDIR       ?= $(PREFIX)/lib
INCLUDEDIR   ?= $(PREFIX)/include
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
INSTALL      ?= install
ZCAL_VERSION := $(shell sed -n 1p VERSION)
ZCAL_PUBLIC_HDRS := $(sort $(wildcard include/*.h))

# Directories under $(PREFIX) are written relative to ${prefix} in the .pc
# files (pkgconf --define-prefix can then move them).
pc_rel = $(patsubst $(PREFIX)/%,$${prefix}/%,$(1))
# $(call pc_file,name,precision,cflags) on standard output.
pc_file = sed -e 's|@PC_PREFIX@|$(PREFIX)|' -e 's|@PC_LIBDIR@|$(call pc_rel,$(LIBDIR))|' \
              -e 's|@PC_INCLUDEDIR@|$(call pc_rel,$(INCLUDEDIR))|' -e 's|@PC_NAME@|$(1)|g' \
              -e 's|@PC_PRECISION@|$(2)|' -e 's|@PC_VERSION@|$(ZCAL_VERSION)|' \
              -e 's|@PC_CFLAGS@|$(3)|' -e 's|@PC_LIBS@| -lm|' cmake/zcal.pc.in

.PHONY: install uninstall consumer-test
install: $(LIB64) $(LIB32) cmake/zcal.pc.in VERSION
	@test -n "$(ZCAL_VERSION)" || { echo "install: VERSION is empty" >&2; exit 1; }
	$(INSTALL) -d "$(DESTDIR)$(INCLUDEDIR)" "$(DESTDIR)$(LIBDIR)" "$(DESTDIR)$(PKGCONFIGDIR)"
	$(INSTALL) -m 644 $(ZCAL_PUBLIC_HDRS) "$(DESTDIR)$(INCLUDEDIR)/"
	$(INSTALL) -m 644 $(LIB64) $(LIB32) "$(DESTDIR)$(LIBDIR)/"
	$(call pc_file,zcal,double,) >"$(DESTDIR)$(PKGCONFIGDIR)/zcal.pc"
	$(call pc_file,zcal_f32,single, -DZCAL_REAL_FLOAT) >"$(DESTDIR)$(PKGCONFIGDIR)/zcal_f32.pc"
	@echo "install: zcal $(ZCAL_VERSION) in $(DESTDIR)$(PREFIX): $(words $(ZCAL_PUBLIC_HDRS)) headers, 2 libraries, 2 pkg-config files"

uninstall:
	for f in $(notdir $(ZCAL_PUBLIC_HDRS)); do rm -f "$(DESTDIR)$(INCLUDEDIR)/$$f"; done
	rm -f "$(DESTDIR)$(LIBDIR)/$(notdir $(LIB64))" "$(DESTDIR)$(LIBDIR)/$(notdir $(LIB32))" \
	      "$(DESTDIR)$(PKGCONFIGDIR)/zcal.pc" "$(DESTDIR)$(PKGCONFIGDIR)/zcal_f32.pc"

consumer-test: $(LIB64) $(LIB32)
	@BUILD='$(BUILD)' CC='$(CC)' MAKE='$(MAKE)' NPROC='$(NPROC)' tests/consumer/run.sh

TEST_SUITES += consumer-test
