"""Writes that fail say so and lose nothing; wrong options are refused.

Through OIIO's Python bindings and oiiotool, with the plugin on
OIIO_LIBRARY_PATH. Usage: honest_writes.py TESTIMAGES_DIR WORK_DIR
Prints one line a check and 'N passed, M failed' at the end; exits 1 on a failure.
"""
import glob
import os
import resource
import signal
import subprocess
import sys

import numpy as np
import OpenImageIO as oiio

IMAGES, WORK = sys.argv[1], sys.argv[2]
os.makedirs(WORK, exist_ok=True)
os.chdir(WORK)
results = {"passed": 0, "failed": 0}
TOOL_ENV = dict(os.environ)
if os.environ.get("GTRI_TOOL_PRELOAD"):
    TOOL_ENV["LD_PRELOAD"] = os.environ["GTRI_TOOL_PRELOAD"]


def check(name, ok, detail=""):
    results["passed" if ok else "failed"] += 1
    print(("ok   " if ok else "FAIL ") + name + ("" if ok else "\n     " + str(detail)))


def run_tool(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, env=TOOL_ENV, **kw)


def buf_of(array):
    """An ImageBuf holding a float numpy array (h, w, c)."""
    h, w, c = array.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, c, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), array.astype(np.float32))
    return buf


def copy_of(buf):
    out = oiio.ImageBuf()
    out.copy(buf)
    return out


def psnr(a, b):
    mse = float(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2))
    return 99.0 if mse == 0 else 10 * np.log10(1.0 / mse)


def old_file(path):
    with open(path, "wb") as f:
        f.write(b"precious old bytes")


def is_old(path):
    return os.path.exists(path) and open(path, "rb").read() == b"precious old bytes"


def no_temp_files():
    return not glob.glob(".*gtri-tmp")


camera = oiio.ImageBuf(os.path.join(IMAGES, "camera.png"))
crop = oiio.ImageBufAlgo.cut(camera, oiio.ROI(200, 328, 200, 328))
crop_px = crop.get_pixels(oiio.FLOAT)

# 1. An impossible rate: ImageBuf.write says False with a message, and the
# file that was there stays.
old_file("keep.gtri")
b = copy_of(crop)
b.specmod().attribute("gtri:bpp", 0.01)
ok = b.write("keep.gtri")
err = b.geterror()
check("impossible rate: ImageBuf.write returns False", ok is False, err)
check("impossible rate: the error says why", "rate" in err, err)
check("impossible rate: the old file is untouched", is_old("keep.gtri"))
check("impossible rate: no temporary file left", no_temp_files(), os.listdir("."))

# A good write replaces the old file, atomically, with its permissions.
old_file("replace.gtri")
os.chmod("replace.gtri", 0o640)
b = copy_of(crop)
b.specmod().attribute("gtri:bpp", 0.5)
check("a good write returns True", b.write("replace.gtri"), b.geterror())
check("a good write replaced the old file", open("replace.gtri", "rb").read(4) == b"GTRI")
check("the old file's permissions carry over", (os.stat("replace.gtri").st_mode & 0o777) == 0o640,
      oct(os.stat("replace.gtri").st_mode))
os.symlink("replace.gtri", "link.gtri")
b.write("link.gtri")
check("writing through a symbolic link keeps the link", os.path.islink("link.gtri"))

# 2. A full disk: /dev/full (not a regular file: written in place, never
# replaced) reports ENOSPC.
if os.path.exists("/dev/full"):
    os.symlink("/dev/full", "full.gtri")
    out = oiio.ImageOutput.create("full.gtri")
    spec = oiio.ImageSpec(64, 64, 1, oiio.UINT8)
    spec.attribute("gtri:bpp", 1.0)
    opened = out.open("full.gtri", spec)
    wrote = opened and out.write_image(np.full((64, 64, 1), 100, np.uint8))
    err = out.geterror()
    out.close()
    check("/dev/full: the write fails with the system's reason", opened and not wrote and "space" in err.lower(), err)

# A file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored so that write() says EFBIG):
# oiiotool fails and the old file stays.
old_file("limited.gtri")


def limit_file_size():
    resource.setrlimit(resource.RLIMIT_FSIZE, (512, 512))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


