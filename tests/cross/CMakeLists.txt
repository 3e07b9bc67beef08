# Cross builds whose tests run under an emulator (toolchains/aarch64-linux-gnu.cmake:
# qemu-aarch64). CTest puts CMAKE_CROSSCOMPILING_EMULATOR in front of a test whose command is
# a target, but not in front of what a CMake script runs:
# - the command-line tests (tests/CMakeLists.txt) call the strata tool through a wrapper that
#   calls the emulator;
# - install_consumer and subdirectory_consumer check the CMake package, which is the same on
#   every target, and run the consumer they build outside the emulator: they run in the native
#   build and are skipped here.

# CTest reads CTestCustom.cmake at the top of the build tree.
file(WRITE ${PROJECT_BINARY_DIR}/CTestCustom.cmake
  "# Written by tests/cross/CMakeLists.txt: these run the target binaries outside the emulator.\n"
  "set(CTEST_CUSTOM_TESTS_IGNORE install_consumer subdirectory_consumer)\n")
message(STATUS "Cross build: install_consumer and subdirectory_consumer are skipped (they run the consumer "
               "outside the emulator)")
