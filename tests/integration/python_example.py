#!/usr/bin/env python3
"""Reading and writing .gtri with OIIO's Python bindings (the README example).
Run with OIIO_LIBRARY_PATH (or plugin_searchpath) naming the plugin."""
import sys

import numpy as np
import OpenImageIO as oiio

src, dst = sys.argv[1], sys.argv[2]

# Write: any image, with the rate (or quality) as an attribute.
buf = oiio.ImageBuf(src)
buf.specmod().attribute("gtri:bpp", 0.2)
if not buf.write(dst):
    sys.exit("write failed: " + buf.geterror())

# Read it back: the spec carries the codec's figures.
inp = oiio.ImageInput.open(dst)
if inp is None:
    sys.exit("open failed: " + oiio.geterror())
spec = inp.spec()
pixels = inp.read_image(oiio.FLOAT)
inp.close()
print(dst, spec.width, "x", spec.height, spec.nchannels, "channels,",
      spec.getattribute("gtri:vertex_count"), "vertices,", "%.3f bpp" % spec.getattribute("gtri:file_bpp"))
# (A photograph's file is mostly its texture layer, format version 12.)
print("texture layer:", spec.getattribute("gtri:texture_bytes") or 0, "bytes")

ref = oiio.ImageBuf(src).get_pixels(oiio.FLOAT)
mse = float(np.mean((np.asarray(ref) - np.asarray(pixels)) ** 2))
psnr = 10 * np.log10(1.0 / mse)
print("PSNR %.2f dB" % psnr)
sys.exit(0 if psnr > 28 and spec.getattribute("gtri:vertex_count") >= 4 else 1)
