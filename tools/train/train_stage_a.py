#!/usr/bin/python3
"""Stage A: train the small pi3-shaped backbone (local points, confidence, pi3's camera head).

  /usr/bin/python3 tools/train/train_stage_a.py --data out/synth_train --ckpt-dir models/train_ckpt \
      --steps 5000 [--resume]
  /usr/bin/python3 tools/train/train_stage_a.py --random --steps 20 --ckpt-dir /tmp/smoke   # smoke run

Saves <ckpt-dir>/stage_a_last.pt (model + optimiser + sampler state) every --save-every steps and every
--save-minutes; --resume continues from it. At the end writes <ckpt-dir>/pi3_small.safetensors.
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

import train_common as C  # noqa: E402
from checkpoint import load_model  # noqa: E402
from data import ClipSampler, RandomClips, Sequence, find_sequences  # noqa: E402
from losses import stage_a_loss  # noqa: E402
from pi3_ref import Pi3  # noqa: E402


def _new_sequences(a, known):
    """Load the complete sequences under a.data not in `known` (names), skipping held-out ones."""
    cache = os.path.join(a.ckpt_dir, "data_cache")
    seqs = []
    for p in find_sequences(a.data):
        name = os.path.basename(p)
        if name in known or name in (a.holdout or []):
            continue
        t0 = time.time()
        seqs.append(Sequence(p, C.HEIGHT, C.WIDTH, cache))
        known.add(name)
        print(f"loaded {p}: {len(seqs[-1])} frames ({time.time() - t0:.1f} s)", flush=True)
    return seqs


def make_sampler(a, t_len, seed):
    if a.random:
        return RandomClips(t_len, C.HEIGHT, C.WIDTH, seed)
    known = set()
    sampler = ClipSampler(_new_sequences(a, known), t_len, a.max_stride, seed, reverse_prob=0.2,
                          warp_prob=a.warp_prob, photo_prob=a.photo_prob)
    sampler.known = known
    return sampler


def refresh_sampler(a, sampler):
    """Pick up sequences that the generator finished since the start (data may still be rendering)."""
    if a.random:
        return
    for s in _new_sequences(a, sampler.known):
        sampler.add(s)


def parse(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    C.add_run_args(ap, steps=5000, frames=8, warmup=300, seed=0)
    ap.add_argument("--init-from", help="start from these weights (a stage-A pi3_small.safetensors) instead of "
                                        "the from-scratch init, with a fresh optimiser and schedule: fine-tuning "
                                        "a finished backbone, e.g. on augmented clips; ignored when resuming")
    return C.parse_run_args(ap, argv)


def main(argv=None):
    a = parse(argv)
    state_path = C.setup(a, "stage_a_last.pt")
    cfg = C.pi3_config()
    model = C.init_for_training(Pi3(cfg))
    if a.init_from and not (a.resume and os.path.isfile(state_path)):
        src = load_model(a.init_from)
        if src.cfg.to_dict() != cfg.to_dict():
            sys.exit(f"train_stage_a: {a.init_from}: its config differs from train_common.TRAIN_PI3")
        model.load_state_dict(src.state_dict())
        print(f"initialised from {a.init_from}", flush=True)
    model.to(a.device)
    opt = torch.optim.AdamW(model.parameters(), lr=a.lr, weight_decay=0.05, betas=(0.9, 0.95))
    sampler = make_sampler(a, a.frames, a.seed)
    step = 0
    if a.resume and os.path.isfile(state_path):
        step = C.restore(state_path, model, opt, sampler, "model")
    log = C.Logger(os.path.join(a.ckpt_dir, "stage_a_log.jsonl"))
    n_params = sum(p.numel() for p in model.parameters())
    print(f"stage A: {n_params:,} parameters, {C.WIDTH}x{C.HEIGHT}, T={a.frames}, steps {step}..{a.steps}",
          flush=True)

    def save(at):
        C.save_state(state_path, model=model.state_dict(), opt=opt.state_dict(), step=at,
                     sampler_rng=C.sampler_rng(sampler),
                     torch_rng=torch.get_rng_state(), config=cfg.to_dict())

    model.train()

    def loss_fn(batch):
        return stage_a_loss(model(batch["imgs"]), batch)

    step, stopped_early = C.train_loop(a, step, opt, list(model.parameters()), sampler, refresh_sampler, loss_fn,
                                       save, log, "stage A")
    C.finish(model, os.path.join(a.ckpt_dir, "pi3_small.safetensors"), f"stage A, {step} steps", stopped_early,
             lambda: save(step))


if __name__ == "__main__":
    main()
