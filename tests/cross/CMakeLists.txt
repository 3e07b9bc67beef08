# Cross builds whose tests run under an emulator (toolchains/aarch64-linux-gnu.cmake:
# qemu-aarch64). CTest puts CMAKE_CROSSCOMPILING_EMULATOR in front of a test whose command is
# a target, but tests/cli_round_trip.cmake and tests/install/run_install_test.cmake run the
# strata tool (and the consumer they build) from a CMake script, where it does not.
# - cli_round_trip runs here again, through a wrapper script that calls the emulator.
# - install_consumer and subdirectory_consumer check the CMake package, which is the same on
#   every target; they run in the native build and are skipped here.
set(_wrapper ${CMAKE_CURRENT_BINARY_DIR}/strata-emulated.sh)
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "\" \"" _emu)
file(GENERATE OUTPUT ${_wrapper}
  CONTENT "#!/bin/sh\nexec \"${_emu}\" \"$<TARGET_FILE:strata>\" \"$@\"\n"
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
add_test(NAME cli_round_trip_emulated
  COMMAND ${CMAKE_COMMAND} -DSTRATA=${_wrapper} -DIN=${PROJECT_SOURCE_DIR}/tests/data/example/bumpy_torus.off
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli -P ${PROJECT_SOURCE_DIR}/tests/cli_round_trip.cmake)

# CTest reads CTestCustom.cmake at the top of the build tree.
file(WRITE ${PROJECT_BINARY_DIR}/CTestCustom.cmake
  "# Written by tests/cross/CMakeLists.txt: these run the target binaries outside the emulator.\n"
  "set(CTEST_CUSTOM_TESTS_IGNORE cli_round_trip install_consumer subdirectory_consumer)\n")
message(STATUS "Cross build: cli_round_trip runs as cli_round_trip_emulated; install_consumer and "
               "subdirectory_consumer are skipped (they run the consumer outside the emulator)")