r = run_tool(["oiiotool", os.path.join(IMAGES, "camera.png"), "--attrib", "gtri:bpp", "0.2", "--attrib", "gtri:effort", "1",
              "-o", "limited.gtri"],
             preexec_fn=limit_file_size)
check("file-size limit: oiiotool exits non-zero", r.returncode != 0, r.stdout + r.stderr)
check("file-size limit: the error names the cause", "too large" in (r.stdout + r.stderr).lower(), r.stdout + r.stderr)
check("file-size limit: the old file is untouched", is_old("limited.gtri"))
check("file-size limit: no temporary file left", no_temp_files(), os.listdir("."))

# A signal during the encode: the old file stays (the target is not touched
# until the encoded file is complete). Effort 3 by name, the whole search,
# so that the signal lands inside the encode (the default writes camera in
# under a second, and a process signalled after its write but before its
# exit has rightly replaced the file).
old_file("signal.gtri")
proc = subprocess.Popen(["oiiotool", os.path.join(IMAGES, "camera.png"), "--attrib", "gtri:bpp", "0.2",
                         "--attrib", "gtri:effort", "3", "-o", "signal.gtri"],
                        env=TOOL_ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
try:
    proc.wait(timeout=1.5)
    interrupted = False
except subprocess.TimeoutExpired:
    proc.terminate()
    proc.wait()
    interrupted = True
check("a signal during the encode leaves the old file", not interrupted or is_old("signal.gtri"))

# 3. Wrong option values: refused with the option's name, no file made.
bad = [
    ("gtri:bpp", 0, "gtri:bpp"), ("gtri:bpp", "abc", "gtri:bpp"), ("gtri:bpp", -1.0, "gtri:bpp"),
    ("compression", "gtri:0", "compression"), ("compression", "gtri:-5", "compression"),
    ("compression", "gtri:abc", "compression"), ("compression", "gtri:101", "compression"),
    ("gtri:vertices", 1, "gtri:vertices"), ("gtri:vertices", -5, "gtri:vertices"),
    ("gtri:vertices", "1e9", "gtri:vertices"), ("gtri:vertices", 2.5, "gtri:vertices"),
    ("gtri:anisotropy", 9.0, "gtri:anisotropy"), ("gtri:effort", 0, "gtri:effort"),
    ("gtri:effort", "fast", "gtri:effort"), ("gtri:mesh", "square", "gtri:mesh"),
    ("gtri:lattice", 3, "gtri:lattice"), ("gtri:edges", "maybe", "gtri:edges"),
    ("gtri:bbp", 0.1, "gtri:bbp"), ("oiio:threads", -2, "oiio:threads"), ("gtri:metadata", "some", "gtri:metadata"), ("gtri:transfer", "gamma", "gtri:transfer"),
]
for name, value, says in bad:
    b = copy_of(crop)
    b.specmod().attribute(name, value)
    path = "bad.gtri"
    ok = b.write(path)
    err = b.geterror()
    check("%s = %r is refused, naming it" % (name, value), not ok and says in err and not os.path.exists(path), err)

# A rate with a vertex count that exceeds it: an error, not a larger file.
b = copy_of(crop)
b.specmod().attribute("gtri:bpp", 0.2)
b.specmod().attribute("gtri:vertices", 300)
ok = b.write("both.gtri")
err = b.geterror()
check("gtri:bpp 0.2 with gtri:vertices 300 is an error naming both",
      not ok and "gtri:bpp" in err and "vertices" in err and not os.path.exists("both.gtri"), err)
b = copy_of(crop)
b.specmod().attribute("gtri:bpp", 0.2)
b.specmod().attribute("compression", "gtri:50")
check("a rate and a quality together are refused", not b.write("both.gtri"), b.geterror())
# Another format's compression name, carried from the input, is no request.
b = copy_of(crop)
b.specmod().attribute("compression", "zip")
b.specmod().attribute("gtri:bpp", 0.5)
check("compression zip (from an EXR input) is ignored", b.write("zip.gtri"), b.geterror())

# Values the coder cannot keep (NaN, infinities, beyond the half range) are
# refused, naming the channel, the pixel and the fix; an old file stays.
for value, label, fix in ((float("nan"), "NaN", "--fixnan"), (float("inf"), "+Inf", "--fixnan"),
                          (1e6, "1e+06", "--mulc")):
    a = np.full((20, 30, 3), 0.25, np.float32)
    a[4, 3, 1] = value
    b = buf_of(a)
    old_file("values.gtri")
    ok = b.write("values.gtri")
    err = b.geterror()
    check("a float image holding %s is refused, naming channel G, pixel (3, 4) and %s" % (label, fix),
          not ok and "channel G holds %s at pixel (3, 4)" % label in err and fix in err and is_old("values.gtri"), err)
r = run_tool(["oiiotool", "--nosoftwareattrib", "--pattern", "constant:color=1e6,0,0", "16x16", "3", "-d", "float",
              "-o", "huge.gtri"])
check("oiiotool with a value of 1e6 exits non-zero, naming it, and writes nothing",
      r.returncode != 0 and "1e+06" in r.stdout + r.stderr and not os.path.exists("huge.gtri"), r.stdout + r.stderr)

# gtri:metadata: "image" drops the tool's record of how the file was made,
# "none" every attribute; the default keeps them all.
for kept, expect in (("all", {"Artist", "Software"}), ("image", {"Artist"}), ("none", set())):
    b = copy_of(crop)
    b.specmod().attribute("gtri:bpp", 0.5)
    b.specmod().attribute("Artist", "tester")
    b.specmod().attribute("Software", "some tool 1.0")
    if kept != "all":
        b.specmod().attribute("gtri:metadata", kept)
    b.write("meta.gtri")
    s = oiio.ImageInput.open("meta.gtri").spec()
    found = {n for n in ("Artist", "Software") if s.getattribute(n) is not None}
    check("gtri:metadata %s keeps %s" % (kept, sorted(expect)), found == expect, found)

# 4. The default serves any size: a small crop and thin strips.
for label, px in [("128x128 crop", crop_px), ("1x1000 strip", None), ("3000x1 strip", None)]:
    if px is None:
        n = 1000 if label.startswith("1x") else 3000
        t = np.linspace(0, 1, n)
        line = (0.5 + 0.4 * np.sin(t * 9))[:, None]
        px = line[:, None, :] if label.startswith("1x") else line[None, :, :]
    b = buf_of(px)
    b.set_write_format(oiio.UINT8)
    ok = b.write("default.gtri")
    back = oiio.ImageBuf("default.gtri").get_pixels(oiio.FLOAT)
    p = psnr(np.round(px * 255) / 255, back)
    check("default on a %s: %.1f dB >= 25" % (label, p), ok and p >= 25, b.geterror())

# 5. A constant image is exact under any quality.
const = np.empty((16, 16, 3))
const[:, :] = (77 / 255.0, 153 / 255.0, 230 / 255.0)
for q in (1, 20, 50, 90, 100):
    b = buf_of(const)
    b.set_write_format(oiio.UINT8)
    b.specmod().attribute("compression", "gtri:%d" % q)
    b.write("const.gtri")
    back = np.round(oiio.ImageBuf("const.gtri").get_pixels(oiio.FLOAT)[3, 3] * 255)
    check("constant (77,153,230) exact at Q %d" % q, list(back) == [77, 153, 230], back)

# 6. Origins and display windows survive the round trip.
spec = oiio.ImageSpec(40, 30, 1, oiio.UINT8)
spec.x, spec.y = 7, -5
spec.full_x, spec.full_y, spec.full_width, spec.full_height = -10, -20, 100, 80
b = oiio.ImageBuf(spec)
oiio.ImageBufAlgo.fill(b, (0.5,))
b.specmod().attribute("gtri:bpp", 2.0)
check("an image with a negative origin writes", b.write("origin.gtri"), b.geterror())
s = oiio.ImageInput.open("origin.gtri").spec()
check("the data window comes back", (s.x, s.y, s.width, s.height) == (7, -5, 40, 30), (s.x, s.y, s.width, s.height))
check("the display window comes back",
      (s.full_x, s.full_y, s.full_width, s.full_height) == (-10, -20, 100, 80),
      (s.full_x, s.full_y, s.full_width, s.full_height))
check("the origin is no attribute", s.getattribute("gtri:data_origin") is None)
back = oiio.ImageBuf("origin.gtri")
check("pixels read at the origin", abs(back.getpixel(7, -5)[0] - 0.5) < 0.01, back.getpixel(7, -5))

# An image closed before its last pixels: no file, and close says so.
out = oiio.ImageOutput.create("half.gtri")
spec = oiio.ImageSpec(32, 32, 1, oiio.UINT8)
out.open("half.gtri", spec)
out.write_scanline(0, 0, np.zeros((32, 1), np.uint8))
closed = out.close()
check("closed before the last scanline: close() is False and no file",
      not closed and not os.path.exists("half.gtri") and "missing" in out.geterror())

# 7. A damaged chunk tag reads as a printable error (no UnicodeDecodeError).
good = open("replace.gtri", "rb").read()
# The header ends 4 bytes after the flags; the next byte is the first chunk's tag.
pos = 5
while good[pos] & 0x80:
    pos += 1
pos += 1
while good[pos] & 0x80:
    pos += 1
pos += 1 + 2 + 4
damaged = good[:pos] + b"\xaf" + good[pos + 1:]
open("tag.gtri", "wb").write(damaged)
inp = oiio.ImageInput.open("tag.gtri")
try:
    msg = oiio.geterror()
    check("a damaged chunk tag: the error is printable and shows it in hex",
          inp is None and "0xAF" in msg and msg.isprintable(), msg)
except UnicodeDecodeError as e:
    check("a damaged chunk tag: the error is printable", False, e)

# 8. Writer hints are not stored: any thread count gives the same file.
files = []
for n in (1, 2):
    b = copy_of(crop)
    b.specmod().attribute("gtri:bpp", 0.5)
    b.specmod().attribute("oiio:threads", n)
    b.write("threads%d.gtri" % n)
    files.append(open("threads%d.gtri" % n, "rb").read())
check("oiio:threads 1 and 2 give the same file", files[0] == files[1])

# 9. A header that claims 16384 x 16384 over a small payload is refused in
# open(), within 100 MB more than reading a small file takes.
def craft_claim(src, side):
    """src's chunks behind a header claiming side x side (CRC and the
    minimum length of docs/FORMAT.md kept)."""
    import struct
    import zlib

    def varint(v):
        out = b""
        while True:
            c, v = v & 127, v >> 7
            if v:
                out += bytes([c | 128])
            else:
                return out + bytes([c])

    p = 5
    for _ in range(2):
        while src[p] & 0x80:
            p += 1
        p += 1
    header = src[:5] + varint(side) + varint(side) + src[p:p + 2]
    header += struct.pack("<I", zlib.crc32(header))
    chunks = src[p + 2 + 4:]
    need = (side * side + 4095) // 4096 - len(header) - len(chunks)
    pad = b""
    if need > 0:
        body = bytes(need + 16)
        pad = b"p" + varint(len(body)) + body + struct.pack("<I", zlib.crc32(b"p" + body))
    return header + pad + chunks


b = copy_of(camera)
b.specmod().attribute("gtri:bpp", 0.1)
b.specmod().attribute("gtri:effort", 1)
b.write("cam.gtri")
open("claim.gtri", "wb").write(craft_claim(open("cam.gtri", "rb").read(), 16384))


def peak_kb(args):
    r = subprocess.run(["/usr/bin/time", "-f", "%M"] + args, capture_output=True, text=True, env=TOOL_ENV)
    return r.returncode, int(r.stderr.strip().splitlines()[-1]), r.stderr


rc0, base, _ = peak_kb(["oiiotool", "cam.gtri", "-o", "cam_back.png"])
rc1, hostile, err = peak_kb(["oiiotool", "claim.gtri", "-o", "claim.png"])
check("hostile size claim: oiiotool fails with a corrupt-payload error", rc0 == 0 and rc1 != 0 and "corrupt" in err, err)
check("hostile size claim: %d KB against %d KB for a real file (< +100 MB)" % (hostile, base),
      hostile - base < 100 * 1024)

print("%d passed, %d failed" % (results["passed"], results["failed"]))
sys.exit(1 if results["failed"] else 0)
