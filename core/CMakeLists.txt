add_library(gtri STATIC
  src/coarse_seeds.cpp
  src/corner_seeds.cpp
  src/coefficient_coder.cpp
  src/container.cpp
  src/crc32.cpp
  src/decoder.cpp
  src/delaunay.cpp
  src/edge_optimizer.cpp
  src/vertex_relocation.cpp
  src/encoder.cpp
  src/fast_marching.cpp
  src/fm_accuracy.cpp
  src/flip_coder.cpp
  src/greedy_sampling.cpp
  src/line_edges.cpp
  src/value_snaps.cpp
  src/mesh.cpp
  src/meshing.cpp
  src/metric.cpp
  src/payload.cpp
  src/planes.cpp
  src/plane_moments.cpp
  src/quantizer.cpp
  src/position_coder.cpp
  src/range_coder.cpp
  src/raster.cpp
  src/sampling.cpp
  src/selling.cpp
  src/spd_solver.cpp
  src/spline_fit.cpp
  src/wedges.cpp
  src/sharp_edges.cpp
  src/sharp_edge_coder.cpp
  src/sharp_edge_rd.cpp
)
target_include_directories(gtri PUBLIC include PRIVATE src)
# The decoder's entropy models start from floating-point priors
# (position_coder.cpp): no fused multiply-adds, so that every machine rounds
# exactly alike (x86-64 has none by default; GCC on AArch64 would fuse).
target_compile_options(gtri PRIVATE $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-ffp-contract=off>)
target_link_libraries(gtri PUBLIC Eigen3::Eigen CGAL::CGAL Threads::Threads)
# Tests reach the stages directly.
target_include_directories(gtri INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
# Linked into the plugin: keep its symbols out of the plugin's export table.
set_target_properties(gtri PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
