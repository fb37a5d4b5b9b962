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
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

import train_common as C  # noqa: E402
from checkpoint import load_model, save_model  # noqa: E402
from losses import all_pairs_mask, normalise_gt, point_alignment_scale, pose_pair_loss, relative_poses  # noqa: E402
from losses import scale_translations  # noqa: E402
from train_stage_a import make_sampler  # noqa: E402

BRANCH = ("camera_decoder.", "camera_head.")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--init", required=True, help="FFVO checkpoint (backbone + heads + pose_decoder)")
    C.add_run_args(ap, steps=400, frames=12, warmup=50, seed=3)
    a = C.parse_run_args(ap, argv)
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    os.makedirs(a.ckpt_dir, exist_ok=True)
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
    t0 = time.time()
    for step in range(1, a.steps + 1):
        for g in opt.param_groups:
            g["lr"] = C.lr_at(step - 1, a.lr, a.warmup, a.steps)
        batch = C.to_device(sampler.sample(a.batch), a.device)
        with torch.no_grad():
            feat, h, w = model.backbone(batch["imgs"])
        b, t = batch["imgs"].shape[:2]
        out = model.heads(feat, b, t, h, w)
        gt_pts, gt_poses = normalise_gt(batch)
        s = point_alignment_scale(out["local_points"].detach(), gt_pts, batch["valid"])
        loss, stats = pose_pair_loss(relative_poses(scale_translations(out["camera_poses"], s)),
                                     relative_poses(gt_poses), all_pairs_mask(b, t, feat.device))
        gn = C.optimizer_step(opt, loss, params)
        if step % a.log_every == 0 or step == a.steps:
            log.log(step, {"loss": float(loss), **stats, "grad_norm": gn, "lr": opt.param_groups[0]["lr"]})
        if a.max_minutes and time.time() - t0 > 60 * a.max_minutes:
            print(f"time limit reached at step {step}", flush=True)
            break
    out_path = os.path.join(a.ckpt_dir, "ffvo_small.safetensors")
    save_model(model, out_path,
               extra_meta={"training": f"pi3 camera branch retrained on the frozen backbone of {a.init}"})
    print(f"wrote {out_path}", flush=True)


if __name__ == "__main__":
    main()
