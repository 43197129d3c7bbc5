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
   and back: the channel list (names and types) kept, the time.
4. The corpus's coffee_hdr.exr as a beauty (1.) and aloe_depth.png as a
   float depth (2.; Z = 100 / disparity).
5. 4 and 36 channels of render1 through oiiotool and back: the time per
   channel.
Usage: render_bench.py [--out bench/render_results.md] [--work DIR] [--corpus ../shared/corpus]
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
    return best


def from_target(target, top, good, target_only, up_steps=6):
    """The target rate first: holding there, the smallest below it (down to
    a quarter of it); missing it, the smallest up to `top`. target_only:
    the target alone (None where it misses). (Bisecting from a fixed 24 bpp
    cost hours on coffee_hdr, which DWAA keeps at ~17 bpp.)"""
    if good(target):
        return target if target_only else smallest(target / 4, target, good, steps=6)
    return None if target_only else smallest(target, top, good, steps=up_steps)


def beauty_row(src, work, target_only=False):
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
        if bpp not in reached:
            if not gtri_file(ref_path, "R,G,B", "half", bpp, g):
                return False
            run(["oiiotool", g, "-o", gd])
            reached[bpp] = (pq_psnr(ref, pixels(gd)), os.path.getsize(g))
        return reached[bpp][0] >= dwaa_db

    # The target: a third of DWAA's size (searched up to DWAA's own).
    h, w = ref.shape[:2]
    third = os.path.getsize(dw) / 3 * 8 / (w * h)
    bpp = from_target(third, 3 * third, good, target_only, up_steps=5)
    gsize, gdb = (reached[bpp][1], reached[bpp][0]) if bpp else (None, max(v[0] for v in reached.values()))
    return {"dwaa bytes": os.path.getsize(dw), "dwaa PQ dB": dwaa_db, "gtri bytes": gsize, "gtri PQ dB": gdb,
            "ratio": gsize / os.path.getsize(dw) if gsize else None, "zip bytes": os.path.getsize(zp),
            "PQ dB at a third": reached[third][0],
            "j2k PQ dB at a third": j2k_pq_db(ref, reached[third][1], work)}


def j2k_pq_db(ref, size, work):
    """OpenJPEG's PQ-space PSNR at `size` bytes (its rate control, -r),
    coding the 16-bit PQ image of `ref` (what a user picking JPEG 2000 for
    HDR would write)."""
    h, w = ref.shape[:2]
    src, j2k, back = (os.path.join(work, n) for n in ("beauty_pq16.png", "beauty.j2k", "beauty_j2k.png"))
    out = oiio.ImageOutput.create(src)
    out.open(src, oiio.ImageSpec(w, h, 3, oiio.UINT16))
    out.write_image(np.round(pq(ref) * 65535).astype(np.uint16))
    out.close()
    ok, _ = run(["opj_compress", "-i", src, "-o", j2k, "-I", "-r", "%g" % (w * h * 3 * 2 / size)])
    ok = ok and run(["opj_decompress", "-i", j2k, "-o", back])[0]
    if not ok:
        return None
    mse = np.mean((pixels(back) - pq(ref)) ** 2)
    return 99.0 if mse == 0 else min(99.0, 10 * np.log10(1.0 / mse))


def depth_row(src, work, target_only=False):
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
        if bpp not in reached:
            if not gtri_file(ref_path, "Z", "float", bpp, g):
                return False
            run(["oiiotool", g, "-o", gd])
            reached[bpp] = (rel_rms(z, pixels(gd)[:, :, 0]), os.path.getsize(g))
        return reached[bpp][0] <= 1e-3

    # The target: a tenth of zfp's size (searched up to zfp's own).
    if tol is not None:
        tenth = zfp_size[tol] / 10 * 8 / (w * h)
        bpp = from_target(tenth, 10 * tenth, good, target_only)
    else:
        bpp = smallest(0.02, 24.0, good)
    gsize = reached[bpp][1] if bpp else None
    best_err = min(v[0] for v in reached.values()) if reached else None
    return {"zfp bytes": zfp_size.get(tol), "gtri bytes": gsize,
            "gtri rel rms %": 100 * (reached[bpp][0] if bpp else best_err),
            "ratio to zfp": gsize / zfp_size[tol] if gsize and tol else None, "zip bytes": os.path.getsize(zp),
            "rel rms % at a tenth": 100 * reached[tenth][0] if tol is not None and tenth in reached else None,
            "ratio to zip": gsize / os.path.getsize(zp) if gsize else None}


