#!/usr/bin/python3
"""Evaluate a trained checkpoint on held-out sequences: pose accuracy of pi3's camera head and of the
FFVO pose decoder, and the depth accuracy of the point head, over consecutive T-frame clips.

  /usr/bin/python3 tools/train/eval_pose.py --model models/train_ckpt/ffvo_small.safetensors \
      --data out/synth_val [--frames 12] [--out metrics.json]

Metrics per clip, averaged: ATE (RMSE of camera centres after a Sim(3) Umeyama fit, in units of the
clip's normalised scale, i.e. mean GT point distance 1), RPE between consecutive frames (rotation in
degrees; translation after the same Sim(3) scale), depth AbsRel after per-clip median scaling.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402

import train_common as C  # noqa: E402
from checkpoint import load_model  # noqa: E402
from data import Sequence, find_sequences  # noqa: E402
from losses import geodesic, normalise_gt, relative_poses  # noqa: E402


def umeyama_sim3(src, dst):
    """s, R, t minimising |s R src + t - dst|^2 over (N, 3) arrays."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    xs, xd = src - mu_s, dst - mu_d
    cov = xd.T @ xs / len(src)
    u, d, vt = np.linalg.svd(cov)
    sgn = np.eye(3)
    if np.linalg.det(u @ vt) < 0:
        sgn[2, 2] = -1
    r = u @ sgn @ vt
    var = (xs ** 2).sum() / len(src)
    s = float(np.trace(np.diag(d) @ sgn) / max(var, 1e-12))
    return s, r, mu_d - s * r @ mu_s


def pose_metrics(pred, gt):
    """pred, gt: (T, 4, 4) camera-to-world tensors."""
    p, g = pred[:, :3, 3].double().numpy(), gt[:, :3, 3].double().numpy()
    s, r, t = umeyama_sim3(p, g)
    ate = float(np.sqrt((((s * (r @ p.T).T + t) - g) ** 2).sum(1).mean()))
    pr, gr = relative_poses(pred[None].double())[0], relative_poses(gt[None].double())[0]
    idx = torch.arange(len(pred) - 1)
    rel_p, rel_g = pr[idx + 1, idx], gr[idx + 1, idx]           # T_{t+1 <- t}
    rpe_r = float(geodesic(rel_p[:, :3, :3], rel_g[:, :3, :3]).mean()) * 57.29578
    rpe_t = float((s * rel_p[:, :3, 3] - rel_g[:, :3, 3]).norm(dim=-1).mean())
    return {"ate": ate, "rpe_rot_deg": rpe_r, "rpe_trans": rpe_t}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--sequences", nargs="*", help="only these sequence folder names")
    ap.add_argument("--frames", type=int, default=12)
    ap.add_argument("--max-clips", type=int, default=40)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    model = load_model(a.model)
    has_pd = hasattr(model, "pose_decoder")
    rows = {"pi3_head": [], "ffvo": [], "depth_absrel": []}
    clips = 0
    for path in find_sequences(a.data):
        if a.sequences and os.path.basename(path) not in a.sequences:
            continue
        seq = Sequence(path, C.HEIGHT, C.WIDTH)
        for start in range(0, len(seq) - a.frames + 1, a.frames):
            if clips >= a.max_clips:
                break
            idx = np.arange(start, start + a.frames)
            batch = {"imgs": torch.from_numpy(seq.images[idx]).permute(0, 3, 1, 2).float()[None] / 255.0,
                     "points": torch.from_numpy(seq.points[idx])[None],
                     "valid": torch.from_numpy(seq.valid[idx])[None],
                     "poses": torch.from_numpy(seq.poses[idx]).float()[None]}
            _, gt_poses = normalise_gt(batch)
            with torch.no_grad():
                out = model(batch["imgs"])
            rows["pi3_head"].append(pose_metrics(out["camera_poses"][0], gt_poses[0]))
            if has_pd:
                rows["ffvo"].append(pose_metrics(out["ffvo_poses"][0], gt_poses[0]))
            z_p, z_g, v = out["local_points"][0, ..., 2], batch["points"][0, ..., 2], batch["valid"][0]
            scale = torch.median(z_g[v]) / torch.median(z_p[v])
            rows["depth_absrel"].append(float(((scale * z_p[v] - z_g[v]).abs() / z_g[v]).mean()))
            clips += 1
    if clips == 0:
        raise SystemExit(f"{a.data}: no clip of {a.frames} frames")
    res = {"clips": clips, "frames_per_clip": a.frames, "model": a.model,
           "depth_absrel": float(np.mean(rows["depth_absrel"]))}
    for k in ("pi3_head", "ffvo"):
        if rows[k]:
            res[k] = {m: float(np.mean([r[m] for r in rows[k]])) for m in rows[k][0]}
    text = json.dumps(res, indent=2)
    print(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
