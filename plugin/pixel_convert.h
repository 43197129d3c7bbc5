// Native interleaved pixels <-> libgtri's planar float, for the four pixel
// types a .gtri file remembers, each channel in its own type (OIIO's
// channelformats: a pixel is its channels' samples one after another).
#pragma once
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/typedesc.h>

#include <cstdint>
#include <vector>

#include "gtri/codec.h"

namespace gtri_plugin {

// The native type a .gtri file stores for a requested OIIO format.
OIIO::TypeDesc native_type_for(OIIO::TypeDesc requested);
gtri::PixelType pixel_type_of(OIIO::TypeDesc t);
OIIO::TypeDesc typedesc_of(gtri::PixelType p);

// Each channel's type in a spec: its channelformats, else its format.
std::vector<OIIO::TypeDesc> channel_formats(const OIIO::ImageSpec& spec);
// The spec's types as the file stores them (native_type_for each): one
// format, or, where they still differ, that per channel with format their
// widest (as the file's header records it).
void set_native_formats(OIIO::ImageSpec& spec);

// `types`: one per channel, each one of the four native types.
void native_to_planar(const uint8_t* native, const std::vector<OIIO::TypeDesc>& types, int w, int h,
                      gtri::Image& out);
// threads: OIIO's setting (0: its pool's own choice, 1: this thread).
void planar_to_native(const gtri::Image& in, const std::vector<OIIO::TypeDesc>& types, std::vector<uint8_t>& native,
                      int threads);

}  // namespace gtri_plugin
