"""Shared helpers for the gtri benchmarks: image I/O through OIIO (with the
gtri plugin), PSNR as in ../shared/anchors (8-bit, all channels, alpha
composited over white), and running commands."""
import os
import subprocess
import tempfile

import numpy as np
import OpenImageIO as oiio

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PLUGIN_DIR = os.environ.get("GTRI_PLUGIN_DIR", os.path.join(REPO, "build", "plugin"))
os.environ["OIIO_LIBRARY_PATH"] = PLUGIN_DIR
oiio.attribute("plugin_searchpath", PLUGIN_DIR)


def read_u8(path):
    """Returns an HxWxC uint8 array (alpha composited over white)."""
    # ImageInput, not ImageBuf: the image cache would hand back a stale copy
    # of a file rewritten under the same name within the same second.
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(oiio.geterror())
    spec = inp.spec()
    px = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    if px is None:
        raise RuntimeError("cannot read " + path)
    px = np.asarray(px, dtype=np.float64).reshape(spec.height, spec.width, spec.nchannels)
    if spec.nchannels in (2, 4):
        alpha = px[..., -1:]
        px = px[..., :-1] * alpha + (1.0 - alpha)
    return np.clip(np.round(px * 255.0), 0, 255).astype(np.uint8)


def psnr(a, b):
    d = a.astype(np.float64) - b.astype(np.float64)
    mse = float(np.mean(d * d))
    return 99.0 if mse == 0 else 10.0 * np.log10(255.0 * 255.0 / mse)


def image_size(path):
    spec = oiio.ImageInput.open(path).spec()
    return spec.width, spec.height, spec.nchannels


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return r.returncode == 0, r.stdout + r.stderr


def tmpdir():
    return tempfile.mkdtemp(prefix="gtri_bench_")


def write_rows(path, rows):
    """Writes a list of dicts (one key order) as a CSV file with a header."""
    import csv
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
