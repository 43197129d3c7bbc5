#!/usr/bin/env python3
"""Turns rd_results.csv and fig_results.csv into bench/RESULTS.md and the
plots in bench/plots/."""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GEOMETRIC = {"phantom.png", "horse.png", "logo.png", "pic5.png", "pic6.png", "smarties.png", "aloe_depth.png", "plot.png"}
PEER = {  # the authors' toolbox pipeline, approximation PSNR (issue: meshing)
    ("camera.png", 200): 19.70, ("camera.png", 500): 22.11, ("camera.png", 1000): 23.65, ("camera.png", 2000): 25.26,
    ("phantom.png", 200): 19.67, ("phantom.png", 500): 22.93, ("phantom.png", 1000): 24.63, ("phantom.png", 2000): 26.17,
}


def fnum(x, fmt="%.2f"):
    return "—" if x in (None, "") else fmt % float(x)


def psnr_by_point(path):
    """(image, rate) -> codec -> PSNR text, from an rd_bench.py CSV."""
    points = defaultdict(dict)
    for r in csv.DictReader(open(path)):
        points[(r["image"], float(r["target_bpp"]))][r["codec"]] = r["psnr"]
    return points


def update_readme(data, rates):
    """Rewrites the README's rate-distortion table (between its rd-table
    markers): gtri / j2k / avif per image and rate."""
    path = os.path.join(os.path.dirname(HERE), "README.md")
    text = open(path).read()
    begin, end = "<!-- rd-table:begin -->", "<!-- rd-table:end -->"
    if begin not in text or end not in text:
        return
    rows = ["| image | " + " | ".join("%g bpp gtri / j2k / avif" % r if i == 0 else "%g bpp" % r
                                      for i, r in enumerate(rates)) + " |", "|---|" + "---|" * len(rates)]
    for image in data:
        cells = []
        for r in rates:
            cells.append(" / ".join(fnum(data[image].get((r, c), (None, None))[1]) for c in ("gtri", "j2k", "avif")))
        rows.append("| %s | %s |" % (image, " | ".join(cells)))
    a, b = text.index(begin) + len(begin), text.index(end)
    open(path, "w").write(text[:a] + "\n" + "\n".join(rows) + "\n" + text[b:])


