#!/usr/bin/python3
"""A control for the pose decoder's speed problem: retrain pi3's camera branch from scratch on the frozen
backbone, with stage A's camera loss only, and see whether *it* learns the speed.

On the frozen stage-A backbone the FFVO decoder learns the average step but not the speed, while
pi3's camera head, trained jointly with that backbone in stage A, follows it (tools/train/probe_speed.py,
docs/ablation.md). This separates the two explanations: a fresh pi3 camera branch (camera_decoder +
camera_head, re-initialised as in stage A) trained on the same frozen features either learns the speed
quickly (then the FFVO decoder's structure is what keeps it from the speed) or not (then the
backbone's features carry speed only for the head they were trained with, and only joint training
gets it).

  /usr/bin/python3 tools/train/train_pi3_head.py --init CKPT.safetensors --data out/synth_train \
      --ckpt-dir out/pi3_head --steps 400 --warp-prob 1

Writes <ckpt-dir>/ffvo_small.safetensors: the input checkpoint with the retrained camera branch
(its pose decoder untouched), for probe_speed.py.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

import train_common as C  # noqa: E402
from checkpoint import load_model  # noqa: E402
from losses import all_pairs_mask, normalise_gt, point_alignment_scale, pose_pair_loss, relative_poses  # noqa: E402
from losses import scale_translations  # noqa: E402
from train_stage_a import make_sampler, refresh_sampler  # noqa: E402

BRANCH = ("camera_decoder.", "camera_head.")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--init", required=True, help="FFVO checkpoint (backbone + heads + pose_decoder)")
    C.add_run_args(ap, steps=400, frames=12, warmup=50, seed=3)
    a = C.parse_run_args(ap, argv)
    C.setup(a, "unused")          # threads, seed, folder; this control neither saves nor resumes state
    model = load_model(a.init)
    branch = {n: p for n, p in model.named_parameters() if n.startswith(BRANCH)}
    for n, p in model.named_parameters():
        p.requires_grad_(n in branch)
    for prefix in BRANCH:
        C.init_for_training(getattr(model, prefix[:-1]), prefix)
    model.to(a.device).eval()
    params = list(branch.values())
    opt = torch.optim.AdamW(params, lr=a.lr, weight_decay=0.05, betas=(0.9, 0.95))
    sampler = make_sampler(a, a.frames, a.seed)
    log = C.Logger(os.path.join(a.ckpt_dir, "pi3_head_log.jsonl"))
    print(f"pi3 camera branch from scratch: {sum(p.numel() for p in params):,} parameters, steps 0..{a.steps}",
          flush=True)

    def loss_fn(batch):
        with torch.no_grad():
            feat, h, w = model.backbone(batch["imgs"])
        b, t = batch["imgs"].shape[:2]
        out = model.heads(feat, b, t, h, w)
        gt_pts, gt_poses = normalise_gt(batch)
        s = point_alignment_scale(out["local_points"].detach(), gt_pts, batch["valid"])
        loss, stats = pose_pair_loss(relative_poses(scale_translations(out["camera_poses"], s)),
                                     relative_poses(gt_poses), all_pairs_mask(b, t, feat.device))
        return loss, {"loss": float(loss), **stats}

    C.train_loop(a, 0, opt, params, sampler, refresh_sampler, loss_fn, lambda step: None, log, "pi3 head")
    C.finish(model, os.path.join(a.ckpt_dir, "ffvo_small.safetensors"),
             f"pi3 camera branch retrained on the frozen backbone of {a.init}", stopped_early=False)

if __name__ == "__main__":
    main()
