#!/usr/bin/python3
"""Does a checkpoint's pose decoder follow the speed on training-distribution clips? (issue 20 §2)

`tools/diagnose_chunk_scale.py` asks the product (`ffvo run`, 24-frame windows of held-out drives).
This asks the PyTorch checkpoint directly, on the clips training draws (T frames, optionally
speed-warped, augment.warp_indices), so a training change can be judged in a minute without
converting a blob: per clip the path length of the FFVO decoder's cameras, of its auxiliary head's
one-frame steps, and of pi3's camera head, against the ground-truth path in the training gauge
(mean scene-point distance 1). Prints each head's spread (coefficient of variation) and its Pearson
correlation with the ground truth: a head that learned only the average step has a small spread and
a correlation near 0.

  /usr/bin/python3 tools/train/probe_speed.py --model CKPT.safetensors --data out/synth_train \
      [--clips 60] [--warp-prob 1] [--frames 12] [--json OUT.json]
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402

import train_common as C  # noqa: E402
from checkpoint import load_model  # noqa: E402
from data import ClipSampler, Sequence, find_sequences  # noqa: E402
from ffvo_ref import aux_to_poses  # noqa: E402
from losses import normalise_gt  # noqa: E402


def path_length(poses):
    c = poses[:, :3, 3]
    return float((c[1:] - c[:-1]).norm(dim=-1).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True, help="FFVO checkpoint (train_stage_b.py's ffvo_small.safetensors)")
    ap.add_argument("--data", required=True, help="folder of sequences (e.g. out/synth_train)")
    ap.add_argument("--sequences", type=int, default=12, help="use the first N sequences")
    ap.add_argument("--clips", type=int, default=60)
    ap.add_argument("--frames", type=int, default=12)
    ap.add_argument("--warp-prob", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=123)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--cache", help="decoded-frame cache folder (as training's <ckpt-dir>/data_cache)")
    ap.add_argument("--json")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    model = load_model(a.model).eval()
    if not hasattr(model, "pose_decoder"):
        sys.exit(f"probe_speed: {a.model}: no pose_decoder.* tensors (a stage-A checkpoint?)")
    window = model.pose_decoder.cfg.pd_window
    seqs = [Sequence(p, C.HEIGHT, C.WIDTH, a.cache) for p in find_sequences(a.data)[:a.sequences]]
    sampler = ClipSampler(seqs, a.frames, 2, seed=a.seed, warp_prob=a.warp_prob)
    gt, ffvo, aux, pi3 = [], [], [], []
    with torch.no_grad():
        for _ in range(a.clips):
            batch = sampler.sample(1)
            out = model(batch["imgs"])
            _, g = normalise_gt(batch)
            gt.append(path_length(g[0]))
            ffvo.append(path_length(out["ffvo_poses"][0]))
            pi3.append(path_length(out["camera_poses"][0]))
            steps = aux_to_poses(out["aux"], window)[0, :-1, window + 1, :3, 3]   # T^aux_{t+1 <- t}
            aux.append(float(steps.norm(dim=-1).sum()))
    gt = np.array(gt)
    res = {"model": a.model, "data": a.data, "clips": a.clips, "frames": a.frames, "warp_prob": a.warp_prob,
           "gt_cv": float(gt.std() / gt.mean())}
    for name, v in (("ffvo", ffvo), ("aux_step", aux), ("pi3", pi3)):
        v = np.array(v)
        res[name] = {"cv": float(v.std() / max(v.mean(), 1e-12)), "corr": float(np.corrcoef(v, gt)[0, 1]),
                     "mean_ratio": float(v.mean() / gt.mean())}
    print(f"{a.clips} clips of {a.frames} (warp {a.warp_prob}): ground-truth path CV {res['gt_cv']:.3f}")
    for name in ("ffvo", "aux_step", "pi3"):
        r = res[name]
        print(f"  {name:9s} CV {r['cv']:.3f}  correlation {r['corr']:+.3f}  mean / ground truth {r['mean_ratio']:.3f}")
    if a.json:
        C.write_json(a.json, res)


if __name__ == "__main__":
    main()
