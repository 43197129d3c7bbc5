#!/usr/bin/env python3
"""Render passes for the benchmarks: a small ray-cast scene (spheres, a box
and a ground plane under a key light and a sky) written as one multi-channel
OpenEXR per camera, the way a renderer writes its AOVs:
  R, G, B   linear beauty (Lambert + Phong highlight + sky fill; highlights
            above 1, shadows near 0.01)
  A         coverage (1 on objects, 0 on the sky)
  Z         camera distance (float; the sky at 1e4)
  N.x N.y N.z  shading normal
  id        object number (0 sky, 1 ground, 2.. objects)
  matte     coverage of one object, anti-aliased
Colour, A, N and the matte are stored as half, Z and id as float.
Every pixel is the mean of 3 x 3 sub-samples, so object edges are
anti-aliased as a renderer's are (Z and id take the nearest sub-sample).
Usage: make_renders.py OUT_DIR [--size WxH] [--seeds 1,2]
Each seed places the objects anew (seed 1 is the benchmark's; others are
held-out scenes of the same kind).
"""
import argparse
import os

import numpy as np
import OpenImageIO as oiio


def scene(seed):
    rng = np.random.default_rng(seed)
    spheres = []
    for k in range(5):
        r = rng.uniform(0.4, 1.1)
        spheres.append((np.array([rng.uniform(-3, 3), r, rng.uniform(3, 9)]), r,
                        rng.uniform(0.05, 0.9, 3)))
    box = (np.array([rng.uniform(-2.5, -0.5), 0.0, rng.uniform(4, 7)]), rng.uniform(0.6, 1.2), rng.uniform(0.1, 0.8, 3))
    return spheres, box


def box_hit(origins, dirs, box):
    """The box's corners and each ray's entry distance (slab test), and whether it enters ahead."""
    c, s, _ = box
    lo, hi = c - np.array([s, 0, s]), c + np.array([s, 2 * s, s])
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = (lo - origins) / dirs
        t1 = (hi - origins) / dirs
    tmin = np.max(np.minimum(t0, t1), axis=1)
    tmax = np.min(np.maximum(t0, t1), axis=1)
    return lo, hi, tmin, (tmax >= tmin) & (tmin > 1e-4)


