# Cross build for 64-bit ARM Linux with Debian's aarch64-linux-gnu toolchain; tests run under
# qemu-aarch64. Usage: cmake -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake ...
# Packages (Debian 12): g++-aarch64-linux-gnu qemu-user, and for the encoder and the tests
# `dpkg --add-architecture arm64` + libtinyobjloader-dev:arm64 (catch2 is header-only).
if(STRATA_AARCH64_TOOLCHAIN_INCLUDED)
  return()
endif()
set(STRATA_AARCH64_TOOLCHAIN_INCLUDED TRUE)
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CROSS aarch64-linux-gnu- CACHE STRING "cross-compiler prefix")
set(CMAKE_C_COMPILER ${CROSS}gcc)
set(CMAKE_CXX_COMPILER ${CROSS}g++)
# The cross sysroot, plus / for Debian's multiarch packages (libtinyobjloader-dev:arm64 puts
# its library and CMake package in /usr/lib/aarch64-linux-gnu; the header-only Catch2 package
# is in /usr/lib/cmake). The library architecture keeps find_* off the host's x86_64 dirs.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/aarch64-linux-gnu)
