// OpenJPEG's own decode time, without a process or an image writer around
// it: the counterpart of gtri_decode_probe, so that speed_bench.py can set
// the two codecs side by side in memory. Reads a .j2k/.jp2 file into memory
// and times opj_read_header + opj_decode + opj_end_decompress from a memory
// stream (best of `repeats` runs), on `threads` threads (opj_decompress's
// default is 1).
//   usage: opj_decode_probe file.j2k [repeats] [threads]
#include <openjpeg.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

struct MemoryReader {
    const std::vector<unsigned char>* data;
    size_t pos;
};

OPJ_SIZE_T read_bytes(void* buffer, OPJ_SIZE_T n, void* user) {
    auto* r = static_cast<MemoryReader*>(user);
    const size_t left = r->data->size() - r->pos;
    if (left == 0) return OPJ_SIZE_T(-1);  // end of stream, as OpenJPEG expects
    const size_t k = std::min<size_t>(n, left);
    std::memcpy(buffer, r->data->data() + r->pos, k);
    r->pos += k;
    return k;
}

OPJ_OFF_T skip_bytes(OPJ_OFF_T n, void* user) {
    auto* r = static_cast<MemoryReader*>(user);
    const OPJ_OFF_T left = OPJ_OFF_T(r->data->size() - r->pos);
    const OPJ_OFF_T k = std::max<OPJ_OFF_T>(-OPJ_OFF_T(r->pos), std::min(n, left));
    r->pos = size_t(OPJ_OFF_T(r->pos) + k);
    return k;
}

OPJ_BOOL seek_to(OPJ_OFF_T n, void* user) {
    auto* r = static_cast<MemoryReader*>(user);
    if (n < 0 || size_t(n) > r->data->size()) return OPJ_FALSE;
    r->pos = size_t(n);
    return OPJ_TRUE;
}

void quiet(const char*, void*) {}

void report_error(const char* msg, void*) { std::fprintf(stderr, "openjpeg: %s", msg); }

// One decode from memory; returns the image (caller destroys) or nullptr.
opj_image_t* decode_once(const std::vector<unsigned char>& file, OPJ_CODEC_FORMAT format, int threads) {
    MemoryReader reader{&file, 0};
    opj_stream_t* stream = opj_stream_create(1 << 20, OPJ_TRUE);
    opj_stream_set_user_data(stream, &reader, nullptr);
    opj_stream_set_user_data_length(stream, file.size());
    opj_stream_set_read_function(stream, read_bytes);
    opj_stream_set_skip_function(stream, skip_bytes);
    opj_stream_set_seek_function(stream, seek_to);
    opj_codec_t* codec = opj_create_decompress(format);
    opj_set_info_handler(codec, quiet, nullptr);
    opj_set_warning_handler(codec, quiet, nullptr);
    opj_set_error_handler(codec, report_error, nullptr);
    opj_dparameters_t params;
    opj_set_default_decoder_parameters(&params);
    opj_image_t* image = nullptr;
    bool ok = opj_setup_decoder(codec, &params) && opj_codec_set_threads(codec, threads) &&
              opj_read_header(stream, codec, &image) && opj_decode(codec, stream, image) &&
              opj_end_decompress(codec, stream);
    opj_destroy_codec(codec);
    opj_stream_destroy(stream);
    if (!ok) {
        opj_image_destroy(image);
        return nullptr;
    }
    return image;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s file.j2k [repeats] [threads]\n", argv[0]);
        return 2;
    }
    std::ifstream f(argv[1], std::ios::binary);
    if (!f) {
        std::fprintf(stderr, "%s: cannot open %s\n", argv[0], argv[1]);
        return 1;
    }
    const std::vector<unsigned char> file((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
    const int threads = argc > 3 ? std::max(1, std::atoi(argv[3])) : 1;
    const std::string name = argv[1];
    const bool jp2 = name.size() > 4 && name.compare(name.size() - 4, 4, ".jp2") == 0;
    double best = 1e30;
    unsigned w = 0, h = 0, c = 0;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        opj_image_t* image = decode_once(file, jp2 ? OPJ_CODEC_JP2 : OPJ_CODEC_J2K, threads);
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!image) {
            std::fprintf(stderr, "%s: cannot decode\n", argv[1]);
            return 1;
        }
        w = image->x1 - image->x0;
        h = image->y1 - image->y0;
        c = image->numcomps;
        opj_image_destroy(image);  // outside the timed span, as gtri_decode_probe's image
        best = std::min(best, t);
    }
    std::printf("%s %ux%ux%u threads %d decode %.4f s\n", argv[1], w, h, c, threads, best);
    return 0;
}
