// OIIO attributes <-> libgtri metadata items, so they survive a round trip.
#pragma once
#include <OpenImageIO/imageio.h>

#include <vector>

#include "gtri/codec.h"

namespace gtri_plugin {

// Attributes worth keeping: not the ones the format itself sets or that only
// steer a writer (compression, gtri:*, oiio:BitsPerSample, oiio:ioproxy).
std::vector<gtri::MetaItem> metadata_from_spec(const OIIO::ImageSpec& spec);
void metadata_to_spec(const std::vector<gtri::MetaItem>& items, OIIO::ImageSpec& spec);

}  // namespace gtri_plugin
