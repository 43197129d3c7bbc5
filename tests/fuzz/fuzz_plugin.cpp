// libFuzzer target: the OIIO reader through an in-memory IOProxy.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <vector>

#ifndef GTRI_PLUGIN_DIR
#error "GTRI_PLUGIN_DIR must name the directory holding gtri.imageio.so"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static bool init = [] {
        OIIO::attribute("plugin_searchpath", GTRI_PLUGIN_DIR);
        return true;
    }();
    (void)init;
    OIIO::Filesystem::IOMemReader reader(const_cast<uint8_t*>(data), size);
    OIIO::ImageSpec config;
    void* p = &reader;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &p);
    config.attribute("gtri:mipmap", 1);
    auto in = OIIO::ImageInput::create("gtri");
    if (!in) return 0;
    OIIO::ImageSpec spec;
    if (in->open("fuzz.gtri", spec, config)) {
        if (uint64_t(spec.width) * uint64_t(spec.height) * uint64_t(spec.nchannels) <= (uint64_t(1) << 22)) {
            std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
            if (in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()) && in->seek_subimage(0, 1)) {
                const OIIO::ImageSpec level = in->spec();  // MIP level 1
                px.resize(size_t(level.width) * level.height * level.nchannels);
                in->read_image(0, 1, 0, level.nchannels, OIIO::TypeDesc::FLOAT, px.data());
            }
        }
        in->close();
    }
    (void)in->geterror();
    return 0;
}
