# Cortex-M targets: the library cross-built, its unit tests and an
# end-to-end calibration run under QEMU, and the footprint figures.
# Included by the top-level Makefile (after LIB_SRCS, WARN, LIB64 are set).
#
#   make target          library for each target (-Os), hygiene checks, size report
#   make target-test     + unit tests and the end-to-end run on each board, figures
#   make callgraph-check recursion check of the host library at -O0
#
# Targets (name: CPU, precision, QEMU board):
#   m4f: Cortex-M4F, float, hard FPU (fpv4-sp-d16)    mps2-an386
#   m7:  Cortex-M7, double, hard FPU (fpv5-d16)        mps2-an500
#   m0p: Cortex-M0+ (ARMv6-M), float, soft float       microbit (a Cortex-M0, 16 KiB RAM)
#
# Start-up, linker scripts, the CMocka-compatible runner, the QEMU runner
# and the tools live in tests/target/ (see tests/target/README.md).

ARM_CC    ?= arm-none-eabi-gcc
ARM_SIZE  ?= arm-none-eabi-size
ARM_NM    ?= arm-none-eabi-nm
ARM_AR    ?= arm-none-eabi-ar
ARM_OBJDUMP ?= arm-none-eabi-objdump
QEMU_ARM  ?= qemu-system-arm
HOST_CC   ?= $(CC)
TGT       := $(BUILD)/target
TT        := tests/target
# The guest's environment for the unit tests: ZCAL_TEST_QUICK skips the
# multi-second host cases (n = ZCAL_MAX_POINTS_PER_VIEW homography: minutes
# under emulation), visibly (SKIPPED); the host runs cover them.
TGT_GUEST_ENV ?= ZCAL_TEST_QUICK=1
# Seconds before a QEMU run counts as a hang. The longest program (the
# Cortex-M0+ build's test_calib, about 140 G emulated instructions) took 210 s
# with the other suites and two fuzzers sharing the 2 cores, and passed 300 s
# under heavier load: a hang is endless, so the bound leaves room for a
# loaded CI machine.
TGT_TIMEOUT ?= 600
# Unit-test programs of one target run this many at a time (the M0+ ones
# are a long serial chain otherwise).
TGT_JOBS ?= 2
# Real corner data for the end-to-end run (made by mk/host.mk from OpenCV's
# sample images). Override to try other data: make target-test E2E_CORNERS=...
E2E_CORNERS ?= $(BUILD)/data/left.corners

TARGETS := m4f m7 m0p

m4f_CPU   := -mthumb -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16
m4f_PREC  := -DZCAL_REAL_FLOAT
m4f_BOARD := mps2-an386
m4f_LD    := $(TT)/mps2.ld
m4f_TDEFS :=
m4f_DESC  := Cortex-M4F, float, FPv4-SP hard float (mps2-an386)
m4f_E2E   :=

m7_CPU    := -mthumb -mcpu=cortex-m7 -mfloat-abi=hard -mfpu=fpv5-d16
m7_PREC   :=
m7_BOARD  := mps2-an500
m7_LD     := $(TT)/mps2.ld
m7_TDEFS  :=
m7_DESC   := Cortex-M7, double, FPv5-D16 hard float (mps2-an500)
m7_E2E    :=

m0p_CPU   := -mthumb -mcpu=cortex-m0plus -mfloat-abi=soft
m0p_PREC  := -DZCAL_REAL_FLOAT
m0p_BOARD := microbit
m0p_LD    := $(TT)/microbit.ld
m0p_TDEFS := -DZCAL_TEST_SMALL
m0p_DESC  := Cortex-M0+ (ARMv6-M), float, soft float (microbit, 16 KiB RAM)
# 16 KiB of RAM: the end-to-end run uses a grid session (board points not
# stored, half the workspace), a smaller stack and a small heap (only the C
# library's FILE structures; its printf has no float support, and it checks
# that the heap does not grow while zcal runs). The stack is 3456 B: the
# results grew by their valid radius and flags (two zcal_result and the blob
# buffer), and 3584 B no longer fit beside them; the run's painted
# high-water mark stays far below (about 2 KiB, see the report).
m0p_E2E   := -DE2E_USE_GRID
m0p_E2E_LDFLAGS := -Wl,--defsym=zt_stack_size_override=3456 -Wl,--defsym=zt_min_heap_override=448

