# mk/fuzz.mk: libFuzzer harnesses (clang-14) for every entry point that
# computes on untrusted input (docs/RELIABILITY.md, its item on untrusted input).
#
#   make fuzz         each target for FUZZ_RUNS_<target> executions (fixed
#                     count, fixed seed), corpus kept in build/fuzz/corpus/
#   make fuzz-smoke   (part of make test) replay every regression input in
#                     tests/fuzz/regress/<target>/ and every seed in
#                     tests/fuzz/corpus/<target>/, then a short bounded run of
#                     each target (FUZZ_SMOKE_RUNS executions, at most
#                     FUZZ_SMOKE_SECONDS seconds)
#
# Targets (harness in tests/fuzz/):
#   homography  zcal_homography_estimate on arbitrary points     (double, float)
#   calib       zcal_calib_init/add_view/solve on arbitrary data (double, float)
#   blob        zcal_blob_read (and zcal_blob_write) on any bytes (double, float)
#   store       zcal_store_load on any flash image, then zcal_store_save on it,
#               whole or with the power cut (double, float)
#   sequence    random sequences of session calls, each checked against a
#               shadow session (double, float)
#   workspace   session calls on a workspace overwritten between calls
#               (double, float)
#   pose        zcal_pose_planar/points and zcal_undistort_points on arbitrary
#               and synthetic views (double, float)
#   umap        the new camera, the undistortion map and the streaming remap
#               on arbitrary cameras and sizes (double, float)
#   corners     zc::parse_corners from host_tools/corners.cpp    (C++)
#
# Every harness and the library under it are built with ASan + UBSan +
# float-divide-by-zero + float-cast-overflow, all fatal. A crash is saved as
# build/fuzz/artifacts/<target>-<precision>-crash-<sha1>; once triaged it is
# copied into tests/fuzz/regress/<target>/ so that make test replays it.

FUZZ_CC    ?= clang-14
FUZZ_CXX   ?= clang++-14
FUZZ_DIR   := $(BUILD)/fuzz
FUZZ_SAN   := -fsanitize=address,undefined,float-divide-by-zero,float-cast-overflow \
              -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_CFLAGS := -std=c99 -g -O1 -ffp-contract=off -Wall -Wextra -Werror $(FUZZ_SAN) -Iinclude -Isrc
FUZZ_CXXFLAGS := -std=c++17 -g -O1 -Wall -Wextra -Werror $(FUZZ_SAN) -Ihost_tools

FUZZ_C_TARGETS := homography calib blob store sequence workspace pose umap
FUZZ_TARGETS   := $(FUZZ_C_TARGETS) corners
# Binaries: one per C target and precision, plus the C++ parser.
FUZZ_BINS := $(foreach t,$(FUZZ_C_TARGETS),$(FUZZ_DIR)/bin/$(t)-f64 $(FUZZ_DIR)/bin/$(t)-f32) \
             $(FUZZ_DIR)/bin/corners-host

# Executions per binary for `make fuzz` (about a minute each on one core;
# the session targets sequence and workspace run about 500 a second, so their
# million takes about half an hour each), and the smoke run's bounds.
FUZZ_RUNS_homography ?= 300000
FUZZ_RUNS_calib      ?= 30000
FUZZ_RUNS_blob       ?= 2000000
FUZZ_RUNS_store      ?= 1000000
FUZZ_RUNS_sequence   ?= 1000000
FUZZ_RUNS_workspace  ?= 1000000
FUZZ_RUNS_corners    ?= 500000
FUZZ_RUNS_pose       ?= 100000
FUZZ_RUNS_umap       ?= 100000
FUZZ_SEED            ?= 1
FUZZ_SMOKE_RUNS      ?= 3000
FUZZ_SMOKE_SECONDS   ?= 8
# Inputs longer than this are not generated (they add nothing but time).
FUZZ_MAXLEN_homography := 4096
FUZZ_MAXLEN_calib      := 8192
FUZZ_MAXLEN_blob       := 512
FUZZ_MAXLEN_store      := 2052
FUZZ_MAXLEN_sequence   := 4096
FUZZ_MAXLEN_workspace  := 4096
FUZZ_MAXLEN_corners    := 4096
FUZZ_MAXLEN_pose       := 4096
FUZZ_MAXLEN_umap       := 1024
FUZZ_OPTS = -seed=$(FUZZ_SEED) -timeout=20 -rss_limit_mb=2048 -print_final_stats=1

