#include "format/text_coder.h"

#include <cstring>

namespace gtri {

namespace {

// The priming text (docs/FORMAT.md, "M: metadata", reproduces it and a
// test holds the two equal). Part of the format: never change it, a new
// dictionary is a new version. It is what image metadata is made of: the
// commands of OIIO's tools with gtri's options, file names, the software,
// cameras and colour spaces that name themselves in files, a date.
constexpr const char kDictionary[] =
    "OpenImageIO 2.4.7.1 : oiiotool input.png --attrib gtri:bpp 0.1 -o output.gtri\n"
    "OpenImageIO 2.5.0 : oiiotool image.exr --compression gtri:90 -o image.gtri\n"
    "oiiotool --nosoftwareattrib in.tif --attrib gtri:effort 2 --attrib gtri:metadata image -o out.gtri\n"
    "oiiotool -i:ch=R,G,B photo.jpg --resize 50% --colorconvert sRGB linear --ch R,G,B,A -d uint8 -d half "
    "-d float --eraseattrib Exif:ImageHistory --iconfig gtri:mipmap 0 --autocc -o /tmp/render.exr\n"
    "oiiotool /home/user/Pictures/IMG_0001.JPG --fit 1920x1080 --cut 0,0,100,100 --over --add --sub --mul "
    "--flip --flop --rotate 90 --unmip -o /tmp/out.tiff\n"
    "maketx texture.tif -o texture.tx; iconvert input.tga output.bmp; C:\\Users\\user\\Documents\\\n"
    "/Users/user/Desktop/ .jpeg .webp .avif .jxl .dpx .hdr .psd .gif .heic\n"
    "Adobe Photoshop CC 2019 (Windows) Adobe Photoshop Lightroom Classic 12.0 (Macintosh) GIMP 2.10.34 "
    "Pixelmator ImageMagick 6.9.11-60 Q16 darktable 4.2.1 Blender 3.6.0 Inkscape gnome-screenshot\n"
    "sRGB Linear lin_rec709 ACEScg scene_linear Rec709 Gamma2.2 inch cm none\n"
    "Canon EOS 5D Mark IV NIKON CORPORATION NIKON D850 SONY ILCE-7M3 Apple iPhone 14 Pro FUJIFILM OLYMPUS\n"
    "2026:12:24 12:00:00 Copyright (c) All rights reserved. File written by CREATOR: quality = 90\n";

constexpr int kContextBits = 14;           // the LZP table: 2^14 hashed 3-byte contexts
constexpr int kCountLimit = 60;            // literal counts are halved past this
constexpr uint32_t kOrder1Weight = 16;     // an order-1 observation counts 16 order-0 ones
constexpr uint32_t kMinP = 31, kMaxP = 4096 - 31;

uint32_t context_hash(uint8_t c1, uint8_t c2, uint8_t c3) {
    const uint32_t key = uint32_t(c1) | uint32_t(c2) << 8 | uint32_t(c3) << 16;
    return (key * 2654435761u) >> (32 - kContextBits);
}

// P(0) in 1/4096 from counts: (2·n0 + 1) / (2·(n0 + n1) + 2), clamped.
uint32_t count_p0(uint32_t n0, uint32_t n1) {
    const uint32_t p = (2 * n0 + 1) * 4096 / (2 * (n0 + n1) + 2);
    return p < kMinP ? kMinP : p > kMaxP ? kMaxP : p;
}

}  // namespace

const char* text_model_dictionary() { return kDictionary; }

TextModel::TextModel()
    : last_at_(size_t(1) << kContextBits, -1), order1_(std::make_unique<std::array<Counts, 256 * 256>>()) {
    const size_t n = sizeof(kDictionary) - 1;
    history_.reserve(n + 256);
    // Priming: every byte of the dictionary updates the models as if coded.
    for (size_t i = 0; i < n; ++i)
        code_byte([](BitModel& m, int bit) { m.update(bit); return bit; }, uint8_t(kDictionary[i]));
    // The first byte coded for real starts without a running match.
    match_ = -1;
    run_ = 0;
}

int TextModel::guess() const {
    if (match_ >= 0) return history_[size_t(match_)];
    const size_t i = history_.size();
    if (i < 3) return -1;
    const int32_t at = last_at_[context_hash(history_[i - 1], history_[i - 2], history_[i - 3])];
    return at >= 0 ? history_[size_t(at)] : -1;
}

uint32_t TextModel::literal_p0(int node) const {
    const Counts& a = order0_[size_t(node)];
    const uint8_t prev = history_.empty() ? 0 : history_.back();
    const Counts& b = (*order1_)[size_t(prev) * 256 + size_t(node)];
    const uint32_t wa = uint32_t(a.n0) + a.n1 + 1, wb = kOrder1Weight * (uint32_t(b.n0) + b.n1);
    return (count_p0(a.n0, a.n1) * wa + count_p0(b.n0, b.n1) * wb) / (wa + wb);
}

void TextModel::count_literal_bit(int node, int bit) {
    const uint8_t prev = history_.empty() ? 0 : history_.back();
    for (Counts* c : {&order0_[size_t(node)], &(*order1_)[size_t(prev) * 256 + size_t(node)]}) {
        (bit ? c->n1 : c->n0)++;
        if (c->n0 + c->n1 > kCountLimit) {
            c->n0 = uint8_t((c->n0 + 1) / 2);
            c->n1 = uint8_t((c->n1 + 1) / 2);
        }
    }
}

void TextModel::append(uint8_t byte, bool guessed) {
    const size_t i = history_.size();
    // The context's next occurrence is looked up where the current match ended.
    int32_t next_match = -1;
    if (guessed) {
        const int32_t from = match_ >= 0 ? match_
                                         : last_at_[context_hash(history_[i - 1], history_[i - 2], history_[i - 3])];
        next_match = from + 1;
        ++run_;
    } else {
        run_ = 0;
    }
    if (i >= 3) last_at_[context_hash(history_[i - 1], history_[i - 2], history_[i - 3])] = int32_t(i);
    history_.push_back(byte);
    // (A match that reaches the end of the history has nothing to guess from.)
    match_ = next_match >= 0 && size_t(next_match) < history_.size() ? next_match : -1;
}

// One byte through the model: the guess flag, then (on a miss) the literal.
// code_bit codes or decodes one decision with the given model and returns
// the bit; `byte` is the encoder's byte (the decoder passes 0, its code_bit
// ignores what it is given).
template <class Code>
uint8_t TextModel::code_byte(Code&& code_bit, int byte) {
    const int g = guess();
    if (g >= 0) {
        BitModel& flag = hit_[size_t(run_ < 15 ? run_ : 15)];
        if (code_bit(flag, byte == g ? 1 : 0)) {
            append(uint8_t(g), true);
            return uint8_t(g);
        }
    }
    int node = 1;
    for (int k = 7; k >= 0; --k) {
        BitModel p;
        p.p0 = uint16_t(literal_p0(node));
        const int bit = code_bit(p, (byte >> k) & 1);
        count_literal_bit(node, bit);
        node = node * 2 + bit;
    }
    const uint8_t out = uint8_t(node - 256);
    append(out, false);
    return out;
}

void TextModel::encode(RangeEncoder& rc, uint8_t byte) {
    code_byte([&rc](BitModel& m, int bit) { rc.encode(m, bit); return bit; }, byte);
}

uint8_t TextModel::decode(RangeDecoder& rc) {
    return code_byte([&rc](BitModel& m, int) { return rc.decode(m); }, 0);
}

}  // namespace gtri
