#!/usr/bin/python3
"""Stage B: train the FFVO pose decoder from scratch on the frozen stage-A backbone (L_rel + L_aux).

  /usr/bin/python3 tools/train/train_stage_b.py --backbone models/train_ckpt/pi3_small.safetensors \
      --data out/synth_train --ckpt-dir models/train_ckpt --steps 3000 [--resume]

Only pose_decoder.* trains (spec/ffvo.md 3). Saves <ckpt-dir>/stage_b_last.pt periodically; at the end
writes <ckpt-dir>/ffvo_small.safetensors (backbone + its pi3 camera branch + pose_decoder, one file).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

import train_common as C  # noqa: E402
from checkpoint import load_model  # noqa: E402
from ffvo_ref import FFVO, aux_to_poses  # noqa: E402
from losses import normalise_gt, point_alignment_scale, stage_b_loss  # noqa: E402
from train_stage_a import make_sampler, refresh_sampler  # noqa: E402


def parse(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--backbone", required=True, help="stage-A pi3 safetensors")
    C.add_run_args(ap, steps=3000, frames=12, warmup=200, seed=1)
    ap.add_argument("--trans-units", choices=["scene", "points"], default="scene",
                    help="scene: translations against the scene-normalised ground truth (spec/ffvo.md 3); points: "
                         "multiplied by the frozen backbone's per-clip point-alignment scale first, as pi3's "
                         "camera head is trained (the decoder then answers in the points' unit)")
    ap.add_argument("--temporal-rope", choices=["all", "none", "local"], default="all",
                    help="experiment: the temporal blocks' 1-D frame-index RoPE in every stage (the spec), in none, "
                         "or only in the local stages (pd_temporal_rope 1 / 0 / 2; the runtime has only 'all', so "
                         "ffvo convert refuses the others)")
    ap.add_argument("--export-only", action="store_true",
                    help="write ffvo_small.safetensors from <ckpt-dir>/stage_b_last.pt as it stands, no training "
                         "(to evaluate a run that is still going: copy the state to another folder first)")
    return C.parse_run_args(ap, argv)


def backbone_point_scale(model, feat, batch, h, w):
    """s* (B,) aligning the frozen backbone's local points to the clip's normalised ground truth. Stage A
    clamps it to [0.1, 10] against a feedback loop through trainable points; here the points are frozen
    and the trained backbone's s* sits at 7-12 (half the clips above 10), so the clamp is only a guard."""
    local = model.point_branch(feat, h, w)[2]
    gt_pts, _ = normalise_gt(batch)
    return point_alignment_scale(local.reshape(gt_pts.shape), gt_pts, batch["valid"], lo=1e-2, hi=1e3)


def main(argv=None):
    a = parse(argv)
    state_path = C.setup(a, "stage_b_last.pt")
    backbone = load_model(a.backbone)
    pdc = C.pd_config()
    pdc.pd_temporal_rope = {"all": 1, "none": 0, "local": 2}[a.temporal_rope]
    model = FFVO(backbone.cfg, pdc)
    missing, unexpected = model.load_state_dict(backbone.state_dict(), strict=False)
    if unexpected or any(not k.startswith("pose_decoder.") for k in missing):
        raise RuntimeError(f"{a.backbone}: backbone does not fit: {unexpected[:3]} {missing[:3]}")
    C.init_for_training(model.pose_decoder, "pose_decoder.")
    model.to(a.device)
    for name, p in model.named_parameters():
        p.requires_grad_(name.startswith("pose_decoder."))
    params = list(model.pose_decoder.parameters())
    opt = torch.optim.AdamW(params, lr=a.lr, weight_decay=0.05, betas=(0.9, 0.95))
    sampler = make_sampler(a, a.frames, a.seed)
    step = 0
    if a.resume and os.path.isfile(state_path):
        step = C.restore(state_path, model.pose_decoder, opt, sampler, "pose_decoder")
    log = C.Logger(os.path.join(a.ckpt_dir, "stage_b_log.jsonl"))
    print(f"stage B: {sum(p.numel() for p in params):,} trainable parameters, T={a.frames}, "
          f"w={pdc.pd_window}, steps {step}..{a.steps}", flush=True)

    def save(at):
        C.save_state(state_path, pose_decoder=model.pose_decoder.state_dict(), opt=opt.state_dict(), step=at,
                     sampler_rng=C.sampler_rng(sampler),
                     torch_rng=torch.get_rng_state(), config=pdc.to_dict())

    if a.export_only:
        if step == 0:
            sys.exit(f"train_stage_b: --export-only: no state {state_path} to export")
        a.steps = step
    model.eval()                 # frozen backbone (no dropout anywhere; eval only documents intent)
    model.pose_decoder.train()

    def loss_fn(batch):
        b, t = batch["imgs"].shape[:2]
        with torch.no_grad():
            feat, h, w = model.backbone(batch["imgs"])
            s_pts = backbone_point_scale(model, feat, batch, h, w) if a.trans_units == "points" else None
        out = model.pose_decoder(feat, b, t, h, w)
        aux = aux_to_poses(out["aux"], pdc.pd_window)
        return stage_b_loss(out["poses"], aux, batch, pdc.pd_window, point_scale=s_pts)

    step, stopped_early = C.train_loop(a, step, opt, params, sampler, refresh_sampler, loss_fn, save, log, "stage B")
    C.finish(model, os.path.join(a.ckpt_dir, "ffvo_small.safetensors"), f"stage B, {step} steps on {a.backbone}",
             stopped_early,
             None if a.export_only else lambda: save(step))


if __name__ == "__main__":
    main()