# target name of a binary path: build/fuzz/bin/calib-f32 -> calib
fuzz_target = $(firstword $(subst -, ,$(notdir $(1))))

FUZZ_OBJ64 := $(patsubst src/%.c,$(FUZZ_DIR)/obj/f64/%.o,$(LIB_SRCS))
FUZZ_OBJ32 := $(patsubst src/%.c,$(FUZZ_DIR)/obj/f32/%.o,$(LIB_SRCS))
# Only pattern rules mention them: keep make from deleting them as intermediates.
.SECONDARY: $(FUZZ_OBJ64) $(FUZZ_OBJ32)

$(FUZZ_DIR)/obj/f64/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c $< -o $@
$(FUZZ_DIR)/obj/f32/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -DZCAL_REAL_FLOAT -c $< -o $@

# The harnesses' reference rotation comes from the unit tests' tests/support/synth.c.
$(FUZZ_DIR)/bin/%-f64: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_common.h tests/support/synth.c tests/support/synth.h $(FUZZ_OBJ64)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Itests/support -fsanitize=fuzzer $< tests/support/synth.c $(FUZZ_OBJ64) -lm -o $@
$(FUZZ_DIR)/bin/%-f32: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_common.h tests/support/synth.c tests/support/synth.h $(FUZZ_OBJ32)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Itests/support -fsanitize=fuzzer -DZCAL_REAL_FLOAT $< tests/support/synth.c $(FUZZ_OBJ32) -lm -o $@
# The store harness runs the store on the unit tests' simulated NOR flash
# (tests/support/simflash.c).
FUZZ_STORE_DEPS := tests/fuzz/fuzz_common.h tests/support/simflash.c tests/support/simflash.h tests/support/synth.c tests/support/synth.h
$(FUZZ_DIR)/bin/store-f64: tests/fuzz/fuzz_store.c $(FUZZ_STORE_DEPS) $(FUZZ_OBJ64)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Itests/support -fsanitize=fuzzer $< tests/support/simflash.c tests/support/synth.c $(FUZZ_OBJ64) -lm -o $@
$(FUZZ_DIR)/bin/store-f32: tests/fuzz/fuzz_store.c $(FUZZ_STORE_DEPS) $(FUZZ_OBJ32)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Itests/support -fsanitize=fuzzer -DZCAL_REAL_FLOAT $< tests/support/simflash.c tests/support/synth.c $(FUZZ_OBJ32) -lm -o $@
# The session harnesses (sharing tests/fuzz/fuzz_session.h) spend their time
# in the library's arithmetic. Comparison tracing there (trace-cmp, which
# steers the fuzzer through parsers and magic values) made them 2.8 times
# slower (188 -> 531 executions a second, sequence-f64) for comparisons of
# reals it cannot steer, so their library objects are built without it; the
# harness keeps it, and coverage feedback stays on everywhere.
FUZZ_NC_FLAGS := -fsanitize=fuzzer-no-link -fno-sanitize-coverage=trace-cmp
FUZZ_NCOBJ64 := $(patsubst src/%.c,$(FUZZ_DIR)/obj-nc/f64/%.o,$(LIB_SRCS))
FUZZ_NCOBJ32 := $(patsubst src/%.c,$(FUZZ_DIR)/obj-nc/f32/%.o,$(LIB_SRCS))
.SECONDARY: $(FUZZ_NCOBJ64) $(FUZZ_NCOBJ32)
$(FUZZ_DIR)/obj-nc/f64/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_NC_FLAGS) -c $< -o $@
$(FUZZ_DIR)/obj-nc/f32/%.o: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_NC_FLAGS) -DZCAL_REAL_FLOAT -c $< -o $@
FUZZ_SESSION_DEPS := tests/fuzz/fuzz_session.h tests/fuzz/fuzz_common.h tests/support/synth.c tests/support/synth.h
FUZZ_SESSION64 := $(FUZZ_DIR)/bin/sequence-f64 $(FUZZ_DIR)/bin/workspace-f64
FUZZ_SESSION32 := $(FUZZ_DIR)/bin/sequence-f32 $(FUZZ_DIR)/bin/workspace-f32
$(FUZZ_SESSION64): $(FUZZ_DIR)/bin/%-f64: tests/fuzz/fuzz_%.c $(FUZZ_SESSION_DEPS) $(FUZZ_NCOBJ64)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Itests/support -fsanitize=fuzzer $< tests/support/synth.c $(FUZZ_NCOBJ64) -lm -o $@
$(FUZZ_SESSION32): $(FUZZ_DIR)/bin/%-f32: tests/fuzz/fuzz_%.c $(FUZZ_SESSION_DEPS) $(FUZZ_NCOBJ32)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Itests/support -fsanitize=fuzzer -DZCAL_REAL_FLOAT $< tests/support/synth.c $(FUZZ_NCOBJ32) -lm -o $@
$(FUZZ_DIR)/bin/corners-host: tests/fuzz/fuzz_corners.cpp host_tools/corners.cpp host_tools/corners.hpp
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(FUZZ_CXXFLAGS) -fsanitize=fuzzer tests/fuzz/fuzz_corners.cpp host_tools/corners.cpp -o $@

