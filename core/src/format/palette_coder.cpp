#include "format/palette_coder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <numeric>
#include <string>
#include <unordered_map>

#include "common/byte_io.h"
#include "common/zeroed_array.h"
#include "format/logistic_mixing.h"
#include "format/range_coder.h"

namespace gtri {

namespace {

// The largest magnitude a colour may have (the coder's range, planes.h).
constexpr float kMaxColour = 65504.0f;

// How the labels are modelled: version 13 and 14's three agreement bits and
// one escape tree; version 15's wide context (wide_label_context) and, when
// the body says so, an escape tree for each west label; version 16 mixes
// three contexts for every decision (logistic_mixing.h).
constexpr int kWideLabelContexts = 24 * 32;
// Version 16's two further contexts of a flag: the wide one with five bits
// more (the labels two rows up and three along), and the neighbours'
// equality pattern with whether W and N repeat beyond them.
constexpr int kWiderLabelContexts = kWideLabelContexts * 32;
constexpr int kPatternLabelContexts = 24 * 4;
// Version 16's new-label tree by the pair of W and N labels: hashed into
// 2^18 counters (collisions share one, alike on both sides).
constexpr int kPairTreeBits = 18;

// The four flags, in the order they are coded: the label is W's, N's, NE's,
// NW's, else the tree codes it.
enum LabelFlag { kSameWest, kSameNorth, kSameNorthEast, kSameNorthWest, kLabelFlags };

struct LabelForm {
    bool wide_context = false;  // version 15 on
    bool keyed_tree = false;    // version 15, when the body says so
    bool mixed = false;         // version 16: every decision mixed (logistic_mixing.h)
};

// The contexts a pixel's label is coded in.
struct LabelKeys {
    int ctx = 0;      // versions 13, 14: label_context; from 15 wide_label_context
    int wider = 0;    // (16) ctx × 32 + five bits further out
    int pattern = 0;  // (16) the equality pattern × 4 + whether W and N repeat beyond
};

// Version 16's models of one flag.
struct MixedFlag {
    ZeroedArray<MixCounter> by_ctx, by_wider, by_pattern;
    std::array<MixWeights, 24> weights;  // by the neighbours' equality pattern
};

struct LabelModels {
    LabelModels(int k, int bits, const LabelForm& f)
        : keyed(f.keyed_tree), mixed(f.mixed), tree_size(size_t(1) << bits) {
        if (!mixed) {
            tree.resize((keyed ? size_t(k) : 1) * tree_size);
            return;
        }
        for (MixedFlag& m : mixed_flags) {
            m.by_ctx.reset(kWideLabelContexts);
            m.by_wider.reset(kWiderLabelContexts);
            m.by_pattern.reset(kPatternLabelContexts);
        }
        tree_by_west.reset(size_t(k) * tree_size);
        tree_by_north.reset(size_t(k) * tree_size);
        tree_by_pair.reset(size_t(1) << kPairTreeBits);
    }
    // Up to version 15: one model per flag and context, the label MSB first
    // down a tree (node m of key j at j * tree_size + m).
    std::array<std::array<BitModel, kWideLabelContexts>, kLabelFlags> flags;
    std::vector<BitModel> tree;
    bool keyed, mixed;
    size_t tree_size;
    // Version 16.
    std::array<MixedFlag, kLabelFlags> mixed_flags;
    ZeroedArray<MixCounter> tree_by_west, tree_by_north, tree_by_pair;
    MixWeights tree_weights;

