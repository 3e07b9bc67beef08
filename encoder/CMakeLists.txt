find_package(tinyobjloader REQUIRED)
file(GLOB STRATA_ENCODER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_encoder STATIC ${STRATA_ENCODER_SOURCES})
add_library(Strata::encoder ALIAS strata_encoder)
target_include_directories(strata_encoder PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/common/src)
target_link_libraries(strata_encoder PUBLIC strata_decoder strata_common PRIVATE tinyobjloader::tinyobjloader)
if(STRATA_WITH_ZSTD)  # the zstd profile's compression (EncodeOptions::entropy)
  target_compile_definitions(strata_encoder PRIVATE STRATA_HAVE_ZSTD=1)
  target_include_directories(strata_encoder PRIVATE ${STRATA_ZSTD_INCLUDE_DIR})
  target_link_libraries(strata_encoder PRIVATE ${STRATA_ZSTD_LIBRARY})
endif()

# Pictures of a stream's levels (`strata render`) and the small image toolkit the benchmark's
# plots share: libpng, on the encoder side only (the decoder never links it). Not installed.
find_package(PNG REQUIRED)
add_library(strata_render STATIC render/render.cpp render/image.cpp render/font.cpp)
target_include_directories(strata_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/render)
target_link_libraries(strata_render PUBLIC strata_decoder PRIVATE PNG::PNG)

add_executable(strata cli/strata.cpp)
target_link_libraries(strata PRIVATE strata_encoder strata_render)
# `strata info` walks the packets with the shared framing code (common/src/format.h).
target_include_directories(strata PRIVATE ${PROJECT_SOURCE_DIR}/common/src)
