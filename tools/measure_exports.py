#!/usr/bin/env python3
"""Accuracy of the run's intrinsics and metric scale (docs/exports.md, issue 18 §2-§3).

For each held-out synthetic drive (`ffvo synth --split test --seed S`; synth.txt holds the true
fx, fy; the renderer puts the camera 1.65 +- 0.05 m above the road) and the real KITTI 07 clip
(fx 707.09 px at 1226 px from its calib.txt; camera 1.65 m above the road), this runs
`ffvo run --camera-height 1.65 --colmap-text` with the shipped model and reports
  focal error     |fx_est / fx_true - 1| (and fy), the drive's estimate at the input resolution
  map scale error the median of true depth / metric depth over the exported COLMAP points
                  (synthetic only: KITTI odometry has no depth), i.e. how metric the map is
  traj. scale     the Sim(3) scale that still aligns the metric trajectory with the ground truth
                  (1 = metric), from `ffvo eval --align sim3`
  ATE             `ffvo eval` with --align se3 (the metric trajectory as it is) and --align sim3
Needs numpy and Pillow for the depth PNGs (Debian's python3-numpy / python3-pil: /usr/bin/python3).

  /usr/bin/python3 tools/measure_exports.py --ffvo build/tools/ffvo --out out/exports \
      --seeds 101,102,103,104 --kitti ../shared/data/real/kitti07_frames_0000_0159 --json docs/data/exports.json
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sh(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r.stdout


def read_key_values(path):
    kv = {}
    for line in open(path):
        if "=" in line:
            k, v = line.split("=", 1)
            kv[k.strip()] = v.strip()
    return kv


def quat_to_R(w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def map_scale_ratio(model_dir, depth_dir, depth_scale, max_depth):
    """Median of true depth / exported depth over the COLMAP points, each at its observation."""
    lines = [l for l in open(os.path.join(model_dir, "images.txt")) if not l.startswith("#")]
    images, obs = {}, {}
    for i in range(0, len(lines), 2):
        r = lines[i].split()
        images[int(r[0])] = (np.array([float(v) for v in r[1:8]]), r[9])
        p = lines[i + 1].split()
        for k in range(0, len(p), 3):
            obs[int(p[k + 2])] = (int(r[0]), float(p[k]), float(p[k + 1]))
    depth_cache, ratios = {}, []
    for line in open(os.path.join(model_dir, "points3D.txt")):
        if line.startswith("#"):
            continue
        r = line.split()
        X = np.array([float(v) for v in r[1:4]])
        iid, u, v = obs[int(r[0])]
        q, name = images[iid]
        z = (quat_to_R(*q[:4]) @ X + q[4:])[2]
        if name not in depth_cache:
            depth_cache[name] = np.asarray(Image.open(os.path.join(depth_dir, name)), dtype=np.float64) / depth_scale
        d = depth_cache[name][int(v), int(u)]
        if z > 0 and 0 < d < max_depth:
            ratios.append(d / z)
    return float(np.median(ratios)), len(ratios)


def run_drive(a, name, frames_dir, gt, fx_true, fy_true, depth=None):
    out = os.path.join(a.out, name)
    cmd = [a.ffvo, "run", frames_dir, "--model", a.model, "--width", "224", "--chunk", "24", "--overlap", "12",
           "--conf", "0.03", "--gt", gt, "--camera-height", str(a.camera_height), "--colmap-text", "--out", out,
           "--quiet"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    metric = r.returncode == 0
    if not metric:
        if "usable road" not in r.stderr:
            sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
        # No road plane anywhere: the focal figures still count; run again without the scale.
        i = cmd.index("--camera-height")
        sh(cmd[:i] + cmd[i + 2:])
    k = json.load(open(os.path.join(out, "intrinsics.json")))["camera"]
    man = json.load(open(os.path.join(out, "manifest.json")))
    ms = man.get("metric_scale", {"usable_chunks": 0, "chunks_without_road": list(range(man["summary"]["chunks"]))})
    res = {"drive": name, "frames": man["summary"]["frames"], "fx_true": fx_true, "fx_est": k["fx"], "fy_est": k["fy"],
           "fx_error": abs(k["fx"] / fx_true - 1), "fy_error": abs(k["fy"] / fy_true - 1),
           "chunks": ms["usable_chunks"] + len(ms["chunks_without_road"]), "chunks_without_road": ms["chunks_without_road"]}
    for align in ("se3", "sim3"):
        sh([a.ffvo, "eval", gt, os.path.join(out, "poses_kitti.txt"), "--align", align, "--no-kitti",
            "--json", os.path.join(out, f"eval_{align}.json")])
        e = json.load(open(os.path.join(out, f"eval_{align}.json")))
        res[f"ate_{align}_m"] = find_rmse(e)
        if align == "sim3":
            res["traj_sim3_scale"] = find_key(e, "scale") if metric else None
    if not metric:
        res["ate_se3_m"] = None  # not metric: an se3 ATE means nothing
    res["path_m"] = json.load(open(os.path.join(out, "metrics.json")))["gt_path_length_m"]
    if depth and metric:
        ratio, n = map_scale_ratio(os.path.join(out, "sparse", "0"), *depth)
        res["map_depth_ratio"] = ratio
        res["map_scale_error"] = abs(ratio - 1)
        res["map_points_compared"] = n
    return res


def find_key(j, key):
    if isinstance(j, dict):
        if key in j and isinstance(j[key], (int, float)):
            return j[key]
        for v in j.values():
            r = find_key(v, key)
            if r is not None:
                return r
    return None


def find_rmse(e):
    for k in ("ape", "ate", "ape_trans"):
        if k in e:
            return find_key(e[k], "rmse")
    return find_key(e, "rmse")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ffvo", default=os.path.join(ROOT, "build", "tools", "ffvo"))
    ap.add_argument("--model", default=os.path.join(ROOT, "models", "ffvo_small_int8.ffvo"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", default="101,102,103,104")
    ap.add_argument("--frames", type=int, default=96)
    ap.add_argument("--camera-height", type=float, default=1.65)
    ap.add_argument("--kitti", default="")
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for s in [int(x) for x in a.seeds.split(",") if x]:
        seq = os.path.join(a.out, f"synth_{s}")
        if not os.path.exists(os.path.join(seq, "synth.txt")):
            sh([a.ffvo, "synth", "--out", seq, "--seed", str(s), "--split", "test", "--frames", str(a.frames),
                "--width", "640", "--height", "192"])
        kv = read_key_values(os.path.join(seq, "synth.txt"))
        rows.append(run_drive(a, f"synth_test_{s}", seq, os.path.join(seq, "poses.txt"), float(kv["fx"]), float(kv["fy"]),
                              depth=(os.path.join(seq, "depth"), float(kv["depth_scale"]), 80.0)))
        print(json.dumps(rows[-1]), flush=True)
    if a.kitti:
        P = [float(v) for v in next(l for l in open(os.path.join(a.kitti, "calib.txt")) if l.startswith("P0:")).split()[1:]]
        rows.append(run_drive(a, "kitti07_0000_0159", os.path.join(a.kitti, "image_0"), os.path.join(a.kitti, "poses.txt"),
                              P[0], P[5]))
        print(json.dumps(rows[-1]), flush=True)
    print("\n| drive | fx true | fx est (err) | fy est (err) | map depth ratio | traj. Sim(3) scale | ATE se3 | ATE Sim(3) | chunks w/o road |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        md = f"{r['map_depth_ratio']:.3f}" if "map_depth_ratio" in r else "-"
        sc = f"{r['traj_sim3_scale']:.3f}" if r["traj_sim3_scale"] is not None else "-"
        se3 = f"{r['ate_se3_m']:.2f} m" if r["ate_se3_m"] is not None else "-"
        print(f"| {r['drive']} | {r['fx_true']:.1f} | {r['fx_est']:.1f} ({100 * r['fx_error']:.1f} %) | "
              f"{r['fy_est']:.1f} ({100 * r['fy_error']:.1f} %) | {md} | {sc} | "
              f"{se3} | {r['ate_sim3_m']:.2f} m | {len(r['chunks_without_road'])} of {r['chunks']} |")
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump(rows, f, indent=1)
        os.replace(a.json + ".tmp", a.json)


if __name__ == "__main__":
    main()