def trace(origin, dirs, spheres, box):
    n = dirs.shape[0]
    t = np.full(n, np.inf)
    normal = np.zeros((n, 3))
    albedo = np.zeros((n, 3))
    oid = np.zeros(n)
    # Ground plane y = 0.
    with np.errstate(divide="ignore", invalid="ignore"):
        tg = -origin[1] / dirs[:, 1]
    hit = (tg > 1e-4) & (tg < t)
    t[hit] = tg[hit]
    normal[hit] = (0, 1, 0)
    p = origin + dirs * tg[:, None]
    checker = ((np.floor(p[:, 0]) + np.floor(p[:, 2])) % 2 == 0)
    albedo[hit] = np.where(checker[hit, None], 0.6, 0.25) * np.array([0.9, 0.85, 0.8])
    oid[hit] = 1
    for k, (c, r, col) in enumerate(spheres):
        oc = origin - c
        b = dirs @ oc
        disc = b * b - (oc @ oc - r * r)
        ok = disc > 0
        ts = np.where(ok, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
        hit = ok & (ts > 1e-4) & (ts < t)
        t[hit] = ts[hit]
        q = origin + dirs[hit] * ts[hit, None]
        normal[hit] = (q - c) / r
        albedo[hit] = col
        oid[hit] = 2 + k
    # An axis-aligned box resting on the ground.
    col = box[2]
    lo, hi, tmin, inside = box_hit(origin, dirs, box)
    hit = inside & (tmin < t)
    t[hit] = tmin[hit]
    q = origin + dirs[hit] * tmin[hit, None]
    nb = np.zeros((hit.sum(), 3))
    for a in range(3):
        nb[np.abs(q[:, a] - lo[a]) < 1e-6, a] = -1
        nb[np.abs(q[:, a] - hi[a]) < 1e-6, a] = 1
    normal[hit] = nb
    albedo[hit] = col
    oid[hit] = 2 + len(spheres)
    return t, normal, albedo, oid


def shade(origin, dirs, t, normal, albedo, oid, spheres, box):
    light = np.array([-0.5, 0.8, -0.3])
    light /= np.linalg.norm(light)
    sky = np.array([0.35, 0.5, 0.9])
    col = np.tile(sky * 0.8, (len(t), 1))
    hit = np.isfinite(t)
    p = origin + dirs[hit] * t[hit, None]
    n = normal[hit]
    ndl = np.clip(n @ light, 0, None)
    # Shadow rays.
    ts, _, _, _ = trace_from(p + n * 1e-3, np.tile(light, (len(p), 1)), spheres, box)
    lit = ~np.isfinite(ts)
    refl = dirs[hit] - 2 * (dirs[hit] * n).sum(1)[:, None] * n
    spec = np.clip(refl @ light, 0, None) ** 40 * 6.0
    direct = (albedo[hit] * ndl[:, None] * 2.2 + spec[:, None]) * lit[:, None]
    col[hit] = direct + albedo[hit] * sky * 0.15 * (0.5 + 0.5 * n[:, 1:2])
    return col


def trace_from(origins, dirs, spheres, box):
    # Shadow rays start at different points: one origin at a time is too slow,
    # so the sphere and box tests are written for per-ray origins here.
    n = len(dirs)
    t = np.full(n, np.inf)
    for c, r, _ in spheres:
        oc = origins - c
        b = (dirs * oc).sum(1)
        disc = b * b - ((oc * oc).sum(1) - r * r)
        ok = disc > 0
        ts = np.where(ok, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
        t = np.where(ok & (ts > 1e-4) & (ts < t), ts, t)
    _, _, tmin, inside = box_hit(origins, dirs, box)
    t = np.where(inside & (tmin < t), tmin, t)
    return t, None, None, None


def render(w, h, seed, ss=3):
    spheres, box = scene(seed)
    origin = np.array([0.0, 1.6, -1.0])
    ys, xs = np.mgrid[0:h * ss, 0:w * ss]
    u = ((xs + 0.5) / ss - w / 2) / h
    v = -((ys + 0.5) / ss - h / 2) / h
    dirs = np.stack([u, v - 0.12, np.ones_like(u)], -1).reshape(-1, 3)
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    t, normal, albedo, oid = trace(origin, dirs, spheres, box)
    beauty = shade(origin, dirs, t, normal, albedo, oid, spheres, box)
    cover = np.isfinite(t).astype(float)
    matte = (oid == 2).astype(float)

    def mean(a):
        a = a.reshape(h, ss, w, ss, -1)
        return a.mean(axis=(1, 3))

    def centre(a):  # the middle sub-sample: depth and ids are not averaged
        return a.reshape(h, ss, w, ss, -1)[:, ss // 2, :, ss // 2]

    z = np.where(np.isfinite(t), t, 1e4)
    out = np.concatenate([mean(beauty), mean(cover[:, None]), centre(z[:, None]), mean(normal),
                          centre(oid[:, None]), mean(matte[:, None])], -1)
    return out.astype(np.float32)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--size", default="512x384")
    ap.add_argument("--seeds", default="1")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    os.makedirs(a.out, exist_ok=True)
    names = ["R", "G", "B", "A", "Z", "N.x", "N.y", "N.z", "id", "matte"]
    for seed in (int(s) for s in a.seeds.split(",")):
        img = render(w, h, seed)
        path = os.path.join(a.out, "render%d.exr" % seed)
        spec = oiio.ImageSpec(w, h, len(names), oiio.FLOAT)
        spec.channelnames = names
        # As a renderer writes them: colour, coverage, normals and the matte
        # half, depth and ids float.
        spec.channelformats = tuple(oiio.TypeDesc("float" if n in ("Z", "id") else "half") for n in names)
        spec.alpha_channel = 3
        spec.z_channel = 4
        spec.attribute("compression", "zip")
        out = oiio.ImageOutput.create(path)
        if not out or not out.open(path, spec) or not out.write_image(img) or not out.close():
            raise SystemExit("cannot write %s: %s" % (path, oiio.geterror()))
        print(path)


if __name__ == "__main__":
    main()
