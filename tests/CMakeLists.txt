find_package(GTest REQUIRED)

add_executable(gtri_unit_tests
  test_codec.cpp
  test_container.cpp
  test_delaunay.cpp
  test_geodesic.cpp
  test_meshing.cpp
  test_range_coder.cpp
  test_spline.cpp
  test_util.cpp
)
target_link_libraries(gtri_unit_tests PRIVATE gtri GTest::gtest GTest::gtest_main)
# Tests load images with OIIO (the core itself never does).
if(GTRI_BUILD_PLUGIN)
  target_link_libraries(gtri_unit_tests PRIVATE OpenImageIO::OpenImageIO)
endif()
target_compile_definitions(gtri_unit_tests PRIVATE GTRI_TESTIMAGES="${CMAKE_SOURCE_DIR}/testimages")
include(GoogleTest)
gtest_discover_tests(gtri_unit_tests DISCOVERY_TIMEOUT 60)

if(GTRI_BUILD_PLUGIN)
  add_executable(gtri_plugin_tests test_plugin.cpp)
  target_link_libraries(gtri_plugin_tests PRIVATE OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
                        GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(gtri_plugin_tests PRIVATE GTRI_PLUGIN_DIR="$<TARGET_FILE_DIR:gtri_imageio>")
  add_dependencies(gtri_plugin_tests gtri_imageio)
  gtest_discover_tests(gtri_plugin_tests DISCOVERY_TIMEOUT 60)
  add_test(NAME integration_oiio
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_oiio_tests.sh
                   $<TARGET_FILE_DIR:gtri_imageio> ${CMAKE_SOURCE_DIR}/testimages)
  set_tests_properties(integration_oiio PROPERTIES TIMEOUT 900)
endif()
