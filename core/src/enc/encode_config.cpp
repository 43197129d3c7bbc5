#include "enc/encode_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "format/container.h"

namespace gtri {

int channel_groups(int channels) { return (std::max(channels, 1) + 3) / 4; }

double default_bpp(int64_t pixels, int channels) {
    return channel_groups(channels) * std::max(kDefaultBpp, double(kMinDefaultBytes) * 8.0 / double(pixels));
}

bool memory_bound(int64_t pixels, int channels) { return pixels * channel_groups(channels) > kLargeImagePixels; }

uint8_t step_index_for_quality(int q) { return uint8_t(std::lround(200.0 - (q - 1) * 136.0 / 99.0)); }

double rd_lambda(double step, double mean_weight, double channel_weight) {
    return kRdoqSlope * step * step * mean_weight / channel_weight;
}

double quality_psnr(int quality) { return 15.0 + 0.35 * double(std::clamp(quality, 1, 100)); }

namespace {

// The coder stores finite values within the half range, so that is what it
// accepts: anything else would come back changed (clamped, or NaN as 0),
// and a write must not report success for data it did not keep.
Status check_values(const EncodeInput& in) {
    const Image& img = *in.image;
    const size_t n = size_t(img.width) * size_t(img.height);
    for (int c = 0; c < img.channels; ++c) {
        const float* p = img.plane(c);
        for (size_t i = 0; i < n; ++i) {
            const float v = p[i];
            if (std::isfinite(v) && std::fabs(v) <= kMaxSampleMagnitude) continue;
            const std::string channel =
                in.channel_names.empty() ? standard_channel_names(img.channels)[size_t(c)] : in.channel_names[size_t(c)];
            char value[32], where[160];
            if (std::isnan(v)) std::snprintf(value, sizeof value, "NaN");
            else if (std::isinf(v)) std::snprintf(value, sizeof value, "%cInf", v > 0 ? '+' : '-');
            else std::snprintf(value, sizeof value, "%g", double(v));
            std::snprintf(where, sizeof where, "gtri: channel %.40s holds %s at pixel (%zu, %zu)", channel.c_str(), value,
                          i % size_t(img.width), i / size_t(img.width));
            if (!std::isfinite(v))
                return Status::failure(std::string(where) +
                                       "; gtri stores finite values only: replace NaN and infinite values first "
                                       "(oiiotool --fixnan black, or --fixnan box3)");
            return Status::failure(std::string(where) +
                                   ", beyond the range gtri stores (-65504 to 65504, that of half floats): scale "
                                   "the image into it first (oiiotool --mulc)");
        }
    }
    return Status::success();
}

}  // namespace

Status validate_request(const EncodeInput& in, const EncodeParams& requested, EncodeParams& params) {
    if (!in.image) return Status::failure("gtri: no image given");
    const Image& img = *in.image;
    if (img.width <= 0 || img.height <= 0) return Status::failure("gtri: cannot encode an empty (zero-size) image");
    if (img.channels < 1 || img.channels > kMaxChannels)
        return Status::failure("gtri: supports 1 to 64 channels, not " + std::to_string(img.channels));
    if (uint32_t(img.width) > kMaxDimension || uint32_t(img.height) > kMaxDimension ||
        uint64_t(img.width) * uint64_t(img.height) > kMaxPixels)
        return Status::failure("gtri: image exceeds the size limit (65536 per side, 2^28 pixels)");
    if (uint64_t(img.width) * uint64_t(img.height) > kMaxEncodePixels)
        return Status::failure("gtri: the encoder accepts at most 2^26 pixels (e.g. 8192 x 8192); this image has " +
                               std::to_string(uint64_t(img.width) * uint64_t(img.height)) +
                               " (decoding such files is supported)");
    if (uint64_t(img.width) * uint64_t(img.height) * uint64_t(img.channels) > kMaxEncodeSamples)
        return Status::failure("gtri: the encoder accepts at most 2^28 samples (pixels x channels, e.g. 8192 x 8192 "
                               "x 4 or 2048 x 2048 x 64); this image has " +
                               std::to_string(uint64_t(img.width) * uint64_t(img.height) * uint64_t(img.channels)));
    if (img.data.size() != size_t(img.width) * img.height * img.channels)
        return Status::failure("gtri: pixel buffer does not match the image size");
    if (!in.channel_names.empty() && int(in.channel_names.size()) != img.channels)
        return Status::failure("gtri: channel name count does not match the channel count");
    if (!in.channel_types.empty() && int(in.channel_types.size()) != img.channels)
        return Status::failure("gtri: channel type count does not match the channel count");
    for (PixelType t : in.channel_types)
        if (uint8_t(t) > uint8_t(PixelType::Float)) return Status::failure("gtri: unknown channel pixel type");
    if (uint8_t(in.pixel_type) > uint8_t(PixelType::Float)) return Status::failure("gtri: unknown pixel type");
    Status values = check_values(in);
    if (!values) return values;
    if (requested.target_bpp < 0 || !std::isfinite(requested.target_bpp))
        return Status::failure("gtri: the target bpp must be a positive number");
    if (requested.effort < 0 || requested.effort > 3)
        return Status::failure("gtri: the effort must be 1, 2 or 3 (0: chosen by size), not " +
                               std::to_string(requested.effort));
    params = requested;
    // (By the work: a pixel for each group of up to four channels, as the
    // search's time grows with them.)
    const int64_t work = int64_t(img.width) * img.height * channel_groups(img.channels);
    if (params.effort == 0) params.effort = work > kHugeImagePixels ? 1 : work > kFullSearchPixels ? 2 : 3;
    return Status::success();
}

}  // namespace gtri
