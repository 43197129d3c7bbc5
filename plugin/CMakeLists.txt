add_library(gtri_imageio MODULE
  gtri_input.cpp
  gtri_output.cpp
  gtri_plugin.cpp
  file_replace.cpp
  metadata_bridge.cpp
  option_reader.cpp
  pixel_convert.cpp
  reader_hints.cpp
  wireframe.cpp
  writer_options.cpp
)
target_link_libraries(gtri_imageio PRIVATE gtri OpenImageIO::OpenImageIO Imath::Imath)
set_target_properties(gtri_imageio PROPERTIES
  PREFIX ""
  OUTPUT_NAME "gtri.imageio"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
# Install rules: packaging/CMakeLists.txt.
