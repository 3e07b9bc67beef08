# wasm32 with clang and wasm-ld (Debian clang + lld): decoder and common only, no libc and no
# WASI. decoder/examples/wasm/ links them into a module with no imports.
#   cmake -DCMAKE_TOOLCHAIN_FILE=toolchains/wasm32-clang.cmake -DCMAKE_BUILD_TYPE=MinSizeRel -DSTRATA_BUILD_EXAMPLES=ON
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR wasm32)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_COMPILER clang)
set(CMAKE_CXX_COMPILER clang++)
set(CMAKE_C_COMPILER_TARGET wasm32)
set(CMAKE_CXX_COMPILER_TARGET wasm32)
# GNU ar writes no symbol index wasm-ld can read.
find_program(CMAKE_AR NAMES llvm-ar llvm-ar-14 REQUIRED)
find_program(CMAKE_RANLIB NAMES llvm-ranlib llvm-ranlib-14 REQUIRED)
# -mbulk-memory: __builtin_memcpy/memmove/memset become memory.copy/memory.fill instead of
# imported memcpy/memmove/memset.
set(CMAKE_C_FLAGS_INIT "-ffreestanding -mbulk-memory")
set(CMAKE_CXX_FLAGS_INIT "-ffreestanding -mbulk-memory -fno-exceptions -fno-rtti")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-nostdlib -Wl,--no-entry")
