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
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

import train_common as C  # noqa: E402
from train_common import EXIT_TIME_LIMIT  # noqa: E402
from checkpoint import load_model, save_model  # noqa: E402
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
    a.resume = a.resume or a.export_only
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    os.makedirs(a.ckpt_dir, exist_ok=True)
    state_path = os.path.join(a.ckpt_dir, "joint_last.pt")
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
        st = C.load_state(state_path)
        model.load_state_dict(st["model"])
        opt.load_state_dict(st["opt"])
        step = st["step"]
        if st.get("sampler_rng") is not None and hasattr(sampler, "rng"):
            sampler.rng.bit_generator.state = st["sampler_rng"]
        torch.set_rng_state(st["torch_rng"])
        print(f"resumed {state_path} at step {step}", flush=True)
    if a.export_only:
        if step == 0:
            sys.exit(f"train_joint: --export-only: no state {state_path} to export")
        a.steps = step
    log = C.Logger(os.path.join(a.ckpt_dir, "joint_log.jsonl"))
    window = model.pose_decoder.cfg.pd_window
    print(f"stage C: {sum(p.numel() for p in dec):,} decoder + {sum(p.numel() for p in rest):,} backbone "
          f"parameters, T={a.frames}, steps {step}..{a.steps}", flush=True)

    def save():
        C.save_state(state_path, model=model.state_dict(), opt=opt.state_dict(), step=step,
                     sampler_rng=sampler.rng.bit_generator.state if hasattr(sampler, "rng") else None,
                     torch_rng=torch.get_rng_state())

    last_save = t_start = time.time()
    stopped_early = False
    params = dec + rest
    while step < a.steps:
        if a.max_minutes and time.time() - t_start > 60 * a.max_minutes:
            print(f"time limit of {a.max_minutes} min reached at step {step}; resume to continue", flush=True)
            stopped_early = True
            break
        for g, s in zip(opt.param_groups, scales):
            g["lr"] = s * C.lr_at(step, a.lr, a.warmup, a.steps)
        if step % a.refresh_every == 0:
            refresh_sampler(a, sampler)
        batch = C.to_device(sampler.sample(a.batch), a.device)
        out = model(batch["imgs"])
        l_a, st_a = stage_a_loss(out, batch)
        l_b, st_b = stage_b_loss(out["ffvo_poses"], aux_to_poses(out["aux"], window), batch, window)
        loss = l_b + a.a_weight * l_a
        if not torch.isfinite(loss):
            raise RuntimeError(f"stage C: non-finite loss at step {step}: {st_a} {st_b}")
        gn = C.optimizer_step(opt, loss, params)
        step += 1
        if step % a.log_every == 0 or step == a.steps:
            log.log(step, {**st_b, **{"a_" + k: v for k, v in st_a.items()}, "grad_norm": gn,
                           "lr": opt.param_groups[0]["lr"]})
        if step % a.save_every == 0 or time.time() - last_save > 60 * a.save_minutes:
            save()
            last_save = time.time()
    if not a.export_only:
        save()
    out_path = os.path.join(a.ckpt_dir, "ffvo_small.safetensors")
    save_model(model, out_path, extra_meta={"training": f"stage C (joint), {step} steps from {a.init}"})
    print(f"wrote {out_path}", flush=True)
    if stopped_early:
        sys.exit(EXIT_TIME_LIMIT)


if __name__ == "__main__":
    main()
