# libgtri, one object library a stage (docs/ENCODER.md, "Layout"):
#   common/    geometry, mesh, rasterisers (raster, area_raster, box_raster), Delaunay (CGAL),
#              byte I/O, CRC, the parallel loop
#   format/    container, payload and its coders              (uses common)
#   dec/       the decoder                                     (uses format, common)
#   geodesic/  metric, fast marching, sampling, seeds, meshing (uses common; Eigen)
#   enc/       fits, sampling, relocation, edges, quantiser, the searches (uses all; Eigen)
# gtri_decoder (common + format + dec) builds without Eigen; gtri is the
# whole codec. Only include/ is public: the stages' headers are for the
# library itself and, through gtri_internal, for the tests and benchmarks.
function(gtri_stage name)
  add_library(${name} OBJECT ${ARGN})
  target_include_directories(${name} PRIVATE include src)
  # The decoder's entropy models start from floating-point priors
  # (format/position_coder.cpp): no fused multiply-adds, so that every
  # machine rounds exactly alike (x86-64 has none by default; GCC on AArch64
  # would fuse).
  target_compile_options(${name} PRIVATE $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-ffp-contract=off>)
  # Linked into the plugin: keep its symbols out of the plugin's export table.
  set_target_properties(${name} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()

gtri_stage(gtri_common
  src/common/area_raster.cpp
  src/common/box_raster.cpp
  src/common/crc32.cpp
  src/common/constrained_delaunay.cpp
  src/common/delaunay.cpp
  src/common/drawing_enlarge.cpp
  src/common/mesh.cpp
  src/common/morton.cpp
  src/common/plane_resample.cpp
  src/common/planes.cpp
  src/common/raster.cpp
  src/common/wavelet.cpp
)
target_link_libraries(gtri_common PUBLIC CGAL::CGAL Threads::Threads)

gtri_stage(gtri_format
  src/format/antialias.cpp
  src/format/coefficient_coder.cpp
  src/format/container.cpp
  src/format/flip_coder.cpp
  src/format/line_edges.cpp
  src/format/metadata.cpp
  src/format/payload.cpp
  src/format/position_coder.cpp
  src/format/range_coder.cpp
  src/format/sharp_edge_coder.cpp
  src/format/subpixel_coder.cpp
  src/format/text_coder.cpp
  src/format/texture_coder.cpp
  src/format/logistic_mixing.cpp
  src/format/palette_coder.cpp
  src/format/value_snaps.cpp
  src/format/wedges.cpp
)

gtri_stage(gtri_dec src/dec/decoder.cpp)

gtri_stage(gtri_geodesic
  src/geodesic/coarse_seeds.cpp
  src/geodesic/corner_seeds.cpp
  src/geodesic/fast_marching.cpp
  src/geodesic/fm_accuracy.cpp
  src/geodesic/meshing.cpp
  src/geodesic/metric.cpp
  src/geodesic/sampling.cpp
  src/geodesic/selling.cpp
)
target_link_libraries(gtri_geodesic PUBLIC Eigen3::Eigen)

gtri_stage(gtri_enc
  src/enc/candidate_encoder.cpp
  src/enc/candidate_plan.cpp
  src/enc/coded_image.cpp
  src/enc/edge_optimizer.cpp
  src/enc/encode_config.cpp
  src/enc/encoder.cpp
  src/enc/flat_blocks.cpp
  src/enc/photograph_trial.cpp
  src/enc/reduced_palette.cpp
  src/enc/fit_builder.cpp
  src/enc/fit_cache.cpp
  src/enc/greedy_sampling.cpp
  src/enc/plane_moments.cpp
  src/enc/progress.cpp
  src/enc/quality_search.cpp
  src/enc/quantizer.cpp
  src/enc/rate_search.cpp
  src/enc/sharp_edge_rd.cpp
  src/enc/sharp_edges.cpp
  src/enc/spd_solver.cpp
  src/enc/spline_fit.cpp
  src/enc/structure.cpp
  src/enc/subpixel_placement.cpp
  src/enc/texture_layer.cpp
  src/enc/trial_coder.cpp
  src/enc/vertex_relocation.cpp
)
target_link_libraries(gtri_enc PUBLIC Eigen3::Eigen Threads::Threads)

# The decoder alone: read_info, check_file, decode (no Eigen).
add_library(gtri_decoder STATIC $<TARGET_OBJECTS:gtri_common> $<TARGET_OBJECTS:gtri_format> $<TARGET_OBJECTS:gtri_dec>)
target_include_directories(gtri_decoder PUBLIC include)
target_link_libraries(gtri_decoder PUBLIC CGAL::CGAL Threads::Threads)

# The whole codec.
add_library(gtri STATIC $<TARGET_OBJECTS:gtri_geodesic> $<TARGET_OBJECTS:gtri_enc>)
target_include_directories(gtri PUBLIC include)
target_link_libraries(gtri PUBLIC gtri_decoder Eigen3::Eigen Threads::Threads)

# The stages' own headers, for the tests and benchmarks that reach them.
add_library(gtri_internal INTERFACE)
target_include_directories(gtri_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(gtri_internal INTERFACE gtri)
