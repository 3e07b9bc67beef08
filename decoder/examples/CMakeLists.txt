# Examples: decode a .strata file with the C API and with the C++17 wrapper. Cross targets
# get their own: a bare-metal Cortex-M image (bare_metal/) and a wasm32 module (wasm/).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "wasm")
  add_subdirectory(wasm)
  return()
elseif(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_subdirectory(bare_metal)
  return()
endif()

add_executable(strata_example_decode_file_c decode_file.c)
target_link_libraries(strata_example_decode_file_c PRIVATE strata_decoder)
set_target_properties(strata_example_decode_file_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)

add_executable(strata_example_decode_file_cpp decode_file.cpp)
target_link_libraries(strata_example_decode_file_cpp PRIVATE strata_decoder)
# The wrapper needs no C++ runtime: build the example the way the decoder is built.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(strata_example_decode_file_cpp PRIVATE -fno-exceptions -fno-rtti -nostdinc++)
endif()

add_executable(strata_example_stream_chunks stream_chunks.c)
target_link_libraries(strata_example_stream_chunks PRIVATE strata_decoder)
set_target_properties(strata_example_stream_chunks PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)

add_executable(strata_example_static_buffers static_buffers.c)
target_link_libraries(strata_example_static_buffers PRIVATE strata_decoder)
set_target_properties(strata_example_static_buffers PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
