# Bare-metal image (arm-none-eabi, Cortex-M): the decoder with a stream embedded in flash,
# static buffers, its own start-up and linker script, newlib's memcpy/memmove/memset and
# libgcc, and nothing else of a C library (no heap, no syscalls, no C start-up).
#   cmake -DCMAKE_TOOLCHAIN_FILE=toolchains/arm-none-eabi-cortex-m4.cmake -DCMAKE_BUILD_TYPE=MinSizeRel \
#         -DSTRATA_BUILD_EXAMPLES=ON -DSTRATA_EMBED_STREAM=mesh.strata [-DSTRATA_EXPECT_DIGEST=0x...]
set(STRATA_EMBED_STREAM "" CACHE FILEPATH "The .strata stream the bare-metal image embeds (made by strata encode)")
set(STRATA_EXPECT_DIGEST "" CACHE STRING "The digest the image checks its decode against (tests/cross/ply_reference.mjs)")
set(STRATA_BARE_MAX_VERTICES 5000 CACHE STRING "Vertices the bare-metal image's static buffers hold")
set(STRATA_BARE_MAX_TRIANGLES 10000 CACHE STRING "Triangles the bare-metal image's static buffers hold")
if(NOT STRATA_EMBED_STREAM)
  message(FATAL_ERROR "the bare-metal example needs -DSTRATA_EMBED_STREAM=<file.strata>")
endif()

set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_stream.c)
add_custom_command(OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DIN=${STRATA_EMBED_STREAM} -DOUT=${_embedded} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${STRATA_EMBED_STREAM} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake VERBATIM)

add_executable(strata_bare_metal main.c startup.c ${_embedded})
set_target_properties(strata_bare_metal PROPERTIES SUFFIX .elf C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  LINKER_LANGUAGE C)
target_link_libraries(strata_bare_metal PRIVATE strata_decoder)
target_compile_definitions(strata_bare_metal PRIVATE MAX_VERTICES=${STRATA_BARE_MAX_VERTICES}u
  MAX_TRIANGLES=${STRATA_BARE_MAX_TRIANGLES}u)
if(STRATA_EXPECT_DIGEST)
  target_compile_definitions(strata_bare_metal PRIVATE STRATA_EXPECT_DIGEST=${STRATA_EXPECT_DIGEST})
endif()
target_compile_options(strata_bare_metal PRIVATE -ffreestanding)
# -nostartfiles: startup.c is the whole start-up. nano.specs: newlib-nano's libc, which the
# link only takes memcpy, memmove and memset from. No nosys.specs: a reference to a syscall
# or to sbrk would fail the link.
target_link_options(strata_bare_metal PRIVATE -nostartfiles --specs=nano.specs -Wl,--gc-sections
  -T${CMAKE_CURRENT_SOURCE_DIR}/cortex_m.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/strata_bare_metal.map)
set_property(TARGET strata_bare_metal APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m.ld)
