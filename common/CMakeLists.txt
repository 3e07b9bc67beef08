file(GLOB STRATA_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_common STATIC ${STRATA_COMMON_SOURCES})
add_library(Strata::common ALIAS strata_common)
target_include_directories(strata_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(strata_common PRIVATE ${STRATA_FREESTANDING_FLAGS})
if(STRATA_COUNT_DECISIONS)
  target_compile_definitions(strata_common PUBLIC STRATA_COUNT_DECISIONS=1)
endif()
if(STRATA_FUZZ)
  target_compile_definitions(strata_common PUBLIC STRATA_FUZZING=1)
endif()
