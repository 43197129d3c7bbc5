#!/usr/bin/python3
"""Asserts that an X screenshot (xwd -root) shows a given image at 1:1.

usage: find_in_screenshot.py SHOT.xwd EXPECTED.png MIN_PSNR

Finds the offset where the expected image best matches the screen (sparse
probe points first, then the whole overlap) and prints the PSNR there. Exits
non-zero when the best match is below MIN_PSNR or the screen is blank.
"""
import struct
import sys

import numpy as np
import OpenImageIO as oiio


def read_xwd(path):
    data = open(path, "rb").read()
    fields = struct.unpack(">25I", data[:100])
    header_size, version = fields[0], fields[1]
    if version != 7:
        sys.exit(f"{path}: not an XWD version 7 file")
    width, height = fields[4], fields[5]
    byte_order, bits_per_pixel, bytes_per_line = fields[7], fields[11], fields[12]
    red_mask, green_mask, blue_mask = fields[14], fields[15], fields[16]
    ncolors = fields[19]
    if bits_per_pixel not in (24, 32):
        sys.exit(f"{path}: {bits_per_pixel} bits per pixel, expected 24 or 32")
    nbytes = bits_per_pixel // 8
    start = header_size + 12 * ncolors
    raw = np.frombuffer(data, dtype=np.uint8, count=height * bytes_per_line, offset=start)
    rows = raw.reshape(height, bytes_per_line)[:, :width * nbytes].reshape(height, width, nbytes)
    px = np.zeros((height, width), dtype=np.uint32)
    for k in range(nbytes):  # assemble each pixel in the file's byte order
        b = rows[:, :, k].astype(np.uint32)
        px |= b << (8 * k if byte_order == 0 else 8 * (nbytes - 1 - k))

    def channel(mask):
        shift = (mask & -mask).bit_length() - 1
        return ((px & mask) >> shift).astype(np.float64) * 255.0 / (mask >> shift)

    return np.stack([channel(red_mask), channel(green_mask), channel(blue_mask)], axis=-1)


def main():
    shot = read_xwd(sys.argv[1])
    buf = oiio.ImageBuf(sys.argv[2])
    if not buf.read() or buf.has_error:
        sys.exit(f"cannot read {sys.argv[2]}: {buf.geterror()}")
    ref = buf.get_pixels(oiio.FLOAT).astype(np.float64) * 255.0
    if ref.ndim == 2:
        ref = ref[:, :, None]
    ref = ref[:, :, :3]
    if ref.shape[2] == 1:
        ref = np.repeat(ref, 3, axis=2)
    min_psnr = float(sys.argv[3])
    H, W = shot.shape[:2]
    h, w = ref.shape[:2]
    if shot.std() < 1.0:
        sys.exit("screen is blank")
    # Probe points spread over the image; the error of every offset at once.
    rng = np.random.default_rng(1)
    ys = rng.integers(0, h, 64)
    xs = rng.integers(0, w, 64)
    oh, ow = H - h + 1, W - w + 1
    if oh <= 0 or ow <= 0:
        sys.exit("image larger than the screen")
    err = np.zeros((oh, ow))
    for y, x in zip(ys, xs):
        err += np.abs(shot[y:y + oh, x:x + ow, :] - ref[y, x, :]).sum(axis=2)
    oy, ox = np.unravel_index(np.argmin(err), err.shape)
    region = shot[oy:oy + h, ox:ox + w, :]
    mse = np.mean((region - ref) ** 2)
    psnr = float("inf") if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)
    print(f"best match at ({ox}, {oy}): PSNR {psnr:.2f} dB, region std {region.std():.1f}")
    if region.std() < 1.0:
        sys.exit("matched region is flat: nothing shown")
    sys.exit(0 if psnr >= min_psnr else 1)


main()
