#!/usr/bin/env python3
"""Render passes and HDR against OpenEXR's own codecs and zfp (issue 41).

On the scenes of make_renders.py (render1 the benchmark's, render2 held out):
1. Beauty (R, G, B as half): OpenEXR's DWAA at level 45 and its size; the
   smallest gtri file (gtri:bpp bisected) that reaches DWAA's PSNR in PQ
   space (1.0 = 100 cd/m2, SMPTE ST 2084, peak 1); lossless zip for scale.
2. Depth (Z, float): the smallest zfp stream (fixed accuracy, tolerance
   bisected) and the smallest gtri file whose RMS relative error
   sqrt(mean(((z' - z) / z)^2)) is at most 0.1 %; lossless zip.
3. The whole file (10 channels) through oiiotool to gtri at its default
   and back: the channel list kept, the time.
Usage: render_bench.py [--out bench/render_results.md] [--work DIR]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import OpenImageIO as oiio

from common import REPO  # (and the plugin: GTRI_PLUGIN_DIR, default build/plugin)

HERE = os.path.dirname(os.path.abspath(__file__))


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    return r.returncode == 0, r.stdout + r.stderr


def pixels(path):
    inp = oiio.ImageInput.open(path)
    if not inp:
        raise SystemExit(oiio.geterror())
    a = inp.read_image(oiio.FLOAT)
    inp.close()
    return np.asarray(a, np.float64)


def pq(v):
    y = np.clip(v * 100.0 / 10000.0, 0, 1)
    m1, m2, c1, c2, c3 = 0.1593017578125, 78.84375, 0.8359375, 18.8515625, 18.6875
    p = y ** m1
    return ((c1 + c2 * p) / (1 + c3 * p)) ** m2


def pq_psnr(a, b):
    mse = np.mean((pq(a) - pq(b)) ** 2)
    return 99.0 if mse == 0 else min(99.0, 10 * np.log10(1.0 / mse))


def rel_rms(z, zz):
    return float(np.sqrt(np.mean(((zz - z) / z) ** 2)))


def gtri_file(src, channels, dtype, bpp, out):
    ok, log = run(["oiiotool", "--nosoftwareattrib", src, "--ch", channels, "-d", dtype, "--eraseattrib", ".*",
                   "--attrib", "gtri:bpp", "%.6g" % bpp, "-o", out])
    return ok


def smallest(lo, hi, good, steps=9, log_scale=True):
    """The smallest parameter in [lo, hi] with good(p) (good is monotone), by bisection."""
    best = None
    if not good(hi):
        return None
    best = hi
    for _ in range(steps):
        mid = np.sqrt(lo * hi) if log_scale else (lo + hi) / 2
        if good(mid):
            best, hi = mid, mid
        else:
            lo = mid
    good(best)  # leave the chosen file in place
    return best


def beauty_row(src, work):
    ref_path = os.path.join(work, "beauty_ref.exr")
    run(["oiiotool", src, "--ch", "R,G,B", "-d", "half", "-o", ref_path])
    ref = pixels(ref_path)
    dw = os.path.join(work, "beauty_dwaa.exr")
    run(["oiiotool", ref_path, "--compression", "dwaa:45", "-o", dw])
    dwaa_db = pq_psnr(ref, pixels(dw))
    zp = os.path.join(work, "beauty_zip.exr")
    run(["oiiotool", ref_path, "--compression", "zip", "-o", zp])
    g = os.path.join(work, "beauty.gtri")
    gd = os.path.join(work, "beauty_gtri.exr")
    reached = {}

    def good(bpp):
        if not gtri_file(ref_path, "R,G,B", "half", bpp, g):
            return False
        run(["oiiotool", g, "-o", gd])
        reached[bpp] = (pq_psnr(ref, pixels(gd)), os.path.getsize(g))
        return reached[bpp][0] >= dwaa_db

    bpp = smallest(0.05, 24.0, good)
    gsize, gdb = (reached[bpp][1], reached[bpp][0]) if bpp else (None, max(v[0] for v in reached.values()))
    return {"dwaa bytes": os.path.getsize(dw), "dwaa PQ dB": dwaa_db, "gtri bytes": gsize, "gtri PQ dB": gdb,
            "ratio": gsize / os.path.getsize(dw) if gsize else None, "zip bytes": os.path.getsize(zp)}


def depth_row(src, work):
    ref_path = os.path.join(work, "z_ref.exr")
    run(["oiiotool", src, "--ch", "Z", "-d", "float", "-o", ref_path])
    z = pixels(ref_path)[:, :, 0]
    h, w = z.shape
    raw = os.path.join(work, "z.raw")
    z.astype(np.float32).tofile(raw)
    zs, zo = os.path.join(work, "z.zfp"), os.path.join(work, "z_zfp.raw")
    zfp_size = {}

    def zfp_good(tol):
        run(["zfp", "-q", "-f", "-2", str(w), str(h), "-a", "%.8g" % tol, "-i", raw, "-z", zs, "-o", zo])
        back = np.fromfile(zo, np.float32).reshape(h, w).astype(np.float64)
        zfp_size[tol] = os.path.getsize(zs)
        return rel_rms(z, back) <= 1e-3

    tol = None
    # (A larger tolerance is a smaller stream: bisect for the largest that holds.)
    lo, hi = 1e-6, 100.0
    if zfp_good(lo):
        tol = lo
        for _ in range(20):
            mid = np.sqrt(lo * hi)
            if zfp_good(mid):
                tol, lo = mid, mid
            else:
                hi = mid
    zp = os.path.join(work, "z_zip.exr")
    run(["oiiotool", ref_path, "--compression", "zip", "-o", zp])
    g, gd = os.path.join(work, "z.gtri"), os.path.join(work, "z_gtri.exr")
    reached = {}

    def good(bpp):
        if not gtri_file(ref_path, "Z", "float", bpp, g):
            return False
        run(["oiiotool", g, "-o", gd])
        reached[bpp] = (rel_rms(z, pixels(gd)[:, :, 0]), os.path.getsize(g))
        return reached[bpp][0] <= 1e-3

    bpp = smallest(0.02, 24.0, good)
    gsize = reached[bpp][1] if bpp else None
    best_err = min(v[0] for v in reached.values()) if reached else None
    return {"zfp bytes": zfp_size.get(tol), "gtri bytes": gsize,
            "gtri rel rms %": 100 * (reached[bpp][0] if bpp else best_err),
            "ratio to zfp": gsize / zfp_size[tol] if gsize and tol else None, "zip bytes": os.path.getsize(zp),
            "ratio to zip": gsize / os.path.getsize(zp) if gsize else None}


def whole_row(src, work):
    g, back = os.path.join(work, "all.gtri"), os.path.join(work, "all_back.exr")
    t0 = time.time()
    ok, log = run(["oiiotool", src, "-o", g])
    enc = time.time() - t0
    if not ok:
        return {"ok": False, "log": log[-300:]}
    run(["oiiotool", g, "-o", back])
    names_in = oiio.ImageInput.open(src).spec().channelnames
    names_out = oiio.ImageInput.open(back).spec().channelnames
    return {"channels": len(names_in), "names kept": list(names_in) == list(names_out), "gtri bytes": os.path.getsize(g),
            "zip bytes": os.path.getsize(src), "encode s": enc}


def fmt(v):
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "%.3g" % v if abs(v) < 10 else "%.1f" % v
    return str(v)


def table(rows, cols):
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        out.append("| " + " | ".join(fmt(r.get(c)) for c in cols) + " |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(HERE, "render_results.md"))
    ap.add_argument("--work", default=None)
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="gtri_render_")
    scenes = os.path.join(work, "scenes")
    subprocess.run([sys.executable, os.path.join(HERE, "make_renders.py"), scenes, "--seeds", "1,2"], check=True)
    beauty, depth, whole = [], [], []
    for seed in (1, 2):
        src = os.path.join(scenes, "render%d.exr" % seed)
        d = os.path.join(work, str(seed))
        os.makedirs(d, exist_ok=True)
        label = "render%d%s" % (seed, "" if seed == 1 else " (held out)")
        beauty.append(dict(scene=label, **beauty_row(src, d)))
        depth.append(dict(scene=label, **depth_row(src, d)))
        whole.append(dict(scene=label, **whole_row(src, d)))
        print(beauty[-1], depth[-1], whole[-1], flush=True)
    text = "\n".join([
        "## Render passes and HDR (bench/render_bench.py)", "",
        "Command: `GTRI_PLUGIN_DIR=build/plugin /usr/bin/python3 bench/render_bench.py` ("
        "scenes by bench/make_renders.py, 512x384; gtri at its default effort, `--nosoftwareattrib`, metadata "
        "erased).", "",
        "### Beauty: gtri at the PQ-space PSNR of OpenEXR DWAA:45", "",
        table(beauty, ["scene", "dwaa bytes", "dwaa PQ dB", "gtri bytes", "gtri PQ dB", "ratio", "zip bytes"]), "",
        "### Depth: gtri and zfp at 0.1 % RMS relative error", "",
        table(depth, ["scene", "zfp bytes", "gtri bytes", "gtri rel rms %", "ratio to zfp", "zip bytes",
                      "ratio to zip"]), "",
        "### The whole file (10 channels) through oiiotool at gtri's default", "",
        table(whole, ["scene", "channels", "names kept", "gtri bytes", "zip bytes", "encode s"]), ""])
    with open(a.out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
