find_package(Catch2 2 REQUIRED)
include(Catch)

file(GLOB STRATA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(strata_tests main.cpp ${STRATA_TEST_SOURCES})
target_link_libraries(strata_tests PRIVATE strata_encoder strata_decoder strata_common Catch2::Catch2)
target_include_directories(strata_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common/src)
target_compile_definitions(strata_tests PRIVATE STRATA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(CMAKE_CROSSCOMPILING AND NOT CMAKE_CROSSCOMPILING_EMULATOR)
  add_test(NAME strata_tests COMMAND strata_tests)
else()
  catch_discover_tests(strata_tests)
endif()

# The decoder and common libraries reference no heap, exception or RTTI symbol. (Sanitizer
# builds add runtime type-info references of their own, so the check runs on normal builds.)
if(NOT STRATA_SANITIZE)
add_test(NAME freestanding_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
          "-DLIBS=$<TARGET_FILE:strata_decoder>;$<TARGET_FILE:strata_common>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_freestanding.cmake)
endif()

# The command line on a bundled mesh: encode, info, decode, re-encode gives the same stream.
add_test(NAME cli_round_trip
  COMMAND ${CMAKE_COMMAND} -DSTRATA=$<TARGET_FILE:strata> -DIN=${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_round_trip.cmake)
