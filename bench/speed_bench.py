#!/usr/bin/env python3
"""Encode and decode wall time and peak memory (whole processes, /usr/bin/time)
of gtri through oiiotool beside OpenJPEG's opj_compress / opj_decompress on
the same input at 0.1 bpp: camera at 512² and camera upscaled to 1024²,
2048² and 4096² (a smooth upscale, so the larger images have less detail per
pixel than real photographs of that size). Fits the growth exponent of each
time in the pixel count and prints Markdown. Also times gtri::decode in memory
(build/bench/gtri_decode_probe), the codec without oiiotool around it, beside
OpenJPEG's decode of its file in memory (build/bench/opj_decode_probe, built
where libopenjp2-7-dev is installed) on one thread (opj_decompress's default)
and on two, and the OpenJPEG file read through oiiotool (both decodes inside
the same tool).

    GTRI_PLUGIN_DIR=build/plugin /usr/bin/python3 bench/speed_bench.py [--sizes 512,1024,2048] [--timeout 900]
        [--gtri-args '--attrib gtri:effort 1'] [--repeats 7]

The decodes (and oiiotool's pgm→pgm floor) are sub-second whole processes,
noisy on a VM: each runs --repeats times, interleaved with the others, and the
median is reported (the peak memory is the largest). Wall times are taken
with time.perf_counter around the process (/usr/bin/time's 10 ms steps
hid the small decodes), so they include /usr/bin/time's own start, about a
millisecond.
"""
import argparse
import math
import os
import shutil
import subprocess
import time

from common import PLUGIN_DIR, REPO, psnr, read_u8, tmpdir

# The in-memory decode timer (bench/decode_probe.cpp); GTRI_DECODE_PROBE
# names a frozen copy to go with a frozen plugin.
DECODE_PROBE = os.environ.get("GTRI_DECODE_PROBE", os.path.join(REPO, "build", "bench", "gtri_decode_probe"))
# OpenJPEG's decode in memory (bench/opj_decode_probe.cpp).
OPJ_DECODE_PROBE = os.environ.get("OPJ_DECODE_PROBE", os.path.join(REPO, "build", "bench", "opj_decode_probe"))


def probe_seconds(cmd):
    """The seconds a probe prints as its next-to-last word (best of its runs)."""
    out = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True).stdout
    return float(out.split()[-2])


def timed(tfile, cmd, timeout):
    """(wall seconds, peak RSS in MB) of one process, or None on timeout;
    /usr/bin/time writes the peak to tfile."""
    full = ["/usr/bin/time", "-f", "%M", "-o", tfile] + cmd
    try:
        t0 = time.perf_counter()
        r = subprocess.run(full, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout,
                           env=dict(os.environ, OIIO_LIBRARY_PATH=PLUGIN_DIR))
        sec = time.perf_counter() - t0
    except subprocess.TimeoutExpired:
        return None
    if r.returncode != 0:
        raise RuntimeError(" ".join(cmd) + "\n" + r.stdout + r.stderr)
    kb = open(tfile).read().split()[-1]
    return sec, float(kb) / 1024.0


def median(values):
    """The median of a list of numbers, None if it is empty."""
    if not values:
        return None
    v = sorted(values)
    mid = len(v) // 2
    return v[mid] if len(v) % 2 else 0.5 * (v[mid - 1] + v[mid])


def median_of(runs):
    """(median seconds, largest peak MB) of timed() results, None if any timed out."""
    if not runs or any(r is None for r in runs):
        return None
    return median([r[0] for r in runs]), max(r[1] for r in runs)


