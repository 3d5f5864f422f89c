# zcal: fixed-memory Zhang camera calibration in C99.
#
# The Makefile is the project's main entry (tests, targets, checks); this file
# is for projects that build with CMake:
#
#   add_subdirectory(zcal)                 # in a firmware or host tree, with the
#   target_link_libraries(app PRIVATE zcal::zcal_f32)   # caller's toolchain
#
#   cmake -S . -B build/cmake && cmake --build build/cmake
#   cmake --install build/cmake --prefix /opt/zcal
#   find_package(zcal CONFIG REQUIRED)     # then zcal::zcal, zcal::zcal_f32
#
# Targets: zcal (zcal_real = double) and zcal_f32 (float; ZCAL_REAL_FLOAT is a
# PUBLIC definition, so the consumer's view of the headers matches the
# library's). Options:
#   ZCAL_BUILD_F64, ZCAL_BUILD_F32  which of the two libraries (both ON)
#   ZCAL_USER_CONFIG                path of a header of knobs (include/zcal_config.h),
#                                   seen by the library and its consumers alike
#   ZCAL_LIBM                       math library to link ("m"; empty for none)
#   ZCAL_WARNINGS, ZCAL_WERROR      the strict warning set, and -Werror; ON only
#                                   when zcal is the top-level project
#   ZCAL_INSTALL                    install rules (default: top-level only)
# No try_run and no check that needs the host: cross-compiles through any
# toolchain file (cmake/arm-none-eabi-m4f.cmake is a sample for Cortex-M4F).
# The version is the first line of VERSION, the one source the Makefile reads too.
cmake_minimum_required(VERSION 3.13...3.28)

# An in-source build would write its Makefile over the project's own.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_CURRENT_BINARY_DIR)
  message(FATAL_ERROR "zcal: build out of tree (cmake -S . -B build/cmake); the Makefile here is "
                      "zcal's own. Remove the CMakeCache.txt and CMakeFiles/ just made.")
endif()

file(STRINGS "${CMAKE_CURRENT_LIST_DIR}/VERSION" ZCAL_VERSION_LINE LIMIT_COUNT 1)
project(zcal VERSION ${ZCAL_VERSION_LINE}
        DESCRIPTION "fixed-memory Zhang camera calibration in C99" LANGUAGES C)

# PROJECT_IS_TOP_LEVEL arrived in CMake 3.21; this is its older spelling.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(ZCAL_TOP_LEVEL ON)
else()
  set(ZCAL_TOP_LEVEL OFF)
endif()

option(ZCAL_BUILD_F64 "build zcal (zcal_real = double)" ON)
option(ZCAL_BUILD_F32 "build zcal_f32 (zcal_real = float, ZCAL_REAL_FLOAT)" ON)
option(ZCAL_WARNINGS "the library's strict warning set" ${ZCAL_TOP_LEVEL})
option(ZCAL_WERROR "warnings are errors (with ZCAL_WARNINGS)" ${ZCAL_TOP_LEVEL})
option(ZCAL_INSTALL "install rules, CMake package and pkg-config files" ${ZCAL_TOP_LEVEL})
# A parent project may set these as plain variables before add_subdirectory().
if(NOT DEFINED ZCAL_USER_CONFIG)
  set(ZCAL_USER_CONFIG "" CACHE FILEPATH
      "header of compile-time knobs, included first by zcal_config.h (empty: none)")
endif()
if(CMAKE_C_COMPILER_ID MATCHES "^(GNU|Clang|AppleClang|Intel|IntelLLVM)$" AND NOT MSVC)
  set(ZCAL_LIBM_DEFAULT m)
else()
  set(ZCAL_LIBM_DEFAULT "")
endif()
if(NOT DEFINED ZCAL_LIBM)
  set(ZCAL_LIBM "${ZCAL_LIBM_DEFAULT}" CACHE STRING "math library linked with zcal (empty: none)")
endif()

if(NOT ZCAL_BUILD_F64 AND NOT ZCAL_BUILD_F32)
  message(FATAL_ERROR "zcal: ZCAL_BUILD_F64 and ZCAL_BUILD_F32 are both OFF: nothing to build")
endif()
if(ZCAL_TOP_LEVEL AND NOT CMAKE_CONFIGURATION_TYPES AND NOT CMAKE_BUILD_TYPE)
  # -O2 -g as the Makefile builds, with CMake's -DNDEBUG (ZCAL_ASSERT's default,
  # assert, compiled out). A consumer's own build type is never changed.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "build type" FORCE)
endif()

include(GNUInstallDirs)

