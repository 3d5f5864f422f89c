# mk/check.mk: the unit suite under sanitizers and valgrind, and cppcheck + MISRA.
#
#   make test-asan      library + every tests/test_*.c built with ASan + UBSan
#                       (-fno-sanitize-recover=all) into build/asan/, both
#                       precisions, and run
#   make test-valgrind  the normal build's test executables (both precisions)
#                       under valgrind --error-exitcode=1 --leak-check=full
#   make cppcheck       cppcheck (warning, style, performance, portability)
#                       with the MISRA C:2012 addon over src/ and include/, for
#                       the double and the float configuration and the
#                       smallest one (float, ZCAL_MIN_DEFS); any finding
#                       not in tests/misra/suppressions.txt fails. Each
#                       suppression is explained in tests/misra/deviations.md.
#
# Included by the top-level Makefile after its own variables (LIB_SRCS,
# TEST_SRCS, TEST_CFLAGS, WARN, ...), which this file reuses.

.PHONY: test-asan test-valgrind cppcheck

# ---- ASan + UBSan ------------------------------------------------------------
ASAN_DIR    := $(BUILD)/asan
ASAN_FLAGS  := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
ASAN_OBJ64  := $(patsubst src/%.c,$(ASAN_DIR)/obj/f64/%.o,$(LIB_SRCS))
ASAN_OBJ32  := $(patsubst src/%.c,$(ASAN_DIR)/obj/f32/%.o,$(LIB_SRCS))
ASAN_LIB64  := $(ASAN_DIR)/libzcal.a
ASAN_LIB32  := $(ASAN_DIR)/libzcal_f32.a
# The directory names become the log names of scripts/run_tests.sh
# (build/test-logs/asan-f64-test_x.log), apart from the plain unit run's.
ASAN_BINS64 := $(addprefix $(ASAN_DIR)/tests/asan-f64/,$(TEST_NAMES))
ASAN_BINS32 := $(addprefix $(ASAN_DIR)/tests/asan-f32/,$(TEST_NAMES))
# Leaks fail the run too (LeakSanitizer is part of ASan on x86-64 Linux).
ASAN_ENV    := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
               UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

$(ASAN_DIR)/obj/f64/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(LIB_CFLAGS) $(ASAN_FLAGS) -c $< -o $@
$(ASAN_DIR)/obj/f32/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(LIB_CFLAGS) $(ASAN_FLAGS) -DZCAL_REAL_FLOAT -c $< -o $@
$(ASAN_LIB64): $(ASAN_OBJ64)
	@rm -f $@
	$(AR) rcs $@ $^
$(ASAN_LIB32): $(ASAN_OBJ32)
	@rm -f $@
	$(AR) rcs $@ $^

