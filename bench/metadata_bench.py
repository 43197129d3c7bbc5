#!/usr/bin/env python3
"""What oiiotool's own metadata costs a low-rate file (issue: a default a user
can wait for, item 4): each image encoded at each rate through plain
oiiotool (its Software and Exif:ImageHistory strings kept, as a user gets
them) and with --nosoftwareattrib, the metadata chunk's size and the PSNR of
both. Writes bench/metadata_results.md.
Usage: metadata_bench.py [--images pic5.png,logo.png] [--rates 0.05,0.1]
"""
import argparse
import os
import shutil
import subprocess
import tempfile

from common import REPO, psnr, read_u8, run

HERE = os.path.dirname(os.path.abspath(__file__))


def metadata_bytes(path):
    """The body length of the file's 'M' chunk (0 without one)."""
    data = open(path, "rb").read()
    pos = 4 + 1
    for _ in range(2):  # width, height varints
        while data[pos] & 0x80:
            pos += 1
        pos += 1
    pos += 2 + 4  # format, flags, header CRC
    while pos < len(data):
        tag = data[pos:pos + 1]
        pos += 1
        length, shift = 0, 0
        while True:
            b = data[pos]
            pos += 1
            length |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                break
        if tag == b"M":
            return length
        pos += length + 4
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", default="pic5.png,logo.png,camera.png")
    ap.add_argument("--rates", default="0.05,0.1")
    ap.add_argument("--corpus", default=os.path.join(os.path.dirname(REPO), "shared", "corpus"))
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="gtri_meta_")
    rows = []
    for name in a.images.split(","):
        # (A path like the README's: the command line is what the strings hold.)
        src = os.path.join(work, name)
        shutil.copy(os.path.join(a.corpus, name), src)
        ref = read_u8(src)
        for rate in a.rates.split(","):
            out = {}
            for label, extra in (("plain", []), ("nosoftwareattrib", ["--nosoftwareattrib"])):
                g = os.path.join(work, "%s_%s_%s.gtri" % (os.path.splitext(name)[0], rate, label))
                r = subprocess.run(["oiiotool"] + extra + [name, "--attrib", "gtri:bpp", rate, "-o", os.path.basename(g)],
                                   cwd=work, capture_output=True, text=True)
                if r.returncode != 0:
                    raise SystemExit(r.stdout + r.stderr)
                back = g.replace(".gtri", ".png")
                run(["oiiotool", g, "-o", back])
                out[label] = (psnr(ref, read_u8(back)), metadata_bytes(g))
            rows.append((name, rate, out["plain"][1], out["plain"][0], out["nosoftwareattrib"][1],
                         out["nosoftwareattrib"][0], out["nosoftwareattrib"][0] - out["plain"][0]))
            print(rows[-1], flush=True)
    lines = ["## Metadata: plain oiiotool against --nosoftwareattrib", "",
             "Command: `GTRI_PLUGIN_DIR=build/plugin /usr/bin/python3 bench/metadata_bench.py` (`oiiotool IMG --attrib "
             "gtri:bpp R -o out.gtri` in the image's folder, with and without `--nosoftwareattrib`; format version 11, "
             "the metadata chunk range-coded).", "",
             "| image | bpp | plain: metadata bytes | plain dB | --nosoftwareattrib: metadata bytes | dB | gap dB |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %d | %.2f | %d | %.2f | %.2f |" % r)
    text = "\n".join(lines) + "\n"
    open(os.path.join(HERE, "metadata_results.md"), "w").write(text)
    print(text)


if __name__ == "__main__":
    main()