    // A flag's prediction (up to version 15 only its p1 counts: its model's).
    MixPrediction flag_prediction(int f, const LabelKeys& k) const {
        if (!mixed) return single(flags[size_t(f)][size_t(k.ctx)]);
        const MixedFlag& m = mixed_flags[size_t(f)];
        return mixed_prediction(m.by_ctx[size_t(k.ctx)], m.by_wider[size_t(k.wider)],
                                m.by_pattern[size_t(k.pattern)], m.weights[size_t(k.ctx / 32)]);
    }
    int flag_p0(int f, const LabelKeys& k) const { return flag_prediction(f, k).p0(); }
    void flag_update(int f, const LabelKeys& k, const MixPrediction& pr, int bit) {
        if (!mixed) return flags[size_t(f)][size_t(k.ctx)].update(bit);
        MixedFlag& m = mixed_flags[size_t(f)];
        mixed_update(m.by_ctx[size_t(k.ctx)], m.by_wider[size_t(k.wider)], m.by_pattern[size_t(k.pattern)],
                     m.weights[size_t(k.ctx / 32)], pr, bit);
    }
    // Node `node` of the new-label tree, for a pixel whose W label is a and N label b.
    MixPrediction tree_prediction(int a, int b, int node) const {
        if (!mixed) return single(tree[tree_index(a, node)]);
        return mixed_prediction(tree_by_west[size_t(a) * tree_size + size_t(node)],
                                tree_by_north[size_t(b) * tree_size + size_t(node)],
                                tree_by_pair[pair_index(a, b, node)], tree_weights);
    }
    int tree_p0(int a, int b, int node) const { return tree_prediction(a, b, node).p0(); }
    void tree_update(int a, int b, int node, const MixPrediction& pr, int bit) {
        if (!mixed) return tree[tree_index(a, node)].update(bit);
        mixed_update(tree_by_west[size_t(a) * tree_size + size_t(node)],
                     tree_by_north[size_t(b) * tree_size + size_t(node)], tree_by_pair[pair_index(a, b, node)],
                     tree_weights, pr, bit);
    }

private:
    static MixPrediction single(const BitModel& m) {
        MixPrediction pr{};
        pr.p1 = 4096 - int(m.p0);
        return pr;
    }
    size_t tree_index(int a, int node) const { return (keyed ? size_t(a) * tree_size : 0) + size_t(node); }
    static size_t pair_index(int a, int b, int node) {
        const uint32_t key = uint32_t(std::min(a, b)) << 16 | uint32_t(std::max(a, b)) << 8 | uint32_t(node);
        return (key * 2654435761u) >> (32 - kPairTreeBits);
    }
};

// Which of the neighbours agree (versions 13 and 14): W = N, N = NE, W = NW
// (missing neighbours are taken from the ones there, as the labels are).
inline int label_context(int a, int b, int c, int d) { return (a == b) | (b == c) << 1 | (a == d) << 2; }

// Version 15's context: which of W, N, NE, NW are equal (their pattern, as
// the first appearance of each label: one of 15, numbered in 24), and
// whether each repeats the next label out along its direction (WW, NN, and
// for NE and NW the labels two along the row above, NNE for NE as well):
// which way a side runs.
inline int wide_label_context(int a, int b, int c, int d, int ww, int nn, int e, int f, int g) {
    const int pb = b == a ? 0 : 1;
    const int pc = c == a ? 0 : c == b ? 1 : 2;
    const int pd = d == a ? 0 : d == b ? 1 : d == c ? 2 : 3;
    const int pattern = pb * 12 + pc * 4 + pd;
    return pattern * 32 + ((a == ww) | (b == nn) << 1 | (c == e) << 2 | (d == f) << 3 | (c == g) << 4);
}

inline int label_bits(int k) {
    int bits = 0;
    while ((1 << bits) < k) ++bits;
    return bits;
}

// What a pixel's label is coded against: the encoder's rate-distortion
// choice (LabelChoosing) prices each candidate with these models.
struct LabelSite {
    LabelModels& m;
    LabelKeys keys;
    int bits, a, b, c, d;
    bool try_c, try_d;
};

// One pass over the map for both directions: `label(x, y, v)` gives
// (encoding, v < 0) or takes (v >= 0) the pixel's label; the coder codes
// it against its neighbours W (a), N (b), NE (c) and NW (d). Returns false
// on a label the decoder cannot accept.
template <class IO, class Label>
bool code_labels(IO& io, int w, int h, int k, const LabelForm& form, Label&& label, LabelModels* models_out = nullptr) {
    if (k <= 1) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (!label(x, y, 0)) return false;
        return true;
    }
    const int bits = label_bits(k);
    LabelModels m(k, bits, form);
    std::vector<uint8_t> rows(3 * size_t(w), 0);  // the two rows before and this one
    for (int y = 0; y < h; ++y) {
        uint8_t* cur = rows.data() + size_t(y % 3) * w;
        const uint8_t* up = rows.data() + size_t((y + 2) % 3) * w;
        const uint8_t* up2 = rows.data() + size_t((y + 1) % 3) * w;
        for (int x = 0; x < w; ++x) {
            const int a = x > 0 ? cur[x - 1] : (y > 0 ? up[x] : 0);
            const int b = y > 0 ? up[x] : a;
            const int c = y > 0 && x + 1 < w ? up[x + 1] : b;
            const int d = y > 0 && x > 0 ? up[x - 1] : b;
            LabelKeys keys;
            if (form.wide_context) {
                const int ww = x > 1 ? cur[x - 2] : a;
                const int nn = y > 1 ? up2[x] : b;
                const int e = y > 0 && x + 2 < w ? up[x + 2] : c;
                const int f = y > 0 && x > 1 ? up[x - 2] : d;
                const int g = y > 1 && x + 1 < w ? up2[x + 1] : c;
                keys.ctx = wide_label_context(a, b, c, d, ww, nn, e, f, g);
                if (form.mixed) {
                    const int nnw = y > 1 && x > 0 ? up2[x - 1] : nn;
                    const int nnee = y > 1 && x + 2 < w ? up2[x + 2] : g;
                    const int www = x > 2 ? cur[x - 3] : ww;
                    const int eee = y > 0 && x + 3 < w ? up[x + 3] : e;
                    keys.wider = keys.ctx * 32 + ((nnw == d) | (nnee == e) << 1 | (nn == a) << 2 |
                                                  (www == ww) << 3 | (eee == e) << 4);
                    keys.pattern = keys.ctx / 32 * 4 + ((a == ww) | (b == nn) << 1);
                }
            } else {
                keys.ctx = label_context(a, b, c, d);
            }
            int v = 0;
            // The neighbours in turn, each once: W, N, NE, NW; else the label.
            const bool try_c = c != a && c != b, try_d = d != a && d != b && d != c;
            label(x, y, -1);  // (encoding: fetches the label into `want`)
            const int want = io.want(LabelSite{m, keys, bits, a, b, c, d, try_c, try_d});
            auto flag = [&](int f, bool value) {
                const MixPrediction pr = m.flag_prediction(f, keys);
                const int bit = io.bit_p0(uint32_t(pr.p0()), value);
                m.flag_update(f, keys, pr, bit);
                return bit;
            };
            if (flag(kSameWest, want == a)) {
                v = a;
            } else if (b != a && flag(kSameNorth, want == b)) {
                v = b;
            } else if (try_c && flag(kSameNorthEast, want == c)) {
                v = c;
            } else if (try_d && flag(kSameNorthWest, want == d)) {
                v = d;
            } else {
                int node = 1;
                for (int i = bits - 1; i >= 0; --i) {
                    const MixPrediction pr = m.tree_prediction(a, b, node);
                    const int bit = io.bit_p0(uint32_t(pr.p0()), (want >> i) & 1);
                    m.tree_update(a, b, node, pr, bit);
                    node = 2 * node + bit;
                }
                v = node - (1 << bits);
                if (v >= k || v == a || v == b || (try_c && v == c) || (try_d && v == d)) return false;
            }
            cur[x] = uint8_t(v);
            if (!label(x, y, v)) return false;
        }
    }
    if (models_out) *models_out = m;
    return true;
}

struct LabelEncoding : RangeEncoding {
    int current = 0;
    int want(const LabelSite&) const { return current; }
};
struct LabelDecoding : RangeDecoding {
    int want(const LabelSite&) const { return 0; }  // (the decoder does not know it: the bits say)
};

constexpr double kMaxChoiceBits = 12.0;
// The share of its bits a pixel's nearest colour is priced at when the
// pixel after it or below it has the same nearest colour: kept, it makes
// that one cheap too (the choice sees only its own pixel's bits).
constexpr double kContinuedShare = 0.4;

// -log2(p0 / 4096) for every p0 a model can hold, in bits.
const std::array<float, 4097>& bit_costs() {
    static const std::array<float, 4097> table = [] {
        std::array<float, 4097> t{};
        t[0] = 12.0f;
        for (int i = 1; i <= 4096; ++i) t[size_t(i)] = float(-std::log2(double(i) / 4096.0));
        return t;
    }();
    return table;
}

// The encoder's rate-distortion choice (LabelChoice): of the labels a pixel
// can take cheaply (a neighbour's) and its nearest colour `current`, the one
// of the least squared error + lambda × bits, priced with the models as they
// stand when the pixel is coded.
struct LabelChoosing : LabelEncoding {
    const Image* target = nullptr;                 // the colours to approach
    size_t pixel = 0;                              // this pixel's index in its planes
    const std::vector<float>* colours = nullptr;  // by coded label
    const std::vector<uint8_t>* nearest = nullptr;  // every pixel's nearest colour (PaletteImage::labels)
    const std::vector<int>* coded = nullptr;        // a PaletteImage label's coded label
    int width = 0, height = 0;
    const LabelModels* pricing = nullptr;  // the models bits are priced with (null: as they stand)
    double lambda = 0;
    const std::array<float, 4097>& cost = bit_costs();

