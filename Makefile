# zcal: fixed-memory Zhang camera calibration in C99.
#
#   make            build/libzcal.a (double) and build/libzcal_f32.a (float)
#   make test       install what is missing (apt), then every test suite
#   make demo       install what is missing, calibrate OpenCV's sample images
#   make deps       install everything (apt), nothing else
#   make install    headers, both libraries, zcal.pc, zcal_f32.pc (PREFIX, DESTDIR)
#   make clean
#
# Parts live in mk/*.mk (host tools, Cortex-M target, fuzzing, benchmarks,
# install); each adds its suites to TEST_SUITES. CMake projects use
# CMakeLists.txt instead (add_subdirectory or find_package; docs/FIRMWARE.md).

.DEFAULT_GOAL := all
.SUFFIXES:
.DELETE_ON_ERROR:

BUILD   ?= build
ifeq ($(origin CC),default)
CC      := gcc
endif
AR      ?= ar
OPT     ?= -O2 -g

# The library's flags: strict C99, warnings are errors, no implicit
# double<->float traffic. -ffp-contract=off keeps results identical to the
# target builds (no fused multiply-add unless written).
WARN    := -std=c99 -pedantic -Wall -Wextra -Werror -Wdouble-promotion -Wfloat-conversion \
           -Wshadow -Wvla -Wstrict-prototypes -Wmissing-prototypes -Wundef -Wcast-qual
LIB_CFLAGS := $(WARN) -ffp-contract=off $(OPT) -Iinclude -Isrc $(EXTRA_CFLAGS)

# The smallest configuration zcal offers (include/zcal_config.h): every
# optional stage compiled out, no assertions, status names without their
# sentences. Built by the host suite test-minimal (mk/check.mk) and for the
# Cortex-M footprint (mk/target.mk).
ZCAL_MIN_DEFS := -DNDEBUG -DZCAL_STATUS_MESSAGES=0 -DZCAL_WITH_ROBUST=0 -DZCAL_WITH_HOMOGRAPHY_ML=0 \
                 -DZCAL_WITH_RADIAL_START=0 -DZCAL_WITH_FOCAL_SEARCH=0

