// The writer's options: every gtri option of an ImageSpec read, checked and
// turned into gtri::EncodeParams in one place (as libwebp's WebPConfig and
// WebPValidateConfig), so that a wrong value is refused at open() with a
// message that names the option and its valid range, before any pixel is
// sent. README "Writer options" is the user's side of this table.
#pragma once
#include <OpenImageIO/imageio.h>

#include <string>

#include "gtri/codec.h"
#include "metadata_bridge.h"

namespace gtri_plugin {

struct WriterOptions {
    gtri::EncodeParams params;
    MetadataKept metadata = MetadataKept::All;  // gtri:metadata
    bool report = false;  // gtri:report: one line on stderr after the write (rate, PSNR, time)
};

// Reads the options of `spec` (whose width and height are the image's).
// False, with `error` set, if any is malformed or out of range, or if two
// cannot hold together.
bool writer_options_from_spec(const OIIO::ImageSpec& spec, WriterOptions& options, std::string& error);

}  // namespace gtri_plugin
