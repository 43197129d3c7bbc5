// The symbols OIIO looks for when it loads gtri.imageio.so.
#include <OpenImageIO/imageio.h>

#include "gtri_imageio.h"

OIIO_NAMESPACE_USING

OIIO_PLUGIN_EXPORTS_BEGIN

OIIO_EXPORT int gtri_imageio_version = OIIO_PLUGIN_VERSION;

OIIO_EXPORT const char* gtri_imageio_library_version() { return gtri::version_string(); }

OIIO_EXPORT ImageInput* gtri_input_imageio_create() { return new GtriInput; }
OIIO_EXPORT const char* gtri_input_extensions[] = {"gtri", nullptr};

OIIO_EXPORT ImageOutput* gtri_output_imageio_create() { return new GtriOutput; }
OIIO_EXPORT const char* gtri_output_extensions[] = {"gtri", nullptr};

OIIO_PLUGIN_EXPORTS_END
