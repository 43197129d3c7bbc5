find_package(GTest REQUIRED)

add_executable(gtri_unit_tests
  test_candidate_search.cpp
  test_cgal_arena.cpp
  test_codec.cpp
  test_container.cpp
  test_delaunay.cpp
  test_encoder_hashes.cpp
  test_antialias.cpp
  test_line_edges.cpp
  test_geodesic.cpp
  test_meshing.cpp
  test_logistic_mixing.cpp
  test_range_coder.cpp
  test_sharp_edges.cpp
  test_resample.cpp
  test_structure.cpp
  test_texture.cpp
  test_palette.cpp
  test_photograph_shortcut.cpp
  test_sharp_edge_rd.cpp
  test_spline.cpp
  test_quantizer.cpp
  test_value_snaps.cpp
  test_position_coder.cpp
  test_util.cpp
)
target_link_libraries(gtri_unit_tests PRIVATE gtri_internal GTest::gtest GTest::gtest_main)
# Tests load images with OIIO (the core itself never does).
if(GTRI_BUILD_PLUGIN)
  target_link_libraries(gtri_unit_tests PRIVATE OpenImageIO::OpenImageIO)
endif()
target_compile_definitions(gtri_unit_tests PRIVATE GTRI_TESTIMAGES="${CMAKE_SOURCE_DIR}/testimages"
                           GTRI_HASH_FILE="${CMAKE_CURRENT_SOURCE_DIR}/encoder_hashes.txt")
include(GoogleTest)
gtest_discover_tests(gtri_unit_tests DISCOVERY_TIMEOUT 60)

if(GTRI_BUILD_PLUGIN)
  add_executable(gtri_plugin_tests test_plugin.cpp)
  target_link_libraries(gtri_plugin_tests PRIVATE gtri OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
                        GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(gtri_plugin_tests PRIVATE GTRI_PLUGIN_DIR="$<TARGET_FILE_DIR:gtri_imageio>")
  add_dependencies(gtri_plugin_tests gtri_imageio)
  gtest_discover_tests(gtri_plugin_tests DISCOVERY_TIMEOUT 60)
  add_test(NAME integration_oiio
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_oiio_tests.sh
                   $<TARGET_FILE_DIR:gtri_imageio> ${CMAKE_SOURCE_DIR}/testimages)
  # Under the sanitizers every encode is 3-5 times slower (the suite took
  # 455 s alone, over 900 s beside a benchmark).
  if(GTRI_SANITIZE)
    set_tests_properties(integration_oiio PROPERTIES TIMEOUT 2400)
  else()
    set_tests_properties(integration_oiio PROPERTIES TIMEOUT 900)
  endif()
  # The real iv under Xvfb shows a .gtri (and its wireframe).
  add_test(NAME integration_iv
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer/iv_screenshot.sh
                   $<TARGET_FILE_DIR:gtri_imageio> ${CMAKE_SOURCE_DIR}/testimages/camera.png ${CMAKE_CURRENT_BINARY_DIR}/iv_work)
  set_tests_properties(integration_iv PROPERTIES TIMEOUT 120)
  # cpack -G DEB, dpkg -i, iinfo from a clean login shell, dpkg -P (root only).
  add_test(NAME integration_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/test_deb.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}/testimages)
  set_tests_properties(integration_package PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL ON)
endif()
