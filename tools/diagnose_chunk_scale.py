#!/usr/bin/env python3
"""Does the model perceive speed? Per-chunk trajectory length, predicted against true (issue 6 §3).

Long mode stitches chunks; inside one chunk the pose head must give the trajectory in the chunk's
own gauge, whose unit is the scene's scale (training normalises each clip so that the mean
distance of its ground-truth points is 1, docs/training.md §4). A head that perceives speed gives
a chunk path length proportional to  true path / mean scene distance;  a head that only learned
the average motion gives about the same length for every chunk.

For every held-out sequence (from `ffvo synth --split test`: image_2/, poses.txt, depth/) this runs
each non-overlapping window of --chunk frames alone through `ffvo run` (one chunk: no stitching),
and compares
  predicted  = path length of the predicted camera centres (network units)
  target     = true path length / mean true depth of the window's valid pixels (the training gauge)
It prints both per window, the ratio's spread (coefficient of variation: 0 = the scale is right up
to one global factor) and the Pearson correlation of predicted with target (1 = speed perceived,
0 = not). Needs numpy and Pillow (Debian's python3-numpy / python3-pil, /usr/bin/python3).

  /usr/bin/python3 tools/diagnose_chunk_scale.py --data out/synth_test \
      --model models/ffvo_small_f32.ffvo --out out/chunk_scale --json docs/data/chunk_scale.json
"""
import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np
from PIL import Image


def read_kitti(path):
    rows = [[float(x) for x in line.split()] for line in open(path) if line.strip()]
    for n, r in enumerate(rows, 1):
        if len(r) != 12:
            sys.exit(f"diagnose_chunk_scale: {path}:{n}: expected 12 numbers, got {len(r)}")
    return np.array(rows).reshape(-1, 3, 4)


def path_length(poses):
    c = poses[:, :, 3]
    return float(np.linalg.norm(np.diff(c, axis=0), axis=1).sum())


def mean_depth(seq, first, count):
    vals = []
    for f in range(first, first + count):
        name = os.path.join(seq, "depth", f"{f:06d}.png")
        try:
            d = np.asarray(Image.open(name), dtype=np.float64) / 256.0
        except OSError as e:
            sys.exit(f"diagnose_chunk_scale: {name}: {e}")
        v = d[d > 0]
        if v.size:
            vals.append(v.mean())
    if not vals:
        sys.exit(f"diagnose_chunk_scale: {seq}: no valid depth in frames {first}..{first + count - 1}")
    return float(np.mean(vals))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="folder of held-out sequences (seq_*/)")
    ap.add_argument("--model", required=True)
    ap.add_argument("--out", required=True, help="scratch folder for the per-window runs")
    ap.add_argument("--ffvo", default="build/tools/ffvo")
    ap.add_argument("--chunk", type=int, default=24)
    ap.add_argument("--width", type=int, default=224)
    ap.add_argument("--pose-head", default="ffvo", choices=["ffvo", "pi3"])
    ap.add_argument("--json", help="write the figures here")
    a = ap.parse_args()
    seqs = sorted(d for d in os.listdir(a.data) if os.path.isfile(os.path.join(a.data, d, "poses.txt")))
    if not seqs:
        sys.exit(f"diagnose_chunk_scale: {a.data}: no sequence folders with poses.txt")
    windows = []
    for s in seqs:
        seq = os.path.join(a.data, s)
        gt = read_kitti(os.path.join(seq, "poses.txt"))
        for first in range(0, len(gt) - a.chunk + 1, a.chunk):
            out = os.path.join(a.out, f"{s}_{first:04d}")
            cmd = [a.ffvo, "run", seq, "--model", a.model, "--out", out, "--width", str(a.width),
                   "--chunk", str(a.chunk), "--overlap", "1", "--start", str(first), "--end",
                   str(first + a.chunk), "--pose-head", a.pose_head, "--pose-units", "scene",
                   "--no-map", "--no-loops", "--quiet"]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit(f"diagnose_chunk_scale: {' '.join(cmd)} failed:\n{r.stderr}")
            pred = read_kitti(os.path.join(out, "poses_kitti.txt"))
            depth = mean_depth(seq, first, a.chunk)
            true_len = path_length(gt[first:first + a.chunk])
            windows.append({"sequence": s, "first": first, "true_path_m": true_len, "mean_depth_m": depth,
                            "target": true_len / depth, "predicted": path_length(pred)})
            w = windows[-1]
            print(f"{s} frames {first:3d}-{first + a.chunk - 1:3d}: true path {true_len:6.2f} m, depth "
                  f"{depth:5.1f} m, target {w['target']:.4f}, predicted {w['predicted']:.4f}, "
                  f"ratio {w['predicted'] / w['target']:.3f}")
    t = np.array([w["target"] for w in windows])
    p = np.array([w["predicted"] for w in windows])
    ratio = p / t
    corr = float(np.corrcoef(t, p)[0, 1]) if t.std() > 0 and p.std() > 0 else float("nan")
    summary = {
        "model": a.model, "pose_head": a.pose_head, "chunk": a.chunk, "windows": len(windows),
        "target_cv": float(t.std() / t.mean()), "predicted_cv": float(p.std() / p.mean()),
        "ratio_cv": float(ratio.std() / ratio.mean()), "pearson_predicted_target": corr,
        "per_window": windows,
    }
    print(f"{len(windows)} windows: target spread (CV) {summary['target_cv']:.3f}, predicted spread "
          f"{summary['predicted_cv']:.3f}, ratio spread {summary['ratio_cv']:.3f}, "
          f"correlation predicted/target {corr:.3f}")
    if a.json:
        tmp = a.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(summary, f, indent=1)
        os.replace(tmp, a.json)


if __name__ == "__main__":
    main()