LIB_SRCS := $(sort $(wildcard src/*.c))
LIB_HDRS := $(wildcard include/*.h src/*.h)
OBJ64    := $(patsubst src/%.c,$(BUILD)/obj/f64/%.o,$(LIB_SRCS))
OBJ32    := $(patsubst src/%.c,$(BUILD)/obj/f32/%.o,$(LIB_SRCS))
LIB64    := $(BUILD)/libzcal.a
LIB32    := $(BUILD)/libzcal_f32.a

.PHONY: all lib test test-all test-rest test-unit deps clean demo
all: lib
lib: $(LIB64) $(LIB32)

$(BUILD)/obj/f64/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(LIB_CFLAGS) -c $< -o $@
$(BUILD)/obj/f32/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(LIB_CFLAGS) -DZCAL_REAL_FLOAT -c $< -o $@
$(LIB64): $(OBJ64)
	@rm -f $@
	$(AR) rcs $@ $^
$(LIB32): $(OBJ32)
	@rm -f $@
	$(AR) rcs $@ $^

# ---- unit tests (CMocka), one executable per module and precision ----------
TEST_SRCS    := $(sort $(wildcard tests/test_*.c))
TEST_SUPPORT := $(sort $(wildcard tests/support/*.c))
TEST_NAMES   := $(patsubst tests/%.c,%,$(TEST_SRCS))
TEST_BINS64  := $(addprefix $(BUILD)/tests/f64/,$(TEST_NAMES))
TEST_BINS32  := $(addprefix $(BUILD)/tests/f32/,$(TEST_NAMES))
TEST_CFLAGS  := -std=c99 -Wall -Wextra -Werror -Wno-float-conversion \
                -ffp-contract=off $(OPT) -Iinclude -Isrc -Itests -Itests/support -D_POSIX_C_SOURCE=200809L
TEST_LIBS    := -lcmocka -lm

# The support code (synthetic scenes, helpers) is compiled once per precision.
TEST_SUPPORT_HDRS := $(wildcard tests/support/*.h)
TEST_SUP64 := $(patsubst tests/support/%.c,$(BUILD)/tests/support-f64/%.o,$(TEST_SUPPORT))
TEST_SUP32 := $(patsubst tests/support/%.c,$(BUILD)/tests/support-f32/%.o,$(TEST_SUPPORT))
$(BUILD)/tests/support-f64/%.o: tests/support/%.c $(TEST_SUPPORT_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) -c $< -o $@
$(BUILD)/tests/support-f32/%.o: tests/support/%.c $(TEST_SUPPORT_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) -DZCAL_REAL_FLOAT -c $< -o $@

.SECONDARY: $(TEST_SUP64) $(TEST_SUP32)

$(BUILD)/tests/f64/%: tests/%.c $(TEST_SUP64) $(TEST_SUPPORT_HDRS) $(LIB64)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $< $(TEST_SUP64) $(LIB64) $(TEST_LIBS) -o $@
$(BUILD)/tests/f32/%: tests/%.c $(TEST_SUP32) $(TEST_SUPPORT_HDRS) $(LIB32)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) -DZCAL_REAL_FLOAT $< $(TEST_SUP32) $(LIB32) $(TEST_LIBS) -o $@

# The README's usage example, cut out of README.md and compiled as it stands.
$(BUILD)/readme/example.c: README.md
	@mkdir -p $(@D)
	sed -n '/<!-- example:begin -->/,/<!-- example:end -->/p' README.md | sed '/^<!--/d;/^```/d' > $@
	@test -s $@ || { echo "README.md has no example block" >&2; exit 1; }
$(BUILD)/readme/example: $(BUILD)/readme/example.c $(LIB64)
	$(CC) -std=c99 -pedantic -Wall -Wextra -Werror -Iinclude $< $(LIB64) -lm -o $@
$(BUILD)/readme/example_f32: $(BUILD)/readme/example.c $(LIB32)
	$(CC) -std=c99 -pedantic -Wall -Wextra -Werror -DZCAL_REAL_FLOAT -Iinclude $< $(LIB32) -lm -o $@

# The second one: using a calibration (pose, undistortion map, streaming remap).
$(BUILD)/readme/example2.c: README.md
	@mkdir -p $(@D)
	sed -n '/<!-- example2:begin -->/,/<!-- example2:end -->/p' README.md | sed '/^<!--/d;/^```/d' > $@
	@test -s $@ || { echo "README.md has no example2 block" >&2; exit 1; }
$(BUILD)/readme/example2: $(BUILD)/readme/example2.c $(LIB64)
	$(CC) -std=c99 -pedantic -Wall -Wextra -Werror -Iinclude $< $(LIB64) -lm -o $@
$(BUILD)/readme/example2_f32: $(BUILD)/readme/example2.c $(LIB32)
	$(CC) -std=c99 -pedantic -Wall -Wextra -Werror -DZCAL_REAL_FLOAT -Iinclude $< $(LIB32) -lm -o $@
README_EXAMPLES := $(BUILD)/readme/example $(BUILD)/readme/example_f32 $(BUILD)/readme/example2 $(BUILD)/readme/example2_f32

test-unit: $(TEST_BINS64) $(TEST_BINS32) $(README_EXAMPLES)
	@ZCAL_TEST_JOBS=$(NPROC) scripts/run_tests.sh $(TEST_BINS64) $(TEST_BINS32) $(README_EXAMPLES)

# Library hygiene: both compilers, -O0 and -O2, no allocator, no .data/.bss,
# no VLA, no recursion (call graph), no double in the float build's solver.
TEST_SUITES += lib-check
.PHONY: lib-check
lib-check:
	@ZCAL_MIN_DEFS='$(ZCAL_MIN_DEFS)' scripts/check_lib.sh

TEST_SUITES := test-unit $(TEST_SUITES)

-include mk/host.mk
-include mk/target.mk
-include mk/fuzz.mk
-include mk/bench.mk
-include mk/stress.mk
-include mk/check.mk
-include mk/install.mk

# test: deps first (serially), then every suite in parallel: as many jobs as
# the machine has cores unless the caller gave -j itself (make -j2 test).
NPROC := $(shell nproc 2>/dev/null || echo 2)
test: deps-test
	@start=$$(date +%s); j='$(if $(filter -j%,$(MAKEFLAGS)),,-j$(NPROC))'; \
	$(MAKE) --no-print-directory $$j test-unit && \
	$(MAKE) --no-print-directory $$j test-rest && \
	echo "make test: all suites passed in $$(( $$(date +%s) - start )) s ($(TEST_SUITES))"
# The unit tests alone first (the first verdict within a minute of a fresh
# clone), then the others together, the longest chain (the emulated targets)
# first.
TEST_ORDER := target-test test-valgrind test-asan host-test
test-rest: $(foreach s,$(TEST_ORDER),$(filter $(s),$(TEST_SUITES))) \
           $(filter-out test-unit $(TEST_ORDER),$(TEST_SUITES))
test-all: test-unit test-rest
	@echo "make test-all: suites $(TEST_SUITES)"

deps:
	@scripts/deps.sh all
deps-test:
	@scripts/deps.sh all

clean:
	rm -rf $(BUILD)