def channel_list(path):
    """Each channel's name and type, as iinfo lists them."""
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    inp.close()
    types = list(spec.channelformats) or [spec.format] * spec.nchannels
    return [(n, str(t)) for n, t in zip(spec.channelnames, types)]


def types_arg(channels):
    """oiiotool's -d for one type per channel (it writes one type otherwise)."""
    return ",".join("%s=%s" % (n, t) for n, t in channels)


def whole_row(src, work):
    g, back = os.path.join(work, "all.gtri"), os.path.join(work, "all_back.exr")
    channels = channel_list(src)
    t0 = time.time()
    ok, log = run(["oiiotool", src, "-d", types_arg(channels), "-o", g])
    enc = time.time() - t0
    if not ok:
        return {"ok": False, "log": log[-300:]}
    run(["oiiotool", g, "-d", types_arg(channels), "-o", back])
    out = channel_list(back)
    return {"channels": len(channels), "names kept": [n for n, _ in channels] == [n for n, _ in out],
            "types kept": channels == out and channel_list(g) == channels, "gtri bytes": os.path.getsize(g),
            "zip bytes": os.path.getsize(src), "encode s": enc}


def channels_row(src, work, count):
    """The render's first `count` channels (past its ten, more AOVs made from
    them: each a scaled copy of one, as a light group is of the beauty),
    through oiiotool to gtri at its default and back: the time per channel."""
    inp = oiio.ImageInput.open(src)
    spec = inp.spec()
    px = np.asarray(inp.read_image(oiio.FLOAT), np.float32)
    inp.close()
    os.makedirs(work, exist_ok=True)  # (also when the scenes' rows did not run)
    names, planes = [], []
    for k in range(count):
        base = k % spec.nchannels
        names.append(spec.channelnames[base] if k < spec.nchannels else "aov%d.%s" % (k // spec.nchannels,
                                                                                        spec.channelnames[base]))
        planes.append(px[:, :, base] * (1.0 + 0.1 * (k // spec.nchannels)))
    path = os.path.join(work, "ch%d.exr" % count)
    out_spec = oiio.ImageSpec(spec.width, spec.height, count, oiio.HALF)
    out_spec.channelnames = names
    out = oiio.ImageOutput.create(path)
    if not out or not out.open(path, out_spec) or not out.write_image(np.stack(planes, -1)) or not out.close():
        raise SystemExit("cannot write %s" % path)
    g, back = os.path.join(work, "ch%d.gtri" % count), os.path.join(work, "ch%d_back.exr" % count)
    t0 = time.time()
    ok, _ = run(["oiiotool", "--nosoftwareattrib", path, "-o", g])
    ok = ok and run(["oiiotool", g, "-o", back])[0]
    total = time.time() - t0
    kept = ok and [n for n, _ in channel_list(back)] == names
    return {"channels": count, "names kept": kept, "gtri bytes": os.path.getsize(g) if ok else None,
            "round trip s": total, "s per channel": total / count}


def float_depth(png, path):
    """A depth map as a stereo rig measures it: Z = 100 / d for the 8-bit
    disparity d of the PNG, its holes (d = 0) at the far plane Z = 100."""
    inp = oiio.ImageInput.open(png)
    d = np.asarray(inp.read_image(oiio.UINT8), np.float64)[:, :, 0]
    spec = inp.spec()
    inp.close()
    z = (100.0 / np.maximum(d, 1.0)).astype(np.float32)
    out_spec = oiio.ImageSpec(spec.width, spec.height, 1, oiio.FLOAT)
    out_spec.channelnames = ("Z",)
    out = oiio.ImageOutput.create(path)
    if not out or not out.open(path, out_spec) or not out.write_image(z[:, :, None]) or not out.close():
        raise SystemExit("cannot write %s" % path)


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
    ap.add_argument("--corpus", default=os.path.join(REPO, "..", "shared", "corpus"))
    # (DWAA keeps coffee_hdr at about 17 bpp: gtri's encodes at a third of
    # that take minutes each.)
    ap.add_argument("--rows", default="scenes,hdr,aloe,channels",
                    help="which rows: scenes (beauty, depth and whole file of each render), hdr (coffee_hdr's "
                         "beauty), aloe (aloe_depth as float depth), channels (4 and 36 channels)")
    ap.add_argument("--scenes", default="1,2", help="render seeds (1 is the benchmark's, others held out)")
    ap.add_argument("--target-only", action="store_true",
                    help="beauty and depth: only the file at the target size (a third of DWAA's, a tenth of zfp's), "
                         "no bisection (ratio: the target's where it holds, none where it does not)")
    a = ap.parse_args()
    rows = set(a.rows.split(","))
    work = a.work or tempfile.mkdtemp(prefix="gtri_render_")
    scenes = os.path.join(work, "scenes")
    seeds = [int(v) for v in a.scenes.split(",") if v] if "scenes" in rows else []
    subprocess.run([sys.executable, os.path.join(HERE, "make_renders.py"), scenes, "--seeds", "1,2"], check=True)
    beauty, depth, whole, channels = [], [], [], []
    for seed in seeds:
        src = os.path.join(scenes, "render%d.exr" % seed)
        d = os.path.join(work, str(seed))
        os.makedirs(d, exist_ok=True)
        label = "render%d%s" % (seed, "" if seed == 1 else " (held out)")
        beauty.append(dict(scene=label, **beauty_row(src, d, a.target_only)))
        depth.append(dict(scene=label, **depth_row(src, d, a.target_only)))
        whole.append(dict(scene=label, **whole_row(src, d)))
        print(beauty[-1], depth[-1], whole[-1], flush=True)
    # The corpus's HDR photograph and its depth map as float.
    d = os.path.join(work, "corpus")
    os.makedirs(d, exist_ok=True)
    if "hdr" in rows:
        beauty.append(dict(scene="coffee_hdr.exr (corpus)", **beauty_row(os.path.join(a.corpus, "coffee_hdr.exr"), d,
                                                                           a.target_only)))
        print(beauty[-1], flush=True)
    if "aloe" in rows:
        aloe = os.path.join(d, "aloe_depth_float.exr")
        float_depth(os.path.join(a.corpus, "aloe_depth.png"), aloe)
        depth.append(dict(scene="aloe_depth, float (corpus)", **depth_row(aloe, d, a.target_only)))
        print(depth[-1], flush=True)
    for count in (4, 36) if "channels" in rows else ():
        channels.append(channels_row(os.path.join(scenes, "render1.exr"), os.path.join(work, "1"), count))
        print(channels[-1], flush=True)
    parts = ["## Render passes and HDR (bench/render_bench.py)", "",
             "Command: `GTRI_PLUGIN_DIR=build/plugin /usr/bin/python3 bench/render_bench.py --rows %s%s` ("
             "scenes by bench/make_renders.py, 512x384; gtri at its default effort, `--nosoftwareattrib`, metadata "
             "erased)." % (a.rows, " --target-only" if a.target_only else ""), ""]
    if beauty:
        parts += ["### Beauty: gtri at the PQ-space PSNR of OpenEXR DWAA:45", "",
                  table(beauty, ["scene", "dwaa bytes", "dwaa PQ dB", "gtri bytes", "gtri PQ dB", "ratio",
                                 "PQ dB at a third", "j2k PQ dB at a third", "zip bytes"]), "",
                  "(j2k: OpenJPEG, `opj_compress -I -r`, on the 16-bit PQ image, at the size of gtri's file at a third "
                  "of DWAA's.)", ""]
    if depth:
        parts += ["### Depth: gtri and zfp at 0.1 % RMS relative error", "",
                  table(depth, ["scene", "zfp bytes", "gtri bytes", "gtri rel rms %", "ratio to zfp",
                                "rel rms % at a tenth", "zip bytes", "ratio to zip"]), ""]
    if whole:
        parts += ["### The whole file (10 channels) through oiiotool at gtri's default", "",
                  "Each channel's type given to oiiotool (`-d R=half,...,Z=float,...`: it writes one type otherwise) "
                  "both ways; kept: the same names and types in the .gtri and back in the EXR.", "",
                  table(whole, ["scene", "channels", "names kept", "types kept", "gtri bytes", "zip bytes",
                                "encode s"]), ""]
    if channels:
        parts += ["### Many channels: the time per channel", "",
                  "render1's channels (past its ten, scaled copies as further AOVs), half, through oiiotool to gtri "
                  "at its default and back to EXR; one run each.", "",
                  table(channels, ["channels", "names kept", "gtri bytes", "round trip s", "s per channel"]), ""]
    text = "\n".join(parts)
    with open(a.out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