# Where each unit-test program runs: the first board of <target>_FIT whose
# RAM holds it (tests/target/tools/link_fit.sh). The Cortex-M0+ build's
# programs that do not fit the microbit's 16 KiB run on QEMU's lm3s6965evb
# with -cpu cortex-m0 (an ARMv6-M core model with 64 KiB of SRAM), the same
# objects; the run names each one so moved, and any that fits no board.
m4f_FIT := $(m4f_BOARD)=$(m4f_LD)
m7_FIT  := $(m7_BOARD)=$(m7_LD)
m0p_FIT := $(m0p_BOARD)=$(m0p_LD) lm3s6965evb+cortex-m0=$(TT)/lm3s6965.ld

# The library exactly as firmware would build it: -Os, strict warnings as
# errors, -ffp-contract=off (same rounding as the host), one section per
# function so the firmware's --gc-sections keeps only what it calls.
# -fno-math-errno: zcal never reads errno, and sqrtf then compiles to the
# FPU's vsqrt instead of a call through newlib's errno wrapper (the same
# correctly rounded result). -fstack-usage and -fcallgraph-info give each
# object's frames and calls.
TGT_LIB_CFLAGS = $(WARN) -ffp-contract=off -fno-math-errno -Os -g -ffunction-sections -fdata-sections \
                 -fstack-usage -fcallgraph-info=su -Iinclude -Isrc
# The unit tests: the host's own test flags (TEST_CFLAGS of the Makefile),
# with -Os instead of the host's optimisation and the target's cmocka.h.
TGT_TEST_CFLAGS = $(filter-out -O% -g,$(TEST_CFLAGS)) -Os -g -ffunction-sections -fdata-sections \
                  -I$(TT)/cmocka -I$(TT)
