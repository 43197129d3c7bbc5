add_executable(gtri_fm_bench fm_bench.cpp)
target_link_libraries(gtri_fm_bench PRIVATE gtri OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
add_executable(gtri_encode_probe encode_probe.cpp)
target_link_libraries(gtri_encode_probe PRIVATE gtri OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
