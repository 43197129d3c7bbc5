#include "enc/photograph_trial.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace gtri {

bool reduce_for_trial(const EncodeInput& in, TrialInput& out) {
    const Image& img = *in.image;
    const double pixels = double(img.width) * double(img.height);
    int f = std::max(2, int(std::ceil(std::sqrt(pixels / double(kTrialPixels)))));
    while (double((img.width + f - 1) / f) * double((img.height + f - 1) / f) > double(kTrialPixels)) ++f;
    const int w = (img.width + f - 1) / f, h = (img.height + f - 1) / f;
    if (w < kTrialMinSide || h < kTrialMinSide) return false;
    out.factor = f;
    out.image.resize(w, h, img.channels);
    std::vector<double> row(static_cast<size_t>(w));
    for (int c = 0; c < img.channels; ++c) {
        const float* src = img.plane(c);
        float* dst = out.image.plane(c);
        for (int ty = 0; ty < h; ++ty) {
            std::fill(row.begin(), row.end(), 0.0);
            const int y0 = ty * f, y1 = std::min(img.height, y0 + f);
            for (int y = y0; y < y1; ++y) {
                const float* s = src + size_t(y) * size_t(img.width);
                for (int x = 0; x < img.width; ++x) row[size_t(x / f)] += double(s[x]);
            }
            for (int tx = 0; tx < w; ++tx) {
                const int cols = std::min(img.width, (tx + 1) * f) - tx * f;
                dst[size_t(ty) * size_t(w) + size_t(tx)] = float(row[size_t(tx)] / double(cols * (y1 - y0)));
            }
        }
    }
    out.input = EncodeInput{};
    out.input.image = &out.image;
    out.input.pixel_type = in.pixel_type;
    out.input.channel_types = in.channel_types;
    out.input.channel_names = in.channel_names;
    out.input.alpha_channel = in.alpha_channel;
    return true;
}

}  // namespace gtri
