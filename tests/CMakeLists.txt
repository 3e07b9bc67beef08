find_package(Catch2 2 REQUIRED)
find_package(PNG REQUIRED)  # test_render.cpp reads the PNGs back
include(Catch)

file(GLOB STRATA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(strata_tests main.cpp ${STRATA_TEST_SOURCES})
target_link_libraries(strata_tests PRIVATE strata_encoder strata_render strata_decoder strata_common Catch2::Catch2 PNG::PNG)
# encoder/src: test_layering.cpp tests the encoder's layering directly.
target_include_directories(strata_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common/src
                                                ${PROJECT_SOURCE_DIR}/encoder/src)
target_compile_definitions(strata_tests PRIVATE STRATA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(STRATA_WITH_ZSTD)  # test_zstd.cpp recompresses corrupted byte forms
  target_compile_definitions(strata_tests PRIVATE STRATA_TEST_ZSTD=1)
  target_include_directories(strata_tests PRIVATE ${STRATA_ZSTD_INCLUDE_DIR})
  target_link_libraries(strata_tests PRIVATE ${STRATA_ZSTD_LIBRARY})
endif()
if(CMAKE_CROSSCOMPILING AND NOT CMAKE_CROSSCOMPILING_EMULATOR)
  add_test(NAME strata_tests COMMAND strata_tests)
else()
  catch_discover_tests(strata_tests)
endif()

# The run-time half of "no heap": a binary whose allocation functions count (operator new and
# delete replaced, the C allocator wrapped at link time) sees none while the decoder runs.
# Sanitizer runtimes bring their own operator new and allocator: the check runs on normal builds.
if(NOT STRATA_SANITIZE)
  add_executable(strata_no_heap_test main.cpp no_heap.cpp)
  target_link_libraries(strata_no_heap_test PRIVATE strata_encoder strata_decoder strata_common Catch2::Catch2)
  target_include_directories(strata_no_heap_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common/src)
  target_link_options(strata_no_heap_test PRIVATE
    "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign,--wrap=free")
  add_test(NAME decoder_no_heap COMMAND strata_no_heap_test)
endif()

# The measurement counters of -DSTRATA_COUNT_DECISIONS builds (common/src/rc.h,
# tests/bench/decisions.py), tested in every build: a binary of its own, compiled with the define
# and linked with no Strata library (whose inline decoders are compiled without it).
add_executable(strata_count_decisions_test main.cpp count_decisions.cpp)
target_link_libraries(strata_count_decisions_test PRIVATE Catch2::Catch2)
target_include_directories(strata_count_decisions_test PRIVATE ${PROJECT_SOURCE_DIR}/common/src)
target_compile_definitions(strata_count_decisions_test PRIVATE STRATA_COUNT_DECISIONS=1)
add_test(NAME decision_counters COMMAND strata_count_decisions_test)

# A build with the zstd profile also builds the decoder without it (the configuration of the
# cross builds and of hosts without libzstd), from the same sources: a zstd stream gives
# STRATA_E_UNSUPPORTED there, a range-coded one decodes.
if(STRATA_WITH_ZSTD)
  get_target_property(_dec_sources strata_decoder SOURCES)
  add_library(strata_decoder_nozstd STATIC ${_dec_sources})
  target_include_directories(strata_decoder_nozstd PUBLIC ${PROJECT_SOURCE_DIR}/decoder/include
    PRIVATE ${PROJECT_SOURCE_DIR}/decoder/src ${PROJECT_SOURCE_DIR}/common/src)
  target_link_libraries(strata_decoder_nozstd PUBLIC strata_common)
  target_compile_options(strata_decoder_nozstd PRIVATE ${STRATA_FREESTANDING_FLAGS})
  add_executable(strata_no_zstd_check no_zstd.c)
  target_link_libraries(strata_no_zstd_check PRIVATE strata_decoder_nozstd)
  set_target_properties(strata_no_zstd_check PROPERTIES C_STANDARD 11)  # aligned_alloc
  add_test(NAME no_zstd_streams
    COMMAND ${CMAKE_COMMAND} -E chdir ${CMAKE_CURRENT_BINARY_DIR} sh -c
            "$<TARGET_FILE:strata> encode ${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off -o nz_range.strata >/dev/null && $<TARGET_FILE:strata> encode ${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off --zstd -o nz_zstd.strata >/dev/null && $<TARGET_FILE:strata_no_zstd_check> nz_range.strata nz_zstd.strata")
  set(_freestanding_libs "$<TARGET_FILE:strata_decoder>;$<TARGET_FILE:strata_decoder_nozstd>;$<TARGET_FILE:strata_common>")
else()
  set(_freestanding_libs "$<TARGET_FILE:strata_decoder>;$<TARGET_FILE:strata_common>")
endif()

# The decoder and common libraries reference no heap, exception or RTTI symbol. (Sanitizer
# builds add runtime type-info references of their own, so the check runs on normal builds.)
# With the zstd profile, strata_decoder's own objects reference only ZSTD_* functions (checked
# here), but the libzstd it links references malloc for the APIs Strata does not call: the
# link-level promise of no heap is the zstd-less decoder's (strata_decoder_nozstd, and the
# cross builds' images); decoder_no_heap shows that a zstd decode allocates nothing at run time.
if(NOT STRATA_SANITIZE)
add_test(NAME freestanding_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
          "-DLIBS=${_freestanding_libs}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_freestanding.cmake)
endif()

# The tests below run the strata tool from CMake scripts, where CTest does not put the cross
# build's emulator in front of it: there they run it through a wrapper that does.
set(STRATA_CLI $<TARGET_FILE:strata>)
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  set(STRATA_CLI ${CMAKE_CURRENT_BINARY_DIR}/strata-emulated.sh)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "\" \"" _emu)
  file(GENERATE OUTPUT ${STRATA_CLI}
    CONTENT "#!/bin/sh\nexec \"${_emu}\" \"$<TARGET_FILE:strata>\" \"$@\"\n"
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endif()

# The command line on a bundled mesh: encode, info, decode, re-encode gives the same stream.
add_test(NAME cli_round_trip
  COMMAND ${CMAKE_COMMAND} -DSTRATA=${STRATA_CLI} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_round_trip.cmake)

# Attribute seams through the command line: OBJ vt/vn indices -> wedges -> OBJ again.
add_test(NAME cli_seams
  COMMAND ${CMAKE_COMMAND} -DSTRATA=${STRATA_CLI} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/data/example/uv_sphere.obj
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_seams -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_seams.cmake)

# strata render: a deterministic PNG of the right size; bad options refused.
add_test(NAME cli_render
  COMMAND ${CMAKE_COMMAND} -DSTRATA=${STRATA_CLI} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_render -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_render.cmake)

# Install test: `cmake --install` to a scratch prefix, then a C project outside the tree finds
# it with find_package(Strata COMPONENTS decoder), links Strata::decoder and decodes a stream
# the strata tool made; the same consumer through add_subdirectory of the source tree.
if(STRATA_INSTALL)
  foreach(_mode install subdirectory)
    add_test(NAME ${_mode}_consumer
      COMMAND ${CMAKE_COMMAND} -DMODE=${_mode} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              -DSTRATA=$<TARGET_FILE:strata> -DMESH=${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${_mode}_consumer "-DGENERATOR=${CMAKE_GENERATOR}"
              -DC_COMPILER=${CMAKE_C_COMPILER} -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCONFIG=$<CONFIG>
              "-DSANITIZE=${STRATA_SANITIZE}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
  endforeach()
endif()

# The decoder examples on the bundled mesh: the C and the C++ wrapper version print the same
# counts, and a file that is not a stream gives a non-zero exit with the status name.
if(TARGET strata_example_decode_file_c AND TARGET strata_example_decode_file_cpp)
  add_test(NAME examples_stream
    COMMAND strata encode ${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off -o ${CMAKE_CURRENT_BINARY_DIR}/examples.strata)
  set_tests_properties(examples_stream PROPERTIES FIXTURES_SETUP examples_stream)
  foreach(_lang c cpp)
    add_test(NAME example_decode_file_${_lang} COMMAND strata_example_decode_file_${_lang} ${CMAKE_CURRENT_BINARY_DIR}/examples.strata)
    set_tests_properties(example_decode_file_${_lang} PROPERTIES FIXTURES_REQUIRED examples_stream
      PASS_REGULAR_EXPRESSION "vertices, 9216 triangles, [0-9]+ workspace bytes\nbounding box: min ")
    add_test(NAME example_decode_file_${_lang}_bad COMMAND strata_example_decode_file_${_lang} ${CMAKE_CURRENT_SOURCE_DIR}/data/example/bumpy_torus.off)
    set_tests_properties(example_decode_file_${_lang}_bad PROPERTIES WILL_FAIL TRUE)
  endforeach()
endif()

if(TARGET strata_example_stream_chunks)
  add_test(NAME example_stream_chunks COMMAND strata_example_stream_chunks ${CMAKE_CURRENT_BINARY_DIR}/examples.strata)
  set_tests_properties(example_stream_chunks PROPERTIES FIXTURES_REQUIRED examples_stream
    PASS_REGULAR_EXPRESSION "level 0: [0-9]+ triangles.*level [0-9]+: 9216 triangles")
endif()
if(TARGET strata_example_static_buffers)
  add_test(NAME example_static_buffers COMMAND strata_example_static_buffers ${CMAKE_CURRENT_BINARY_DIR}/examples.strata)
  set_tests_properties(example_static_buffers PROPERTIES FIXTURES_REQUIRED examples_stream
    PASS_REGULAR_EXPRESSION "level: 9216 triangles, 4608 vertices")
endif()

# The malformed-mesh corpus through the command line: each file is refused with a non-zero
# exit and a one-line message naming it.
add_test(NAME cli_bad_input
  COMMAND ${CMAKE_COMMAND} -DSTRATA=${STRATA_CLI} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/data/bad
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_bad -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.cmake)
