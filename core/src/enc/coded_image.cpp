#include "enc/coded_image.h"

#include <algorithm>

#include "enc/encode_config.h"
#include "format/container.h"

namespace gtri {

// Every value of the plane within the PQ transfer's range [0, kPqPeak].
static bool within_pq_range(const float* p, size_t n) {
    for (size_t i = 0; i < n; ++i)
        if (!(p[i] >= 0.0f && p[i] <= kPqPeak)) return false;
    return true;
}

TransferChannels transfer_channels(const EncodeInput& in, EncodeParams::Transfer choice) {
    TransferChannels t;
    if (choice == EncodeParams::Transfer::Linear) return t;
    const Image& img = *in.image;
    const int n = img.channels;
    const std::vector<std::string> names = in.channel_names.empty() ? standard_channel_names(n) : in.channel_names;
    uint64_t colour = 0;
    for (int c = 0; c < n; ++c) {
        const PixelType type = channel_type(in, c);
        if (type != PixelType::Half && type != PixelType::Float) continue;
        if (c == in.alpha_channel) continue;
        const std::string& name = names[size_t(c)];
        const size_t dot = name.rfind('.');
        const std::string last = dot == std::string::npos ? name : name.substr(dot + 1);
        const uint64_t bit = uint64_t(1) << c;
        if (last == "R" || last == "G" || last == "B" || last == "Y") colour |= bit;
        else if (last == "Z" || last == "Depth" || last == "depth") t.log |= bit;
    }
    // The colour channels take one transfer together (R, G and B are coded
    // as Y, Co, Cg of their transfer's values): PQ when every value of
    // every one of them lies in its range.
    bool pq = choice == EncodeParams::Transfer::Auto;
    for (int c = 0; pq && c < n; ++c)
        if ((colour >> c) & 1) pq = within_pq_range(img.plane(c), size_t(img.width) * size_t(img.height));
    (pq ? t.pq : t.log) |= colour;
    return t;
}

std::vector<PixelType> channel_types_of(const EncodeInput& in) {
    std::vector<PixelType> types;
    for (int c = 0; c < in.image->channels; ++c) types.push_back(channel_type(in, c));
    return types;
}

CodedImage::CodedImage(const EncodeInput& in, bool snaps, EncodeParams::Transfer transfer) {
    const Image& img = *in.image;
    layout = plan_layout(img.width, img.height, img.channels, in.alpha_channel);
    const TransferChannels t = transfer_channels(in, transfer);
    layout.log_channels = t.log;
    layout.pq_channels = t.pq;
    coded = to_coded_planes(img, layout);
    const size_t gn = size_t(layout.grid_w) * size_t(layout.grid_h);
    for (int c = 0; c < layout.channels; ++c) planes.push_back(coded.data() + size_t(c) * gn);
    moments = std::make_unique<PlaneMoments>(planes, layout.grid_w, layout.grid_h);
    // A flat colour worth a snap covers a few hundred pixels of a 512² image
    // at least; more than kFrequentValues of them are noise.
    if (snaps)
        for (const float* plane : planes)
            frequent.push_back(
                frequent_values(plane, layout.grid_w, layout.grid_h, std::max<size_t>(16, gn / 4096), kFrequentValues));
}

std::vector<int32_t> SeedCache::get(int count, int draw_count, const std::function<std::vector<int32_t>(int)>& draw) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (drawn_ < count) {
        drawn_ = std::max(count, draw_count);
        seeds_ = draw(drawn_);
    }
    return std::vector<int32_t>(seeds_.begin(), seeds_.begin() + std::min<ptrdiff_t>(count, ptrdiff_t(seeds_.size())));
}

}  // namespace gtri