def main(command):
    os.makedirs(os.path.join(HERE, "plots"), exist_ok=True)
    out = ["# Benchmark results", "",
           "Made by `%s` on this machine (2 cores, Debian 12)." % command, ""]
    rd_path = os.path.join(HERE, "rd_results.csv")
    if os.path.exists(rd_path):
        data = defaultdict(dict)  # image -> (rate, codec) -> (bpp, psnr)
        codecs, rates = [], []
        for r in csv.DictReader(open(rd_path)):
            key = (float(r["target_bpp"]), r["codec"])
            data[r["image"]][key] = (r["bpp"] or None, r["psnr"] or None)
            if r["codec"] not in codecs:
                codecs.append(r["codec"])
            if float(r["target_bpp"]) not in rates:
                rates.append(float(r["target_bpp"]))
        out += ["## Rate–distortion", "",
                "PSNR in dB (peak 255, all channels of the 8-bit image, alpha composited over white), best "
                "quality whose file is no larger than the target; gtri by its `gtri:bpp` rate control through "
                "`oiiotool --nosoftwareattrib`. avif2 is AVIF at its strongest for graphics (`avifenc -s 2 -a tune=psnr "
                "-a tune-content=screen`). Δ columns: gtri minus OpenJPEG / AVIF / avif2.", ""]
        head = "| image | bpp | " + " | ".join(codecs) + " | Δ j2k | Δ avif | Δ avif2 |"
        out += [head, "|" + "---|" * (len(codecs) + 5)]
        for image in data:
            for rate in rates:
                cells = []
                for c in codecs:
                    bpp, q = data[image].get((rate, c), (None, None))
                    cells.append(fnum(q))
                g = data[image].get((rate, "gtri"), (None, None))[1]
                j = data[image].get((rate, "j2k"), (None, None))[1]
                a = data[image].get((rate, "avif"), (None, None))[1]
                a2 = data[image].get((rate, "avif2"), (None, None))[1]
                dj = fnum(float(g) - float(j), "%+.2f") if g and j else "—"
                da = fnum(float(g) - float(a), "%+.2f") if g and a else "—"
                da2 = fnum(float(g) - float(a2), "%+.2f") if g and a2 else "—"
                tag = " (geometric)" if image in GEOMETRIC else ""
                out.append("| %s%s | %g | %s | %s | %s | %s |" % (image, tag, rate, " | ".join(cells), dj, da, da2))
            # Plot
            plt.figure(figsize=(5, 3.6))
            for c in codecs:
                pts = sorted((float(b), float(q)) for (rt, cc), (b, q) in data[image].items() if cc == c and b and q)
                if pts:
                    plt.plot([p[0] for p in pts], [p[1] for p in pts], "o-" if c == "gtri" else ".--", label=c,
                             linewidth=2 if c == "gtri" else 1)
            plt.xlabel("bits per pixel")
            plt.ylabel("PSNR (dB)")
            plt.title(image)
            plt.grid(alpha=0.3)
            plt.legend(fontsize=7)
            plt.tight_layout()
            plt.savefig(os.path.join(HERE, "plots", image.replace(".png", "_rd.png")), dpi=90)
            plt.close()
        out += ["", "Plots: " + ", ".join("[%s](plots/%s)" % (i, i.replace(".png", "_rd.png")) for i in data), ""]
        update_readme(data, rates)
    stream_path = os.path.join(HERE, "stream_results.csv")
    if os.path.exists(stream_path):
        out += ["## Where the bits go", "",
                "Each default gtri file of the table above by part, in % of the file (`build/bench/gtri_stream_probe`, "
                "run by rd_bench.py on every gtri file): the container (header, chunk framing, what metadata is left), "
                "each payload section as the decoder reads it (to a byte), the texture layer (format version 12) and "
                "the palette layer (version 13: the whole image exactly).",
                "", "| image | bpp | bytes | container | positions | connectivity | sharp edges | coefficients | "
                "lines | texture | palette |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in csv.DictReader(open(stream_path)):
            if r["codec"] != "gtri":
                continue
            total = float(r["file"])
            parts = ["%.1f" % (100.0 * float(r.get(k) or 0) / total) for k in
                     ("container", "positions", "connectivity", "sharp_edges", "coefficients", "lines", "texture",
                      "palette")]
            out.append("| %s | %s | %d | %s |" % (r["image"], r["target_bpp"], int(total) // 8, " | ".join(parts)))
        out.append("")
    wire_path = os.path.join(HERE, "wire_results.csv")
    if os.path.exists(wire_path):
        rows = list(csv.DictReader(open(wire_path)))
        out += ["## Wireframes", "",
                "Each file's triangles over its decoded pixels (`GTRI_PLUGIN_DIR=<plugin> python3 "
                "bench/wireframe_bench.py`: oiiotool with metadata stripped, `--iconfig gtri:wireframe 1`; in a "
                "colour image edges red, sharp edges yellow).", ""]
        for r in rows:
            out += ["%s at %s bpp: %s vertices, %s dB." % (r["image"], r["bpp"], r["vertices"], r["psnr"]), "",
                    "![%s wireframe](%s)" % (r["image"], r["picture"]), ""]
    heldout_path = os.path.join(HERE, "heldout_results.csv")
    if os.path.exists(heldout_path):
        psnr_of = psnr_by_point(heldout_path)
        out += ["## Held-out drawings", "",
                "Drawings not in the corpus (`python3 bench/make_heldout.py DIR`, then `bench/rd_bench.py "
                "--codecs gtri,j2k,avif,avif2 --corpus DIR --images chart2.png,pie.png,icon.png,lineart.png,"
                "cartoon.png`), measured as above: whether what the corpus shows carries over.", "",
                "| image | bpp | gtri | j2k | avif | avif2 |", "|---|---|---|---|---|---|"]
        for (image, bpp), c in sorted(psnr_of.items()):
            out.append("| %s | %g | %s |" % (image, bpp, " | ".join(c.get(k) or "—" for k in ("gtri", "j2k", "avif",
                                                                                             "avif2"))))
        out.append("")
    photo_path = os.path.join(HERE, "heldout_photo_results.csv")
    if os.path.exists(photo_path):
        psnr_of = psnr_by_point(photo_path)
        out += ["## Held-out photographs", "",
                "Photographs not in the corpus (`python3 bench/make_heldout_photos.py DIR`: chelsea, coins and grass "
                "from python3-skimage, rubberwhale, baboon and fruits from opencv-doc; then `bench/rd_bench.py "
                "--codecs gtri,j2k --corpus DIR --images chelsea.png,coins.png,grass.png,rubberwhale.png,baboon.png,"
                "fruits.png`), measured as above.", "",
                "| image | bpp | gtri | j2k | Δ j2k |", "|---|---|---|---|---|"]
        for (image, bpp), c in sorted(psnr_of.items()):
            g, j = c.get("gtri"), c.get("j2k")
            d = "%+.2f" % (float(g) - float(j)) if g and j else "—"
            out.append("| %s | %g | %s | %s | %s |" % (image, bpp, g or "—", j or "—", d))
        out.append("")
    structure_path = os.path.join(HERE, "structure_results.csv")
    if os.path.exists(structure_path):
        rows = list(csv.DictReader(open(structure_path)))
        out += ["## Structure stage", "",
                "The structure candidate's edges as segments (`python3 bench/structure_bench.py`: "
                "`build/bench/gtri_structure_probe` on each image, one core, best of three runs; docs/ENCODER.md, "
                "\"The structure candidate\").", "",
                "| image | size | points | segments | time (s) |", "|---|---|---|---|---|"]
        out += ["| %s | %s | %s | %s | %s |" % (r["image"], r["size"], r["points"], r["segments"], r["seconds"])
                for r in rows]
        out += [""]
        for r in rows:
            if r["picture"]:
                out += ["%s: segments red, their ends green (2x)." % r["image"], "",
                        "![%s structure](%s)" % (r["image"], r["picture"]), ""]
    rate_path = os.path.join(HERE, "rate_results.csv")
    if os.path.exists(rate_path):
        rows = list(csv.DictReader(open(rate_path)))
        targets = sorted({float(r["target_bpp"]) for r in rows})
        out += ["## Rate control", "",
                "`gtri:bpp` through oiiotool on every corpus image (`GTRI_PLUGIN_DIR=<plugin> python3 bench/rate_bench.py --rates %s --quality`): "
                "bits per pixel of the file / target. The target is to be met from below within 5 %%; a file "
                "further below holds the image exactly (PSNR 99: nothing left to spend bits on)."
                % ",".join("%g" % t for t in targets), "",
                "| image | " + " | ".join("%g" % t for t in targets) + " |", "|" + "---|" * (len(targets) + 1)]
        by_image = defaultdict(dict)
        for r in rows:
            by_image[r["image"]][float(r["target_bpp"])] = r
        for image, cells in by_image.items():
            txt = []
            for t in targets:
                r = cells.get(t)
                if not r or not r["bpp"]:
                    txt.append("—")
                    continue
                ratio = float(r["bpp"]) / t
                exact = r["psnr"] and float(r["psnr"]) >= 99.0
                txt.append("%.3f%s" % (ratio, " (exact)" if exact else ""))
            out.append("| %s | %s |" % (image, " | ".join(txt)))
        out.append("")
    quality_path = os.path.join(HERE, "quality_results.csv")
    if os.path.exists(quality_path):
        rows = list(csv.DictReader(open(quality_path)))
        out += ["## Quality setting", "",
                "`compression gtri:Q` through oiiotool, PSNR as above. Q asks for a PSNR in its window "
                "[15 + 0.35·Q, 15 + 0.35·(Q + 1)) dB; an inversion is a Q whose PSNR is below "
                "the best of the lower Q (by how much).", "",
                "| image | Q range | in the window | inversions | largest drop (dB) | bpp |", "|---|---|---|---|---|---|"]
        by_image = defaultdict(list)
        for r in rows:
            by_image[r["image"]].append((int(r["quality"]), float(r["psnr"]), float(r["bpp"])))
        for image, pts in by_image.items():
            pts.sort()
            best, inv, drop = -1e9, 0, 0.0
            for q, p, _ in pts:
                if p < best:
                    inv += 1
                    drop = max(drop, best - p)
                best = max(best, p)
            inside = sum(1 for q, p, _ in pts
                         if 15 + 0.35 * q - 5e-5 <= p and (q >= 100 or p < 15 + 0.35 * (q + 1) + 5e-5))
            out.append("| %s | %d–%d | %d of %d | %d | %.2f | %.3f–%.3f |" % (
                image, pts[0][0], pts[-1][0], inside, len(pts), inv, drop,
                min(b for _, _, b in pts), max(b for _, _, b in pts)))
        out.append("")
    fig_path = os.path.join(HERE, "fig_results.csv")
    if os.path.exists(fig_path):
        rows = list(csv.DictReader(open(fig_path)))
        out += ["## Fig. 3: geodesic mesh against the Delaunay mesh of the same samples", "",
                "`gtri:vertices N`, `compression gtri:100` (finest steps), the default α = 1.5. Peer: the authors' toolbox "
                "pipeline (no quantisation).", "",
                "| image | vertices | geodesic | delaunay | peer (geodesic) |", "|---|---|---|---|---|"]
        f3 = defaultdict(dict)
        for r in rows:
            if r["figure"] == "fig3":
                f3[(r["image"], int(r["vertices"]))][r["mesh"]] = float(r["psnr"])
        for (image, n), v in sorted(f3.items()):
            out.append("| %s | %d | %.2f | %.2f | %s |" % (image, n, v.get("geodesic", 0), v.get("delaunay", 0),
                                                          fnum(PEER.get((image, n)))))
        for image in sorted({k[0] for k in f3}):
            plt.figure(figsize=(5, 3.6))
            for mesh, style in (("geodesic", "o-"), ("delaunay", "s--")):
                pts = sorted((n, v[mesh]) for (im, n), v in f3.items() if im == image and mesh in v)
                plt.plot([p[0] for p in pts], [p[1] for p in pts], style, label=mesh)
            peer = sorted((n, q) for (im, n), q in PEER.items() if im == image)
            plt.plot([p[0] for p in peer], [p[1] for p in peer], "k:", label="peer (toolbox)")
            plt.xlabel("vertices")
            plt.ylabel("PSNR (dB)")
            plt.title("Fig. 3 — " + image)
            plt.legend(fontsize=7)
            plt.grid(alpha=0.3)
            plt.tight_layout()
            plt.savefig(os.path.join(HERE, "plots", image.replace(".png", "_fig3.png")), dpi=90)
            plt.close()
        out += ["", "## Fig. 4: PSNR against α at fixed vertex counts", "",
                "| image | vertices | " + " | ".join("α=%s" % a for a in sorted({r["alpha"] for r in rows if r["figure"] == "fig4"}, key=float)) + " |"]
        alphas = sorted({r["alpha"] for r in rows if r["figure"] == "fig4"}, key=float)
        out.append("|---|---|" + "---|" * len(alphas))
        f4 = defaultdict(dict)
        for r in rows:
            if r["figure"] == "fig4":
                f4[(r["image"], int(r["vertices"]))][r["alpha"]] = float(r["psnr"])
        for (image, n), v in sorted(f4.items()):
            out.append("| %s | %d | %s |" % (image, n, " | ".join(fnum(v.get(a)) for a in alphas)))
        for image in sorted({k[0] for k in f4}):
            plt.figure(figsize=(5, 3.6))
            for (im, n), v in sorted(f4.items()):
                if im != image:
                    continue
                plt.plot([float(a) for a in alphas], [v.get(a) for a in alphas], "o-", label="%d vertices" % n)
            plt.xlabel("α")
            plt.ylabel("PSNR (dB)")
            plt.title("Fig. 4 — " + image)
            plt.legend(fontsize=7)
            plt.grid(alpha=0.3)
            plt.tight_layout()
            plt.savefig(os.path.join(HERE, "plots", image.replace(".png", "_fig4.png")), dpi=90)
            plt.close()
        out += ["", "Plots: " + ", ".join("[%s](plots/%s)" % (n, n) for n in sorted(os.listdir(os.path.join(HERE, "plots"))) if "fig" in n), ""]
    # The latest speed figures (bench/speed_bench.py's tables and what they
    # say of the targets). What was tried and lost is bench/TRIED.md.
    # And the reads at other sizes (bench/resample_bench.py's tables) and the
    # render passes (bench/render_bench.py), the metadata (bench/metadata_bench.py)
    # and the decode against an earlier build (bench/decode_bench.py).
    for name in ("speed_results.md", "decode_results.md", "resample_results.md", "render_results.md",
                 "metadata_results.md"):
        path = os.path.join(HERE, name)
        if os.path.exists(path):
            out += [open(path).read()]
    open(os.path.join(HERE, "RESULTS.md"), "w").write("\n".join(out) + "\n")
    print("wrote", os.path.join(HERE, "RESULTS.md"))


if __name__ == "__main__":
    main(" ".join(sys.argv[1:]) or "bash bench/run_all.sh")
