// Native interleaved pixels <-> libgtri's planar float, for the four pixel
// types a .gtri file remembers.
#pragma once
#include <OpenImageIO/typedesc.h>

#include <cstdint>
#include <vector>

#include "gtri/codec.h"

namespace gtri_plugin {

// The native type a .gtri file stores for a requested OIIO format.
OIIO::TypeDesc native_type_for(OIIO::TypeDesc requested);
gtri::PixelType pixel_type_of(OIIO::TypeDesc t);
OIIO::TypeDesc typedesc_of(gtri::PixelType p);

void native_to_planar(const uint8_t* native, OIIO::TypeDesc type, int w, int h, int nch, gtri::Image& out);
// threads: OIIO's setting (0: its pool's own choice, 1: this thread).
void planar_to_native(const gtri::Image& in, OIIO::TypeDesc type, std::vector<uint8_t>& native, int threads);

}  // namespace gtri_plugin
