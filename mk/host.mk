# Host tools (C++17 + OpenCV 4.6 components, nlohmann-json, CLI11), their
# test suite, the sample corner files and `make demo`. Included by Makefile.
#
#   make host        build/zcal-cli (zcal in double) and build/zcal-cli-f32 (float)
#   make host-test   acceptance tests of the tools (part of make test)
#   make demo        OpenCV's left*.jpg: detect, calibrate, compare, pictures in build/demo/
#   make real-sets REAL_SETS=DIR   detect + calibrate on real image sets, today's defaults
#                    beside the previous ones: build/real-sets.md

ifeq ($(origin CXX),default)
CXX := g++
endif
# Debian's OpenCV components ship no opencv4.pc (only the umbrella
# libopencv-dev does), so the include path and the modules are named here.
# -isystem: the same path as -I, without warnings from OpenCV's headers.
# Line tables only (-g1): backtraces and gdb lines, without the full debug
# information that makes the CLI11/OpenCV-heavy sources compile a third slower.
HOST_OPT ?= $(filter-out -g,$(OPT)) -g1
HOST_CXXFLAGS := -std=c++17 $(HOST_OPT) -Wall -Wextra -Werror -Wshadow -MMD -MP \
                 -Iinclude -Ihost_tools -isystem /usr/include/opencv4 $(EXTRA_CXXFLAGS)
HOST_LIBS     := -lopencv_aruco -lopencv_calib3d -lopencv_imgproc -lopencv_imgcodecs -lopencv_core -lm

