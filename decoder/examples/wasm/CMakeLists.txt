# wasm32 module (toolchains/wasm32-clang.cmake): the decoder and strata_wasm.c, no libc, no
# imports; exports the linear memory and the strata_wasm_* functions.
add_executable(strata_wasm strata_wasm.c)
target_link_libraries(strata_wasm PRIVATE strata_decoder)
set_target_properties(strata_wasm PROPERTIES SUFFIX .wasm C_STANDARD 99 C_STANDARD_REQUIRED ON LINKER_LANGUAGE C)
target_link_options(strata_wasm PRIVATE -nostdlib -Wl,--no-entry -Wl,--strip-all -Wl,--gc-sections)
