#include "format/texture_coder.h"

#include "common/huge_pages.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "common/wavelet.h"
#include "format/range_coder.h"

namespace gtri {

namespace {

// 2^(i/64), i = 0 .. 63.
constexpr float kStepMantissa[64] = {
    1.000000000e+00f, 1.010889286e+00f, 1.021897149e+00f, 1.033024879e+00f, 1.044273782e+00f, 1.055645178e+00f,
    1.067140401e+00f, 1.078760798e+00f, 1.090507733e+00f, 1.102382583e+00f, 1.114386743e+00f, 1.126521619e+00f,
    1.138788635e+00f, 1.151189230e+00f, 1.163724859e+00f, 1.176396992e+00f, 1.189207115e+00f, 1.202156731e+00f,
    1.215247360e+00f, 1.228480536e+00f, 1.241857812e+00f, 1.255380757e+00f, 1.269050957e+00f, 1.282870016e+00f,
    1.296839555e+00f, 1.310961212e+00f, 1.325236643e+00f, 1.339667524e+00f, 1.354255547e+00f, 1.369002423e+00f,
    1.383909882e+00f, 1.398979673e+00f, 1.414213562e+00f, 1.429613338e+00f, 1.445180807e+00f, 1.460917794e+00f,
    1.476826146e+00f, 1.492907728e+00f, 1.509164428e+00f, 1.525598151e+00f, 1.542210825e+00f, 1.559004400e+00f,
    1.575980845e+00f, 1.593142151e+00f, 1.610490332e+00f, 1.628027422e+00f, 1.645755478e+00f, 1.663676580e+00f,
    1.681792831e+00f, 1.700106354e+00f, 1.718619298e+00f, 1.737333835e+00f, 1.756252160e+00f, 1.775376493e+00f,
    1.794709075e+00f, 1.814252176e+00f, 1.834008086e+00f, 1.853979125e+00f, 1.874167634e+00f, 1.894575982e+00f,
    1.915206561e+00f, 1.936061793e+00f, 1.957144124e+00f, 1.978456026e+00f};

// Quantisation: q = sign(c) floor(|c| / step + kRounding): a dead zone
// of 1 - kRounding steps either side of 0 (the rate-distortion optimum for
// the Laplacian-like detail coefficients is wider than plain rounding's).
constexpr float kRounding = 0.34f;
// Reconstruction of |q| >= 1 at (|q| + offset) steps, offset = (byte - 64) / 256
// (with this dead zone the best of 0 to 3/32 on camera, astronaut and moon).
constexpr int kOffsetByte = 64 + 8;
// The largest |level| a file may hold.
constexpr uint32_t kMaxLevel = 1u << 24;
constexpr int kBlock = 8;  // zero blocks: kBlock x kBlock coefficients of a band

constexpr int kGroups = 3;        // detail bands by level: 1, 2, 3 and coarser
constexpr int kClasses = 10;      // of the neighbourhood's magnitude
constexpr int kParentClasses = 3;  // of the parent's
// A spatial layer's samples also by how much the mesh's own decode varies
// around them: its residual lies along the decode's edges, and where the
// decode is flat there is almost none.
constexpr int kEdgeClasses = 5;

int magnitude_class(int s) {
    static const uint8_t table[49] = {0, 1, 2, 3, 3, 4, 4, 5, 5, 5, 6, 6, 6, 6, 7, 7, 7, 7, 7, 7, 8, 8, 8, 8, 8,
                                      8, 8, 8, 8, 8, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9};
    return table[std::min(s, 48)];
}

struct PlaneModels {
    BitModel block[kGroups][6];
    BitModel zero[kGroups][kClasses * kParentClasses];
    BitModel spatial_block[12];
    BitModel spatial_zero[kClasses * kParentClasses * kEdgeClasses];
    BitModel sign[3][9];
    BitModel above1[kGroups][kClasses], above2[kGroups][kClasses];
    UIntModel rest[kGroups][2];
    SIntModel low[4];  // the LL band's prediction residuals, by local gradient
};

using Encoding = RangeEncoding;
using Decoding = RangeDecoding;

inline int sgn(int32_t v) { return (v > 0) - (v < 0); }
inline int cap(int32_t v, int c) { return std::min(std::abs(v), c); }

// The LL band: each level predicted from its coded neighbours (the median
// of west, north and west + north - north-west), the difference coded.
template <class IO>
bool code_low_band(IO& io, PlaneModels& m, int32_t* q, int stride, const BandRect& r) {
    for (int y = 0; y < r.h; ++y)
        for (int x = 0; x < r.w; ++x) {
            int32_t* p = q + size_t(y) * stride + x;
            const int32_t w = x > 0 ? p[-1] : (y > 0 ? p[-stride] : 0);
            const int32_t n = y > 0 ? p[-stride] : w;
            const int32_t nw = x > 0 && y > 0 ? p[-stride - 1] : n;
            const int32_t pred = std::max(std::min(w, n), std::min(std::max(w, n), w + n - nw));
            const int64_t grad = int64_t(std::abs(w - nw)) + std::abs(n - nw);
            const int ctx = grad == 0 ? 0 : grad <= 2 ? 1 : grad <= 6 ? 2 : 3;
            int32_t d = *p - pred;
            if (!io.sint(m.low[ctx], d)) return false;
            const int64_t v = int64_t(pred) + d;
            if (v > int64_t(kMaxLevel) || v < -int64_t(kMaxLevel)) return false;
            *p = int32_t(v);
        }
    return true;
}

// A detail band: its zero-block flags first, then its coefficients in raster
// order, those of zero blocks skipped (0).
// `parent`: the band's parent (the band of the next coarser level, at
// half the coordinates: parent_shift 1) or, in a spatial layer, the
// largest magnitudes of the channels coded before (the same coordinates:
// parent_shift 0), or null.
// `edges` (a spatial layer's only): each sample's edge class, else null.
template <class IO>
bool code_detail_band(IO& io, PlaneModels& m, int32_t* q, int stride, const BandRect& r, int group,
                      int orientation, const int32_t* parent, const BandRect* pr, int parent_shift = 1,
                      const uint8_t* edges = nullptr) {
    const int bw = (r.w + kBlock - 1) / kBlock, bh = (r.h + kBlock - 1) / kBlock;
    std::vector<uint8_t> nonzero(size_t(bw) * size_t(bh));
    auto parent_at = [&](int x, int y) -> int32_t {
        if (!parent) return 0;
        return parent[size_t(std::min(y >> parent_shift, pr->h - 1)) * stride +
                      std::min(x >> parent_shift, pr->w - 1)];
    };
    const int parent_stride = 1 << parent_shift;
    // Per block of a block row: whether its parent has a level (read at
    // the block's every parent_stride-th sample) and whether it holds an
    // edge sample (class 2 and up), found a row at a time.
    std::vector<uint8_t> parent_any(static_cast<size_t>(bw)), edge_any(static_cast<size_t>(bw));
    for (int by = 0; by < bh; ++by) {
        const int y0 = by * kBlock, y1 = std::min(r.h, (by + 1) * kBlock);
        std::fill(parent_any.begin(), parent_any.end(), uint8_t(0));
        std::fill(edge_any.begin(), edge_any.end(), uint8_t(0));
        if (parent)
            for (int y = y0; y < y1; y += parent_stride) {
                const int32_t* row = parent + size_t(std::min(y >> parent_shift, pr->h - 1)) * stride;
                for (int bx = 0; bx < bw; ++bx) {
                    int32_t acc = 0;
                    for (int x = bx * kBlock; x < std::min(r.w, (bx + 1) * kBlock); x += parent_stride)
                        acc |= row[std::min(x >> parent_shift, pr->w - 1)];
                    parent_any[size_t(bx)] |= uint8_t(acc != 0);
                }
            }
        if (edges)
            for (int y = y0; y < y1; ++y) {
                const uint8_t* row = edges + size_t(y) * stride;
                for (int bx = 0; bx < bw; ++bx) {
                    unsigned acc = 0;
                    for (int x = bx * kBlock; x < std::min(r.w, (bx + 1) * kBlock); ++x) acc |= row[x] >> 1;
                    edge_any[size_t(bx)] |= uint8_t(acc != 0);
                }
            }
        for (int bx = 0; bx < bw; ++bx) {
            int any = 0;
            // (Decoding, the levels are yet to come: nothing to look at.)
            for (int y = y0; IO::kEncodes && y < y1 && !any; ++y)
                for (int x = bx * kBlock; x < std::min(r.w, (bx + 1) * kBlock); ++x)
                    if (q[size_t(y) * stride + x]) {
                        any = 1;
                        break;
                    }
            const int ctx = (bx > 0 ? nonzero[size_t(by) * bw + bx - 1] : 0) +
                            (by > 0 ? nonzero[size_t(by - 1) * bw + bx] : 0) + 3 * parent_any[size_t(bx)];
            if (edges)
                nonzero[size_t(by) * bw + bx] = uint8_t(io.bit(m.spatial_block[ctx + 6 * edge_any[size_t(bx)]], any));
            else
                nonzero[size_t(by) * bw + bx] = uint8_t(io.bit(m.block[group][ctx], any));
        }
    }
    for (int y = 0; y < r.h; ++y)
        for (int bx = 0; bx < bw; ++bx) {
            if (!nonzero[size_t(y / kBlock) * bw + bx]) continue;  // (its levels stay 0)
            for (int x = bx * kBlock; x < std::min(r.w, (bx + 1) * kBlock); ++x) {
                int32_t* p = q + size_t(y) * stride + x;
                const int32_t w = x > 0 ? p[-1] : 0, ww = x > 1 ? p[-2] : 0;
                const int32_t n = y > 0 ? p[-stride] : 0, nn = y > 1 ? p[-2 * stride] : 0;
                const int32_t nw = x > 0 && y > 0 ? p[-stride - 1] : 0;
                const int32_t ne = x + 1 < r.w && y > 0 ? p[-stride + 1] : 0;
                const int s = 2 * (cap(w, 7) + cap(n, 7)) + cap(nw, 7) + cap(ne, 7) + cap(ww, 3) + cap(nn, 3);
                const int cls = magnitude_class(s);
                const int pc = cap(parent_at(x, y), 2);
                const int32_t v = *p;
                BitModel& zero = edges ? m.spatial_zero[(cls * kParentClasses + pc) * kEdgeClasses +
                                                        edges[size_t(y) * stride + x]]
                                       : m.zero[group][cls * kParentClasses + pc];
                if (!io.bit(zero, v != 0)) {
                    *p = 0;
                    continue;
                }
                const int negative = io.bit(m.sign[orientation - 1][(sgn(w) + 1) * 3 + sgn(n) + 1], v < 0);
                uint32_t mag = uint32_t(std::abs(v));
                if (!io.bit(m.above1[group][cls], mag > 1)) {
                    mag = 1;
                } else if (!io.bit(m.above2[group][cls], mag > 2)) {
                    mag = 2;
                } else {
                    uint32_t rest = mag - 3;
                    if (!io.uint(m.rest[group][cls >= 4], rest)) return false;
                    if (rest > kMaxLevel) return false;
                    mag = rest + 3;
                }
                *p = negative ? -int32_t(mag) : int32_t(mag);
            }
        }
    return true;
}

// Every band of one plane's levels, coarse to fine; a spatial plane is
// one detail band (the finest group's models), its parent `prior`: where
// the channels before it have levels (an edge's residual is in all).
template <class IO>
bool code_plane(IO& io, int32_t* q, int w, int h, int levels, TextureTransform transform,
                const int32_t* prior = nullptr, const uint8_t* edges = nullptr) {
    PlaneModels m;
    if (transform == TextureTransform::Spatial) {
        const BandRect whole{0, 0, w, h};
        return code_detail_band(io, m, q, w, whole, 0, 1, prior, &whole, 0, edges);
    }
    for (int b = 0; b < band_count(levels); ++b) {
        const BandRect r = band_rect(w, h, levels, b);
        if (r.w <= 0 || r.h <= 0) continue;
        int32_t* origin = q + size_t(r.y0) * w + r.x0;
        if (b == 0) {
            if (!code_low_band(io, m, origin, w, r)) return false;
            continue;
        }
        const int level = band_level(levels, b);
        const int group = std::min(level, kGroups) - 1;
        BandRect pr;
        const int32_t* parent = nullptr;
        if (b >= 4) {
            pr = band_rect(w, h, levels, b - 3);
            parent = q + size_t(pr.y0) * w + pr.x0;
        }
        if (!code_detail_band(io, m, origin, w, r, group, band_orientation(levels, b), parent, &pr)) return false;
    }
    return true;
}

// The steps of every band of a plane at step code `code` (a spatial
// plane's one band: the step itself).
std::vector<float> band_steps(int levels, TextureTransform transform, int code) {
    if (transform == TextureTransform::Spatial) return {texture_step(code)};
    std::vector<float> steps(size_t(band_count(levels)));
    for (int b = 0; b < band_count(levels); ++b)
        steps[size_t(b)] = float(double(texture_step(code)) / std::sqrt(band_energy(levels, b)));
    return steps;
}

void put_varint(std::vector<uint8_t>& out, uint32_t v) {
    while (v >= 0x80) {
        out.push_back(uint8_t(v | 0x80));
        v >>= 7;
    }
    out.push_back(uint8_t(v));
}

bool get_varint(const uint8_t* data, size_t size, size_t& pos, uint32_t& v) {
    v = 0;
    for (int shift = 0; shift < 28; shift += 7) {
        if (pos >= size) return false;
        const uint8_t b = data[pos++];
        v |= uint32_t(b & 0x7F) << shift;
        if (!(b & 0x80)) return true;
    }
    return false;
}

}  // namespace

float texture_step(int code) {
    return std::ldexp(kStepMantissa[code % 64], code / 64 - 32);
}

int texture_version(TextureTransform t) { return t == TextureTransform::Spatial ? kTextureTransformVersion : 12; }

namespace {

// A spatial layer's edge classes: the largest difference between a sample
// of the planes the layer is added to and its 3 x 3 neighbours (clamped at
// the borders), over all channels, against 0.5, 3, 12 and 40 / 255.
std::vector<uint8_t> edge_classes(const float* base, int w, int h, int channels) {
    static const float limits[kEdgeClasses - 1] = {0.5f / 255.0f, 3.0f / 255.0f, 12.0f / 255.0f, 40.0f / 255.0f};
    const size_t n = size_t(w) * size_t(h);
    // The largest |neighbour - v| over the 3 x 3 neighbourhood (borders
    // clamped) is max(max - v, v - min) of its extremes, found a row at a
    // time (rounding is monotonic: the same floats as every difference);
    // a row of every channel at a time, so no image-sized plane is needed.
    const size_t ring = 3 * size_t(w);
    std::vector<float> row_min(ring * size_t(channels)), row_max(ring * size_t(channels));
    auto row_extremes = [&](int c, int y) {
        const float* r = base + size_t(c) * n + size_t(y) * w;
        float* lo = row_min.data() + size_t(c) * ring + size_t(y % 3) * w;
        float* hi = row_max.data() + size_t(c) * ring + size_t(y % 3) * w;
        auto at = [&](int x) {
            const float a = r[std::max(x - 1, 0)], b = r[x], c3 = r[std::min(x + 1, w - 1)];
            lo[x] = std::min(a, std::min(b, c3));
            hi[x] = std::max(a, std::max(b, c3));
        };
        at(0);
        for (int x = 1; x + 1 < w; ++x) {  // (no clamping inside: it vectorises)
            lo[x] = std::min(r[x - 1], std::min(r[x], r[x + 1]));
            hi[x] = std::max(r[x - 1], std::max(r[x], r[x + 1]));
        }
        if (w > 1) at(w - 1);
    };
    for (int c = 0; c < channels; ++c) {
        row_extremes(c, 0);
        if (h > 1) row_extremes(c, 1);
    }
    std::vector<float> spread(static_cast<size_t>(w));
    std::vector<uint8_t> classes(n);
    for (int y = 0; y < h; ++y) {
        std::fill(spread.begin(), spread.end(), 0.0f);
        const int ya = std::max(y - 1, 0) % 3, yb = y % 3, yc = std::min(y + 1, h - 1) % 3;
        for (int c = 0; c < channels; ++c) {
            if (y + 1 < h && y >= 1) row_extremes(c, y + 1);
            const float* mins = row_min.data() + size_t(c) * ring;
            const float* maxs = row_max.data() + size_t(c) * ring;
            const float *la = mins + size_t(ya) * w, *lb = mins + size_t(yb) * w, *lc = mins + size_t(yc) * w;
            const float *ha = maxs + size_t(ya) * w, *hb = maxs + size_t(yb) * w, *hc = maxs + size_t(yc) * w;
            const float* r = base + size_t(c) * n + size_t(y) * w;
            for (int x = 0; x < w; ++x) {
                const float lo = std::min(la[x], std::min(lb[x], lc[x]));
                const float hi = std::max(ha[x], std::max(hb[x], hc[x]));
                spread[size_t(x)] = std::max(spread[size_t(x)], std::max(hi - r[x], r[x] - lo));
            }
        }
        uint8_t* out = classes.data() + size_t(y) * w;
        // (The limits rise: the class is how many of them the spread reaches.)
        static_assert(kEdgeClasses == 5, "four limits");
        for (int x = 0; x < w; ++x) {
            const float v = spread[size_t(x)];
            out[x] = uint8_t(int(v >= limits[0]) + int(v >= limits[1]) + int(v >= limits[2]) + int(v >= limits[3]));
        }
    }
    return classes;
}

// A spatial layer's prior: each sample's largest magnitude over the
// channels coded so far.
void add_to_prior(const PixelVector<int32_t>& q, PixelVector<int32_t>& prior) {
    if (prior.empty()) prior.assign(q.size(), 0);
    for (size_t i = 0; i < q.size(); ++i) prior[i] = std::max(prior[i], std::abs(q[i]));
}

// Band b of a plane as coded: the wavelet's, or the whole spatial plane.
BandRect coded_band(int w, int h, int levels, TextureTransform transform, int b) {
    return transform == TextureTransform::Spatial ? BandRect{0, 0, w, h} : band_rect(w, h, levels, b);
}
int coded_bands(int levels, TextureTransform transform) {
    return transform == TextureTransform::Spatial ? 1 : band_count(levels);
}
// The LL band (rounded, no offset) is the wavelet's band 0 only.
bool is_low_band(TextureTransform transform, int b) { return transform == TextureTransform::Wavelet && b == 0; }

}  // namespace

TextureCoefficients analyse_texture(const std::vector<float>& residual, int width, int height, int channels,
                                    TextureTransform transform, const float* base) {
    TextureCoefficients t;
    t.width = width;
    t.height = height;
    t.channels = channels;
    t.transform = transform;
    t.levels = transform == TextureTransform::Spatial ? 0 : wavelet_levels(width, height);
    t.coefficients = residual;
    const size_t n = size_t(width) * size_t(height);
    if (transform == TextureTransform::Wavelet)
        for (int c = 0; c < channels; ++c)
            forward_dwt97(t.coefficients.data() + size_t(c) * n, width, height, t.levels);
    else if (base)
        t.edges = edge_classes(base, width, height, channels);
    else
        t.edges.assign(n, 0);
    return t;
}

size_t encode_texture(const TextureCoefficients& t, const std::vector<int>& steps, int version,
                      std::vector<uint8_t>& out) {
    if (version < texture_version(t.transform))
        throw std::invalid_argument("encode_texture: the transform needs a later file version");
    const size_t start = out.size();
    const size_t n = size_t(t.width) * size_t(t.height);
    if (version >= kTextureTransformVersion) out.push_back(uint8_t(t.transform));
    out.push_back(uint8_t(kOffsetByte));
    for (int c = 0; c < t.channels; ++c) put_varint(out, uint32_t(steps[size_t(c)]));
    RangeEncoder rc(out);
    Encoding io{rc};
    PixelVector<int32_t> q(n), prior;
    for (int c = 0; c < t.channels; ++c) {
        if (steps[size_t(c)] == 0) continue;
        const std::vector<float> step = band_steps(t.levels, t.transform, steps[size_t(c)]);
        const float* coef = t.coefficients.data() + size_t(c) * n;
        for (int b = 0; b < coded_bands(t.levels, t.transform); ++b) {
            const BandRect r = coded_band(t.width, t.height, t.levels, t.transform, b);
            const float inv = 1.0f / step[size_t(b)];
            const float rounding = is_low_band(t.transform, b) ? 0.5f : kRounding;
            for (int y = r.y0; y < r.y0 + r.h; ++y)
                for (int x = r.x0; x < r.x0 + r.w; ++x) {
                    const size_t i = size_t(y) * t.width + x;
                    const float a = std::min(std::fabs(coef[i]) * inv + rounding, float(kMaxLevel));
                    const int32_t level = int32_t(a);
                    q[i] = coef[i] < 0 ? -level : level;
                }
        }
        code_plane(io, q.data(), t.width, t.height, t.levels, t.transform, prior.empty() ? nullptr : prior.data(),
                   t.edges.empty() ? nullptr : t.edges.data());
        if (t.transform == TextureTransform::Spatial) add_to_prior(q, prior);
    }
    rc.finish();
    return out.size() - start;
}

TextureTransform texture_transform(const uint8_t* data, size_t size, int version) {
    return version >= kTextureTransformVersion && size > 0 && data[0] == uint8_t(TextureTransform::Spatial)
               ? TextureTransform::Spatial
               : TextureTransform::Wavelet;
}

Status decode_texture(const uint8_t* data, size_t size, int version, int width, int height, int channels,
                      float* planes, const float* base) {
    auto corrupt = [](const std::string& what) { return Status::failure("corrupt gtri file: texture layer " + what); };
    size_t pos = 0;
    if (size < 1) return corrupt("is empty");
    TextureTransform transform = TextureTransform::Wavelet;
    if (version >= kTextureTransformVersion) {
        if (data[pos] > uint8_t(TextureTransform::Spatial)) return corrupt("names an unknown transform");
        transform = TextureTransform(data[pos++]);
        if (pos >= size) return corrupt("ends after its transform");
    }
    const float offset = float(int(data[pos++]) - 64) / 256.0f;
    std::vector<int> steps(static_cast<size_t>(channels));
    for (int c = 0; c < channels; ++c) {
        uint32_t v;
        if (!get_varint(data, size, pos, v)) return corrupt("ends in its steps");
        if (v > uint32_t(kMaxTextureStep)) return corrupt("has a step out of range");
        steps[size_t(c)] = int(v);
    }
    const int levels = transform == TextureTransform::Spatial ? 0 : wavelet_levels(width, height);
    const size_t n = size_t(width) * size_t(height);
    RangeDecoder rc(data + pos, size - pos);
    Decoding io{rc};
    // (Planes of the image's size in huge pages: their page faults were a
    // third of a large photograph's decode.)
    PixelVector<int32_t> q, prior;
    PixelVector<float> plane;
    const std::vector<uint8_t> edges = transform == TextureTransform::Spatial
                                           ? edge_classes(base ? base : planes, width, height, channels)
                                           : std::vector<uint8_t>();
    for (int c = 0; c < channels; ++c) {
        if (steps[size_t(c)] == 0) continue;
        q.assign(n, 0);
        if (!code_plane(io, q.data(), width, height, levels, transform, prior.empty() ? nullptr : prior.data(),
                        edges.empty() ? nullptr : edges.data()))
            return corrupt("holds a level out of range");
        // (The prior is for the channels after this one: none after the last.)
        if (transform == TextureTransform::Spatial && c + 1 < channels) add_to_prior(q, prior);
        if (rc.overrun()) return corrupt("is truncated");
        const std::vector<float> step = band_steps(levels, transform, steps[size_t(c)]);
        float* dst = planes + size_t(c) * n;
        if (transform == TextureTransform::Spatial) {
            // (The samples themselves: added as they are dequantised.)
            const float s = step[0];
            for (size_t i = 0; i < n; ++i) {
                const int32_t v = q[i];
                const float add = v ? (v < 0 ? -1.0f : 1.0f) * (float(std::abs(v)) + offset) * s : 0.0f;
                dst[i] = std::clamp(dst[i] + add, -65504.0f, 65504.0f);
            }
            continue;
        }
        plane.assign(n, 0.0f);
        for (int b = 0; b < coded_bands(levels, transform); ++b) {
            const BandRect r = coded_band(width, height, levels, transform, b);
            const float s = step[size_t(b)];
            const float off = is_low_band(transform, b) ? 0.0f : offset;
            for (int y = r.y0; y < r.y0 + r.h; ++y)
                for (int x = r.x0; x < r.x0 + r.w; ++x) {
                    const size_t i = size_t(y) * width + x;
                    const int32_t v = q[i];
                    if (v) plane[i] = (v < 0 ? -1.0f : 1.0f) * (float(std::abs(v)) + off) * s;
                }
        }
        inverse_dwt97(plane.data(), width, height, levels);
        // (Within the half range, as every decoded value: a hostile layer cannot make infinities.)
        for (size_t i = 0; i < n; ++i) dst[i] = std::clamp(dst[i] + plane[i], -65504.0f, 65504.0f);
    }
    return Status::success();
}

}  // namespace gtri