.PHONY: fuzz fuzz-smoke fuzz-build fuzz-replay
fuzz-build: $(FUZZ_BINS)

# Replay: a binary given files runs each once and fails on the first crash.
# Regression inputs run one by one, so that every failing one is named.
fuzz-replay: $(FUZZ_BINS)
	@mkdir -p $(FUZZ_DIR)/logs/replay
	@fail=0; for b in $(FUZZ_BINS); do \
	  name=$$(basename $$b); t=$${name%%-*}; \
	  seeds=$$(find tests/fuzz/corpus/$$t -type f 2>/dev/null | sort); \
	  regs=$$(find tests/fuzz/regress/$$t -type f ! -name '*.md' 2>/dev/null | sort); \
	  bad=0; \
	  for r in $$regs; do \
	    log=$(FUZZ_DIR)/logs/replay/$$name-$$(basename $$r).log; \
	    if ! $$b $$r >$$log 2>&1; then \
	      echo "  FAIL  fuzz replay $$name: $$r"; \
	      grep -E 'violation|ERROR: |runtime error|SUMMARY' $$log | head -4 | sed 's/^/        /'; bad=1; \
	    fi; \
	  done; \
	  if [ -n "$$seeds" ] && ! $$b $$seeds >$(FUZZ_DIR)/logs/replay/$$name-seeds.log 2>&1; then \
	    echo "  FAIL  fuzz replay $$name: a seed (log $(FUZZ_DIR)/logs/replay/$$name-seeds.log)"; \
	    grep -E 'Running:|violation|ERROR: |runtime error' $(FUZZ_DIR)/logs/replay/$$name-seeds.log | tail -3 | sed 's/^/        /'; bad=1; \
	  fi; \
	  [ $$bad = 0 ] && echo "  PASS  fuzz replay $$name: $$(echo $$regs | wc -w) regression inputs, $$(echo $$seeds | wc -w) seeds"; \
	  [ $$bad = 0 ] || fail=1; \
	done; [ $$fail = 0 ]

