"""Shared pieces of the two training stages: model sizes, from-scratch init, schedule, resumable state."""
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "reference"))

import torch  # noqa: E402

from ffvo_ref import PoseDecoderConfig  # noqa: E402
from pi3_ref import Pi3Config  # noqa: E402

# Sizes chosen for 2 CPU cores (docs/training.md): 224x70 input = 16x5 patches (w >= 7 for the 2x7
# camera grid), width 128 everywhere, 4 encoder + 4 decoder blocks, 1-block head decoders.
HEIGHT, WIDTH = 70, 224
# Exit status of a stage stopped by --max-minutes (its state is saved; re-run with --resume).
EXIT_TIME_LIMIT = 3
TRAIN_PI3 = dict(pos_grid=16, enc_dim=128, enc_depth=4, enc_heads=4, enc_mlp_dim=512,
                 dec_dim=128, dec_depth=4, dec_heads=4, dec_mlp_dim=512,
                 head_dim=128, head_depth=1, head_heads=4, head_mlp_dim=512, cam_dim=128)
TRAIN_PD = dict(pd_in_dim=256, pd_dim=128, pd_heads=4, pd_mlp_dim=256, pd_window=3,
                pd_cam_grid_h=2, pd_cam_grid_w=7, pd_head_width=128)


def pi3_config():
    return Pi3Config(**TRAIN_PI3).validate()


def pd_config():
    return PoseDecoderConfig(**TRAIN_PD).validate()


def _is_pose_mlp(name):
    """The ReLU MLPs that turn a token into a pose (and the linear feeding them): with std 0.02 their
    activations shrink ~5x per layer, so fc_t / fc_rot barely received gradient (a stage-B test run had
    the relative-pose loss flat for 40 steps while the one-linear aux head learned)."""
    return (name.startswith(("camera_head.", "pose_decoder.head.")) or
            name in ("camera_decoder.linear_out.weight", "pose_decoder.linear_out.weight"))


def init_for_training(module, prefix=""):
    """From-scratch init: linears trunc-normal 0.02 (pose MLPs 1/sqrt(fan_in)), LayerNorm (1, 0),
    LayerScale 0.1, tokens 0.02, cam_embed 0 (spec/ffvo.md), rotation heads biased to the identity,
    translation heads at 0."""
    with torch.no_grad():
        for name, p in module.named_parameters():
            full = prefix + name
            if full.endswith(".gamma"):
                p.fill_(0.1)
            elif full.endswith("cam_embed"):
                p.zero_()
            elif full.endswith(("cls_token", "register_tokens", "register_token", "pos_embed")):
                torch.nn.init.trunc_normal_(p, std=0.02)
            elif "patch_embed" in full:
                continue  # PyTorch's conv default
            elif p.dim() == 1 and ("norm" in full) and full.endswith("weight"):
                p.fill_(1.0)
            elif p.dim() == 1:
                p.zero_()
            elif _is_pose_mlp(full):
                torch.nn.init.trunc_normal_(p, std=p.shape[1] ** -0.5)
            else:
                torch.nn.init.trunc_normal_(p, std=0.02)
            if full.endswith("fc_t.weight"):
                p.zero_()
            if full.endswith("fc_rot.bias"):
                eye = [1, 0, 0, 0, 1, 0, 0, 0, 1] if p.numel() == 9 else [1, 0, 0, 0, 1, 0]
                p.copy_(torch.tensor(eye, dtype=p.dtype))
            if full.endswith("aux_head.bias"):   # every offset starts at the identity relative pose
                p.copy_(torch.tensor([0, 0, 0, 1, 0, 0, 0, 1, 0], dtype=p.dtype).repeat(p.numel() // 9))
    return module


def lr_at(step, base_lr, warmup, total):
    if step < warmup:
        return base_lr * (step + 1) / warmup
    prog = min(1.0, (step - warmup) / max(1, total - warmup))
    return base_lr * (0.1 + 0.9 * 0.5 * (1 + math.cos(math.pi * prog)))


def save_state(path, **state):
    tmp = f"{path}.tmp.{os.getpid()}"
    torch.save(state, tmp)
    os.replace(tmp, path)


def load_state(path):
    return torch.load(path, map_location="cpu")


def write_json(path, obj):
    """JSON written to a temporary name, then renamed: a reader never sees half a file."""
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1)
    os.replace(tmp, path)


def setup(a, state_name):
    """Start of a stage: torch threads and seed, the checkpoint folder; returns the state file's path.
    --export-only (where a stage has it) implies --resume."""
    a.resume = a.resume or getattr(a, "export_only", False)
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    os.makedirs(a.ckpt_dir, exist_ok=True)
    return os.path.join(a.ckpt_dir, state_name)


def restore(state_path, module, opt, sampler, key="model"):
    """Resume from a saved state: module's weights (stored under `key`), the optimiser, the sampler's
    and torch's RNG. Returns the saved step."""
    st = load_state(state_path)
    module.load_state_dict(st[key])
    opt.load_state_dict(st["opt"])
    if st.get("sampler_rng") is not None and hasattr(sampler, "rng"):
        sampler.rng.bit_generator.state = st["sampler_rng"]
    torch.set_rng_state(st["torch_rng"])
    print(f"resumed {state_path} at step {st['step']}", flush=True)
    return st["step"]


def sampler_rng(sampler):
    """The sampler's RNG state for save_state (None for random clips)."""
    return sampler.rng.bit_generator.state if hasattr(sampler, "rng") else None


def train_loop(a, step, opt, params, sampler, refresh, loss_fn, save, log, name, lr_scales=None):
    """The loop every stage runs from `step` to a.steps: learning-rate schedule (times lr_scales per
    parameter group), new sequences picked up every a.refresh_every steps, loss_fn(batch) -> (loss,
    stats), one optimiser step, a log line every a.log_every steps, save(step) every a.save_every
    steps and every a.save_minutes. Returns (step, stopped by --max-minutes)."""
    scales = lr_scales or [1.0] * len(opt.param_groups)
    last_save = t_start = time.time()
    while step < a.steps:
        if a.max_minutes and time.time() - t_start > 60 * a.max_minutes:
            print(f"time limit of {a.max_minutes} min reached at step {step}; resume to continue", flush=True)
            return step, True
        for g, s in zip(opt.param_groups, scales):
            g["lr"] = s * lr_at(step, a.lr, a.warmup, a.steps)
        if step % a.refresh_every == 0:
            refresh(a, sampler)
        loss, stats = loss_fn(to_device(sampler.sample(a.batch), a.device))
        if not torch.isfinite(loss):
            raise RuntimeError(f"{name}: non-finite loss at step {step}: {stats}")
        gn = optimizer_step(opt, loss, params)
        step += 1
        if step % a.log_every == 0 or step == a.steps:
            log.log(step, {**stats, "grad_norm": gn, "lr": opt.param_groups[0]["lr"]})
        if step % a.save_every == 0 or time.time() - last_save > 60 * a.save_minutes:
            save(step)
            last_save = time.time()
    return step, False


def finish(model, out_path, training_note, stopped_early, save=None):
    """End of a stage: the last state (save(), unless export-only: None), the exported checkpoint,
    and EXIT_TIME_LIMIT when --max-minutes stopped it."""
    from checkpoint import save_model
    if save is not None:
        save()
    save_model(model, out_path, extra_meta={"training": training_note})
    print(f"wrote {out_path}", flush=True)
    if stopped_early:
        sys.exit(EXIT_TIME_LIMIT)


class Logger:
    """Appends one JSON line per log step (and echoes a short line)."""

    def __init__(self, path):
        self.path = path
        self.t0 = time.time()

    def log(self, step, stats):
        rec = {"step": step, "time_s": round(time.time() - self.t0, 1), **stats}
        with open(self.path, "a") as f:
            f.write(json.dumps(rec) + "\n")
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in rec.items()),
              flush=True)


