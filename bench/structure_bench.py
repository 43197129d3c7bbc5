#!/usr/bin/env python3
"""The structure stage (core/src/enc/structure.h) on every corpus image: its
time on one core (best of three runs of build/bench/gtri_structure_probe),
the points and segments it finds, into bench/structure_results.csv, and
pictures of it over pic5 and plot in bench/plots/<image>_structure.png
(report.py shows them in bench/RESULTS.md). Issue 37 asks <= 0.3 s at 512².

Usage: python3 bench/structure_bench.py [--images a.png,b.png] [--pictures pic5.png,plot.png]
"""
import argparse
import os
import re
import subprocess

from common import REPO, write_rows

HERE = os.path.dirname(os.path.abspath(__file__))
PROBE = os.path.join(REPO, "build", "bench", "gtri_structure_probe")
IMAGES = ("camera.png,astronaut.png,coffee.png,moon.png,ml.png,phantom.png,horse.png,logo.png,pic5.png,pic6.png,"
          "smarties.png,aloe_depth.png,plot.png")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", default=IMAGES)
    ap.add_argument("--pictures", default="pic5.png,plot.png")
    ap.add_argument("--corpus", default=os.path.join(REPO, "testimages"))
    args = ap.parse_args()
    pictures = set(args.pictures.split(","))
    rows = []
    for image in args.images.split(","):
        src = os.path.join(args.corpus, image)
        best = None
        for run in range(3):
            cmd = [PROBE, src]
            if run == 0 and image in pictures:
                cmd.append(os.path.join(HERE, "plots", image.replace(".png", "_structure.png")))
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            m = re.search(r"(\d+) points, (\d+) segments, ([0-9.]+) s", out)
            if best is None or float(m.group(3)) < float(best[2]):
                best = m.groups()
        size = subprocess.run(["oiiotool", "--info", src], check=True, capture_output=True, text=True).stdout
        dims = re.search(r"(\d+) x\s+(\d+)", size)
        rows.append({"image": image, "size": "%sx%s" % dims.groups(), "points": best[0], "segments": best[1],
                     "seconds": best[2],
                     "picture": ("plots/" + image.replace(".png", "_structure.png")) if image in pictures else ""})
        print(rows[-1])
    write_rows(os.path.join(HERE, "structure_results.csv"), rows)


if __name__ == "__main__":
    main()
