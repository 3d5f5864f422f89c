# mk/stress.mk: the stress test (random hard problems against the reference
# minimum of OpenCV, tests/stress/). Included by the top-level Makefile after
# mk/host.mk.
#
#   make stress-smoke   bounded run, part of make test (STRESS_SMOKE_N problems)
#   make stress         the full run (STRESS_N problems, default 1200, and the
#                       shallow family): build/stress/full/report.md and *.tsv
#
# Every problem is made by tests/stress/gen.cpp from its index and a seed, so
# both precisions (and both targets) see the same problems.

STRESS_DIR     := $(BUILD)/stress
STRESS_N       ?= 1200
STRESS_SMOKE_N ?= 150
STRESS_SEED    ?= 1
# The smoke run takes a different seed from the full run, so the two are
# independent samples of the same family.
STRESS_SMOKE_SEED ?= 7
STRESS_CXXFLAGS := -std=c++17 $(OPT) -Wall -Wextra -Werror -Wshadow -Iinclude -Ihost_tools -Itests/stress \
                   -isystem /usr/include/opencv4 $(EXTRA_CXXFLAGS)
STRESS_HOST    := host_tools/synth.cpp host_tools/corners.cpp host_tools/calib_zcal.cpp host_tools/viewcheck.cpp
STRESS_SRCS    := tests/stress/stress.cpp tests/stress/gen.cpp $(STRESS_HOST)
STRESS_DEPS    := $(STRESS_SRCS) $(wildcard tests/stress/*.hpp) $(wildcard host_tools/*.hpp) $(LIB_HDRS)

$(STRESS_DIR)/stress: $(STRESS_DEPS) $(LIB64)
	@mkdir -p $(@D)
	$(CXX) $(STRESS_CXXFLAGS) $(STRESS_SRCS) $(LIB64) -lopencv_calib3d -lopencv_imgproc -lopencv_core -lpthread -lm -o $@
$(STRESS_DIR)/stress-f32: $(STRESS_DEPS) $(LIB32)
	@mkdir -p $(@D)
	$(CXX) $(STRESS_CXXFLAGS) -DZCAL_REAL_FLOAT -DZCAL_STRESS_NO_OPENCV $(STRESS_SRCS) $(LIB32) -lpthread -lm -o $@
$(STRESS_DIR)/stress-report: tests/stress/report.cpp include/zcal.h include/zcal_config.h
	@mkdir -p $(@D)
	$(CXX) -std=c++17 $(OPT) -Wall -Wextra -Werror -Iinclude $< -o $@

STRESS_BINS := $(STRESS_DIR)/stress $(STRESS_DIR)/stress-f32 $(STRESS_DIR)/stress-report

.PHONY: stress stress-smoke stress-build
stress-build: $(STRESS_BINS)

TEST_SUITES += stress-smoke
stress-smoke: $(STRESS_BINS)
	@tests/stress/run.sh $(STRESS_DIR)/smoke $(STRESS_SMOKE_N) $(STRESS_SMOKE_SEED) $(STRESS_DIR)

stress:
	@scripts/deps.sh core host
	@$(MAKE) --no-print-directory stress-build
	@tests/stress/run.sh $(STRESS_DIR)/full $(STRESS_N) $(STRESS_SEED) $(STRESS_DIR) full
