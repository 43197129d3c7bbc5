#!/usr/bin/env python3
"""Replicates the paper's Fig. 3 (PSNR against vertex count, geodesic mesh vs
the Delaunay mesh of the same samples) and Fig. 4 (PSNR against alpha at
fixed vertex counts) on camera and phantom, through oiiotool with
gtri:vertices N at the finest quality (Q 100). Writes fig_results.csv."""
import argparse
import os
import shutil

from common import REPO, psnr, read_u8, run, tmpdir


def point(src, work, vertices, mesh="geodesic", alpha=None):
    dst = os.path.join(work, "f.gtri")
    cmd = ["oiiotool", src, "--nosoftwareattrib", "--eraseattrib", ".*", "--compression", "gtri:100", "--attrib", "gtri:vertices",
           str(vertices), "--attrib", "gtri:mesh", mesh, "--attrib", "gtri:edges", "off"]
    if alpha is not None:
        cmd += ["--attrib", "gtri:anisotropy", str(alpha)]
    ok, log = run(cmd + ["-o", dst])
    if not ok:
        raise RuntimeError(log)
    return psnr(read_u8(src), read_u8(dst))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", default="camera.png,phantom.png")
    ap.add_argument("--vertices", default="200,500,1000,2000")
    ap.add_argument("--alpha-vertices", default="230,260,300,1000")
    ap.add_argument("--alphas", default="0,0.25,0.5,0.75,1.0,1.25,1.5,1.75")
    ap.add_argument("--out", default=os.path.join(REPO, "bench"))
    args = ap.parse_args()
    work = tmpdir()
    rows = []
    for name in args.images.split(","):
        src = os.path.join(REPO, "testimages", name)
        for n in [int(v) for v in args.vertices.split(",")]:
            for mesh in ("geodesic", "delaunay"):
                q = point(src, work, n, mesh)
                rows.append(("fig3", name, mesh, n, 1.5, q))
                print("fig3 %s %s %d %.2f" % (name, mesh, n, q), flush=True)
        for n in [int(v) for v in args.alpha_vertices.split(",")]:
            for a in [float(x) for x in args.alphas.split(",")]:
                q = point(src, work, n, "geodesic", a)
                rows.append(("fig4", name, "geodesic", n, a, q))
                print("fig4 %s %d alpha=%.2f %.2f" % (name, n, a, q), flush=True)
    shutil.rmtree(work, ignore_errors=True)
    with open(os.path.join(args.out, "fig_results.csv"), "w") as f:
        f.write("figure,image,mesh,vertices,alpha,psnr\n")
        for r in rows:
            f.write("%s,%s,%s,%d,%g,%.2f\n" % r)


if __name__ == "__main__":
    main()
