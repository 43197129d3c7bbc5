#include "reader_hints.h"

#include <OpenImageIO/strutil.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "option_reader.h"
#include "wireframe.h"

namespace gtri_plugin {
using namespace OIIO;

namespace {

bool is_hint(string_view name) {
    for (const char* h : {"gtri:scale", "gtri:resolution", "gtri:mipmap", "gtri:wireframe"})
        if (Strutil::iequals(name, h)) return true;
    return false;
}

// "W x H", "WxH" (any case, spaces allowed) or two ints.
bool size_of(const ParamValue& p, double& w, double& h) {
    const TypeDesc t = p.type();
    if (t.basetype == TypeDesc::INT32 && t.aggregate == TypeDesc::SCALAR && t.arraylen == 2) {
        const int* v = static_cast<const int*>(p.data());
        w = v[0];
        h = v[1];
        return true;
    }
    if (t != TypeDesc::STRING) return false;
    const std::string s = Strutil::lower(p.get_string());
    const size_t x = s.find('x');
    return x != std::string::npos && parse_number(s.substr(0, x), w) && parse_number(s.substr(x + 1), h);
}

}  // namespace

bool reader_hints_from_config(const ImageSpec& config, int file_w, int file_h, ReadHints& hints, std::string& error) {
    OptionReader r{config, error};
    hints = ReadHints();
    hints.width = file_w;
    hints.height = file_h;
    for (const ParamValue& p : config.extra_attribs)
        if (Strutil::istarts_with(p.name(), "gtri:") && !is_hint(p.name()))
            return r.fail(Strutil::fmt::format(
                "unknown reader hint {} (the hints are gtri:scale, gtri:resolution, gtri:mipmap and gtri:wireframe)",
                p.name()));
    const ParamValue* scale = r.find("gtri:scale");
    const ParamValue* resolution = r.find("gtri:resolution");
    if (scale && resolution) return r.fail("give gtri:scale or gtri:resolution, not both");
    double w = file_w, h = file_h;
    if (scale) {
        double s = 1;
        if (!r.number("gtri:scale", 1.0 / 16, 16, false, s, "a number from 1/16 (0.0625) to 16")) return false;
        w = std::max(1.0, std::round(file_w * s));
        h = std::max(1.0, std::round(file_h * s));
    }
    if (resolution && (!size_of(*resolution, w, h) || w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h)))
        return r.fail(Strutil::fmt::format("gtri:resolution must be a size \"WxH\" in whole pixels, not \"{}\"",
                                           text_of(*resolution)));
    if (w > kMaxReadSide || h > kMaxReadSide || w * h > double(kMaxReadPixels))
        return r.fail(Strutil::fmt::format("a read of {:.0f}x{:.0f} pixels is larger than gtri reads (at most {} a "
                                           "side and {} pixels)",
                                           w, h, kMaxReadSide, kMaxReadPixels));
    hints.width = int(w);
    hints.height = int(h);
    hints.resampled = hints.width != file_w || hints.height != file_h;
    // (Tools such as iv pass no hints: the environment stands in.)
    const char* env = std::getenv("GTRI_MIPMAP");
    hints.mipmap = env && *env && std::strcmp(env, "0") != 0;
    if (!r.on_off("gtri:mipmap", hints.mipmap)) return false;
    hints.wireframe = wireframe_requested(config.get_int_attribute("gtri:wireframe", -1));
    return true;
}

int mip_level_count(const ReadHints& hints) {
    if (!hints.mipmap) return 1;
    int levels = 1;
    for (int side = std::max(hints.width, hints.height); side > 1; side >>= 1) ++levels;
    return levels;
}

void mip_level_size(const ReadHints& hints, int level, int& w, int& h) {
    const int64_t f = int64_t(1) << level;
    w = int((hints.width + f - 1) / f);
    h = int((hints.height + f - 1) / f);
}

}  // namespace gtri_plugin
