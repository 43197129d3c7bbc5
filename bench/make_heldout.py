#!/usr/bin/env python3
"""Drawings that are not in the corpus, for the held-out check of the
rate-distortion bench (run_all.sh; bench/heldout_results.csv): a
step-and-scatter chart, a pie chart, an icon, line art with text and a
cartoon of flat shapes with thick outlines, anti-aliased as matplotlib
draws them, saved as 8-bit RGB, each also at 4x its size (NAME_4x.png, the
true rendering a 4x read is measured against: resample_bench.py). A method
tuned to the corpus files would not carry over to these.

Usage: python3 bench/make_heldout.py DIR
"""
import os
import subprocess
import sys


def make(out):
    os.makedirs(out, exist_ok=True)
    os.chdir(out)
    import matplotlib; matplotlib.use('Agg')
    import matplotlib.pyplot as plt, numpy as np
    from matplotlib import patches
    rng = np.random.default_rng(11)

    def save(fig, name):
        fig.savefig(name + '.png', dpi=100)
        fig.savefig(name + '_4x.png', dpi=400)
        plt.close(fig)
    # 1: scatter + steps chart
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    x = np.arange(30); ax.step(x, np.cumsum(rng.normal(0, 1, 30)), where='mid', color='purple', lw=1.5, label='walk')
    ax.scatter(rng.uniform(0, 30, 40), rng.normal(0, 3, 40), s=18, color='teal', label='samples')
    ax.axhline(0, color='k', lw=0.8); ax.set_xlabel('step'); ax.set_ylabel('value'); ax.legend(); ax.set_title('Random walk')
    fig.tight_layout(); save(fig, 'chart2')
    # 2: pie
    fig, ax = plt.subplots(figsize=(4.8, 4.8), dpi=100)
    ax.pie([35, 25, 20, 12, 8], labels=['north', 'south', 'east', 'west', 'other'], autopct='%1.0f%%',
           colors=['#e76f51', '#f4a261', '#e9c46a', '#2a9d8f', '#264653'])
    ax.set_title('Share by region'); save(fig, 'pie')
    # 3: icon
    fig = plt.figure(figsize=(2.56, 2.56), dpi=100); ax = fig.add_axes([0, 0, 1, 1]); ax.set_xlim(0, 1); ax.set_ylim(0, 1); ax.axis('off')
    ax.add_patch(patches.FancyBboxPatch((0.08, 0.08), 0.84, 0.84, boxstyle='round,pad=0,rounding_size=0.18', color='#3a86ff'))
    ax.add_patch(patches.Circle((0.5, 0.56), 0.22, color='white'))
    ax.add_patch(patches.RegularPolygon((0.5, 0.56), 5, radius=0.14, color='#ffbe0b'))
    ax.add_patch(patches.Rectangle((0.25, 0.18), 0.5, 0.08, color='white'))
    save(fig, 'icon')
    # 4: line art with text
    fig = plt.figure(figsize=(5.0, 3.5), dpi=100); ax = fig.add_axes([0, 0, 1, 1]); ax.set_xlim(0, 10); ax.set_ylim(0, 7); ax.axis('off')
    ax.plot([1, 4, 4, 1, 1], [1, 1, 4, 4, 1], 'k', lw=1)
    ax.plot([4, 7], [2.5, 5.5], 'k', lw=1); ax.add_patch(patches.Circle((7.5, 5.5), 0.6, fill=False, lw=1))
    ax.add_patch(patches.Arc((6, 2), 3, 2, theta1=0, theta2=200, lw=1.5))
    ax.text(1.2, 4.4, 'Figure 2: a box', fontsize=11); ax.text(5.5, 0.6, 'arc, r = 1.5', fontsize=10, style='italic')
    ax.text(6.6, 6.4, 'node', fontsize=10)
    save(fig, 'lineart')
    # 5: cartoon: flat regions with thick outlines
    fig = plt.figure(figsize=(4.0, 3.0), dpi=100); ax = fig.add_axes([0, 0, 1, 1]); ax.set_xlim(0, 4); ax.set_ylim(0, 3); ax.axis('off')
    ax.add_patch(patches.Rectangle((0, 0), 4, 3, color='#a8dadc'))
    ax.add_patch(patches.Ellipse((1.3, 1.4), 1.6, 1.2, facecolor='#f1c40f', edgecolor='k', lw=3))
    ax.add_patch(patches.Polygon([[2.3, 0.4], [3.7, 0.7], [3.2, 2.4]], facecolor='#e63946', edgecolor='k', lw=3))
    ax.add_patch(patches.Circle((1.0, 1.6), 0.12, color='k')); ax.add_patch(patches.Circle((1.6, 1.6), 0.12, color='k'))
    ax.add_patch(patches.Rectangle((0, 0), 4, 0.3, color='#2d6a4f'))
    save(fig, 'cartoon')

    for name in ("chart2", "pie", "icon", "lineart", "cartoon"):
        for f in (name + ".png", name + "_4x.png"):
            subprocess.run(["oiiotool", f, "--ch", "R,G,B", "-o", f], check=True)


if __name__ == "__main__":
    make(sys.argv[1] if len(sys.argv) > 1 else "heldout")
