#!/usr/bin/env python3
"""Rate-distortion benchmark: gtri (through oiiotool and the plugin) against
OpenJPEG, WebP, AVIF, JPEG XL and JPEG (Debian's command-line encoders), on the
corpus at fixed rates. For each codec and rate: the best PSNR with a file no
larger than the target, by bisection on the codec's own quality knob (gtri:
its gtri:bpp rate control). Writes a CSV, a Markdown section and one plot per
image.

usage: rd_bench.py [--images a.png,b.png] [--rates 0.05,0.1,0.2,0.4]
                   [--codecs gtri,gtri-noedges,gtri-nolines,gtri-e1,gtri-e2,j2k,webp,avif,avif2,jxl,jpeg] [--out DIR]
"""
import argparse
import os
import shutil
import time

from common import REPO, image_size, psnr, read_u8, run, tmpdir

# Where each gtri file's bits go (bench/stream_probe.cpp), when it is built.
STREAM_PROBE = os.environ.get("GTRI_STREAM_PROBE", os.path.join(REPO, "build", "bench", "gtri_stream_probe"))
STREAM_FIELDS = ["file", "container", "positions", "connectivity", "sharp_edges", "coefficients", "lines", "texture",
                 "palette"]

GEOMETRIC = ["phantom.png", "horse.png", "logo.png", "pic5.png", "pic6.png", "smarties.png", "aloe_depth.png", "plot.png"]
NATURAL = ["camera.png", "astronaut.png", "coffee.png", "moon.png", "ml.png"]


# gtri variants: the default, without sharp edges (the gain of gtri:edges),
# without line edges (the gain of gtri:lines), and the lower efforts (what
# the speed costs).
GTRI_VARIANTS = {"gtri": [], "gtri-noedges": ["--attrib", "gtri:edges", "off"],
                 "gtri-nolines": ["--attrib", "gtri:lines", "off"],
                 "gtri-e1": ["--attrib", "gtri:effort", "1"], "gtri-e2": ["--attrib", "gtri:effort", "2"]}


def gtri_encode(src, dst, bpp, extra):
    # Metadata stripped, as the other command-line encoders do by default.
    ok, log = run(["oiiotool", src, "--nosoftwareattrib", "--eraseattrib", ".*", "--attrib", "gtri:bpp", str(bpp)] +
                  extra + ["-o", dst])
    return ok


class Codec:
    """A command-line codec with a quality knob in [lo, hi] (monotone in size)."""

    def __init__(self, name, ext, lo, hi, integer, encode, decode, larger_is_bigger=True):
        self.name, self.ext, self.lo, self.hi, self.integer = name, ext, lo, hi, integer
        self.encode, self.decode, self.larger_is_bigger = encode, decode, larger_is_bigger


def gray(path):
    return image_size(path)[2] == 1


CODECS = {
    "webp": Codec("webp", "webp", 0, 100, True,
                  lambda s, d, q: ["cwebp", "-quiet", "-m", "6", "-q", str(q), s, "-o", d],
                  lambda s, d: ["dwebp", "-quiet", s, "-o", d]),
    "avif": Codec("avif", "avif", 0, 63, True,
                  lambda s, d, q: ["avifenc", "-j", "1", "--min", str(q), "--max", str(q),
                                   "--minalpha", str(q), "--maxalpha", str(q)] +
                                  (["--yuv", "400"] if gray(s) else []) + [s, d],
                  lambda s, d: ["avifdec", s, d], larger_is_bigger=False),
    # AVIF at its strongest for graphics (../shared/anchors' "avif2"):
    # slowest useful speed, tuned for PSNR, the screen-content tools on.
    "avif2": Codec("avif2", "avif", 0, 63, True,
                   lambda s, d, q: ["avifenc", "-j", "1", "-s", "2", "-a", "tune=psnr", "-a", "tune-content=screen",
                                    "--min", str(q), "--max", str(q), "--minalpha", str(q), "--maxalpha", str(q)] +
                                   (["--yuv", "400"] if gray(s) else []) + [s, d],
                   lambda s, d: ["avifdec", s, d], larger_is_bigger=False),
    "jxl": Codec("jxl", "jxl", 0.05, 25.0, False,
                 lambda s, d, q: ["cjxl", "--quiet", "-d", "%.4f" % q, s, d],
                 lambda s, d: ["djxl", s, d], larger_is_bigger=False),
    "jpeg": Codec("jpeg", "jpg", 1, 100, True,
                  lambda s, d, q: ["convert", s, "-quality", str(q), d],
                  lambda s, d: ["convert", s, d]),
}