ASAN_SUP64 := $(patsubst tests/support/%.c,$(ASAN_DIR)/support-f64/%.o,$(TEST_SUPPORT))
ASAN_SUP32 := $(patsubst tests/support/%.c,$(ASAN_DIR)/support-f32/%.o,$(TEST_SUPPORT))
$(ASAN_DIR)/support-f64/%.o: tests/support/%.c $(TEST_SUPPORT_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(ASAN_FLAGS) -c $< -o $@
$(ASAN_DIR)/support-f32/%.o: tests/support/%.c $(TEST_SUPPORT_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(ASAN_FLAGS) -DZCAL_REAL_FLOAT -c $< -o $@

.SECONDARY: $(ASAN_SUP64) $(ASAN_SUP32)

$(ASAN_DIR)/tests/asan-f64/%: tests/%.c $(ASAN_SUP64) $(TEST_SUPPORT_HDRS) $(ASAN_LIB64)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(ASAN_FLAGS) $< $(ASAN_SUP64) $(ASAN_LIB64) $(TEST_LIBS) -o $@
$(ASAN_DIR)/tests/asan-f32/%: tests/%.c $(ASAN_SUP32) $(TEST_SUPPORT_HDRS) $(ASAN_LIB32)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(ASAN_FLAGS) -DZCAL_REAL_FLOAT $< $(ASAN_SUP32) $(ASAN_LIB32) $(TEST_LIBS) -o $@

# The blob test once more with -fshort-enums, library and test alike: the
# enum layout of arm-none-eabi (AAPCS). The public enums are int-sized on
# every ABI now (their *_FORCE_INT32 members, 82c0782); this build keeps the
# blob reader honest if that ever changes (a reader that converted a stored
# u32 to a one-byte enum before checking it accepted 0x80000005 as model 5).
SHORT_ENUM_BINS := $(ASAN_DIR)/tests/asan-short-enums-f64/test_blob $(ASAN_DIR)/tests/asan-short-enums-f32/test_blob
# The golden calibration (tests/support/golden.c) is built with it, the same way.
$(ASAN_DIR)/tests/asan-short-enums-f64/test_blob: tests/test_blob.c tests/support/golden.c tests/support/golden.h $(LIB_SRCS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(ASAN_FLAGS) -fshort-enums $< tests/support/golden.c $(LIB_SRCS) $(TEST_LIBS) -o $@
$(ASAN_DIR)/tests/asan-short-enums-f32/test_blob: tests/test_blob.c tests/support/golden.c tests/support/golden.h $(LIB_SRCS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(ASAN_FLAGS) -fshort-enums -DZCAL_REAL_FLOAT $< tests/support/golden.c $(LIB_SRCS) $(TEST_LIBS) -o $@

test-asan: $(ASAN_BINS64) $(ASAN_BINS32) $(SHORT_ENUM_BINS)
	@echo "test-asan: ASan + UBSan (-fno-sanitize-recover=all), double and float (+ test_blob with -fshort-enums)"
	@env $(ASAN_ENV) ZCAL_TEST_JOBS=$(NPROC) scripts/run_tests.sh $(ASAN_BINS64) $(ASAN_BINS32) $(SHORT_ENUM_BINS)

# ---- valgrind ----------------------------------------------------------------
# The normal (-O2 -g) test executables, both precisions, one after the other.
# ZCAL_TEST_QUICK=1 lets a test skip a case that takes seconds natively (and
# minutes under valgrind); the plain and ASan runs still cover it.
VALGRIND       ?= valgrind
VALGRIND_FLAGS := --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect,possible \
                  --quiet

# VALGRIND_JOBS executables at a time (valgrind itself is single-threaded).
VALGRIND_JOBS ?= 2
VALGRIND_RUN  := $(BUILD)/valgrind/run-one.sh

$(VALGRIND_RUN): mk/check.mk
	@mkdir -p $(@D)
	@printf '%s\n' '#!/bin/sh' \
	  '# one test executable under valgrind: prints PASS/FAIL, log in $(BUILD)/test-logs' \
	  't=$$1; log=$(BUILD)/test-logs/valgrind-$$(basename $$(dirname $$t))-$$(basename $$t).log' \
	  'start=$$(date +%s)' \
	  'if ZCAL_TEST_QUICK=1 $(VALGRIND) $(VALGRIND_FLAGS) $$t >$$log 2>&1; then' \
	  '  printf "  PASS  valgrind %-40s (%ss)\n" $$t $$(( $$(date +%s) - start ))' \
	  'else' \
	  '  printf "  FAIL  valgrind %-40s\n" $$t; grep -E "^==[0-9]+== [A-Z].*|FAILED|^==[0-9]+==    (at|by) " $$log | head -20 | sed "s/^/        /"; exit 1' \
	  'fi' >$@
	@chmod +x $@

test-valgrind: $(TEST_BINS64) $(TEST_BINS32) $(VALGRIND_RUN)
	@mkdir -p $(BUILD)/test-logs
	@echo "test-valgrind: $(words $(TEST_BINS64) $(TEST_BINS32)) executables under valgrind, $(VALGRIND_JOBS) at a time"
	@n=$(words $(TEST_BINS64) $(TEST_BINS32)); sum=$(BUILD)/valgrind/summary.txt; \
	printf '%s\n' $(TEST_BINS64) $(TEST_BINS32) | xargs -n1 -P$(VALGRIND_JOBS) $(VALGRIND_RUN) >$$sum; \
	cat $$sum; fails=$$(grep -c '^  FAIL' $$sum); \
	echo "valgrind: $$((n - fails))/$$n executables clean"; [ $$fails = 0 ]

# ---- cppcheck + MISRA C:2012 -------------------------------------------------
# Rule texts are not shipped with cppcheck: findings carry the rule number
# (misra-c2012-R.N); tests/misra/deviations.md gives each suppressed rule a
# one-line summary of our own, the place and the reason.
CPPCHECK       ?= cppcheck
MISRA_DIR      := tests/misra
CPPCHECK_OUT   := $(BUILD)/cppcheck
# cppcheck does not read the system headers; the <float.h> values the
# library's #if checks need are given here (IEEE-754 binary32 / binary64).
CPPCHECK_STDC  := -DFLT_RADIX=2 -DFLT_MANT_DIG=24 -DFLT_MAX_EXP=128 -DDBL_MANT_DIG=53 -DDBL_MAX_EXP=1024
CPPCHECK_FLAGS := --std=c99 --language=c --enable=warning,style,performance,portability \
                  --addon=misra --error-exitcode=1 --quiet \
                  --suppressions-list=$(MISRA_DIR)/suppressions.txt \
                  --template='{file}:{line}: {severity}: {id}: {message}' \
                  -Iinclude -Isrc $(CPPCHECK_STDC)

# The build directory starts empty each run: cppcheck 2.10's cached results
# of an older tree gave false MISRA 5.6 / 8.5 findings in the header.
cppcheck: $(LIB_SRCS) $(LIB_HDRS) $(MISRA_DIR)/suppressions.txt
	@rm -rf $(CPPCHECK_OUT)
	@mkdir -p $(CPPCHECK_OUT)/f64 $(CPPCHECK_OUT)/f32 $(CPPCHECK_OUT)/min
	@fail=0; \
	for cfg in f64 f32 min; do \
	  def=-DZCAL_REAL_DOUBLE; [ $$cfg = f32 ] && def=-DZCAL_REAL_FLOAT; \
	  [ $$cfg = min ] && def="-DZCAL_REAL_FLOAT $(ZCAL_MIN_DEFS)"; \
	  if ! $(CPPCHECK) $(CPPCHECK_FLAGS) $$def --cppcheck-build-dir=$(CPPCHECK_OUT)/$$cfg \
	       $(LIB_SRCS) >$(CPPCHECK_OUT)/$$cfg.log 2>&1; then fail=1; fi; \
	  if [ -s $(CPPCHECK_OUT)/$$cfg.log ]; then fail=1; fi; \
	  echo "cppcheck ($$cfg): $$(wc -l <$(CPPCHECK_OUT)/$$cfg.log) line(s) of findings outside tests/misra/suppressions.txt"; \
	  sed 's/^/        /' $(CPPCHECK_OUT)/$$cfg.log; \
	done; [ $$fail = 0 ]

TEST_SUITES += test-asan test-valgrind cppcheck

# ---- the smallest configuration ----------------------------------------------
# make test-minimal: the library and the unit tests that reach an optional
# stage, built with ZCAL_MIN_DEFS (Makefile: every ZCAL_WITH_* knob 0, no
# assertions, no status sentences), both precisions, so that the compiled-out
# paths are compiled and tested: a test that needs a missing stage checks for
# ZCAL_ERR_NOT_BUILT or skips, visibly (ZT_NEEDS, tests/support/ztest.h).
# The tests see the knobs (not -DNDEBUG: their own checks stay on).
MIN_DIR     := $(BUILD)/minimal
MIN_TESTS   := test_status test_contract test_homography test_calib test_robust test_session_rules \
               test_nonfinite test_zhang
MIN_TFLAGS  := $(filter-out -DNDEBUG,$(ZCAL_MIN_DEFS))
MIN_OBJ64   := $(patsubst src/%.c,$(MIN_DIR)/obj/f64/%.o,$(LIB_SRCS))
MIN_OBJ32   := $(patsubst src/%.c,$(MIN_DIR)/obj/f32/%.o,$(LIB_SRCS))
MIN_LIB64   := $(MIN_DIR)/libzcal.a
MIN_LIB32   := $(MIN_DIR)/libzcal_f32.a
MIN_SUP64   := $(patsubst tests/support/%.c,$(MIN_DIR)/support-f64/%.o,$(TEST_SUPPORT))
MIN_SUP32   := $(patsubst tests/support/%.c,$(MIN_DIR)/support-f32/%.o,$(TEST_SUPPORT))
MIN_BINS64  := $(addprefix $(MIN_DIR)/tests/min-f64/,$(MIN_TESTS))
MIN_BINS32  := $(addprefix $(MIN_DIR)/tests/min-f32/,$(MIN_TESTS))
.SECONDARY: $(MIN_SUP64) $(MIN_SUP32)

$(MIN_DIR)/obj/f64/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(LIB_CFLAGS) $(ZCAL_MIN_DEFS) -c $< -o $@
$(MIN_DIR)/obj/f32/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(LIB_CFLAGS) $(ZCAL_MIN_DEFS) -DZCAL_REAL_FLOAT -c $< -o $@
$(MIN_LIB64): $(MIN_OBJ64)
	@rm -f $@
	$(AR) rcs $@ $^
$(MIN_LIB32): $(MIN_OBJ32)
	@rm -f $@
	$(AR) rcs $@ $^
$(MIN_DIR)/support-f64/%.o: tests/support/%.c $(TEST_SUPPORT_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(MIN_TFLAGS) -c $< -o $@
$(MIN_DIR)/support-f32/%.o: tests/support/%.c $(TEST_SUPPORT_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(MIN_TFLAGS) -DZCAL_REAL_FLOAT -c $< -o $@
$(MIN_DIR)/tests/min-f64/%: tests/%.c $(MIN_SUP64) $(TEST_SUPPORT_HDRS) $(MIN_LIB64)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(MIN_TFLAGS) $< $(MIN_SUP64) $(MIN_LIB64) $(TEST_LIBS) -o $@
$(MIN_DIR)/tests/min-f32/%: tests/%.c $(MIN_SUP32) $(TEST_SUPPORT_HDRS) $(MIN_LIB32)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(MIN_TFLAGS) -DZCAL_REAL_FLOAT $< $(MIN_SUP32) $(MIN_LIB32) $(TEST_LIBS) -o $@

.PHONY: test-minimal
test-minimal: $(MIN_BINS64) $(MIN_BINS32)
	@echo "test-minimal: $(ZCAL_MIN_DEFS): $(MIN_TESTS), double and float"
	@ZCAL_TEST_JOBS=$(NPROC) scripts/run_tests.sh $(MIN_BINS64) $(MIN_BINS32)

TEST_SUITES += test-minimal
