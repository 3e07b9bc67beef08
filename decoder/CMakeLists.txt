file(GLOB STRATA_DECODER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_decoder STATIC ${STRATA_DECODER_SOURCES})
add_library(Strata::decoder ALIAS strata_decoder)
target_include_directories(strata_decoder PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/common/src)
target_link_libraries(strata_decoder PUBLIC strata_common)
target_compile_options(strata_decoder PRIVATE ${STRATA_FREESTANDING_FLAGS})
# The zstd profile: the decoder calls only ZSTD_estimateDCtxSize, ZSTD_initStaticDCtx,
# ZSTD_findFrameCompressedSize, ZSTD_getFrameContentSize and ZSTD_decompressDCtx (no allocation);
# libzstd itself references malloc for the APIs Strata does not call.
if(STRATA_WITH_ZSTD)
  target_compile_definitions(strata_decoder PRIVATE STRATA_HAVE_ZSTD=1)
  target_include_directories(strata_decoder PRIVATE ${STRATA_ZSTD_INCLUDE_DIR})
  target_link_libraries(strata_decoder PUBLIC ${STRATA_ZSTD_LIBRARY})
endif()
