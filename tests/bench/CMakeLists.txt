# Corpus benchmarks: Strata vs Draco, and rate-distortion vs meshoptimizer (built only with -DSTRATA_BUILD_BENCH=ON; not part of the tests).
find_package(draco REQUIRED)

add_executable(strata_bench_corpus bench_corpus.cpp)
if(TARGET draco::draco_static)
  # Static, so that the bench's counting operator new also sees Draco's allocations.
  target_link_libraries(strata_bench_corpus PRIVATE strata_encoder strata_decoder draco::draco_static)
else()
  target_link_libraries(strata_bench_corpus PRIVATE strata_encoder strata_decoder draco::draco)
endif()
# Draco's imported targets carry no include directory in some distributions.
if(DEFINED draco_INCLUDE_DIRS)
  target_include_directories(strata_bench_corpus SYSTEM PRIVATE ${draco_INCLUDE_DIRS})
endif()

# Until encoder/src/mesh_io.cpp (strata::load_mesh) is in the tree, read OFF files locally.
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/encoder/src/mesh_io.cpp)
  message(STATUS "strata_bench_corpus: encoder/src/mesh_io.cpp not found, using the bench's local OFF reader")
  target_compile_definitions(strata_bench_corpus PRIVATE STRATA_BENCH_LOCAL_OFF=1)
endif()

# Rate-distortion of Strata's levels against meshoptimizer (its codecs + zstd, and an LOD chain
# from meshopt_simplify), with a log-log plot drawn by the render tool's image code.
find_package(meshoptimizer REQUIRED)
find_package(zstd REQUIRED)
add_executable(strata_bench_rd bench_rd.cpp)
target_link_libraries(strata_bench_rd PRIVATE strata_encoder strata_render strata_decoder
  meshoptimizer::meshoptimizer zstd::libzstd_shared)

# Geomorph starts against the level before, in pictures drawn by the render tool.
add_executable(strata_bench_geomorph bench_geomorph.cpp)
target_link_libraries(strata_bench_geomorph PRIVATE strata_encoder strata_render strata_decoder)

# Vertex attributes (normals, colors) against Draco: the marginal cost of each at the same
# quantization, at several position bit counts and Draco speeds (bench_attributes.cpp).
add_executable(strata_bench_attributes bench_attributes.cpp)
if(TARGET draco::draco_static)
  target_link_libraries(strata_bench_attributes PRIVATE strata_encoder strata_decoder draco::draco_static)
else()
  target_link_libraries(strata_bench_attributes PRIVATE strata_encoder strata_decoder draco::draco)
endif()
if(DEFINED draco_INCLUDE_DIRS)
  target_include_directories(strata_bench_attributes SYSTEM PRIVATE ${draco_INCLUDE_DIRS})
endif()

# Attribute seams against Draco: the same OBJ files with per-corner normals and uvs for both
# codecs (bench_seams.cpp).
add_executable(strata_bench_seams bench_seams.cpp)
if(TARGET draco::draco_static)
  target_link_libraries(strata_bench_seams PRIVATE strata_encoder strata_decoder draco::draco_static)
else()
  target_link_libraries(strata_bench_seams PRIVATE strata_encoder strata_decoder draco::draco)
endif()
if(DEFINED draco_INCLUDE_DIRS)
  target_include_directories(strata_bench_seams SYSTEM PRIVATE ${draco_INCLUDE_DIRS})
endif()