# Every file of src/: the Makefile builds the same set (LIB_SRCS).
file(GLOB ZCAL_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*.c")
file(GLOB ZCAL_PUBLIC_HEADERS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/*.h")

# What the library needs whatever the caller's flags: rounding as written, so
# that every build rounds as the tested ones (-ffp-contract=off: no fused
# multiply-add unless written); no errno from libm (zcal never reads it, and
# sqrtf becomes the FPU's instruction); one section per function and object so
# that the firmware's --gc-sections keeps only what it calls. PRIVATE: the
# consumer's own code is left alone.
set(ZCAL_PRIVATE_OPTIONS "")
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  list(APPEND ZCAL_PRIVATE_OPTIONS -ffp-contract=off -fno-math-errno
       -ffunction-sections -fdata-sections)
  if(ZCAL_WARNINGS)
    # The Makefile's WARN (scripts/check_lib.sh checks that the two agree).
    list(APPEND ZCAL_PRIVATE_OPTIONS -pedantic -Wall -Wextra -Wdouble-promotion -Wfloat-conversion
         -Wshadow -Wvla -Wstrict-prototypes -Wmissing-prototypes -Wundef -Wcast-qual)
    if(ZCAL_WERROR)
      list(APPEND ZCAL_PRIVATE_OPTIONS -Werror)
    endif()
  endif()
endif()

# The user's config header: an absolute path while building, its file name
# once installed (it is installed beside zcal's headers).
if(ZCAL_USER_CONFIG)
  get_filename_component(ZCAL_USER_CONFIG_PATH "${ZCAL_USER_CONFIG}" ABSOLUTE
                         BASE_DIR "${CMAKE_SOURCE_DIR}")
  if(NOT EXISTS "${ZCAL_USER_CONFIG_PATH}")
    message(FATAL_ERROR "zcal: ZCAL_USER_CONFIG ${ZCAL_USER_CONFIG_PATH} does not exist")
  endif()
  get_filename_component(ZCAL_USER_CONFIG_NAME "${ZCAL_USER_CONFIG_PATH}" NAME)
endif()

set(ZCAL_TARGETS "")
function(zcal_add_library name precision)
  add_library(${name} ${ZCAL_SOURCES})
  add_library(zcal::${name} ALIAS ${name})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # The library is C99 exactly (-std=c99, as the Makefile builds it); its
  # headers ask at least C99 of the consumer.
  set_target_properties(${name} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_compile_features(${name} PUBLIC c_std_99)
  target_compile_options(${name} PRIVATE ${ZCAL_PRIVATE_OPTIONS})
  if(precision STREQUAL "float")
    target_compile_definitions(${name} PUBLIC ZCAL_REAL_FLOAT)
  endif()
  if(ZCAL_USER_CONFIG)
    target_compile_definitions(${name} PUBLIC
      $<BUILD_INTERFACE:ZCAL_USER_CONFIG="${ZCAL_USER_CONFIG_PATH}">
      $<INSTALL_INTERFACE:ZCAL_USER_CONFIG="${ZCAL_USER_CONFIG_NAME}">)
  endif()
  if(ZCAL_LIBM)
    # PRIVATE: a static library passes it on to the final link by itself.
    target_link_libraries(${name} PRIVATE ${ZCAL_LIBM})
  endif()
  if(WIN32 AND BUILD_SHARED_LIBS)
    set_target_properties(${name} PROPERTIES WINDOWS_EXPORT_ALL_SYMBOLS ON)
  endif()
  set(ZCAL_TARGETS ${ZCAL_TARGETS} ${name} PARENT_SCOPE)
endfunction()

if(ZCAL_BUILD_F64)
  zcal_add_library(zcal double)
endif()
if(ZCAL_BUILD_F32)
  zcal_add_library(zcal_f32 float)
endif()

if(NOT ZCAL_INSTALL)
  return()
endif()

# ---- install: libraries, headers, CMake package, pkg-config files -----------
include(CMakePackageConfigHelpers)
set(ZCAL_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/zcal")

install(TARGETS ${ZCAL_TARGETS} EXPORT zcalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${ZCAL_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(ZCAL_USER_CONFIG)
  install(FILES "${ZCAL_USER_CONFIG_PATH}" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
install(EXPORT zcalTargets NAMESPACE zcal:: DESTINATION ${ZCAL_CMAKE_DIR})

configure_package_config_file(cmake/zcalConfig.cmake.in
  "${PROJECT_BINARY_DIR}/zcalConfig.cmake" INSTALL_DESTINATION ${ZCAL_CMAKE_DIR})
# Before 1.0 a minor version may change the API; from 1.0 on, the major.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(ZCAL_COMPATIBILITY SameMinorVersion)
else()
  set(ZCAL_COMPATIBILITY SameMajorVersion)
endif()
write_basic_package_version_file("${PROJECT_BINARY_DIR}/zcalConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY ${ZCAL_COMPATIBILITY})
install(FILES "${PROJECT_BINARY_DIR}/zcalConfig.cmake" "${PROJECT_BINARY_DIR}/zcalConfigVersion.cmake"
        DESTINATION ${ZCAL_CMAKE_DIR})

# zcal.pc / zcal_f32.pc from cmake/zcal.pc.in (the Makefile's template too),
# written at install time by cmake/zcal_pc.cmake: `cmake --install --prefix P`
# then gives P, and DESTDIR stays out of the file.
foreach(lib IN LISTS ZCAL_TARGETS)
  install(CODE "
    set(ZCAL_PC_NAME \"${lib}\")
    set(ZCAL_PC_VERSION \"${PROJECT_VERSION}\")
    set(ZCAL_PC_LIBM \"${ZCAL_LIBM}\")
    set(ZCAL_PC_USER_CONFIG \"${ZCAL_USER_CONFIG_NAME}\")
    set(ZCAL_PC_LIBDIR \"${CMAKE_INSTALL_LIBDIR}\")
    set(ZCAL_PC_INCLUDEDIR \"${CMAKE_INSTALL_INCLUDEDIR}\")
    set(ZCAL_PC_IN \"${PROJECT_SOURCE_DIR}/cmake/zcal.pc.in\")
    include(\"${PROJECT_SOURCE_DIR}/cmake/zcal_pc.cmake\")")
endforeach()
