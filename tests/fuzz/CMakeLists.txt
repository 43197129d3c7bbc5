# libFuzzer targets (clang): cmake -DCMAKE_CXX_COMPILER=clang++ -DGTRI_FUZZ=ON -DGTRI_SANITIZE=ON
# The whole build skips CRC checks (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION,
# set in the top-level CMakeLists.txt) so inputs reach the payload decoder.
add_executable(fuzz_decode fuzz_decode.cpp)
target_link_libraries(fuzz_decode PRIVATE gtri_decoder)
target_compile_options(fuzz_decode PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_decode PRIVATE -fsanitize=fuzzer)
if(GTRI_BUILD_PLUGIN)
  add_executable(fuzz_plugin fuzz_plugin.cpp)
  target_link_libraries(fuzz_plugin PRIVATE OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  target_compile_options(fuzz_plugin PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_plugin PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_plugin PRIVATE GTRI_PLUGIN_DIR="$<TARGET_FILE_DIR:gtri_imageio>")
  add_dependencies(fuzz_plugin gtri_imageio)
endif()
