# A consumer project of zcal, as a firmware or host tree would write it; run by
# tests/consumer/run.sh (make consumer-test). ZCAL_CONSUMER selects the way in:
#   subdir   add_subdirectory(${ZCAL_SOURCE_DIR}) (natively, or cross-built with
#            the caller's -DCMAKE_TOOLCHAIN_FILE)
#   package  find_package(zcal CONFIG REQUIRED) of an installed zcal
# Each zcal target present gets one program: consumer_zcal, consumer_zcal_f32.
cmake_minimum_required(VERSION 3.13...3.28)
project(zcal_consumer LANGUAGES C)

set(ZCAL_CONSUMER "subdir" CACHE STRING "subdir or package")
set(ZCAL_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "zcal's source tree (subdir)")
set(ZCAL_CONSUMER_VERSION "" CACHE STRING "version the installed package must have (package)")
set(ZCAL_CONSUMER_MAX_VIEWS "" CACHE STRING
    "ZCAL_MAX_VIEWS that the zcal build's ZCAL_USER_CONFIG sets (empty: no user config)")

if(ZCAL_CONSUMER STREQUAL "subdir")
  add_subdirectory("${ZCAL_SOURCE_DIR}" zcal)
  # Not the top-level project: zcal must not impose its warnings (let alone
  # -Werror) or its install rules on this one.
  foreach(t zcal zcal_f32)
    if(TARGET ${t})
      get_target_property(opts ${t} COMPILE_OPTIONS)
      if(opts MATCHES "-Werror|-Wextra")
        message(FATAL_ERROR "consumer: zcal built with its strict warnings as a subproject: ${opts}")
      endif()
    endif()
  endforeach()
elseif(ZCAL_CONSUMER STREQUAL "package")
  # ZCAL_CONSUMER_VERSION: the version the package must report (zcal's VERSION).
  find_package(zcal ${ZCAL_CONSUMER_VERSION} CONFIG REQUIRED COMPONENTS zcal zcal_f32)
  if(ZCAL_CONSUMER_VERSION AND NOT zcal_VERSION VERSION_EQUAL ZCAL_CONSUMER_VERSION)
    message(FATAL_ERROR "consumer: zcal ${zcal_VERSION} found, ${ZCAL_CONSUMER_VERSION} expected")
  endif()
  message(STATUS "consumer: zcal ${zcal_VERSION} from ${zcal_DIR}")
else()
  message(FATAL_ERROR "consumer: ZCAL_CONSUMER must be subdir or package")
endif()

foreach(t zcal zcal_f32)
  if(NOT TARGET zcal::${t})
    continue()
  endif()
  # zcal's requirements reach the consumer through the target alone: the
  # include path, ZCAL_REAL_FLOAT for zcal_f32, C99, and no compile options.
  get_target_property(iface_opts zcal::${t} INTERFACE_COMPILE_OPTIONS)
  if(iface_opts)
    message(FATAL_ERROR "consumer: zcal::${t} imposes compile options: ${iface_opts}")
  endif()
  add_executable(consumer_${t} consumer.c)
  target_link_libraries(consumer_${t} PRIVATE zcal::${t})
  if(NOT MSVC)
    target_link_libraries(consumer_${t} PRIVATE m)   # its own cos() and sin()
  endif()
  set_target_properties(consumer_${t} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(consumer_${t} PRIVATE -pedantic -Wall -Wextra -Werror -Wdouble-promotion
                           -Wfloat-conversion -Wundef)
  endif()
  if(t STREQUAL "zcal_f32")
    target_compile_definitions(consumer_${t} PRIVATE ZCAL_CONSUMER_FLOAT)
  endif()
  if(ZCAL_CONSUMER_MAX_VIEWS)
    target_compile_definitions(consumer_${t} PRIVATE ZCAL_CONSUMER_MAX_VIEWS=${ZCAL_CONSUMER_MAX_VIEWS}u)
  endif()
  if(CMAKE_CROSSCOMPILING)
    # A bare-metal ELF: newlib's stub syscalls, a map to look at.
    target_link_options(consumer_${t} PRIVATE --specs=nosys.specs
                        "LINKER:-Map=${CMAKE_CURRENT_BINARY_DIR}/consumer_${t}.map")
    set_target_properties(consumer_${t} PROPERTIES SUFFIX ".elf")
  endif()
endforeach()
