cmake_minimum_required(VERSION 3.16)
project(Strata VERSION 0.1.0 LANGUAGES C CXX)
# The C header's version is the project's (common/include/strata/common.h).
file(STRINGS ${PROJECT_SOURCE_DIR}/common/include/strata/common.h _strata_version_lines REGEX "^#define STRATA_VERSION_(MAJOR|MINOR|PATCH) ")
string(REGEX REPLACE "[^;]*MAJOR ([0-9]+);[^;]*MINOR ([0-9]+);[^;]*PATCH ([0-9]+)" "\\1.\\2.\\3" _strata_header_version "${_strata_version_lines}")
if(NOT _strata_header_version STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "common.h says version ${_strata_header_version}, CMakeLists.txt ${PROJECT_VERSION}")
endif()

# ---- options -------------------------------------------------------------------------
set(_strata_host ON)
if(CMAKE_SYSTEM_NAME STREQUAL "Generic" OR CMAKE_SYSTEM_PROCESSOR MATCHES "wasm")
  set(_strata_host OFF)   # bare-metal / wasm: decoder and common only
endif()
option(STRATA_BUILD_ENCODER "Build the encoder library and the strata tool" ${_strata_host})
option(STRATA_BUILD_TESTS "Build the Catch2 test suite" ${_strata_host})
option(STRATA_BUILD_EXAMPLES "Build the decoder examples (decoder/examples)" ${_strata_host})
option(STRATA_BUILD_BENCH "Build the benchmarks against Draco and meshoptimizer" OFF)
option(STRATA_FUZZ "Build the libFuzzer targets (clang)" OFF)
# Measurement only: the range decoder counts its decisions and `strata bench` prints them
# (common/src/rc.h); slower, never for a product build.
option(STRATA_COUNT_DECISIONS "Count the range decoder's adaptive decisions (measurement builds)" OFF)
set(STRATA_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
option(STRATA_INSTALL "Generate install rules and the CMake package" ON)
# The zstd entropy profile (STRATA_FLAG_ZSTD): the decoder decompresses through a static
# ZSTD_DCtx in its workspace, the encoder can write it (`strata encode --zstd`). On by default
# on a host build where libzstd is found (Debian: libzstd-dev); never for bare metal or wasm.
find_path(STRATA_ZSTD_INCLUDE_DIR zstd.h)
find_library(STRATA_ZSTD_LIBRARY NAMES zstd)
set(_strata_zstd_default OFF)
if(_strata_host AND STRATA_ZSTD_INCLUDE_DIR AND STRATA_ZSTD_LIBRARY)
  set(_strata_zstd_default ON)
endif()
option(STRATA_WITH_ZSTD "Build the zstd entropy profile (needs libzstd)" ${_strata_zstd_default})
if(STRATA_WITH_ZSTD AND NOT (STRATA_ZSTD_INCLUDE_DIR AND STRATA_ZSTD_LIBRARY))
  message(FATAL_ERROR "STRATA_WITH_ZSTD is ON but zstd.h or libzstd was not found (Debian: libzstd-dev)")
endif()
message(STATUS "Strata: zstd profile ${STRATA_WITH_ZSTD}")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)

if(STRATA_SANITIZE)
  add_compile_options(-fsanitize=${STRATA_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${STRATA_SANITIZE})
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra)
endif()

include(GNUInstallDirs)

# Flags that make common/ and decoder/ freestanding: no exceptions, no RTTI, no C++ standard
# library headers at all (-nostdinc++ makes <vector>, <new> or <cstdint> fail to compile).
# -ffp-contract=off: no fused multiply-add in the dequantization, so every target (aarch64 and
# Cortex-M4 have FMA, x86-64 and wasm32 do not) writes bit-identical positions.
set(STRATA_FREESTANDING_FLAGS
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics -nostdinc++>
  -ffreestanding -fno-builtin-malloc -fno-builtin-free -ffp-contract=off)

add_subdirectory(common)
add_subdirectory(decoder)
if(STRATA_BUILD_EXAMPLES)
  add_subdirectory(decoder/examples)
endif()
if(STRATA_BUILD_ENCODER)
  add_subdirectory(encoder)
endif()
if(STRATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
    add_subdirectory(tests/cross)   # tests under qemu (toolchains/aarch64-linux-gnu.cmake)
  endif()
endif()
if(STRATA_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
if(STRATA_FUZZ OR (STRATA_BUILD_TESTS AND STRATA_BUILD_ENCODER))
  add_subdirectory(fuzz)
endif()

# ---- package export ------------------------------------------------------------------
if(STRATA_INSTALL)
  include(CMakePackageConfigHelpers)
  set(_targets strata_common strata_decoder)
  if(STRATA_BUILD_ENCODER)
    list(APPEND _targets strata_encoder strata)
  endif()
  install(TARGETS ${_targets} EXPORT StrataTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY common/include/strata decoder/include/strata DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(STRATA_BUILD_ENCODER)
    install(DIRECTORY encoder/include/strata DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
  install(EXPORT StrataTargets NAMESPACE Strata:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)
  export(EXPORT StrataTargets NAMESPACE Strata:: FILE ${CMAKE_CURRENT_BINARY_DIR}/StrataTargets.cmake)
  configure_package_config_file(common/cmake/StrataConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/StrataConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/StrataConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/StrataConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/StrataConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)
endif()
