// OIIO attributes <-> libgtri metadata items, so they survive a round trip.
#pragma once
#include <OpenImageIO/imageio.h>

#include <vector>

#include "gtri/codec.h"

namespace gtri_plugin {

// Which attributes a file keeps (gtri:metadata): all of the image's, all but
// the tool's record of how the file was made (Software, Exif:ImageHistory,
// HostComputer), or none. The data and display windows are kept in any case.
enum class MetadataKept { All, Image, None };

// Attributes worth keeping: not the ones the format itself sets or that only
// steer a writer (compression, gtri:*, oiio:BitsPerSample, oiio:ioproxy).
std::vector<gtri::MetaItem> metadata_from_spec(const OIIO::ImageSpec& spec, MetadataKept kept = MetadataKept::All);
void metadata_to_spec(const std::vector<gtri::MetaItem>& items, OIIO::ImageSpec& spec);

}  // namespace gtri_plugin
