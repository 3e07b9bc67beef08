# A project outside the Strata tree that uses an installed Strata, as an engine would:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<strata prefix> && cmake --build build
# or, with -DSTRATA_SOURCE_DIR=<strata source tree>, through add_subdirectory.
# It is C only: the decoder needs no C++ compiler or runtime from its users.
cmake_minimum_required(VERSION 3.16)
project(StrataConsumer LANGUAGES C)

if(STRATA_SOURCE_DIR)
  # The other way in: the Strata source tree as a subdirectory, decoder only.
  set(STRATA_BUILD_ENCODER OFF CACHE BOOL "" FORCE)
  set(STRATA_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(STRATA_BUILD_EXAMPLES OFF CACHE BOOL "" FORCE)
  add_subdirectory(${STRATA_SOURCE_DIR} strata)
else()
  find_package(Strata 0.1 REQUIRED COMPONENTS decoder)
endif()

add_executable(strata_consumer main.c)
target_link_libraries(strata_consumer PRIVATE Strata::decoder)
set_target_properties(strata_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
# A Strata built with sanitizers is no longer freestanding (clang's -fsanitize=function
# references the C++ ABI's type info): the test links such a build with the C++ driver.
if(STRATA_CONSUMER_LINK_CXX)
  enable_language(CXX)
  set_target_properties(strata_consumer PROPERTIES LINKER_LANGUAGE CXX)
endif()
