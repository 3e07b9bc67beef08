# Install test: a project outside the tree (tests/install/consumer) builds against Strata and
# decodes a stream made by the strata tool.
#
#   cmake -DMODE=install|subdirectory -DBUILD_DIR=<strata build> -DSOURCE_DIR=<strata source>
#         -DSTRATA=<strata tool> -DMESH=<mesh> -DWORK=<scratch dir> [-DGENERATOR=Ninja]
#         [-DC_COMPILER=cc] [-DCXX_COMPILER=c++] [-DCONFIG=Release] [-DSANITIZE=address,...]
#         -P run_install_test.cmake
#
# MODE=install (default): `cmake --install BUILD_DIR --prefix WORK/prefix`, then the consumer
# finds it with find_package(Strata COMPONENTS decoder) through CMAKE_PREFIX_PATH, and the
# stream is made with the installed strata tool. MODE=subdirectory: the consumer takes the
# source tree with add_subdirectory instead.
foreach(v BUILD_DIR SOURCE_DIR STRATA MESH WORK)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_install_test.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT MODE)
  set(MODE install)
endif()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "command failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  set(OUT "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

# The consumer is built with the same compilers, generator and sanitizers as Strata (static
# libraries built with -fsanitize need it at link time too).
set(consumer_args -DCMAKE_BUILD_TYPE=${CONFIG})
if(GENERATOR)
  list(APPEND consumer_args -G ${GENERATOR})
endif()
if(C_COMPILER)
  list(APPEND consumer_args -DCMAKE_C_COMPILER=${C_COMPILER})
endif()
if(CXX_COMPILER)
  list(APPEND consumer_args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
if(SANITIZE)
  list(APPEND consumer_args "-DCMAKE_C_FLAGS=-fsanitize=${SANITIZE}" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE}"
       -DSTRATA_CONSUMER_LINK_CXX=ON)
endif()

if(MODE STREQUAL "install")
  set(prefix ${WORK}/prefix)
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --config ${CONFIG})
  foreach(f include/strata/common.h include/strata/decoder.h include/strata/decoder.hpp)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "the install lacks ${f}")
    endif()
  endforeach()
  file(GLOB_RECURSE config ${prefix}/*/StrataConfig.cmake)
  if(NOT config)
    message(FATAL_ERROR "the install lacks StrataConfig.cmake")
  endif()
  # The installed tool, when the encoder was built and installed.
  get_filename_component(tool_name ${STRATA} NAME)
  file(GLOB_RECURSE installed_tool ${prefix}/*/${tool_name})
  if(installed_tool)
    list(GET installed_tool 0 STRATA)
  endif()
  list(APPEND consumer_args -DCMAKE_PREFIX_PATH=${prefix})
elseif(MODE STREQUAL "subdirectory")
  if(SANITIZE)
    list(APPEND consumer_args "-DSTRATA_SANITIZE=${SANITIZE}")
  endif()
  list(APPEND consumer_args -DSTRATA_SOURCE_DIR=${SOURCE_DIR})
else()
  message(FATAL_ERROR "MODE must be install or subdirectory, not ${MODE}")
endif()

set(stream ${WORK}/stream.strata)
run(${STRATA} encode ${MESH} -o ${stream})
message(STATUS "${STRATA}: ${OUT}")

run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${WORK}/consumer ${consumer_args})
run(${CMAKE_COMMAND} --build ${WORK}/consumer --config ${CONFIG})
file(GLOB_RECURSE consumer ${WORK}/consumer/strata_consumer ${WORK}/consumer/strata_consumer.exe)
if(NOT consumer)
  message(FATAL_ERROR "the consumer built no strata_consumer executable")
endif()
list(GET consumer 0 consumer)

run(${consumer} ${stream})
set(consumer_out "${OUT}")
message(STATUS "${consumer_out}")
run(${STRATA} info ${stream} --json)
string(REGEX MATCH "\"vertices\": ([0-9]+)" _ "${OUT}")
set(v ${CMAKE_MATCH_1})
string(REGEX MATCH "\"triangles\": ([0-9]+)" _ "${OUT}")
set(t ${CMAKE_MATCH_1})
if(NOT v OR NOT consumer_out MATCHES "consumer: ${v} vertices, ${t} triangles")
  message(FATAL_ERROR "the consumer's counts differ from strata info (${v} vertices, ${t} triangles): ${consumer_out}")
endif()

# A damaged stream: the consumer must fail with a status, not crash or succeed.
file(WRITE ${WORK}/bad.strata "STRAxxxx")
execute_process(COMMAND ${consumer} ${WORK}/bad.strata RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 1 OR NOT err MATCHES "STRATA_")
  message(FATAL_ERROR "the consumer accepted a bad stream (${rc}): ${err}")
endif()
message(STATUS "${MODE} consumer ok")
