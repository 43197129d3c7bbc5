#!/usr/bin/env python3
"""Rate control and quality benchmark for gtri, through oiiotool and the plugin.

--rates: for every corpus image (8-bit, 16-bit, float EXR), the file size
that `gtri:bpp` gives at each target, as bits per pixel and as a fraction of
the target (the target must be met from below within 5 %).
--quality: PSNR (8-bit, as in rd_bench.py) of `compression gtri:Q` over a
range of Q: a higher Q must never give a lower PSNR.

Writes bench/rate_results.csv and/or bench/quality_results.csv, which
report.py turns into tables in RESULTS.md.
"""
import argparse
import os
import time

from common import REPO, image_size, psnr, read_u8, run, tmpdir

CORPUS = os.path.join(os.path.dirname(REPO), "shared", "corpus")
IMAGES = ["camera.png", "astronaut.png", "coffee.png", "moon.png", "ml.png", "phantom.png", "horse.png",
          "logo.png", "pic5.png", "pic6.png", "smarties.png", "aloe_depth.png", "chessboard_rgb16.png",
          "coffee_hdr.exr"]


def encode(src, dst, attribs):
    ok, log = run(["oiiotool", src, "--nosoftwareattrib", "--eraseattrib", ".*"] + attribs + ["-o", dst])
    if not ok:
        print(log)
    return ok


def rates(args, work):
    rows = []
    for name in args.images.split(","):
        src = os.path.join(args.corpus, name)
        w, h, _ = image_size(src)
        for bpp in [float(r) for r in args.rates.split(",")]:
            dst = os.path.join(work, "o.gtri")
            t0 = time.time()
            ok = encode(src, dst, ["--attrib", "gtri:bpp", str(bpp)])
            secs = time.time() - t0
            got = os.path.getsize(dst) * 8.0 / (w * h) if ok else None
            q = psnr(read_u8(src), read_u8(dst)) if ok else None
            rows.append((name, bpp, got, q, secs))
            print("%-20s %.2f -> %s bpp (%s) %s dB %.1fs" % (name, bpp, "%.4f" % got if got else "fail",
                                                         "%.3f" % (got / bpp) if got else "-",
                                                         "%.2f" % q if q is not None else "-", secs), flush=True)
    with open(os.path.join(args.out, "rate_results.csv"), "w") as f:
        f.write("image,target_bpp,bpp,psnr,seconds\n")
        for r in rows:
            f.write("%s,%g,%s,%s,%.2f\n" % (r[0], r[1], "" if r[2] is None else "%.4f" % r[2],
                                            "" if r[3] is None else "%.2f" % r[3], r[4]))


def quality(args, work):
    rows = []
    lo, hi = [int(x) for x in args.q_range.split(",")]
    for name in args.q_images.split(","):
        src = os.path.join(args.corpus, name)
        ref = read_u8(src)
        w, h, _ = image_size(src)
        for q in range(lo, hi + 1, args.q_step):
            dst = os.path.join(work, "o.gtri")
            if not encode(src, dst, ["--compression", "gtri:%d" % q]):
                continue
            bpp = os.path.getsize(dst) * 8.0 / (w * h)
            p = psnr(ref, read_u8(dst))
            rows.append((name, q, bpp, p))
            print("%-16s Q%3d %.4f bpp %.2f dB" % (name, q, bpp, p), flush=True)
    with open(os.path.join(args.out, "quality_results.csv"), "w") as f:
        f.write("image,quality,bpp,psnr\n")
        for r in rows:
            f.write("%s,%d,%.4f,%.4f\n" % r)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rates", default="", help="targets in bpp, e.g. 0.05,0.1,0.2,0.4,0.7,1.0")
    ap.add_argument("--images", default=",".join(IMAGES))
    ap.add_argument("--quality", action="store_true")
    ap.add_argument("--q-images", default="phantom.png,camera.png,pic5.png")
    ap.add_argument("--q-range", default="30,70")
    ap.add_argument("--q-step", type=int, default=1)
    ap.add_argument("--corpus", default=CORPUS)
    ap.add_argument("--out", default=os.path.join(REPO, "bench"))
    args = ap.parse_args()
    work = tmpdir()
    if args.rates:
        rates(args, work)
    if args.quality:
        quality(args, work)


if __name__ == "__main__":
    main()
