# Sample toolchain file: Cortex-M4F, FPv4-SP hard float, arm-none-eabi-gcc with
# newlib-nano. Copy it into a firmware tree and adapt the CPU flags and the
# link line to your board (start-up code, linker script, syscalls).
#
#   cmake -S app -B build/m4f -DCMAKE_TOOLCHAIN_FILE=path/to/arm-none-eabi-m4f.cmake \
#         -DCMAKE_BUILD_TYPE=MinSizeRel
#
# With it, add_subdirectory(zcal) and zcal::zcal_f32 (float: no double-precision
# routine is linked). zcal adds its own -ffp-contract=off -fno-math-errno
# -ffunction-sections -fdata-sections; the link below drops what is not called.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

# The cross tools from PATH, or from ARM_TOOLCHAIN_DIR (its bin/ folder).
set(ARM_TOOLCHAIN_DIR "" CACHE PATH "arm-none-eabi toolchain root (empty: from PATH)")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ARM_TOOLCHAIN_DIR)
if(ARM_TOOLCHAIN_DIR)
  set(arm_prefix "${ARM_TOOLCHAIN_DIR}/bin/arm-none-eabi-")
else()
  set(arm_prefix "arm-none-eabi-")
endif()
set(CMAKE_C_COMPILER "${arm_prefix}gcc")
set(CMAKE_CXX_COMPILER "${arm_prefix}g++")
set(CMAKE_ASM_COMPILER "${arm_prefix}gcc")
set(CMAKE_SIZE "${arm_prefix}size" CACHE FILEPATH "arm-none-eabi-size")

# No host program can run: CMake's compiler checks build a static library
# instead of linking an executable (there is no start-up code yet).
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(ARM_CPU_FLAGS "-mthumb -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(CMAKE_C_FLAGS_INIT "${ARM_CPU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${ARM_CPU_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${ARM_CPU_FLAGS}")
# newlib-nano, unused sections dropped. A hosted-style test program adds
# --specs=nosys.specs (stub syscalls) or --specs=rdimon.specs (semihosting).
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs -Wl,--gc-sections")

# Headers and libraries from the target's sysroot only; programs from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
