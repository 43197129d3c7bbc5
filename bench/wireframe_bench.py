#!/usr/bin/env python3
"""Wireframes of gtri files: each image encoded through oiiotool at a rate
(metadata stripped, as the rate-distortion bench does) and drawn with
`--iconfig gtri:wireframe 1`, into bench/plots/<image>_wire_<bpp>.png, with
the file's vertex count and PSNR in bench/wire_results.csv (report.py
shows them in bench/RESULTS.md).

Usage: GTRI_PLUGIN_DIR=<plugin dir> python3 bench/wireframe_bench.py [--images pic5.png,plot.png] [--bpp 0.1]
"""
import argparse
import os
import subprocess
import tempfile

from common import REPO, psnr, read_u8, write_rows

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", default="pic5.png,plot.png")
    ap.add_argument("--bpp", type=float, default=0.1)
    ap.add_argument("--corpus", default=os.path.join(REPO, "testimages"))
    args = ap.parse_args()
    os.makedirs(os.path.join(HERE, "plots"), exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for image in args.images.split(","):
            src = os.path.join(args.corpus, image)
            coded = os.path.join(work, image + ".gtri")
            decoded = os.path.join(work, image + ".png")
            out = os.path.join(HERE, "plots", "%s_wire_%g.png" % (image.replace(".png", ""), args.bpp))
            subprocess.run(["oiiotool", "--nosoftwareattrib", src, "--eraseattrib", ".*", "--attrib", "gtri:bpp",
                            str(args.bpp), "-o", coded], check=True)
            subprocess.run(["oiiotool", coded, "-o", decoded], check=True)
            subprocess.run(["oiiotool", "--iconfig", "gtri:wireframe", "1", coded, "-o", out], check=True)
            info = subprocess.run(["iinfo", "-v", coded], check=True, capture_output=True, text=True).stdout
            vertices = next((line.split(":")[-1].strip() for line in info.splitlines() if "gtri:vertex_count" in line), "")
            ref = read_u8(src)
            bpp = os.path.getsize(coded) * 8.0 / (ref.shape[0] * ref.shape[1])
            rows.append({"image": image, "target_bpp": args.bpp, "bpp": "%.4f" % bpp,
                         "psnr": "%.2f" % psnr(ref, read_u8(decoded)), "vertices": vertices,
                         "picture": os.path.relpath(out, HERE)})
            print("%s %.4f bpp %s dB %s vertices -> %s" % (image, bpp, rows[-1]["psnr"], vertices, out))
    write_rows(os.path.join(HERE, "wire_results.csv"), rows)


if __name__ == "__main__":
    main()