# One bounded libFuzzer run per binary, from a fresh copy of the seeds (the
# committed corpus is never written). $(1) = runs ("" = FUZZ_RUNS_<target>),
# $(2) = seconds (0 = no limit), $(3) = corpus root, $(4) = extra options,
# $(5) = name of the log directory under build/fuzz/logs/.
# With -fork=1 -ignore_crashes=1 (the long run) libFuzzer goes on after a
# crash and the count of crashes comes from its last status line; without
# (the smoke) the first crash ends the run.
define fuzz_run_all
	@mkdir -p $(FUZZ_DIR)/artifacts $(FUZZ_DIR)/logs/$(5)
	@fail=0; for b in $(FUZZ_BINS); do \
	  name=$$(basename $$b); t=$${name%%-*}; \
	  case $$t in \
	    homography) runs=$(FUZZ_RUNS_homography); ml=$(FUZZ_MAXLEN_homography);; \
	    calib)      runs=$(FUZZ_RUNS_calib);      ml=$(FUZZ_MAXLEN_calib);; \
	    blob)       runs=$(FUZZ_RUNS_blob);       ml=$(FUZZ_MAXLEN_blob);; \
	    store)      runs=$(FUZZ_RUNS_store);      ml=$(FUZZ_MAXLEN_store);; \
	    sequence)   runs=$(FUZZ_RUNS_sequence);   ml=$(FUZZ_MAXLEN_sequence);; \
	    workspace)  runs=$(FUZZ_RUNS_workspace);  ml=$(FUZZ_MAXLEN_workspace);; \
	    pose)       runs=$(FUZZ_RUNS_pose);       ml=$(FUZZ_MAXLEN_pose);; \
	    umap)       runs=$(FUZZ_RUNS_umap);       ml=$(FUZZ_MAXLEN_umap);; \
	    *)          runs=$(FUZZ_RUNS_corners);    ml=$(FUZZ_MAXLEN_corners);; \
	  esac; \
	  [ -n "$(1)" ] && runs=$(1); \
	  corpus=$(3)/$$name; mkdir -p $$corpus; \
	  [ -d tests/fuzz/corpus/$$t ] && cp -n tests/fuzz/corpus/$$t/* $$corpus/ 2>/dev/null; \
	  log=$(FUZZ_DIR)/logs/$(5)/$$name.log; \
	  start=$$(date +%s); \
	  $$b $(FUZZ_OPTS) $(4) -runs=$$runs -max_total_time=$(2) -max_len=$$ml \
	      -artifact_prefix=$(FUZZ_DIR)/artifacts/$$name- $$corpus >$$log 2>&1; rc=$$?; \
	  secs=$$(( $$(date +%s) - start )); \
	  execs=$$(sed -n 's/^stat::number_of_executed_units: *//p' $$log | tail -1); \
	  [ -n "$$execs" ] || execs=$$(grep -o '^#[0-9]*' $$log | tail -1 | tr -d '#'); \
	  crashes=$$(grep -o 'oom/timeout/crash: [0-9]*/[0-9]*/[0-9]*' $$log | tail -1 | sed 's|.*/||'); \
	  [ -n "$$crashes" ] || crashes=0; \
	  [ $$rc = 0 ] || [ $$crashes != 0 ] || crashes=1; \
	  cov=$$(grep -o 'cov: [0-9]*' $$log | tail -1); \
	  if [ $$crashes = 0 ]; then \
	    echo "  PASS  fuzz $$name: $$execs executions in $${secs}s, $$cov, corpus $$(ls $$corpus | wc -l)"; \
	  else \
	    echo "  FAIL  fuzz $$name: $$crashes crash(es) in $$execs executions, $${secs}s (log $$log):"; \
	    grep -E 'violation|ERROR: AddressSanitizer|runtime error|ERROR: libFuzzer' $$log | sed 's/==[0-9]*==//' | sort | uniq -c | sort -rn | head -6 | sed 's/^/        /'; \
	    echo "        inputs: $(FUZZ_DIR)/artifacts/$$name-*; triage, then copy into tests/fuzz/regress/$$t/"; fail=1; \
	  fi; \
	done; [ $$fail = 0 ]
endef

# The smoke starts from the seeds each time, so it is reproducible.
.PHONY: fuzz-short fuzz-campaign
fuzz-smoke: fuzz-replay fuzz-short
fuzz-short: $(FUZZ_BINS)
	@rm -rf $(FUZZ_DIR)/smoke
	$(call fuzz_run_all,$(FUZZ_SMOKE_RUNS),$(FUZZ_SMOKE_SECONDS),$(FUZZ_DIR)/smoke,,smoke)

# The long run keeps its corpus between runs (build/fuzz/corpus/<binary>),
# goes on after crashes, and then replays the regression inputs.
FUZZ_CAMPAIGN_OPTS ?= -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1
fuzz-campaign: $(FUZZ_BINS)
	$(call fuzz_run_all,,0,$(FUZZ_DIR)/corpus,$(FUZZ_CAMPAIGN_OPTS),campaign)
fuzz: $(FUZZ_BINS)
	@st=0; $(MAKE) --no-print-directory fuzz-campaign || st=1; \
	$(MAKE) --no-print-directory fuzz-replay || st=1; exit $$st

TEST_SUITES += fuzz-smoke