    double bits(int p0, bool bit) const { return cost[size_t(bit ? 4096 - p0 : p0)]; }
    // The bits of label v, given the flags' P(0) at this pixel.
    double rate(const LabelSite& s, const LabelModels& pm, const int p0[kLabelFlags], int v) const {
        double r = bits(p0[kSameWest], v == s.a);
        if (v == s.a) return r;
        if (s.b != s.a) {
            r += bits(p0[kSameNorth], v == s.b);
            if (v == s.b) return r;
        }
        if (s.try_c) {
            r += bits(p0[kSameNorthEast], v == s.c);
            if (v == s.c) return r;
        }
        if (s.try_d) {
            r += bits(p0[kSameNorthWest], v == s.d);
            if (v == s.d) return r;
        }
        int node = 1;
        for (int i = s.bits - 1; i >= 0; --i) {
            const int bit = (v >> i) & 1;
            r += bits(pm.tree_p0(s.a, s.b, node), bit);
            node = 2 * node + bit;
        }
        return r;
    }
    double error(int v) const {
        const int nc = target->channels;
        double e = 0;
        for (int ch = 0; ch < nc; ++ch) {
            const double d = double(target->plane(ch)[pixel]) - (*colours)[size_t(v) * size_t(nc) + size_t(ch)];
            e += d * d;
        }
        return e;
    }
    int want(const LabelSite& s) const {
        if (!target) return current;
        const LabelModels& pm = pricing ? *pricing : s.m;
        int p0[kLabelFlags];
        for (int f = 0; f < kLabelFlags; ++f) p0[f] = pm.flag_p0(f, s.keys);
        const int candidates[4] = {s.a, s.b, s.try_c ? s.c : s.a, s.try_d ? s.d : s.a};
        int best = current;
        // Bits priced at most kMaxChoiceBits (a model grown sure that a
        // context never escapes would otherwise hand whole regions to a
        // neighbour's colour); a nearest colour the pixel after it or below
        // it shares is cheap there when kept here, so its bits count in part.
        auto nearest_at = [&](size_t i) { return (*coded)[(*nearest)[i]]; };
        const size_t x = pixel % size_t(width), y = pixel / size_t(width);
        const bool continued = (x + 1 < size_t(width) && nearest_at(pixel + 1) == current) ||
                               (y + 1 < size_t(height) && nearest_at(pixel + size_t(width)) == current);
        auto price = [&](int v) {
            const double r = std::min(rate(s, pm, p0, v), kMaxChoiceBits);
            return error(v) + lambda * (v == current && continued ? kContinuedShare * r : r);
        };
        double best_cost = price(current);
        for (int v : candidates) {
            if (v == best) continue;
            const double c = price(v);
            if (c < best_cost) {
                best_cost = c;
                best = v;
            }
        }
        return best;
    }
};

inline uint64_t mix(uint64_t h, uint32_t v) {
    h ^= v;
    return h * 0x100000001B3ull;
}

}  // namespace

