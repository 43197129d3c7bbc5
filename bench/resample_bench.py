#!/usr/bin/env python3
"""Reads at other sizes (issue: resolution-independent decode and MIP levels).

1. Enlarging: anti-aliased drawings whose true 4x rendering is known
   (../shared/corpus/plot.png with plot_4x.png; the held-out drawings of
   make_heldout.py with theirs), coded at 0.2 bpp. gtri read at 4x
   (--iconfig gtri:scale 4) against the same file decoded at 1x and
   enlarged with oiiotool --resize:filter=lanczos3, AVIF (defaults and
   avif2) at 0.2 bpp enlarged the same way, and the original itself
   enlarged so (the best any raster can do that way). PSNR against the
   true 4x image.
2. MIP levels: each level k of a 0.2 bpp file against the original
   box-downscaled to the level's size, beside OIIO's box-filtered downscale
   of level 0 (8-bit, as the level is) against the same.
3. Level cost: the full decode of two 4096^2 files (camera enlarged, 0.1 bpp,
   effort 1: the wavelet layer over four corners; aloe_depth enlarged, a
   3,000-vertex mesh with line edges) against parse + render of levels 1
   and 2, and against the render alone (gtri_decode_probe).

usage: GTRI_PLUGIN_DIR=build/plugin /usr/bin/python3 bench/resample_bench.py [--out DIR] [--corpus DIR]
Writes DIR/resample_results.md (default bench/).
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

from common import REPO, image_size, psnr, read_u8, run
from rd_bench import CODECS, bisect_point, gtri_encode

BPP = 0.2


def rgb(path):
    a = read_u8(path)
    return a[:, :, :3] if a.ndim == 3 else a


def enlarge(src, dst, factor=4):
    ok, log = run(["oiiotool", src, "--unmip", "--resize:filter=lanczos3", "%d%%" % (100 * factor), "-o", dst])
    if not ok:
        raise RuntimeError(log)


def upscale_rows(images, work):
    rows = []
    for name, src, truth in images:
        t = rgb(truth)
        g = os.path.join(work, name + ".gtri")
        if not gtri_encode(src, g, BPP, []):
            raise RuntimeError("gtri encode failed: " + src)
        w, h, _ = image_size(src)
        bpp = os.path.getsize(g) * 8.0 / (w * h)
        g4 = os.path.join(work, name + "_g4.png")
        ok, log = run(["oiiotool", "--iconfig", "gtri:scale", "4", "--iconfig", "gtri:mipmap", "0", g, "-o", g4])
        if not ok:
            raise RuntimeError(log)
        g1 = os.path.join(work, name + "_g1.png")
        run(["oiiotool", g, "--unmip", "-o", g1])
        l4 = os.path.join(work, name + "_gl4.png")
        enlarge(g1, l4)
        o4 = os.path.join(work, name + "_ol4.png")
        enlarge(src, o4)
        # How far the two renderings agree: the true 4x image box-filtered
        # to 1x against the 1x original (a renderer that snaps lines to each
        # size's pixel grid draws them apart; no enlargement of the 1x image
        # can score far above what this allows).
        o = np.atleast_3d(rgb(src)).astype(np.float64)
        down = np.atleast_3d(t).astype(np.float64).reshape(o.shape[0], 4, o.shape[1], 4, -1).mean(axis=(1, 3))
        row = {"image": name, "gtri_bpp": bpp, "gtri 4x read": psnr(rgb(g4), t),
               "gtri 1x + lanczos3": psnr(rgb(l4), t), "original + lanczos3": psnr(rgb(o4), t),
               "4x truth at 1x": psnr(np.round(down), o)}
        for codec in ("avif", "avif2"):
            point = bisect_point(CODECS[codec], src, BPP, work)
            if point is None:
                row[codec + " + lanczos3"] = float("nan")
                continue
            a4 = os.path.join(work, name + "_" + codec + "4.png")
            enlarge(point[1], a4)
            row[codec + " + lanczos3"] = psnr(rgb(a4), t)
        rows.append(row)
        print(row, flush=True)
    return rows


def level_rows(images, work):
    rows = []
    for src in images:
        name = os.path.basename(src)
        g = os.path.join(work, "lv_" + name + ".gtri")
        if not gtri_encode(src, g, BPP, []):
            raise RuntimeError("gtri encode failed: " + src)
        w, h, _ = image_size(src)
        l0 = os.path.join(work, "l0.png")
        run(["oiiotool", g, "--unmip", "-o", l0])
        k = 1
        while True:
            lw, lh = -(-w // 2 ** k), -(-h // 2 ** k)
            lk, ok_, bk = (os.path.join(work, f) for f in ("lk.png", "ok.tif", "bk.png"))
            ok, _ = run(["oiiotool", "--iconfig", "gtri:mipmap", "1", g, "--selectmip", str(k), "-o", lk])
            if not ok:
                break
            run(["oiiotool", src, "--resize:filter=box", "%dx%d" % (lw, lh), "-d", "float", "-o", ok_])
            run(["oiiotool", l0, "--resize:filter=box", "%dx%d" % (lw, lh), "-d", "uint8", "-o", bk])
            o = read_float(ok_)
            pl, pb = psnr_float(read_u8(lk) / 255.0, o), psnr_float(read_u8(bk) / 255.0, o)
            rows.append({"image": name, "level": k, "size": "%dx%d" % (lw, lh), "level psnr": pl,
                         "box(level 0) psnr": pb, "difference": pl - pb})
            k += 1
    return rows


def read_float(path):
    import OpenImageIO as oiio
    a = oiio.ImageBuf(path).get_pixels(oiio.FLOAT)
    return a if a.ndim == 3 else a[:, :, None]


def psnr_float(a, b):
    if a.ndim == 2:
        a = a[:, :, None]
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return 99.0 if mse <= 1e-10 else min(99.0, 10 * np.log10(1.0 / mse))


def cost_rows(work, probe, corpus):
    """Each level's read against the full decode, of a 4096^2 photograph
    (camera enlarged: the wavelet layer over four corners) and a 4096^2
    mesh with line edges (aloe_depth enlarged, 3,000 vertices): parse and
    render, and the render alone (what each further level costs a reader,
    which parses a file once)."""
    files = []
    src = os.path.join(work, "cam4k.png")
    run(["oiiotool", os.path.join(REPO, "testimages", "camera.png"), "--resize", "4096x4096", "-o", src])
    g = os.path.join(work, "cam4k.gtri")
    if not gtri_encode(src, g, 0.1, ["--attrib", "gtri:effort", "1"]):
        raise RuntimeError("4096^2 encode failed")
    files.append(("camera 4096², 0.1 bpp, effort 1", g))
    src = os.path.join(work, "aloe4k.png")
    run(["oiiotool", os.path.join(corpus, "aloe_depth.png"), "--resize", "4096x3547", "-o", src])
    g = os.path.join(work, "aloe4k.gtri")
    ok, _ = run(["oiiotool", "--nosoftwareattrib", src, "--attrib", "gtri:vertices", "3000", "--attrib",
                 "gtri:effort", "1", "--attrib", "gtri:texture", "off", "--attrib", "gtri:palette", "off", "-o", g])
    if not ok:
        raise RuntimeError("4096^2 mesh encode failed")
    files.append(("aloe_depth 4096x3547, 3,000 vertices, lines", g))
    rows = []
    for name, g in files:
        for level in (1, 2):
            out = subprocess.run([probe, g, "3", str(level)], capture_output=True, text=True, check=True).stdout.split()
            # "... decode F s level K WxH L s (render R s)"
            full = float(out[out.index("decode") + 1])
            at = out.index("level")
            lev, alone = float(out[at + 3]), float(out[at + 6])
            rows.append({"file": name, "level": level, "size": out[at + 2], "full decode s": full, "level s": lev,
                         "ratio": lev / full, "render alone s": alone, "render ratio": alone / full})
    return rows


def table(rows, keys, fmt):
    out = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        out.append("| " + " | ".join(fmt(k, r[k]) for k in keys) + " |")
    return "\n".join(out)


def fmt(k, v):
    if isinstance(v, float):
        return "%.3f" % v if k.endswith("bpp") or k.endswith(" s") or k.endswith("ratio") else "%.2f" % v
    return str(v)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(REPO, "bench"))
    ap.add_argument("--corpus", default=os.path.join(REPO, "..", "shared", "corpus"))
    ap.add_argument("--probe", default=os.path.join(REPO, "build", "bench", "gtri_decode_probe"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as work:
        held = os.path.join(work, "heldout")
        subprocess.run([sys.executable, os.path.join(REPO, "bench", "make_heldout.py"), held], check=True,
                       stdout=subprocess.DEVNULL)
        drawings = [("plot", os.path.join(args.corpus, "plot.png"), os.path.join(args.corpus, "plot_4x.png"))]
        for n in ("chart2", "pie", "icon", "lineart", "cartoon"):
            drawings.append((n, os.path.join(held, n + ".png"), os.path.join(held, n + "_4x.png")))
        up = upscale_rows(drawings, work)
        levels = level_rows([os.path.join(REPO, "testimages", n) for n in ("plot.png", "pic5.png", "camera.png")], work)
        cost = cost_rows(work, args.probe, args.corpus)
    cmd = "GTRI_PLUGIN_DIR=build/plugin /usr/bin/python3 bench/resample_bench.py"
    md = ["## Reads at other sizes", "", "Command: `%s`" % cmd, "",
          "### Enlarged 4x from %.1f bpp (PSNR, dB, against the true 4x rendering)" % BPP, "",
          "The last column: the true 4x rendering box-filtered to 1x against the 1x image, how far the two "
          "renderings agree (matplotlib snaps lines to each size's pixel grid).", "",
          table(up, ["image", "gtri_bpp", "gtri 4x read", "gtri 1x + lanczos3", "avif + lanczos3", "avif2 + lanczos3",
                     "original + lanczos3", "4x truth at 1x"], fmt), "",
          "### MIP levels of %.1f bpp files (PSNR against the original box-downscaled)" % BPP, "",
          table(levels, ["image", "level", "size", "level psnr", "box(level 0) psnr", "difference"], fmt), "",
          "### Level cost (best of 3, both cores; level: parse and render, as a first read; render alone: "
          "a further level of an open file)", "",
          table(cost, ["file", "level", "size", "full decode s", "level s", "ratio", "render alone s",
                       "render ratio"], fmt), ""]
    with open(os.path.join(args.out, "resample_results.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
