// libFuzzer target: the core decoder on arbitrary bytes. Must never crash,
// hang or allocate without bound; errors are fine.
#include <cstddef>
#include <cstdint>

#include "gtri/codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    gtri::FileInfo info;
    if (!gtri::read_info(data, size, info)) return 0;
    // Keep each run small: the format allows up to 2^28 pixels, which is a
    // legitimate (if slow) decode, not a bug.
    if (uint64_t(info.width) * uint64_t(info.height) > (uint64_t(1) << 22)) return 0;
    gtri::Image img;
    gtri::Mesh mesh;
    if (!gtri::decode(data, size, img, info, &mesh)) return 0;
    // A decodable file reads at other sizes too: a MIP level and, for small
    // images, 2x (both rasterisers of render_resampled).
    gtri::ParsedFilePtr parsed;
    if (!gtri::parse(data, size, parsed)) __builtin_trap();  // parse() succeeds exactly when decode() does
    gtri::Image level;
    gtri::render_resampled(*parsed, (info.width + 3) / 4, (info.height + 1) / 2, level);
    if (uint64_t(info.width) * uint64_t(info.height) <= (uint64_t(1) << 16))
        gtri::render_resampled(*parsed, 2 * info.width, 2 * info.height + 1, level);
    return 0;
}