bool count_colours(const Image& img, size_t limit, ColourCounts& out) {
    const size_t n = size_t(img.width) * size_t(img.height);
    const int nc = img.channels;
    ColourCounts seen;
    seen.channels = nc;
    seen.labels.resize(n);
    // Hash of the pixel's bits -> the colours with that hash (compared bit for bit).
    std::unordered_map<uint64_t, std::vector<uint32_t>> slots;
    std::vector<uint32_t> bits(static_cast<size_t>(nc));
    for (size_t i = 0; i < n; ++i) {
        uint64_t h = 0xCBF29CE484222325ull;
        for (int c = 0; c < nc; ++c) {
            std::memcpy(&bits[size_t(c)], img.plane(c) + i, 4);
            h = mix(h, bits[size_t(c)]);
        }
        std::vector<uint32_t>& slot = slots[h];
        uint32_t found = UINT32_MAX;
        for (uint32_t k : slot)
            if (std::memcmp(&seen.colours[size_t(k) * nc], bits.data(), size_t(nc) * 4) == 0) found = k;
        if (found == UINT32_MAX) {
            if (seen.size() >= limit) return false;
            found = uint32_t(seen.size());
            for (int c = 0; c < nc; ++c) seen.colours.push_back(img.plane(c)[i]);
            seen.counts.push_back(0);
            slot.push_back(found);
        }
        ++seen.counts[found];
        seen.labels[i] = found;
    }
    // Most frequent first (a stable order: ties by first sight).
    std::vector<uint32_t> order(seen.size()), rank(seen.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return seen.counts[a] > seen.counts[b]; });
    out = ColourCounts();
    out.channels = nc;
    for (size_t r = 0; r < order.size(); ++r) {
        rank[order[r]] = uint32_t(r);
        out.counts.push_back(seen.counts[order[r]]);
        for (int c = 0; c < nc; ++c) out.colours.push_back(seen.colours[size_t(order[r]) * nc + c]);
    }
    out.labels.resize(n);
    for (size_t i = 0; i < n; ++i) out.labels[i] = rank[seen.labels[i]];
    return true;
}

