# Fuzz targets. Each fuzz_<what> is built from <what>.cpp.
#
# -DSTRATA_FUZZ=ON (clang): libFuzzer binaries (-fsanitize=fuzzer, plus STRATA_SANITIZE,
#   e.g. address,undefined), the libraries instrumented for coverage, and
#   fuzz_decode_oneshot_nocrc against a copy of common/ + decoder/ built with
#   STRATA_FUZZING_SKIP_CRC. fuzz/run.sh drives this build.
# Otherwise (any compiler, normal test builds): the same sources linked with driver_main.cpp,
#   and CTests that replay fuzz/regressions/<target>/ and the generated seed corpus.
#
# Seeds: make_seeds writes ${CMAKE_BINARY_DIR}/fuzz/seeds/<target>/ at build time.

set(STRATA_FUZZ_SEEDS ${CMAKE_BINARY_DIR}/fuzz/seeds)
set(STRATA_FUZZ_REGRESSIONS ${CMAKE_CURRENT_SOURCE_DIR}/regressions)

if(STRATA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STRATA_FUZZ needs clang (libFuzzer); configure with CC=clang CXX=clang++")
  endif()
  # Coverage feedback from the code under test, not only from the harnesses.
  set(_fuzz_instrument -fsanitize=fuzzer-no-link)
  foreach(_lib strata_common strata_decoder strata_encoder)
    if(TARGET ${_lib})
      target_compile_options(${_lib} PRIVATE ${_fuzz_instrument})
    endif()
  endforeach()
  if(TARGET strata_encoder)
    target_compile_definitions(strata_encoder PRIVATE _GLIBCXX_ASSERTIONS)  # container bounds checks
  endif()
endif()

# A second, CRC-less copy of common/ + decoder/, so mutations reach past the checksums. Built
# in every configuration, so its regression inputs replay under gcc too.
file(GLOB _nocrc_sources CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/common/src/*.cpp ${PROJECT_SOURCE_DIR}/decoder/src/*.cpp)
add_library(strata_decoder_nocrc STATIC ${_nocrc_sources})
target_include_directories(strata_decoder_nocrc
  PUBLIC ${PROJECT_SOURCE_DIR}/common/include ${PROJECT_SOURCE_DIR}/decoder/include
  PRIVATE ${PROJECT_SOURCE_DIR}/common/src ${PROJECT_SOURCE_DIR}/decoder/src)
target_compile_definitions(strata_decoder_nocrc PUBLIC STRATA_FUZZING=1 PRIVATE STRATA_FUZZING_SKIP_CRC=1)
target_compile_options(strata_decoder_nocrc PRIVATE ${STRATA_FREESTANDING_FLAGS})
if(STRATA_WITH_ZSTD)  # the zstd profile too, as strata_decoder has it
  target_compile_definitions(strata_decoder_nocrc PRIVATE STRATA_HAVE_ZSTD=1)
  target_include_directories(strata_decoder_nocrc PRIVATE ${STRATA_ZSTD_INCLUDE_DIR})
  target_link_libraries(strata_decoder_nocrc PUBLIC ${STRATA_ZSTD_LIBRARY})
endif()
if(STRATA_FUZZ)
  target_compile_options(strata_decoder_nocrc PRIVATE ${_fuzz_instrument})
endif()

if(NOT STRATA_FUZZ)
  add_library(strata_fuzz_driver STATIC driver_main.cpp)
endif()

# strata_fuzz_target(<what> SOURCE <file> LIBS <libs...>)
function(strata_fuzz_target what)
  cmake_parse_arguments(F "" "SOURCE" "LIBS" ${ARGN})
  if(NOT F_SOURCE)
    set(F_SOURCE ${what}.cpp)
  endif()
  set(t fuzz_${what})
  add_executable(${t} ${F_SOURCE})
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${t} PRIVATE ${F_LIBS})
  if(STRATA_FUZZ)
    target_compile_definitions(${t} PRIVATE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION _GLIBCXX_ASSERTIONS)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  else()
    target_link_libraries(${t} PRIVATE strata_fuzz_driver)
    add_test(NAME ${t}_regressions COMMAND ${t} ${STRATA_FUZZ_REGRESSIONS}/${t})
    add_test(NAME ${t}_seeds COMMAND ${t} ${STRATA_FUZZ_SEEDS}/${t})
    set_tests_properties(${t}_seeds PROPERTIES FAIL_REGULAR_EXPRESSION "ran 0 inputs")
  endif()
endfunction()

strata_fuzz_target(decode_oneshot LIBS strata_decoder)
strata_fuzz_target(decode_oneshot_nocrc SOURCE decode_oneshot.cpp LIBS strata_decoder_nocrc)
strata_fuzz_target(header LIBS strata_decoder)
# Streaming against one-shot, buffer sizes around the exact ones, and the shared record code
# below the packet framing: all three on the CRC-less copy, so mutations reach the decoding.
strata_fuzz_target(decode_stream LIBS strata_decoder_nocrc)
strata_fuzz_target(sizing LIBS strata_decoder_nocrc)
strata_fuzz_target(records LIBS strata_decoder_nocrc)
target_include_directories(fuzz_records PRIVATE ${PROJECT_SOURCE_DIR}/common/src)  # levels.h, rc.h (read-only)
if(TARGET strata_encoder)
  strata_fuzz_target(roundtrip LIBS strata_encoder)
  # The same meshes with per-corner uvs (and normals): the encoder's seams, wedges and charts.
  strata_fuzz_target(roundtrip_seams SOURCE roundtrip.cpp LIBS strata_encoder)
  target_compile_definitions(fuzz_roundtrip_seams PRIVATE STRATA_FUZZ_SEAMS=1)
  strata_fuzz_target(mesh_parsers LIBS strata_encoder)

  add_executable(strata_fuzz_make_seeds make_seeds.cpp)
  target_include_directories(strata_fuzz_make_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests
                             ${PROJECT_SOURCE_DIR}/common/src)  # format.h: the packet framing
  target_link_libraries(strata_fuzz_make_seeds PRIVATE strata_encoder)
  add_custom_command(OUTPUT ${STRATA_FUZZ_SEEDS}/.stamp
    COMMAND strata_fuzz_make_seeds ${STRATA_FUZZ_SEEDS}
    COMMAND ${CMAKE_COMMAND} -E touch ${STRATA_FUZZ_SEEDS}/.stamp
    DEPENDS strata_fuzz_make_seeds
    COMMENT "Writing the fuzz seed corpora into ${STRATA_FUZZ_SEEDS}"
    VERBATIM)
  add_custom_target(fuzz_seeds ALL DEPENDS ${STRATA_FUZZ_SEEDS}/.stamp)
endif()
