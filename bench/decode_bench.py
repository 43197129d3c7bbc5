#!/usr/bin/env python3
"""The decoder's time in memory against an earlier build's (issue 37 asks
the decode to stay within 1.3x of the day it was filed): every geometric
corpus image at 0.05, 0.1 and 0.2 bpp, encoded by each build's plugin
through oiiotool, each file timed by its own build's gtri_decode_probe
(best of --repeats decodes, both cores), side by side with the layers the
new file holds.

The earlier build is any checkout built as usual, for example the commit
before the issue's first change:
  git worktree add /tmp/base aa54a2e && cmake -S /tmp/base -B /tmp/base/build \\
      -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/base/build -j2 \\
      --target gtri_imageio gtri_decode_probe

Usage: python3 bench/decode_bench.py --base /tmp/base/build [--new build]
           [--work DIR] [--out bench/decode_results.md] [--repeats 40]
Files already in --work are reused (DIR/<image>_<bpp>_<base|new>.gtri).
"""
import argparse
import os
import subprocess

from common import REPO

IMAGES = "phantom,horse,logo,pic5,pic6,smarties,aloe_depth,plot"
RATES = (0.05, 0.1, 0.2)


def encode(build, src, bpp, dst):
    if os.path.exists(dst):
        return
    env = dict(os.environ, OIIO_LIBRARY_PATH=os.path.join(build, "plugin"))
    subprocess.run(["oiiotool", src, "--nosoftwareattrib", "--attrib", "gtri:bpp", str(bpp), "-o", dst],
                   env=env, check=True, capture_output=True)


def decode_seconds(build, path, repeats):
    out = subprocess.run([os.path.join(build, "bench", "gtri_decode_probe"), path, str(repeats)],
                         check=True, capture_output=True, text=True).stdout.split()
    return float(out[out.index("decode") + 1]), int(out[out.index("vertices") + 1])


def layers(build, path):
    """The new file's layers, from gtri_stream_probe's bit counts."""
    out = subprocess.run([os.path.join(build, "bench", "gtri_stream_probe"), path],
                         check=True, capture_output=True, text=True).stdout.split("\n")[0].split(",")
    bits = [int(v) for v in out]
    names = []
    if bits[4]:
        names.append("sharp edges")
    if bits[6]:
        names.append("lines")
    if bits[7]:
        names.append("texture")
    if bits[8]:
        names.append("palette")
    return ", ".join(names) or "mesh"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", required=True, help="the earlier build directory")
    ap.add_argument("--new", default=os.path.join(REPO, "build"))
    ap.add_argument("--work", default="/tmp/gtri_decode_bench")
    ap.add_argument("--corpus", default=os.path.join(REPO, "..", "shared", "corpus"))
    ap.add_argument("--images", default=IMAGES)
    ap.add_argument("--repeats", type=int, default=40)
    ap.add_argument("--out", default=os.path.join(REPO, "bench", "decode_results.md"))
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    rows = []
    for image in a.images.split(","):
        src = os.path.join(a.corpus, image + ".png")
        for bpp in RATES:
            cells = {}
            for tag, build in (("base", a.base), ("new", a.new)):
                f = os.path.join(a.work, "%s_%s_%s.gtri" % (image, bpp, tag))
                encode(build, src, bpp, f)
                cells[tag] = (os.path.getsize(f),) + decode_seconds(build, f, a.repeats)
            new_file = os.path.join(a.work, "%s_%s_new.gtri" % (image, bpp))
            rows.append((image, bpp, cells, layers(a.new, new_file)))
            print(rows[-1], flush=True)
    lines = ["## Decode time in memory against an earlier build", "",
             "Command: `python3 bench/decode_bench.py --base <earlier build> --repeats %d` (gtri_decode_probe, "
             "best of %d decodes, both cores; each file made by its own build's plugin at the rate)." %
             (a.repeats, a.repeats), "",
             "| image | bpp | base bytes | base vertices | base ms | new bytes | new vertices | new layers | new ms | ratio |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for image, bpp, c, lay in rows:
        b, n = c["base"], c["new"]
        lines.append("| %s | %s | %d | %d | %.2f | %d | %d | %s | %.2f | %.2f |" %
                     (image, bpp, b[0], b[2], 1000 * b[1], n[0], n[2], lay, 1000 * n[1], n[1] / b[1]))
    with open(a.out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