double covered_share(const ColourCounts& counts, int k) {
    const size_t take = std::min(counts.size(), size_t(std::max(k, 0)));
    const double covered = std::accumulate(counts.counts.begin(), counts.counts.begin() + ptrdiff_t(take), 0.0);
    const double all = std::accumulate(counts.counts.begin(), counts.counts.end(), 0.0);
    return all > 0 ? covered / all : 1.0;
}

bool make_palette_image(const Image& img, PaletteImage& out) {
    ColourCounts counts;
    if (!count_colours(img, size_t(kMaxPaletteColours), counts)) return false;
    out = PaletteImage();
    out.width = img.width;
    out.height = img.height;
    out.channels = img.channels;
    out.colours = std::move(counts.colours);
    out.labels.assign(counts.labels.begin(), counts.labels.end());
    return true;
}

namespace {

// A colour value as a level of `levels` (255 or 65535): level / levels in
// single precision, as the plugin reads an integer sample, or with
// `either_rounding` also level × (1 / levels), as OIIO converts one (the
// two differ in the last bit for about half the levels; an integer image
// reads either back as its level); -1 when the value is neither.
int32_t as_level(float v, int levels, bool either_rounding) {
    if (!(v >= 0.0f && v <= 1.0f)) return -1;
    const int32_t l = int32_t(std::lround(double(v) * levels));
    if (float(l) / float(levels) == v) return l;
    return either_rounding && float(l) * (1.0f / float(levels)) == v ? l : -1;
}

// The levels every colour value is one of, if any: 255, else 65535, else 0.
int colour_levels(const PaletteImage& p, bool either_rounding) {
    for (int levels : {255, 65535}) {
        bool all = true;
        for (float v : p.colours)
            if (as_level(v, levels, either_rounding) < 0) {
                all = false;
                break;
            }
        if (all) return levels;
    }
    return 0;
}

// The colours as levels, channel by channel the difference from the
// colour before (the first from 0), each channel with its own model.
template <class IO>
bool code_colour_levels(IO& io, int32_t* levels, int k, int channels, int32_t max_level) {
    std::vector<SIntModel> models(static_cast<size_t>(channels));
    for (int i = 0; i < k; ++i)
        for (int c = 0; c < channels; ++c) {
            const int32_t before = i > 0 ? levels[size_t(i - 1) * channels + c] : 0;
            int32_t d = levels[size_t(i) * channels + c] - before;
            if (!io.sint(models[size_t(c)], d)) return false;
            const int64_t v = int64_t(before) + d;
            if (v < 0 || v > max_level) return false;
            levels[size_t(i) * channels + c] = int32_t(v);
        }
    return true;
}

}  // namespace

