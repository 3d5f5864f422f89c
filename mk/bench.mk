# mk/bench.mk: `make bench`: zcal against cv::calibrateCamera.
#
#   make bench              install what is missing (apt), fetch OpenCV's sample
#                           images, build, then bench/run.sh: synthetic sweep
#                           N = 5..400 views, the 13 real views, callgrind counts;
#                           writes bench/RESULTS.md and bench/time_vs_views.png
#                           (about 5 minutes; progress on stderr)
#   make bench BENCH_FULL=1 OpenCV at 400 views too (adds several minutes)
#   make bench-build        the two benchmark programs only
#
# Not part of make test: no timing is asserted anywhere. Included by the
# top-level Makefile after mk/host.mk (SAMPLES, ZCAL_CLI, OPT).

BENCH_DIR   := $(BUILD)/bench
BENCH_FULL  ?= 0
BENCH_SRCS  := $(sort $(wildcard bench/*.cpp))
# host_tools' own wrappers and synthesizer, compiled in (not rewritten).
BENCH_HOST  := calib_zcal calib_opencv synth corners viewcheck
BENCH_HDRS  := $(wildcard bench/*.hpp) $(wildcard host_tools/*.hpp) $(LIB_HDRS)
BENCH_CXXFLAGS := -std=c++17 $(OPT) -Wall -Wextra -Werror -Wshadow -Iinclude -Ihost_tools -Ibench \
                  -isystem /usr/include/opencv4 $(EXTRA_CXXFLAGS)
# Not position-independent: callgrind's instruction addresses are then the
# ones objdump prints, which the flop count relies on.
BENCH_LDFLAGS  := -no-pie
BENCH_LIBS     := -lopencv_calib3d -lopencv_imgproc -lopencv_imgcodecs -lopencv_core -lm

BENCH_OBJ64 := $(patsubst bench/%.cpp,$(BENCH_DIR)/obj/f64/%.o,$(BENCH_SRCS)) \
               $(patsubst %,$(BENCH_DIR)/obj/f64/host_%.o,$(BENCH_HOST))
BENCH_OBJ32 := $(patsubst bench/%.cpp,$(BENCH_DIR)/obj/f32/%.o,$(BENCH_SRCS)) \
               $(patsubst %,$(BENCH_DIR)/obj/f32/host_%.o,$(BENCH_HOST))

$(BENCH_DIR)/obj/f64/%.o: bench/%.cpp $(BENCH_HDRS)
	@mkdir -p $(@D)
	$(CXX) $(BENCH_CXXFLAGS) -c $< -o $@
$(BENCH_DIR)/obj/f32/%.o: bench/%.cpp $(BENCH_HDRS)
	@mkdir -p $(@D)
	$(CXX) $(BENCH_CXXFLAGS) -DZCAL_REAL_FLOAT -c $< -o $@
$(BENCH_DIR)/obj/f64/host_%.o: host_tools/%.cpp $(BENCH_HDRS)
	@mkdir -p $(@D)
	$(CXX) $(BENCH_CXXFLAGS) -c $< -o $@
$(BENCH_DIR)/obj/f32/host_%.o: host_tools/%.cpp $(BENCH_HDRS)
	@mkdir -p $(@D)
	$(CXX) $(BENCH_CXXFLAGS) -DZCAL_REAL_FLOAT -c $< -o $@

$(BENCH_DIR)/zcal-bench: $(BENCH_OBJ64) $(LIB64)
	$(CXX) $(BENCH_LDFLAGS) $(BENCH_OBJ64) $(LIB64) $(BENCH_LIBS) -o $@
$(BENCH_DIR)/zcal-bench-f32: $(BENCH_OBJ32) $(LIB32)
	$(CXX) $(BENCH_LDFLAGS) $(BENCH_OBJ32) $(LIB32) $(BENCH_LIBS) -o $@

.PHONY: bench bench-build
bench-build: $(BENCH_DIR)/zcal-bench $(BENCH_DIR)/zcal-bench-f32

# Like make demo: dependencies first (serially), then build, then measure.
bench:
	@scripts/deps.sh core host
	@scripts/fetch_samples.sh $(SAMPLES)
	@$(MAKE) --no-print-directory bench-build $(BUILD)/data/left.corners
	@BENCH_FULL=$(BENCH_FULL) BENCH_OPT='$(OPT)' bench/run.sh $(BUILD)
