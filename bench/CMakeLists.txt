add_executable(gtri_fm_bench fm_bench.cpp)
target_link_libraries(gtri_fm_bench PRIVATE gtri OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