namespace {

// One body of `version` (13, 14 or 15) with `levels` (0: floats) and, from
// version 15, the label form `form`; `choice`, if given, picks the labels.
// False (a partial body in `out`) once the labels' stream passes `limit` bytes.
bool encode_body(const PaletteImage& in, int levels, bool integer_image, int version, const LabelForm& form,
                 const LabelChoice* choice, size_t limit, std::vector<uint8_t>& out) {
    ByteWriter w(out);
    w.varint(uint64_t(in.size()));
    if (version >= kPaletteLabelFormVersion) w.u8(levels == 0 ? kPaletteFloats : levels == 255 ? kPaletteLevels8 : kPaletteLevels16);
    else if (levels) w.u8(levels == 255 ? kPaletteLevels8 : kPaletteLevels16);
    if (!levels)
        for (float v : in.colours) {
            uint32_t u;
            std::memcpy(&u, &v, 4);
            w.u32le(u);
        }
    if (version >= kPaletteLabelFormVersion) w.u8(form.keyed_tree ? kPaletteKeyedTree : 0);
    // Levels: the colours in increasing order (channel 0 first), so that
    // their differences are small; the labels renumbered to match.
    const int k = in.size(), nc = in.channels;
    std::vector<int32_t> level(in.colours.size());
    std::vector<int> order(static_cast<size_t>(k)), rank(static_cast<size_t>(k));
    for (int i = 0; i < k; ++i) order[size_t(i)] = i;
    if (levels) {
        for (size_t i = 0; i < level.size(); ++i) level[i] = as_level(in.colours[i], levels, integer_image);
        std::sort(order.begin(), order.end(), [&](int a, int b) {
            return std::lexicographical_compare(level.begin() + a * nc, level.begin() + (a + 1) * nc,
                                                level.begin() + b * nc, level.begin() + (b + 1) * nc);
        });
    }
    for (int i = 0; i < k; ++i) rank[size_t(order[size_t(i)])] = i;
    RangeEncoder rc(out);
    LabelChoosing io{{{rc}}};
    std::vector<float> by_label(in.colours.size());  // the colours in coded order
    for (int i = 0; i < k; ++i)
        for (int c = 0; c < nc; ++c) by_label[size_t(i) * nc + c] = in.colours[size_t(order[size_t(i)]) * nc + c];
    io.colours = &by_label;
    if (choice) {
        io.target = choice->target;
        io.lambda = choice->lambda;
        io.nearest = &in.labels;
        io.coded = &rank;
        io.width = in.width;
        io.height = in.height;
    }
    if (levels) {
        std::vector<int32_t> sorted(level.size());
        for (int i = 0; i < k; ++i)
            for (int c = 0; c < nc; ++c) sorted[size_t(i) * nc + c] = level[size_t(order[size_t(i)]) * nc + c];
        code_colour_levels(io, sorted.data(), k, nc, levels);
    }
    const size_t width = size_t(in.width);
    std::unique_ptr<LabelModels> frozen;
    if (choice && choice->frozen_pricing && k > 1) {
        // A dry run of the nearest colours: its final models price the
        // choice, so that a choice does not make the next one cheaper.
        std::vector<uint8_t> scratch;
        RangeEncoder dry_rc(scratch);
        LabelEncoding dry{{dry_rc}};
        frozen = std::make_unique<LabelModels>(k, label_bits(k), form);
        code_labels(dry, in.width, in.height, k, form, [&](int x, int y, int v) {
            if (v < 0) dry.current = rank[in.labels[size_t(y) * width + size_t(x)]];
            return true;
        }, frozen.get());
        io.pricing = frozen.get();
    }
    // (At the end of each row: a stream past the limit ends the coding; the
    // finished stream is at least its bytes so far less one.)
    const bool whole = code_labels(io, in.width, in.height, k, form, [&](int x, int y, int v) {
        if (v < 0) {
            io.pixel = size_t(y) * width + size_t(x);
            io.current = rank[in.labels[io.pixel]];
            return true;
        }
        return x + 1 < in.width || limit == SIZE_MAX || rc.bytes_so_far() <= limit + 1;
    });
    rc.finish();
    return whole;
}

}  // namespace

