#!/usr/bin/python3
"""Stage C (ours, not the paper's): fine-tune backbone and pose decoder together, stage A's losses plus
stage B's, from a finished FFVO checkpoint.

The paper freezes its backbone because the released pi3 was trained on far more data than its pose
decoder sees. This project's small backbone was trained here, with pi3's camera head as the only
pose consumer, and on its frozen features the FFVO decoder learned the average step but not the
speed (docs/ablation.md). This stage lets the features adapt to the decoder, while stage A's point,
confidence and camera losses keep the point maps what they were trained to be.

  /usr/bin/python3 tools/train/train_joint.py --init out/cand_base/ffvo_small.safetensors \
      --data out/synth_train --ckpt-dir out/joint --steps 1000 --warp-prob 1 [--resume]

Saves <ckpt-dir>/joint_last.pt (whole model + optimiser), writes <ckpt-dir>/ffvo_small.safetensors.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

import train_common as C  # noqa: E402
from checkpoint import load_model  # noqa: E402
from ffvo_ref import aux_to_poses  # noqa: E402
from losses import stage_a_loss, stage_b_loss  # noqa: E402
from train_stage_a import make_sampler, refresh_sampler  # noqa: E402


def parse(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--init", required=True, help="FFVO checkpoint to start from (backbone + pose_decoder)")
    ap.add_argument("--backbone-lr-scale", type=float, default=0.25,
                    help="backbone learning rate as a fraction of --lr (the decoder's)")
    ap.add_argument("--a-weight", type=float, default=1.0, help="weight of stage A's losses")
    ap.add_argument("--export-only", action="store_true",
                    help="write ffvo_small.safetensors from <ckpt-dir>/joint_last.pt as it stands, no training")
    C.add_run_args(ap, steps=1000, frames=12, warmup=100, seed=2)
    return C.parse_run_args(ap, argv)


def main(argv=None):
    a = parse(argv)
    state_path = C.setup(a, "joint_last.pt")
    model = load_model(a.init)
    if not hasattr(model, "pose_decoder"):
        sys.exit(f"train_joint: {a.init}: no pose_decoder.* tensors (run stage B first)")
    model.to(a.device).train()
    dec = [p for n, p in model.named_parameters() if n.startswith("pose_decoder.")]
    rest = [p for n, p in model.named_parameters() if not n.startswith("pose_decoder.")]
    scales = [1.0, a.backbone_lr_scale]
    opt = torch.optim.AdamW([{"params": dec}, {"params": rest}], lr=a.lr, weight_decay=0.05, betas=(0.9, 0.95))
    sampler = make_sampler(a, a.frames, a.seed)
    step = 0
    if a.resume and os.path.isfile(state_path):
        step = C.restore(state_path, model, opt, sampler, "model")
    if a.export_only:
        if step == 0:
            sys.exit(f"train_joint: --export-only: no state {state_path} to export")
        a.steps = step
    log = C.Logger(os.path.join(a.ckpt_dir, "joint_log.jsonl"))
    window = model.pose_decoder.cfg.pd_window
    print(f"stage C: {sum(p.numel() for p in dec):,} decoder + {sum(p.numel() for p in rest):,} backbone "
          f"parameters, T={a.frames}, steps {step}..{a.steps}", flush=True)

    def save(at):
        C.save_state(state_path, model=model.state_dict(), opt=opt.state_dict(), step=at,
                     sampler_rng=C.sampler_rng(sampler),
                     torch_rng=torch.get_rng_state())

    def loss_fn(batch):
        out = model(batch["imgs"])
        l_a, st_a = stage_a_loss(out, batch)
        l_b, st_b = stage_b_loss(out["ffvo_poses"], aux_to_poses(out["aux"], window), batch, window)
        return l_b + a.a_weight * l_a, {**st_b, **{"a_" + k: v for k, v in st_a.items()}}

    step, stopped_early = C.train_loop(a, step, opt, dec + rest, sampler, refresh_sampler, loss_fn, save, log,
                                       "stage C", lr_scales=scales)
    C.finish(model, os.path.join(a.ckpt_dir, "ffvo_small.safetensors"), f"stage C (joint), {step} steps from {a.init}",
             stopped_early,
             None if a.export_only else lambda: save(step))


if __name__ == "__main__":
    main()