def add_run_args(ap, steps, frames, warmup, seed):
    """The options stage A and stage B share (data, schedule, checkpointing, threads)."""
    ap.add_argument("--data", help="folder of synthetic sequences (KITTI layout)")
    ap.add_argument("--random", action="store_true", help="random clips (smoke run, no data needed)")
    ap.add_argument("--holdout", nargs="*", help="sequence folder names not trained on")
    ap.add_argument("--ckpt-dir", required=True)
    ap.add_argument("--steps", type=int, default=steps)
    ap.add_argument("--frames", type=int, default=frames)
    ap.add_argument("--batch", type=int, default=1)
    ap.add_argument("--max-stride", type=int, default=2)
    ap.add_argument("--lr", type=float, default=2e-4)
    ap.add_argument("--warmup", type=int, default=warmup)
    ap.add_argument("--save-every", type=int, default=250)
    ap.add_argument("--save-minutes", type=float, default=5.0)
    ap.add_argument("--log-every", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=seed)
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--refresh-every", type=int, default=200,
                    help="rescan --data for new sequences every N steps (data may still be rendering)")
    ap.add_argument("--max-minutes", type=float, default=0,
                    help="stop (save + export) after this many minutes even before --steps; 0 = no limit")
    ap.add_argument("--warp-prob", type=float, default=0.0,
                    help="share of clips walked at a drifting speed factor, 0 to 3.2x (augment.warp_indices)")
    ap.add_argument("--photo-prob", type=float, default=0.0,
                    help="share of clips given grey / exposure / blur / noise / JPEG (augment.photometric)")
    ap.add_argument("--device", default="cpu",
                    help="torch device: cpu (default) or cuda[:N]; the same code path on both")


def parse_run_args(ap, argv):
    a = ap.parse_args(argv)
    if not a.random and not a.data:
        ap.error("give --data DIR or --random")
    for name in ("warp_prob", "photo_prob"):
        if not 0.0 <= getattr(a, name) <= 1.0:
            ap.error(f"--{name.replace('_', '-')} must be within [0, 1]")
    if a.device != "cpu" and not (a.device.startswith("cuda") and torch.cuda.is_available()):
        ap.error(f"--device {a.device}: not available here (torch {torch.__version__}, "
                 f"CUDA available: {torch.cuda.is_available()})")
    return a


def to_device(batch, device):
    """The sampler builds clips on the CPU; move them where the model is."""
    return {k: v.to(device, non_blocking=True) for k, v in batch.items()}


def optimizer_step(opt, loss, params, clip=1.0):
    """One update as both stages make it: backward, clip the gradient norm, step. Returns the norm."""
    opt.zero_grad(set_to_none=True)
    loss.backward()
    gn = torch.nn.utils.clip_grad_norm_(params, clip)
    opt.step()
    return float(gn)