# newlib-nano with semihosting; the unit tests print with %g/%e, so they get
# nano's float printf (-u _printf_float); the end-to-end program formats
# its reals itself (nano's float printf mallocs, and the 16 KiB board has
# no room for it).
TGT_LDFLAGS = -nostartfiles --specs=nano.specs --specs=rdimon.specs -L$(TT) -Wl,--gc-sections
TGT_TEST_LDFLAGS = $(TGT_LDFLAGS) -u _printf_float
TGT_RT_HDRS := $(TT)/rt.h $(TT)/cmocka/cmocka.h
# Public entry points: every function declared in the public headers.
# ($(tgt_lp) is a literal "(": make would count a bare one as a paren.)
tgt_lp := (
TGT_PUBLIC = $(shell grep -h -E '^[A-Za-z].*[ *]zcal_[a-z0-9_]+[$(tgt_lp)]' include/*.h | \
                     sed 's/^.*[ *]\(zcal_[a-z0-9_]*\)[$(tgt_lp)].*$$/\1/' | sort -u)

# Keep every public function in the end-to-end image (-u), called or not,
# so that the disassembly bound covers them all.
tgt_comma := ,
TGT_KEEP_PUBLIC = $(foreach f,$(TGT_PUBLIC),-Wl$(tgt_comma)-u$(tgt_comma)$(f))

# The library's one use of function pointers: the store's flash callbacks
# (zcal_store.h). Both stack checks allow indirect calls in these files'
# functions and nowhere else; a store entry point's figure is the library's
# frames plus the deepest of the caller's callbacks.
TGT_INDIRECT_SRCS := src/store.c

TGT_TEST_NAMES := $(patsubst tests/%.c,%,$(sort $(wildcard tests/test_*.c)))
TGT_SUPPORT    := $(sort $(wildcard tests/support/*.c))

.PHONY: target target-test target-report callgraph-check target-deps
TEST_SUITES += target-test callgraph-check

# Cross toolchain and QEMU (and the host tools that make the corner file),
# installed through apt when missing; a no-op otherwise. Order-only
# prerequisite of everything that runs them.
target-deps:
	@scripts/deps.sh host target

# The smallest configuration (ZCAL_MIN_DEFS, Makefile): every optional stage
# compiled out, ZCAL_ASSERT compiled out, status names without the English
# sentences.
TGT_MIN_DEFS := $(ZCAL_MIN_DEFS)

# ---- per-target rules ------------------------------------------------------
define TGT_RULES
$(1)_OBJS   := $$(patsubst src/%.c,$(TGT)/$(1)/lib/%.o,$(LIB_SRCS))
$(1)_LIB    := $(TGT)/$(1)/libzcal.a
$(1)_RT     := $(TGT)/$(1)/rt/startup.o $(TGT)/$(1)/rt/rt.o
$(1)_CMOCKA := $(TGT)/$(1)/rt/cmocka.o
$(1)_TOBJS  := $$(addprefix $(TGT)/$(1)/tests/,$$(addsuffix .o,$(TGT_TEST_NAMES))) $$(patsubst tests/support/%.c,$(TGT)/$(1)/tests/support/%.o,$(TGT_SUPPORT))
.SECONDARY: $$($(1)_TOBJS)
$(1)_TESTS  := $$(addprefix $(TGT)/$(1)/tests/,$$(addsuffix .elf,$(TGT_TEST_NAMES)))

$(TGT)/$(1)/lib/%.o: src/%.c $(LIB_HDRS) mk/target.mk | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) $(TGT_LIB_CFLAGS) -c $$< -o $$@
$$($(1)_LIB): $$($(1)_OBJS)
	@rm -f $$@
	$(ARM_AR) rcs $$@ $$^

$(TGT)/$(1)/rt/startup.o: $(TT)/startup.S | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) -c $$< -o $$@
$(TGT)/$(1)/rt/%.o: $(TT)/%.c $(TGT_RT_HDRS) mk/target.mk | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) -std=c99 -Wall -Wextra -Werror -Os -g -I$(TT) -DZT_ENV='"$(TGT_GUEST_ENV)"' -c $$< -o $$@
$(TGT)/$(1)/rt/cmocka.o: $(TT)/cmocka/cmocka.c $(TT)/cmocka/cmocka.h | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) -std=c99 -Wall -Wextra -Werror -Os -g -I$(TT)/cmocka -c $$< -o $$@

# The same objects in the smallest configuration zcal offers (TGT_MIN_DEFS),
# for the size figure only: what a release firmware build would carry.
$(1)_MIN_OBJS := $$(patsubst src/%.c,$(TGT)/$(1)/lib-min/%.o,$(LIB_SRCS))
$(TGT)/$(1)/lib-min/%.o: src/%.c $(LIB_HDRS) mk/target.mk | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) $(TGT_LIB_CFLAGS) $(TGT_MIN_DEFS) -c $$< -o $$@
$(TGT)/$(1)/lib-check-min.txt: $$($(1)_MIN_OBJS) $(TT)/tools/libcheck.sh
	$(TT)/tools/libcheck.sh $(1) "$$($(1)_PREC)" $$($(1)_MIN_OBJS) > $$@.tmp || { cat $$@.tmp; rm -f $$@.tmp; exit 1; }
	@mv $$@.tmp $$@
	@grep TOTAL $$@ | sed 's/^/$(TGT_MIN_DEFS): /'

# Library hygiene on the target objects, and the size report.
$(TGT)/$(1)/lib-check.txt: $$($(1)_OBJS) $(TT)/tools/libcheck.sh
	$(TT)/tools/libcheck.sh $(1) "$$($(1)_PREC)" $$($(1)_OBJS) > $$@.tmp || { cat $$@.tmp; rm -f $$@.tmp; exit 1; }
	@mv $$@.tmp $$@
	@cat $$@
# Worst-case stack of every public entry point from the call graph (-Os).
$(TGT)/$(1)/stack-graph.txt: $$($(1)_OBJS) $(TT)/tools/stackgraph.awk include/zcal.h
	awk -f $(TT)/tools/stackgraph.awk -v entries="$$(TGT_PUBLIC)" -v indirect_ok="$(TGT_INDIRECT_SRCS)" $$(patsubst %.o,%.ci,$$($(1)_OBJS)) > $$@.tmp || { cat $$@.tmp; rm -f $$@.tmp; exit 1; }
	@mv $$@.tmp $$@

$(TGT)/$(1)/tests/%.o: tests/%.c $(wildcard tests/support/*.h) $(LIB_HDRS) $(TGT_RT_HDRS) | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) $$($(1)_TDEFS) $(TGT_TEST_CFLAGS) -c $$< -o $$@
$(TGT)/$(1)/tests/support/%.o: tests/support/%.c $(wildcard tests/support/*.h) $(LIB_HDRS) $(TGT_RT_HDRS) | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) $$($(1)_TDEFS) $(TGT_TEST_CFLAGS) -c $$< -o $$@
$(TGT)/$(1)/tests/%.elf: $(TGT)/$(1)/tests/%.o $$(patsubst tests/support/%.c,$(TGT)/$(1)/tests/support/%.o,$(TGT_SUPPORT)) $$($(1)_RT) $$($(1)_CMOCKA) $$($(1)_LIB) $(TT)/mps2.ld $(TT)/microbit.ld $(TT)/lm3s6965.ld $(TT)/sections.ld $(TT)/tools/link_fit.sh
	$(TT)/tools/link_fit.sh $$@ $$($(1)_FIT) -- $(ARM_CC) $$($(1)_CPU) $(TGT_TEST_LDFLAGS) -Wl,-Map=$$(@:.elf=.map) $$($(1)_RT) $$($(1)_CMOCKA) $$< $$(patsubst tests/support/%.c,$(TGT)/$(1)/tests/support/%.o,$(TGT_SUPPORT)) $$($(1)_LIB) -lm

# End-to-end calibration on the corner data, checked against the host
# double reference inside the guest.
$(TGT)/$(1)/e2e.elf: $(TT)/e2e/e2e_target.c $(TGT)/e2e/e2e_data.h $(TGT)/e2e/e2e_ref.h $$($(1)_RT) $$($(1)_LIB) $$($(1)_LD) $(TT)/sections.ld $(LIB_HDRS) $(TT)/rt.h $(TT)/ramflash.h
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) -std=c99 -Wall -Wextra -Werror -Wdouble-promotion -ffp-contract=off -Os -g \
	  -Iinclude -I$(TT) -I$(TGT)/e2e -DZT_BOARD='"$$($(1)_BOARD)"' $$($(1)_E2E) -c $$< -o $$(@:.elf=.o)
	$(ARM_CC) $$($(1)_CPU) $(TGT_LDFLAGS) $$($(1)_E2E_LDFLAGS) $$(TGT_KEEP_PUBLIC) -T$$($(1)_LD) -Wl,-Map=$$(@:.elf=.map) $$($(1)_RT) $$(@:.elf=.o) $$($(1)_LIB) -lm -o $$@
# Worst-case stack from the disassembly of the linked program: covers the
# libc, libm and libgcc routines the library calls. The assertion-failure
# exit (__assert_func, which prints and aborts) is not followed.
# Indirect calls are allowed in the functions of TGT_INDIRECT_SRCS' objects.
$(TGT)/$(1)/stack-elf.txt: $(TGT)/$(1)/e2e.elf $(TT)/tools/elfstack.awk
	ok=$$$$($(ARM_NM) --defined-only $(patsubst src/%.c,$(TGT)/$(1)/lib/%.o,$(TGT_INDIRECT_SRCS)) | awk '$$$$2 ~ /^[tT]$$$$/ {print $$$$3}' | tr '\n' ' '); \
	$(ARM_OBJDUMP) -d --no-show-raw-insn $$< | awk -f $(TT)/tools/elfstack.awk -v entries="$$(TGT_PUBLIC)" -v stop="__assert_func" -v indirect_ok="$$$$ok" > $$@.tmp || { cat $$@.tmp; rm -f $$@.tmp; exit 1; }
	@mv $$@.tmp $$@
$(TGT)/$(1)/desc.txt: mk/target.mk
	@mkdir -p $$(@D)
	@printf 'desc %s\nprec %s\n' "$$($(1)_DESC)" "$$(if $$($(1)_PREC),float,double)" > $$@

# The harness's own test: programs that must fail, each its own way.
$(TGT)/$(1)/selftest/selftest-%.elf: $(TT)/selftest/selftest.c $$($(1)_RT) $$($(1)_CMOCKA) $$($(1)_LD) $(TT)/sections.ld $(TGT_RT_HDRS)
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) -std=c99 -Wall -Wextra -Werror -Os -I$(TT)/cmocka -DZT_MODE=$$* -c $$< -o $$(@:.elf=.o)
	$(ARM_CC) $$($(1)_CPU) $(TGT_LDFLAGS) -T$$($(1)_LD) $$($(1)_RT) $$($(1)_CMOCKA) $$(@:.elf=.o) -o $$@
target-selftest-$(1): $$(foreach m,0 1 2 3 4 5 6,$(TGT)/$(1)/selftest/selftest-$$(m).elf)
	@$(TT)/tools/selftest.sh $$($(1)_BOARD) $(TGT)/$(1)/selftest

.PHONY: target-$(1) target-test-$(1) target-unit-$(1) target-e2e-$(1) target-selftest-$(1)
target-$(1): $(TGT)/$(1)/lib-check.txt $(TGT)/$(1)/lib-check-min.txt $(TGT)/$(1)/stack-graph.txt $(TGT)/$(1)/desc.txt

target-unit-$(1): target-$(1) $$($(1)_TESTS) $(TGT)/icount.so
	@ZT_JOBS=$(TGT_JOBS) ZT_ICOUNT_PLUGIN=$(TGT)/icount.so $(TT)/tools/run_all.sh $(1) $$($(1)_BOARD) $(TGT_TIMEOUT) $(TGT)/$(1)/unit-summary.txt $$($(1)_TESTS)

target-e2e-$(1): target-$(1) $(TGT)/$(1)/e2e.elf $(TGT)/$(1)/stack-elf.txt $(TGT)/icount.so
	@$(TT)/run.sh $$($(1)_BOARD) $(TGT)/$(1)/e2e.elf $(TGT)/$(1)/e2e.log $(TGT_TIMEOUT) \
	  -plugin $(TGT)/icount.so,out=$(TGT)/$(1)/e2e.icount,mark=$$$$($(ARM_NM) $(TGT)/$(1)/e2e.elf | awk '$$$$3 == "zt_mark" {print $$$$1}')
	@# Where the calibration's instructions go (between the 1st and 3rd marks).
	@$(ARM_NM) -n --defined-only $(TGT)/$(1)/e2e.elf > $(TGT)/$(1)/e2e.syms
	@timeout -k 5 $(TGT_TIMEOUT) $(QEMU_ARM) -M $$($(1)_BOARD) -nographic -monitor none \
	  -semihosting-config enable=on,target=native -kernel $(TGT)/$(1)/e2e.elf </dev/null >/dev/null 2>&1 \
	  -plugin $(TGT)/icount.so,out=$(TGT)/$(1)/e2e.prof.raw,mark=$$$$($(ARM_NM) $(TGT)/$(1)/e2e.elf | awk '$$$$3 == "zt_mark" {print $$$$1}'),profile=1-3
	@awk -f $(TT)/tools/profile.awk $(TGT)/$(1)/e2e.syms $(TGT)/$(1)/e2e.prof.raw > $(TGT)/$(1)/e2e.profile

target-test-$(1): target-selftest-$(1) target-unit-$(1) target-e2e-$(1)
endef
$(foreach t,$(TARGETS),$(eval $(call TGT_RULES,$(t))))

target: $(addprefix target-,$(TARGETS))

# The QEMU plugin that counts executed instructions (host shared object).
$(TGT)/icount.so: $(TT)/tools/icount.c
	@mkdir -p $(@D)
	$(HOST_CC) -std=c99 -Wall -Wextra -Werror -O2 -shared -fPIC $< -o $@

# ---- end-to-end data and host reference ------------------------------------
$(E2E_CORNERS): | target-deps
$(TGT)/e2e/e2e_data.h: $(E2E_CORNERS) $(TT)/tools/corners2c.awk
	@mkdir -p $(@D)
	awk -f $(TT)/tools/corners2c.awk $(E2E_CORNERS) > $@.tmp
	@mv $@.tmp $@
$(TGT)/e2e/e2e_ref: $(TT)/e2e/e2e_ref.c $(TGT)/e2e/e2e_data.h $(LIB64) $(LIB_HDRS)
	$(HOST_CC) -std=c99 -Wall -Wextra -Werror -ffp-contract=off -O2 -Iinclude -I$(TGT)/e2e $< $(LIB64) -lm -o $@
$(TGT)/e2e/e2e_ref.h: $(TGT)/e2e/e2e_ref
	$< > $@.tmp
	@mv $@.tmp $@

# ---- using the calibration: pose, undistortion map, remap of a frame -------
# On the boards with room for a 640x480 frame (and its two outputs): the
# Cortex-M4F and M7. The Cortex-M0+ runs the same calls in its unit tests.
USE_TARGETS := m4f m7
$(TGT)/use/use_ref: $(TT)/use/use_ref.c $(TT)/use/use_frame.h $(TGT)/e2e/e2e_data.h $(TGT)/e2e/e2e_ref.h $(LIB64) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(HOST_CC) -std=c99 -Wall -Wextra -Werror -ffp-contract=off -O2 -Iinclude -I$(TGT)/e2e -I$(TT)/use $< $(LIB64) -lm -o $@
$(TGT)/use/use_ref.h: $(TGT)/use/use_ref
	$< > $@.tmp
	@mv $@.tmp $@

define USE_RULES
$(TGT)/$(1)/use.elf: $(TT)/use/use_target.c $(TT)/use/use_frame.h $(TGT)/use/use_ref.h $(TGT)/e2e/e2e_data.h $(TGT)/e2e/e2e_ref.h $$($(1)_RT) $$($(1)_LIB) $$($(1)_LD) $(TT)/sections.ld $(LIB_HDRS) $(TT)/rt.h
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) -std=c99 -Wall -Wextra -Werror -Wdouble-promotion -ffp-contract=off -Os -g \
	  -Iinclude -I$(TT) -I$(TT)/use -I$(TGT)/e2e -I$(TGT)/use -DZT_BOARD='"$$($(1)_BOARD)"' -c $$< -o $$(@:.elf=.o)
	$(ARM_CC) $$($(1)_CPU) $(TGT_LDFLAGS) -T$$($(1)_LD) -Wl,-Map=$$(@:.elf=.map) $$($(1)_RT) $$(@:.elf=.o) $$($(1)_LIB) -lm -o $$@
.PHONY: target-use-$(1)
target-use-$(1): target-$(1) $(TGT)/$(1)/use.elf $(TGT)/icount.so
	@$(TT)/run.sh $$($(1)_BOARD) $(TGT)/$(1)/use.elf $(TGT)/$(1)/use.log $(TGT_TIMEOUT) \
	  -plugin $(TGT)/icount.so,out=$(TGT)/$(1)/use.icount,mark=$$$$($(ARM_NM) $(TGT)/$(1)/use.elf | awk '$$$$3 == "zt_mark" {print $$$$1}')
target-test-$(1): target-use-$(1)
endef
$(foreach t,$(USE_TARGETS),$(eval $(call USE_RULES,$(t))))

# ---- footprint of a firmware that calibrates ---------------------------------
# Four programs (tests/target/footprint/): calib_only (init, add_view,
# options_default, solve), calib_blob (+ blob from_result, write, read),
# calib_store (+ blob from_result, store save, load, into a NOR flash kept
# in RAM whose callbacks are the program's) and everything (calib_blob's
# program with every public function kept, -u),
# each linked with --gc-sections against the -Os library in several
# configurations:
#   default   the library as built above;
#   min       the smallest configuration (TGT_MIN_DEFS);
#   <KNOB>    the default with one knob of ZCAL_MIN_DEFS alone off, for the
#             bytes it saves (only the sources it can change are rebuilt:
#             those that name it, for NDEBUG those that assert; all of them
#             when a header other than zcal_config.h names it outside a
#             comment).
# Flash: the library's input sections in the link map (tools/mapsize.awk);
# RAM: the library's .data/.bss there plus the caller's session and
# workspace (nm -S; and the blob record, the flash image, the store's work
# buffer where the program has them); stack: the call-graph worst of the
# entry points the program calls (tools/stackgraph.awk, default and min;
# the store's callbacks are the caller's and count 0). calib_only,
# calib_blob and calib_store also run under QEMU (default and min) and
# check their result
# against the host reference, and fp_host.c runs the same calibration on the
# host in double against the smallest configuration (build/minimal, made by
# mk/check.mk), to compare with the default result without float rounding.
# All of it goes to footprint.txt, which tools/report.sh turns into the
# footprint table (make target-report).
FP_TARGETS := m4f
FP_PROGS   := calib_only calib_blob calib_store everything
FP_RUNS    := calib_only calib_blob calib_store
FP_KNOBS   := $(subst =0,,$(patsubst -D%,%,$(ZCAL_MIN_DEFS)))
FP_VARIANTS := default min $(FP_KNOBS)
FP_ENTRIES_calib_only := zcal_calib_init zcal_calib_add_view zcal_options_default zcal_calib_solve
FP_ENTRIES_calib_blob := $(FP_ENTRIES_calib_only) zcal_blob_from_result zcal_blob_write zcal_blob_read
FP_ENTRIES_calib_store := $(FP_ENTRIES_calib_only) zcal_blob_from_result zcal_store_save zcal_store_load
FP_ENTRIES_everything = $(TGT_PUBLIC)
# The knob's flag in ZCAL_MIN_DEFS; what its sources name.
fp_def   = $(filter -D$(1) -D$(1)=0,$(ZCAL_MIN_DEFS))
fp_regex = $(if $(filter NDEBUG,$(1)),NDEBUG|ZCAL_ASSERT|assert,$(1))
fp_hdr_uses = $(shell cat $(filter-out include/zcal_config.h,$(LIB_HDRS)) | \
                grep -v -E '^[[:space:]]*(\*|/\*|//)' | grep -c -w -E '$(fp_regex)')
fp_srcs  = $(if $(filter-out 0,$(fp_hdr_uses)),$(LIB_SRCS),$(shell grep -l -w -E '$(fp_regex)' $(LIB_SRCS)))

define FP_KNOB_RULES
$(1)_FP_$(2)_SRCS := $$(call fp_srcs,$(2))
$(1)_FP_$(2)_OBJS := $$(patsubst src/%.c,$(TGT)/$(1)/fp/$(2)/lib/%.o,$$($(1)_FP_$(2)_SRCS))
$(TGT)/$(1)/fp/$(2)/lib/%.o: src/%.c $(LIB_HDRS) mk/target.mk | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) $(TGT_LIB_CFLAGS) $(call fp_def,$(2)) -c $$< -o $$@
$(TGT)/$(1)/fp/$(2)/libzcal.a: $$($(1)_FP_$(2)_OBJS) $$($(1)_OBJS)
	@rm -f $$@
	$(ARM_AR) rcs $$@ $$($(1)_FP_$(2)_OBJS) $$(filter-out $$(patsubst src/%.c,$(TGT)/$(1)/lib/%.o,$$($(1)_FP_$(2)_SRCS)),$$($(1)_OBJS))
endef

define FP_RULES
$(TGT)/$(1)/fp/default/libzcal.a: $$($(1)_LIB)
	@mkdir -p $$(@D)
	cp $$< $$@
$(TGT)/$(1)/fp/min/libzcal.a: $$($(1)_MIN_OBJS)
	@mkdir -p $$(@D)
	@rm -f $$@
	$(ARM_AR) rcs $$@ $$^
$(TGT)/$(1)/fp/%.o: $(TT)/footprint/%.c $(TT)/footprint/footprint.h $(TT)/ramflash.h $(TGT)/e2e/e2e_data.h $(TGT)/e2e/e2e_ref.h $(LIB_HDRS) $(TT)/rt.h | target-deps
	@mkdir -p $$(@D)
	$(ARM_CC) $$($(1)_CPU) $$($(1)_PREC) -std=c99 -Wall -Wextra -Werror -Wdouble-promotion -ffp-contract=off -Os -g \
	  -Iinclude -I$(TT) -I$(TGT)/e2e -c $$< -o $$@
$(TGT)/$(1)/fp/%/calib_only.elf: $(TGT)/$(1)/fp/calib_only.o $(TGT)/$(1)/fp/%/libzcal.a $$($(1)_RT) $$($(1)_LD) $(TT)/sections.ld
	$(ARM_CC) $$($(1)_CPU) $(TGT_LDFLAGS) -T$$($(1)_LD) -Wl,-Map=$$(@:.elf=.map) $$($(1)_RT) $$< $$(@D)/libzcal.a -lm -o $$@
$(TGT)/$(1)/fp/%/calib_blob.elf: $(TGT)/$(1)/fp/calib_blob.o $(TGT)/$(1)/fp/%/libzcal.a $$($(1)_RT) $$($(1)_LD) $(TT)/sections.ld
	$(ARM_CC) $$($(1)_CPU) $(TGT_LDFLAGS) -T$$($(1)_LD) -Wl,-Map=$$(@:.elf=.map) $$($(1)_RT) $$< $$(@D)/libzcal.a -lm -o $$@
$(TGT)/$(1)/fp/%/calib_store.elf: $(TGT)/$(1)/fp/calib_store.o $(TGT)/$(1)/fp/%/libzcal.a $$($(1)_RT) $$($(1)_LD) $(TT)/sections.ld
	$(ARM_CC) $$($(1)_CPU) $(TGT_LDFLAGS) -T$$($(1)_LD) -Wl,-Map=$$(@:.elf=.map) $$($(1)_RT) $$< $$(@D)/libzcal.a -lm -o $$@
$(TGT)/$(1)/fp/%/everything.elf: $(TGT)/$(1)/fp/calib_blob.o $(TGT)/$(1)/fp/%/libzcal.a $$($(1)_RT) $$($(1)_LD) $(TT)/sections.ld
	$(ARM_CC) $$($(1)_CPU) $(TGT_LDFLAGS) $$(TGT_KEEP_PUBLIC) -T$$($(1)_LD) -Wl,-Map=$$(@:.elf=.map) $$($(1)_RT) $$< $$(@D)/libzcal.a -lm -o $$@
# The runs: exit 0 (result within the tolerances), instructions at the marks.
$(TGT)/$(1)/fp/%.log: $(TGT)/$(1)/fp/%.elf $(TGT)/icount.so
	@$(TT)/run.sh $$($(1)_BOARD) $$< $$@.tmp $(TGT_TIMEOUT) \
	  -plugin $(TGT)/icount.so,out=$$(@:.log=.icount),mark=$$$$($(ARM_NM) $$< | awk '$$$$3 == "zt_mark" {print $$$$1}')
	@mv $$@.tmp $$@
# Stack: the call-graph worst of each program's entry points.
$(TGT)/$(1)/fp/default/stack-%.txt: $$($(1)_OBJS) $(TT)/tools/stackgraph.awk include/zcal.h
	@mkdir -p $$(@D)
	awk -f $(TT)/tools/stackgraph.awk -v entries="$$(FP_ENTRIES_$$*)" -v indirect_ok="$(TGT_INDIRECT_SRCS)" $$($(1)_OBJS:.o=.ci) > $$@.tmp || { cat $$@.tmp; rm -f $$@.tmp; exit 1; }
	@mv $$@.tmp $$@
$(TGT)/$(1)/fp/min/stack-%.txt: $$($(1)_MIN_OBJS) $(TT)/tools/stackgraph.awk include/zcal.h
	@mkdir -p $$(@D)
	awk -f $(TT)/tools/stackgraph.awk -v entries="$$(FP_ENTRIES_$$*)" -v indirect_ok="$(TGT_INDIRECT_SRCS)" $$($(1)_MIN_OBJS:.o=.ci) > $$@.tmp || { cat $$@.tmp; rm -f $$@.tmp; exit 1; }
	@mv $$@.tmp $$@
$(1)_FP_FILES := $(TGT)/e2e/fp_host_min.txt \
                 $$(foreach v,$(FP_VARIANTS),$$(foreach p,$(FP_PROGS),$(TGT)/$(1)/fp/$$(v)/$$(p).elf)) \
                 $$(foreach v,default min,$$(foreach p,$(FP_PROGS),$(TGT)/$(1)/fp/$$(v)/stack-$$(p).txt)) \
                 $$(foreach v,default min,$$(foreach p,$(FP_RUNS),$(TGT)/$(1)/fp/$$(v)/$$(p).log))
$(TGT)/$(1)/footprint.txt: $$($(1)_FP_FILES) $(TT)/tools/footprint.sh $(TT)/tools/mapsize.awk
	ARM_NM=$(ARM_NM) $(TT)/tools/footprint.sh $(TGT)/$(1)/fp "$(FP_VARIANTS)" "$(FP_PROGS)" "$(TGT_MIN_DEFS)" $(TGT)/e2e/fp_host_min.txt > $$@.tmp || { cat $$@.tmp; rm -f $$@.tmp; exit 1; }
	@mv $$@.tmp $$@
	@grep '^fp-summary' $$@
.PHONY: target-footprint-$(1)
target-footprint-$(1): target-$(1) $(TGT)/$(1)/footprint.txt
target-test-$(1): target-footprint-$(1)
endef
$(foreach t,$(FP_TARGETS),$(eval $(call FP_RULES,$(t))))
$(TGT)/e2e/fp_host_min: $(TT)/footprint/fp_host.c $(TT)/e2e/e2e_calib.h $(TGT)/e2e/e2e_data.h $(TGT)/e2e/e2e_ref.h $(BUILD)/minimal/libzcal.a $(LIB_HDRS)
	$(HOST_CC) -std=c99 -Wall -Wextra -Werror -ffp-contract=off -O2 -Iinclude -I$(TT)/e2e -I$(TGT)/e2e $< $(BUILD)/minimal/libzcal.a -lm -o $@
$(TGT)/e2e/fp_host_min.txt: $(TGT)/e2e/fp_host_min
	$< > $@.tmp || { cat $@.tmp; rm -f $@.tmp; exit 1; }
	@mv $@.tmp $@
$(foreach t,$(FP_TARGETS),$(foreach k,$(FP_KNOBS),$(eval $(call FP_KNOB_RULES,$(t),$(k)))))

# ---- all of it, then the figures --------------------------------------------
target-test: $(addprefix target-test-,$(TARGETS))
	@$(TT)/tools/report.sh $(TGT) $(TARGETS) > $(TGT)/report.md
	@echo "target-test: all targets passed; figures in $(TGT)/report.md"

target-report:
	@$(TT)/tools/report.sh $(TGT) $(TARGETS)

# ---- recursion check of the host build at -O0 ------------------------------
# -O0 keeps every call a call (-Os turns tail recursion into loops), so a
# cycle in this graph is recursion in the source.
CG_DIR := $(BUILD)/check/callgraph-O0
CG_CI64 := $(patsubst src/%.c,$(CG_DIR)/f64/%.ci,$(LIB_SRCS))
CG_CI32 := $(patsubst src/%.c,$(CG_DIR)/f32/%.ci,$(LIB_SRCS))
$(CG_DIR)/f64/%.ci: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(WARN) -ffp-contract=off -O0 -fcallgraph-info=su -Iinclude -Isrc -c $< -o $(@:.ci=.o)
$(CG_DIR)/f32/%.ci: src/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(CC) $(WARN) -ffp-contract=off -O0 -DZCAL_REAL_FLOAT -fcallgraph-info=su -Iinclude -Isrc -c $< -o $(@:.ci=.o)
callgraph-check: $(CG_CI64) $(CG_CI32)
	@awk -f $(TT)/tools/stackgraph.awk -v indirect_ok="$(TGT_INDIRECT_SRCS)" $(CG_CI64) && \
	  awk -f $(TT)/tools/stackgraph.awk -v indirect_ok="$(TGT_INDIRECT_SRCS)" $(CG_CI32) && \
	  echo "callgraph-check: host library at -O0, double and float: no recursion, no dynamic frame, no indirect call outside $(TGT_INDIRECT_SRCS)'s flash callbacks ($(words $(LIB_SRCS)) files)"