def j2k_point(src, bpp, work):
    """OpenJPEG's own rate control (-r ratio), tightened until the file fits."""
    w, h, c = image_size(src)
    target = bpp * w * h / 8.0
    ratio = 8.0 * c / bpp
    if c in (1, 3):
        # opj_compress misreads some gray and RGB PNGs (18 dB where the
        # anchors have 34): give it PGM/PPM, as the anchors' numbers need.
        pnm = os.path.join(work, "in." + ("pgm" if c == 1 else "ppm"))
        run(["oiiotool", src, "-d", "uint8", "-o", pnm])
        src = pnm
    for _ in range(12):
        out = os.path.join(work, "o.j2k")
        ok, _ = run(["opj_compress", "-i", src, "-o", out, "-r", "%.4f" % ratio])
        if not ok:
            return None
        size = os.path.getsize(out)
        if size <= target:
            dec = os.path.join(work, "o_j2k." + ("pgm" if c == 1 else "ppm" if c == 3 else "png"))
            run(["opj_decompress", "-i", out, "-o", dec])
            return size * 8.0 / (w * h), dec
        ratio *= size / target * 1.01
    return None


def bisect_point(codec, src, bpp, work):
    """Best quality whose file fits the target; None if even the smallest does not."""
    w, h, _ = image_size(src)
    target = bpp * w * h / 8.0
    out = os.path.join(work, "o." + codec.ext)
    lo, hi = codec.lo, codec.hi
    best = None

    def size_at(q):
        ok, _ = run(codec.encode(src, out, q))
        return os.path.getsize(out) if ok and os.path.exists(out) else None

    # Smallest-file end of the knob.
    small = lo if codec.larger_is_bigger else hi
    s = size_at(small)
    if s is None or s > target:
        return None
    good = small
    bad = hi if codec.larger_is_bigger else lo
    for _ in range(10 if codec.integer else 14):
        mid = (good + bad) / 2.0
        if codec.integer:
            mid = int(round(mid))
            if mid in (good, bad):
                break
        s = size_at(mid)
        if s is not None and s <= target:
            good = mid
        else:
            bad = mid
    size_at(good)
    dec = os.path.join(work, "o_" + codec.name + ".png")
    run(codec.decode(out, dec))
    return os.path.getsize(out) * 8.0 / (w * h), dec


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", default=",".join(NATURAL[:3] + GEOMETRIC + NATURAL[3:]))
    ap.add_argument("--rates", default="0.05,0.1,0.2,0.4")
    ap.add_argument("--codecs", default="gtri,gtri-noedges,j2k,webp,avif,avif2,jxl,jpeg")
    ap.add_argument("--corpus", default=os.path.join(REPO, "testimages"))
    ap.add_argument("--out", default=os.path.join(REPO, "bench"), help="the directory the CSVs are written into")
    ap.add_argument("--merge", action="store_true", help="replace only the rows this run makes in an existing CSV")
    ap.add_argument("--gtri-args", default="", help="extra oiiotool arguments for gtri, space separated")
    args = ap.parse_args()
    # (--out names the directory of the CSVs: checked before the run, not after it.)
    if args.out.endswith(".csv") or (os.path.exists(args.out) and not os.path.isdir(args.out)):
        ap.error("--out is a directory (the CSVs are written into it), not " + args.out)
    os.makedirs(args.out, exist_ok=True)
    rates = [float(r) for r in args.rates.split(",")]
    codecs = args.codecs.split(",")
    rows = []
    streams = []  # (image, target_bpp, codec, bits of each STREAM_FIELDS)
    work = tmpdir()
    for name in args.images.split(","):
        src = os.path.join(args.corpus, name)
        ref = read_u8(src)
        w, h, _ = image_size(src)
        for bpp in rates:
            for codec in codecs:
                t0 = time.time()
                if codec in GTRI_VARIANTS:
                    dst = os.path.join(work, "o.gtri")
                    ok = gtri_encode(src, dst, bpp, GTRI_VARIANTS[codec] + (args.gtri_args.split() if args.gtri_args else []))
                    point = (os.path.getsize(dst) * 8.0 / (w * h), dst) if ok else None
                    if ok and os.path.exists(STREAM_PROBE):
                        sok, text = run([STREAM_PROBE, dst])
                        if sok:
                            streams.append((name, bpp, codec, text.strip()))
                elif codec == "j2k":
                    point = j2k_point(src, bpp, work)
                else:
                    point = bisect_point(CODECS[codec], src, bpp, work)
                secs = time.time() - t0
                if point is None:
                    rows.append((name, bpp, codec, None, None, secs))
                    print("%-16s %.2f %-5s unreachable" % (name, bpp, codec), flush=True)
                    continue
                achieved, decoded = point
                q = psnr(ref, read_u8(decoded))
                rows.append((name, bpp, codec, achieved, q, secs))
                print("%-16s %.2f %-5s %.4f bpp %6.2f dB (%.1fs)" % (name, bpp, codec, achieved, q, secs), flush=True)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(args.out, exist_ok=True)  # (an --out of its own need not exist yet)
    path = os.path.join(args.out, "rd_results.csv")
    if args.merge and os.path.exists(path):
        # Keep the earlier rows this run did not redo.
        redone = {(r[0], r[1], r[2]) for r in rows}
        import csv
        for old in csv.DictReader(open(path)):
            key = (old["image"], float(old["target_bpp"]), old["codec"])
            if key not in redone:
                rows.append((old["image"], float(old["target_bpp"]), old["codec"],
                             float(old["bpp"]) if old["bpp"] else None, float(old["psnr"]) if old["psnr"] else None,
                             float(old["seconds"])))
        order = {n: i for i, n in enumerate(args.images.split(",") + NATURAL + GEOMETRIC)}
        rows.sort(key=lambda r: (order.get(r[0], 99), r[1], r[2]))
    with open(path, "w") as f:
        f.write("image,target_bpp,codec,bpp,psnr,seconds\n")
        for r in rows:
            f.write("%s,%g,%s,%s,%s,%.2f\n" % (r[0], r[1], r[2], "" if r[3] is None else "%.4f" % r[3],
                                               "" if r[4] is None else "%.2f" % r[4], r[5]))
    print("wrote", os.path.join(args.out, "rd_results.csv"))
    spath = os.path.join(args.out, "stream_results.csv")
    if streams:
        if args.merge and os.path.exists(spath):
            import csv
            redone = {(r[0], r[1], r[2]) for r in streams}
            for old in csv.DictReader(open(spath)):
                key = (old["image"], float(old["target_bpp"]), old["codec"])
                if key not in redone:
                    streams.append((old["image"], float(old["target_bpp"]), old["codec"],
                                    ",".join(old.get(f) or "0" for f in STREAM_FIELDS)))
            order = {n: i for i, n in enumerate(args.images.split(",") + NATURAL + GEOMETRIC)}
            streams.sort(key=lambda r: (order.get(r[0], 99), r[1], r[2]))
        with open(spath, "w") as f:
            f.write("image,target_bpp,codec," + ",".join(STREAM_FIELDS) + "\n")
            for r in streams:
                f.write("%s,%g,%s,%s\n" % r)
        print("wrote", spath)


if __name__ == "__main__":
    main()