def slope(points):
    """Least-squares slope of log(t) against log(N)."""
    pts = [(math.log(n), math.log(t)) for n, t in points if t]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="512,1024,2048,4096")
    ap.add_argument("--bpp", type=float, default=0.1)
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per gtri encode before giving up")
    ap.add_argument("--repeats", type=int, default=7, help="runs of each decode; the median is reported")
    ap.add_argument("--gtri-args", default="", help="extra oiiotool arguments for gtri, e.g. '--attrib gtri:effort 1'")
    args = ap.parse_args()
    extra = args.gtri_args.split() if args.gtri_args else []
    work = tmpdir()
    src = os.path.join(REPO, "testimages", "camera.png")
    rows, growth = [], {"gtri enc": [], "gtri dec": [], "opj enc": [], "opj dec": [], "oiiotool j2k dec": [],
                        "gtri::decode": [], "opj decode in memory, 1 thread": []}
    for n in [int(s) for s in args.sizes.split(",")]:
        img = os.path.join(work, "in%d.pgm" % n)
        subprocess.run(["oiiotool", src, "--resize", "%dx%d" % (n, n), "-o", img], check=True)
        gt, gd_out = os.path.join(work, "o.gtri"), os.path.join(work, "g.pgm")
        tag = lambda name: os.path.join(work, name + ".time")
        enc = timed(tag("ge"), ["oiiotool", img, "--attrib", "gtri:bpp", str(args.bpp)] + extra + ["-o", gt], args.timeout)
        j2k, jd_out = os.path.join(work, "o.j2k"), os.path.join(work, "j.pgm")
        oenc = timed(tag("oe"), ["opj_compress", "-i", img, "-o", j2k, "-r", "%g" % (8.0 / args.bpp)], 600)
        # Both codecs' own decodes in memory (best of 3 a run), interleaved,
        # medians of --repeats runs: without a process, oiiotool's start-up
        # or an image writer around them.
        mem = {"g": [], "o1": [], "o2": []}
        for _ in range(max(1, args.repeats)):
            if enc and os.path.exists(DECODE_PROBE):
                mem["g"].append(probe_seconds([DECODE_PROBE, gt, "3"]))
            if os.path.exists(OPJ_DECODE_PROBE):
                mem["o1"].append(probe_seconds([OPJ_DECODE_PROBE, j2k, "3", "1"]))
                mem["o2"].append(probe_seconds([OPJ_DECODE_PROBE, j2k, "3", "2"]))
        core, opj1, opj2 = median(mem["g"]), median(mem["o1"]), median(mem["o2"])
        # The decodes, interleaved run by run: gtri through oiiotool,
        # oiiotool's own cost (start-up, reading and writing the image, to
        # tell it from gtri's decode), opj_decompress, and the same j2k file
        # through oiiotool (OIIO's reader on OpenJPEG: the decode beside
        # gtri's with the same tool around both).
        runs = {"gd": [], "b": [], "od": [], "ood": []}
        for _ in range(max(1, args.repeats)):
            if enc:
                runs["gd"].append(timed(tag("gd"), ["oiiotool", gt, "-o", gd_out], 600))
            runs["b"].append(timed(tag("b"), ["oiiotool", img, "-o", os.path.join(work, "b.pgm")], 600))
            runs["od"].append(timed(tag("od"), ["opj_decompress", "-i", j2k, "-o", jd_out], 600))
            runs["ood"].append(timed(tag("ood"), ["oiiotool", j2k, "-o", os.path.join(work, "jo.pgm")], 600))
        dec, base, odec, oodec = (median_of(runs[k]) for k in ("gd", "b", "od", "ood"))
        ref = read_u8(img)
        gq = psnr(ref, read_u8(gd_out)) if dec else None
        oq = psnr(ref, read_u8(jd_out))
        gbpp = 8.0 * os.path.getsize(gt) / (n * n) if enc else None
        obpp = 8.0 * os.path.getsize(j2k) / (n * n)
        rows.append((n, enc, dec, core, base, gbpp, gq, oenc, odec, oodec, obpp, oq, opj1, opj2))
        for key, v in (("gtri enc", enc), ("gtri dec", dec), ("opj enc", oenc), ("opj dec", odec),
                       ("oiiotool j2k dec", oodec)):
            growth[key].append((n * n, v[0] if v else None))
        for key, v in (("gtri::decode", core), ("opj decode in memory, 1 thread", opj1)):
            growth[key].append((n * n, v))
        print("done %d" % n, flush=True)
    shutil.rmtree(work, ignore_errors=True)

    f = lambda v, i, fmt: (fmt % v[i]) if v else "—"
    g = lambda v: "%.4f" % v if v else "—"
    print("\n| size | gtri encode s | MB | gtri decode s | MB | oiiotool pgm→pgm s | gtri bpp | PSNR | opj encode s | MB | opj decode s | MB | oiiotool j2k→pgm s | opj bpp | PSNR |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n, enc, dec, core, base, gbpp, gq, oenc, odec, oodec, obpp, oq, opj1, opj2 in rows:
        print("| %d² | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.3f | %.2f |" % (
            n, f(enc, 0, "%.2f"), f(enc, 1, "%.0f"), f(dec, 0, "%.3f"), f(dec, 1, "%.0f"), f(base, 0, "%.3f"),
            "%.3f" % gbpp if gbpp else "timeout", "%.2f" % gq if gq else "—",
            f(oenc, 0, "%.3f"), f(oenc, 1, "%.0f"), f(odec, 0, "%.3f"), f(odec, 1, "%.0f"), f(oodec, 0, "%.3f"),
            obpp, oq))
    print("\nIn memory (probes, best of 3 a run, median of the runs):\n")
    print("| size | gtri::decode s | OpenJPEG decode, 1 thread s | OpenJPEG decode, 2 threads s | gtri / OpenJPEG 1 thread |")
    print("|---|---|---|---|---|")
    for n, enc, dec, core, base, gbpp, gq, oenc, odec, oodec, obpp, oq, opj1, opj2 in rows:
        print("| %d² | %s | %s | %s | %s |" % (n, g(core), g(opj1), g(opj2),
                                           "%.2f" % (core / opj1) if core and opj1 else "—"))
    print("\nGrowth exponent of wall time in pixel count (least squares over the sizes that finished):")
    for key, pts in growth.items():
        s = slope(pts)
        print("- %s: %s" % (key, "%.2f" % s if s is not None else "—"))


if __name__ == "__main__":
    main()