int encode_palette(const PaletteImage& in, std::vector<uint8_t>& out, bool integer_image, int version,
                   const LabelChoice* choice, size_t limit) {
    const int levels = colour_levels(in, integer_image);
    if (version < kPaletteLabelFormVersion) {
        // (The older forms, for readers of versions 13 and 14: floats need 13.)
        const int v = levels ? kPaletteLevelsVersion : 13;
        return encode_body(in, levels, integer_image, v, LabelForm{}, nullptr, limit, out) ? v : 0;
    }
    if (version >= kPaletteMixedVersion) {
        return encode_body(in, levels, integer_image, kPaletteMixedVersion, LabelForm{true, false, true}, choice,
                           limit, out)
                   ? kPaletteMixedVersion
                   : 0;
    }
    // Both escape trees; the smaller body is kept (one tree learns faster,
    // one per west label predicts the colours beside each colour better).
    std::vector<uint8_t> shared, keyed;
    const bool shared_whole = encode_body(in, levels, integer_image, kPaletteLabelFormVersion,
                                          LabelForm{true, false}, choice, limit, shared);
    const bool keyed_whole = encode_body(in, levels, integer_image, kPaletteLabelFormVersion,
                                         LabelForm{true, true}, choice, limit, keyed);
    if (!shared_whole && !keyed_whole) return 0;
    const std::vector<uint8_t>& best =
        !shared_whole || (keyed_whole && keyed.size() < shared.size()) ? keyed : shared;
    out.insert(out.end(), best.begin(), best.end());
    return kPaletteLabelFormVersion;
}

Status decode_palette(const uint8_t* data, size_t size, int version, int w, int h, int channels, Image* out) {
    ByteReader r(data, size);
    const uint64_t k = r.varint();
    if (!r.ok || k < 1 || k > uint64_t(kMaxPaletteColours) || k > uint64_t(w) * uint64_t(h))
        return Status::failure("corrupt gtri file: bad palette size");
    int levels = 0;
    if (version >= kPaletteLevelsVersion) {
        const int form = r.u8();
        if (!r.ok) return Status::failure("truncated gtri file (palette colours)");
        const bool floats_allowed = version >= kPaletteLabelFormVersion;
        if (form != kPaletteLevels8 && form != kPaletteLevels16 && !(floats_allowed && form == kPaletteFloats))
            return Status::failure("corrupt gtri file: unknown palette colour form");
        levels = form == kPaletteLevels8 ? 255 : form == kPaletteLevels16 ? 65535 : 0;
    }
    if (!levels && r.remaining() < k * uint64_t(channels) * 4)
        return Status::failure("truncated gtri file (palette colours)");
    std::vector<float> colours(size_t(k) * size_t(channels));
    if (!levels)
        for (float& v : colours) {
            const uint32_t u = r.u32le();
            std::memcpy(&v, &u, 4);
            if (!std::isfinite(v) || std::fabs(v) > kMaxColour)
                return Status::failure("corrupt gtri file: bad palette colour");
        }
    LabelForm form;
    if (version >= kPaletteLabelFormVersion) {
        const int model = r.u8();
        if (!r.ok) return Status::failure("truncated gtri file (palette labels)");
        const int allowed = version >= kPaletteMixedVersion ? 0 : int(kPaletteKeyedTree);
        if (model & ~allowed) return Status::failure("corrupt gtri file: unknown palette label model");
        form.wide_context = true;
        form.keyed_tree = model & kPaletteKeyedTree;
        form.mixed = version >= kPaletteMixedVersion;
    }
    RangeDecoder rc(data + r.pos, r.remaining());
    LabelDecoding io{{rc}};
    if (levels) {
        std::vector<int32_t> level(colours.size());
        if (!code_colour_levels(io, level.data(), int(k), channels, levels) || rc.overrun())
            return Status::failure("corrupt gtri file: bad palette colour");
        for (size_t i = 0; i < level.size(); ++i) colours[i] = float(level[i]) / float(levels);
    }
    const size_t plane = size_t(w) * size_t(h);
    const bool ok = code_labels(io, w, h, int(k), form, [&](int x, int y, int v) {
        if (v >= 0 && out)
            for (int c = 0; c < channels; ++c)
                out->data[size_t(c) * plane + size_t(y) * size_t(w) + size_t(x)] = colours[size_t(v) * channels + c];
        return true;
    });
    if (!ok) return Status::failure("corrupt gtri file: bad palette label");
    if (rc.overrun()) return Status::failure("truncated gtri file (palette labels)");
    return Status::success();
}

}  // namespace gtri
