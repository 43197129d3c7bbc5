#!/usr/bin/env python3
"""Photographs not in the corpus, for the held-out rows of bench/RESULTS.md:
taken from Debian's python3-skimage and opencv-doc packages (downloaded with
apt-get download, unpacked with dpkg -x, nothing installed) and written as
8-bit PNG into DIR.

usage: make_heldout_photos.py DIR
"""
import os
import subprocess
import sys
import tempfile

import OpenImageIO as oiio

# (package, path inside it, name in DIR)
PHOTOS = [
    ("python3-skimage", "usr/lib/python3/dist-packages/skimage/data/chelsea.png", "chelsea.png"),
    ("python3-skimage", "usr/lib/python3/dist-packages/skimage/data/coins.png", "coins.png"),
    ("python3-skimage", "usr/lib/python3/dist-packages/skimage/data/grass.png", "grass.png"),
    ("opencv-doc", "usr/share/doc/opencv-doc/examples/data/rubberwhale1.png", "rubberwhale.png"),
    ("opencv-doc", "usr/share/doc/opencv-doc/examples/data/baboon.jpg", "baboon.png"),
    ("opencv-doc", "usr/share/doc/opencv-doc/examples/data/fruits.jpg", "fruits.png"),
]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="gtri_photos_")
    for pkg in sorted({p[0] for p in PHOTOS}):
        subprocess.run(["apt-get", "download", pkg], cwd=work, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        deb = [f for f in os.listdir(work) if f.startswith(pkg + "_") and f.endswith(".deb")][0]
        subprocess.run(["dpkg", "-x", deb, os.path.join(work, pkg)], cwd=work, check=True)
    for pkg, path, name in PHOTOS:
        buf = oiio.ImageBuf(os.path.join(work, pkg, path))
        # 8-bit, without alpha (the benchmarks erase the metadata themselves).
        if buf.nchannels == 4:
            buf = oiio.ImageBufAlgo.channels(buf, (0, 1, 2))
        if not buf.write(os.path.join(out, name), oiio.UINT8):
            sys.exit(buf.geterror())
        print(name, buf.spec().width, "x", buf.spec().height, buf.nchannels)
    subprocess.run(["rm", "-rf", work])


if __name__ == "__main__":
    main()