HOST_SRCS  := $(sort $(wildcard host_tools/*.cpp))
# The sources that see zcal_real are compiled for each precision; the others
# once, for both programs. When a shared object is built, its source's
# preprocessed text in the two precisions is compared: a source that starts
# to depend on the precision stops the build and names itself.
HOST_PREC_SRCS   := host_tools/calib_zcal.cpp host_tools/plots.cpp host_tools/pose.cpp host_tools/report.cpp \
                    host_tools/undistort.cpp
HOST_COMMON_SRCS := $(filter-out $(HOST_PREC_SRCS),$(HOST_SRCS))
HOST_OBJC  := $(patsubst host_tools/%.cpp,$(BUILD)/host/common/%.o,$(HOST_COMMON_SRCS))
HOST_OBJ64 := $(patsubst host_tools/%.cpp,$(BUILD)/host/f64/%.o,$(HOST_PREC_SRCS)) $(HOST_OBJC)
HOST_OBJ32 := $(patsubst host_tools/%.cpp,$(BUILD)/host/f32/%.o,$(HOST_PREC_SRCS)) $(HOST_OBJC)
HOST_CPPFLAGS_E := $(filter-out -MMD -MP,$(HOST_CXXFLAGS))
ZCAL_CLI   := $(BUILD)/zcal-cli
ZCAL_CLI32 := $(BUILD)/zcal-cli-f32

.PHONY: host host-test
host: $(ZCAL_CLI) $(ZCAL_CLI32)

$(BUILD)/host/common/%.o: host_tools/%.cpp
	@mkdir -p $(@D)
	@$(CXX) $(HOST_CPPFLAGS_E) -E $< -o $@.e64 && $(CXX) $(HOST_CPPFLAGS_E) -DZCAL_REAL_FLOAT -E $< -o $@.e32 && \
	  cmp -s $@.e64 $@.e32 || { echo "mk/host.mk: $< depends on the precision: add it to HOST_PREC_SRCS" >&2; \
	  rm -f $@.e64 $@.e32; exit 1; }
	@rm -f $@.e64 $@.e32
	$(CXX) $(HOST_CXXFLAGS) -c $< -o $@
$(BUILD)/host/f64/%.o: host_tools/%.cpp
	@mkdir -p $(@D)
	$(CXX) $(HOST_CXXFLAGS) -c $< -o $@
$(BUILD)/host/f32/%.o: host_tools/%.cpp
	@mkdir -p $(@D)
	$(CXX) $(HOST_CXXFLAGS) -DZCAL_REAL_FLOAT -c $< -o $@
$(ZCAL_CLI): $(HOST_OBJ64) $(LIB64)
	$(CXX) $(HOST_OBJ64) $(LIB64) $(HOST_LIBS) -o $@
$(ZCAL_CLI32): $(HOST_OBJ32) $(LIB32)
	$(CXX) $(HOST_OBJ32) $(LIB32) $(HOST_LIBS) -o $@

-include $(sort $(HOST_OBJ64:.o=.d) $(HOST_OBJ32:.o=.d))

# ---- sample corner files (OpenCV's left*/right*.jpg, 9x6 inner corners) ------
# build/data/left.corners is also the input of the Cortex-M end-to-end test.
# One stamp for the extraction, so that a parallel make does not run
# fetch_samples.sh twice at once (left and right) into the same folder.
SAMPLES       := $(BUILD)/data/opencv
SAMPLES_STAMP := $(BUILD)/data/.samples-extracted
$(SAMPLES_STAMP):
	@scripts/fetch_samples.sh $(SAMPLES)
	@touch $@
# Made again when detection changes (its sources, not every rebuild of the tool).
DETECT_SRCS := host_tools/detect.cpp host_tools/detect.hpp host_tools/viewcheck.cpp host_tools/viewcheck.hpp \
               host_tools/corners.cpp
$(BUILD)/data/%.corners: $(DETECT_SRCS) | $(ZCAL_CLI) $(SAMPLES_STAMP)
	$(ZCAL_CLI) detect --pattern 9x6 --quiet -o $@.tmp $(SAMPLES)/$*[0-9]*.jpg
	@mv $@.tmp $@
.PRECIOUS: $(BUILD)/data/%.corners

# ---- tests -------------------------------------------------------------------
HOST_TEST_BIN := $(BUILD)/host/tests
$(HOST_TEST_BIN)/test_corners: tests/host/test_corners.cpp tests/host/expect.hpp host_tools/corners.cpp host_tools/corners.hpp
	@mkdir -p $(@D)
	$(CXX) -std=c++17 $(OPT) -Wall -Wextra -Werror -Ihost_tools tests/host/test_corners.cpp host_tools/corners.cpp -o $@
$(HOST_TEST_BIN)/test_viewcheck: tests/host/test_viewcheck.cpp tests/host/expect.hpp host_tools/viewcheck.cpp host_tools/viewcheck.hpp host_tools/corners.hpp
	@mkdir -p $(@D)
	$(CXX) -std=c++17 $(OPT) -Wall -Wextra -Werror -Wshadow -Ihost_tools tests/host/test_viewcheck.cpp host_tools/viewcheck.cpp -o $@
$(HOST_TEST_BIN)/check_results: tests/host/check_results.cpp
	@mkdir -p $(@D)
	$(CXX) -std=c++17 $(OPT) -Wall -Wextra -Werror tests/host/check_results.cpp -o $@
# The calls that use a calibration (pose, undistortion, map, remap) against
# OpenCV: one program per precision, on the library of that precision.
$(HOST_TEST_BIN)/check_use: tests/host/check_use.cpp $(LIB64)
	@mkdir -p $(@D)
	$(CXX) $(HOST_CXXFLAGS) $< $(LIB64) $(HOST_LIBS) -o $@
$(HOST_TEST_BIN)/check_use_f32: tests/host/check_use.cpp $(LIB32)
	@mkdir -p $(@D)
	$(CXX) $(HOST_CXXFLAGS) -DZCAL_REAL_FLOAT $< $(LIB32) $(HOST_LIBS) -o $@
-include $(HOST_TEST_BIN)/check_use.d $(HOST_TEST_BIN)/check_use_f32.d

# Synthetic camera images of a ChArUco board and a chessboard, with their truth
# (tests/host/charuco.sh): the tool's ChArUco and corner-file code, OpenCV's aruco.
RENDER_BOARD_SRCS := tests/host/render_board.cpp host_tools/charuco.cpp host_tools/corners.cpp
$(HOST_TEST_BIN)/render_board: $(RENDER_BOARD_SRCS) host_tools/charuco.hpp host_tools/corners.hpp
	@mkdir -p $(@D)
	$(CXX) $(filter-out -MMD -MP,$(HOST_CXXFLAGS)) $(RENDER_BOARD_SRCS) $(HOST_LIBS) -o $@

TEST_SUITES += host-test
host-test: $(ZCAL_CLI) $(ZCAL_CLI32) $(HOST_TEST_BIN)/test_corners $(HOST_TEST_BIN)/test_viewcheck $(HOST_TEST_BIN)/check_results \
           $(HOST_TEST_BIN)/check_use $(HOST_TEST_BIN)/check_use_f32 $(HOST_TEST_BIN)/render_board \
           $(BUILD)/data/left.corners $(BUILD)/data/right.corners
	@tests/host/run.sh $(BUILD)

# ---- real image sets (optional; not part of make test) ----------------------
# Detection and calibration on two public wide-angle sets and on OpenCV's
# samples, today's detect defaults beside the previous ones:
# build/real-sets.md (docs/CLI.md shows it, abridged). REAL_SETS=DIR holds
# udacity_lane/images/*.jpg (Udacity CarND-Advanced-Lane-Lines, camera_cal/)
# and udacity_gopro/images/*.jpg (Udacity CarND-Camera-Calibration,
# calibration_wide/), both MIT-licensed on GitHub.
.PHONY: real-sets
real-sets: $(ZCAL_CLI) $(SAMPLES_STAMP)
	@[ -n "$(REAL_SETS)" ] || { echo "make real-sets REAL_SETS=DIR (DIR/udacity_lane/images, DIR/udacity_gopro/images)" >&2; exit 2; }
	@scripts/real_sets.sh $(BUILD) $(REAL_SETS) $(BUILD)/real-sets.md

# ---- demo --------------------------------------------------------------------
# On a fresh machine: install what is missing, extract the sample images,
# build, then detect / calibrate / compare (scripts/demo.sh).
demo:
	@scripts/deps.sh core host
	@scripts/fetch_samples.sh $(SAMPLES)
	@$(MAKE) --no-print-directory host
	@scripts/demo.sh $(BUILD)
