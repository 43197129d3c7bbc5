// The reader's hints (the config spec of ImageInput::open, oiiotool's
// --iconfig) read and checked in one place, and the MIP chain they give:
//   gtri:scale       a number from 1/16 to 16: the image read at that
//                    multiple of its size (each side rounded, at least 1)
//   gtri:resolution  "WxH" (or two ints): the image read at that size
//   gtri:mipmap      1: MIP levels 1, 2, ... after the image; 0: the image
//                    alone; unset: the environment variable GTRI_MIPMAP
//                    (unset or 0: the image alone). Off by default so that
//                    a conversion writes the image, not a pyramid: OIIO's
//                    OpenEXR writer refuses MIP levels for a scanline file
//                    and its PNG writer drops them with a warning
//   gtri:wireframe   1: the triangulation drawn over the pixels
// A read is at most kMaxReadSide a side and kMaxReadPixels pixels.
#pragma once
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <string>

namespace gtri_plugin {

constexpr int kMaxReadSide = 65535;
constexpr uint64_t kMaxReadPixels = uint64_t(1) << 28;

struct ReadHints {
    int width = 0, height = 0;  // level 0: the file's size, or the one asked for
    bool resampled = false;     // level 0 is not the file's own size
    bool mipmap = false;
    bool wireframe = false;
};

// The hints of `config` for a file_w x file_h file. False, with `error` set,
// if one is malformed, out of range, unknown, or two cannot hold together.
bool reader_hints_from_config(const OIIO::ImageSpec& config, int file_w, int file_h, ReadHints& hints,
                              std::string& error);

// floor(log2(max(w, h))) + 1 levels with the chain on, else 1; level k is
// ceil(w / 2^k) x ceil(h / 2^k).
int mip_level_count(const ReadHints& hints);
void mip_level_size(const ReadHints& hints, int level, int& w, int& h);

}  // namespace gtri_plugin
