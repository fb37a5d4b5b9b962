#!/usr/bin/python3
"""Smoke test of the training code: loader on a generated KITTI-layout sequence, loss properties, and a
few steps of stage A, stage B and the evaluation. Exit status 1 on any failure.

  /usr/bin/python3 tools/train/check_train.py [--keep DIR]

The generated scene is a textured ground plane seen by a camera driving forward with slow yaw, written
as image_2/, depth/ (16-bit, 1/256 m), sky/, calib.txt and poses.txt - the layout `ffvo synth` writes.
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402
from PIL import Image  # noqa: E402

import train_common as C  # noqa: E402
from augment import photometric, warp_indices  # noqa: E402
from data import ClipSampler, Sequence  # noqa: E402
from losses import geodesic, normalise_gt, pose_pair_loss, relative_poses, scale_translations  # noqa: E402
from losses import stage_a_loss  # noqa: E402

FAILED = []


def check(name, ok, detail=""):
    print(f"[{'PASS' if ok else 'FAIL'}] {name} {detail}", flush=True)
    if not ok:
        FAILED.append(name)


HERE = os.path.dirname(os.path.abspath(__file__))


def run_script(name, *args):
    """One of tools/train's scripts in a child interpreter, output captured."""
    return subprocess.run([sys.executable, os.path.join(HERE, name), *map(str, args)], capture_output=True,
                          text=True)


def tail(r):
    """The end of a child's output, for a failed check's detail."""
    return r.stdout[-500:] + r.stderr[-1000:]


def write_sequence(root, n_frames=20, w0=448, h0=140, seed=0):
    rng = np.random.default_rng(seed)
    for sub in ("image_2", "depth", "sky"):
        os.makedirs(os.path.join(root, sub), exist_ok=True)
    fx = fy = 0.8 * w0
    cx, cy = (w0 - 1) / 2, (h0 - 1) / 2
    with open(os.path.join(root, "calib.txt"), "w") as f:
        for k in range(4):
            f.write(f"P{k}: {fx} 0 {cx} 0 0 {fy} {cy} 0 0 0 1 0\n")
    u, v = np.meshgrid(np.arange(w0), np.arange(h0))
    ray = np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u, dtype=float)], -1)
    ground = ray[..., 1] > 0.03
    depth = np.where(ground, 1.6 / np.maximum(ray[..., 1], 0.03), 0.0)
    depth = np.where(depth > 200, 0.0, depth)
    lines = []
    yaw, pos = 0.0, np.zeros(3)
    for i in range(n_frames):
        r = np.array([[math.cos(yaw), 0, math.sin(yaw)], [0, 1, 0], [-math.sin(yaw), 0, math.cos(yaw)]])
        lines.append(" ".join(f"{x:.9g}" for x in np.hstack([r, pos[:, None]]).ravel()))
        world = (ray * depth[..., None]) @ r.T + pos
        check_x, check_z = np.floor(world[..., 0] / 0.7), np.floor(world[..., 2] / 0.7)
        tex = ((check_x + check_z) % 2)[..., None] * np.array([150, 90, 60]) + 60
        img = np.where(depth[..., None] > 0, tex, np.array([120, 170, 230]))
        img = np.clip(img + rng.normal(0, 6, img.shape), 0, 255).astype(np.uint8)
        stem = f"{i:06d}.png"
        Image.fromarray(img).save(os.path.join(root, "image_2", stem))
        Image.fromarray(np.round(depth * 256).astype(np.uint16)).save(os.path.join(root, "depth", stem))
        Image.fromarray(((depth == 0) * 255).astype(np.uint8)).save(os.path.join(root, "sky", stem))
        yaw += 0.02
        pos = pos + r @ np.array([0.0, 0.0, 0.8])
    with open(os.path.join(root, "poses.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")


def check_loader(data_root):
    seq = Sequence(os.path.join(data_root, "seq00"), C.HEIGHT, C.WIDTH)
    check("loader shapes", seq.images.shape == (20, C.HEIGHT, C.WIDTH, 3) and seq.points.shape[-1] == 3,
          str(seq.images.shape))
    # Ground points must lie on the plane y = 1.6 in every camera frame (camera height, yaw only).
    ys = seq.points[..., 1][seq.valid]
    check("loader: GT points on the ground plane", float(np.abs(ys - 1.6).max()) < 0.01,
          f"max |y - 1.6| {float(np.abs(ys - 1.6).max()):.4f}")
    check("loader: sky mask is the complement of valid depth", bool((seq.sky == ~seq.valid).all()))
    batch = ClipSampler([seq], 8, 2, seed=0).sample(2)
    pts, poses = normalise_gt(batch)
    world = torch.einsum("btij,bthwj->bthwi", poses[..., :3, :3], pts) + poses[:, :, None, None, :3, 3]
    mean = float((world.norm(dim=-1) * batch["valid"]).sum() / batch["valid"].sum())
    check("normalise_gt: unit mean point distance", abs(mean - 1) < 1e-4, f"{mean:.6f}")
    return batch


def check_losses(batch):
    _, gt = normalise_gt(batch)
    rel = relative_poses(gt)
    mask = torch.ones(rel.shape[:3])
    loss, _ = pose_pair_loss(rel, rel, mask)
    check("pose loss is 0 for pred == GT", float(loss) < 1e-4, f"{float(loss):.2e}")
    r = torch.eye(3).repeat(4, 1, 1).requires_grad_(True)
    g = geodesic(r, torch.eye(3).repeat(4, 1, 1))
    g.sum().backward()
    check("geodesic finite gradient at 0", bool(torch.isfinite(r.grad).all()), f"{float(g.abs().max()):.1e}")
    ang = torch.tensor(2.5)
    rz = torch.tensor([[torch.cos(ang), -torch.sin(ang), 0], [torch.sin(ang), torch.cos(ang), 0], [0, 0, 1]])
    check("geodesic angle", abs(float(geodesic(torch.eye(3)[None], rz[None])) - 2.5) < 1e-5)
    # Stage-A loss: perfect points at a different scale -> zero point loss (scale alignment).
    pts, _ = normalise_gt(batch)
    out = {"local_points": pts * 3.0, "conf": torch.zeros(pts.shape[:-1] + (1,)),
           "camera_poses": batch["poses"]}
    _, st = stage_a_loss(out, batch)
    check("stage-A point loss scale invariant", st["pts"] < 1e-5 and st["inlier"] > 0.99, f"{st['pts']:.2e}")
    p = torch.randn(2, 3, 5, 4, 4)
    q = scale_translations(p, torch.tensor([2.0, 3.0]))
    check("scale_translations scales each clip's translations by its own factor, nothing else",
          torch.allclose(q[0, ..., :3, 3], 2 * p[0, ..., :3, 3])
          and torch.allclose(q[1, ..., :3, 3], 3 * p[1, ..., :3, 3])
          and torch.equal(q[..., :3, :3], p[..., :3, :3]) and torch.equal(q[..., 3, :], p[..., 3, :]))


def check_augment(data_root):
    rng = np.random.default_rng(3)
    clips = [warp_indices(rng, 200, 12) for _ in range(400)]
    ok = all(len(c) == 12 and (np.diff(c) >= 0).all() and c.min() >= 0 and c.max() < 200 for c in clips)
    check("warp_indices: 12 ordered indices inside the sequence", ok)
    spans = np.array([c[-1] - c[0] for c in clips])
    accel = np.mean([np.diff(c)[-4:].mean() > 1.5 * max(np.diff(c)[:4].mean(), 0.25) for c in clips])
    still = np.mean([(np.diff(c) == 0).any() for c in clips])
    check("warp_indices: speeds from standing still to > 3 frames / step, changing inside clips",
          spans.min() <= 4 and spans.max() >= 30 and accel > 0.05 and still > 0.05,
          f"span {spans.min()}..{spans.max()}, accelerating {accel:.2f}, with a stop {still:.2f}")
    short = warp_indices(np.random.default_rng(0), 13, 12, lo=3.0, hi=3.2)
    check("warp_indices: a fast clip fits a short sequence", short.max() <= 12 and short.min() >= 0, str(short))
    seq = Sequence(os.path.join(data_root, "seq00"), C.HEIGHT, C.WIDTH)
    frames = seq.images[:8]
    a1 = photometric(np.random.default_rng(5), frames)
    a2 = photometric(np.random.default_rng(5), frames)
    check("photometric: same seed, same clip; uint8 of the input's shape",
          a1.dtype == np.uint8 and a1.shape == frames.shape and (a1 == a2).all())
    diff = np.abs(a1.astype(int) - frames.astype(int)).mean()
    check("photometric: changes the images", diff > 1.0, f"mean |diff| {diff:.1f}")
    g = photometric(np.random.default_rng(1), frames, grey_prob=1.0).astype(int)
    check("photometric: grey clips have equal channels", int(np.abs(g[..., 0] - g[..., 2]).max()) <= 2)
    plain = ClipSampler([seq], 8, 2, seed=4).sample(3)["imgs"]
    again = ClipSampler([seq], 8, 2, seed=4, warp_prob=0.0, photo_prob=0.0).sample(3)["imgs"]
    check("ClipSampler without augmentation draws the clips it drew before", bool(torch.equal(plain, again)))
    aug = ClipSampler([seq], 8, 2, seed=4, warp_prob=1.0, photo_prob=1.0).sample(3)
    check("ClipSampler with augmentation: same shapes, images in [0, 1]",
          aug["imgs"].shape == plain.shape and float(aug["imgs"].min()) >= 0 and float(aug["imgs"].max()) <= 1)


def check_config_keys():
    pdc = C.pd_config()
    check("pose-decoder config: the experiment key is absent by default (checkpoints convert as before)",
          "pd_temporal_rope" not in pdc.to_dict())
    pdc.pd_temporal_rope = 0
    check("pose-decoder config: --temporal-rope none is recorded, so ffvo convert can refuse it",
          pdc.to_dict().get("pd_temporal_rope") == 0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--keep", help="keep the generated data and checkpoints in this folder")
    a = ap.parse_args()
    torch.set_num_threads(1)
    work = a.keep or tempfile.mkdtemp(prefix="ffvo_train_check_")
    data = os.path.join(work, "data")
    for i in range(2):
        write_sequence(os.path.join(data, f"seq{i:02d}"), seed=i)
    batch = check_loader(data)
    check_losses(batch)
    check_augment(data)
    check_config_keys()
    ck = os.path.join(work, "ckpt")
    r = run_script("run_training.py", "--data", data, "--val-data", data, "--ckpt-dir", ck, "--steps-a", 3,
                   "--steps-b", 2, "--threads", 1, "--export", os.path.join(work, "ffvo_small.safetensors"))
    check("run_training (3 steps A, 2 steps B, eval)", r.returncode == 0, r.stderr[-2000:])
    r2 = run_script("train_stage_a.py", "--data", data, "--ckpt-dir", ck, "--steps", 5, "--threads", 1, "--resume",
                    "--log-every", 1)
    check("stage A resumes from its checkpoint", r2.returncode == 0 and "resumed" in r2.stdout
          and "step=4" in r2.stdout and "step=3 " not in r2.stdout, tail(r2))
    check("exported checkpoint exists", os.path.isfile(os.path.join(work, "ffvo_small.safetensors")))
    backbone = os.path.join(ck, "pi3_small.safetensors")
    small = os.path.join(work, "ckpt_aug", "ffvo_small.safetensors")
    r3 = run_script("train_stage_b.py", "--backbone", backbone, "--data", data, "--ckpt-dir", os.path.dirname(small),
                    "--steps", 2, "--threads", 1, "--log-every", 1, "--warp-prob", 1, "--photo-prob", 1,
                    "--device", "cpu", "--trans-units", "points")
    check("stage B with speed warp, photometric augmentation, point units",
          r3.returncode == 0 and "step=2" in r3.stdout, tail(r3))
    joint = os.path.join(work, "ckpt_joint")
    joint_out = os.path.join(joint, "ffvo_small.safetensors")
    r6 = run_script("train_joint.py", "--init", small, "--data", data, "--ckpt-dir", joint, "--steps", 2,
                    "--threads", 1, "--log-every", 1)
    check("stage C (joint fine-tune) runs and exports", r6.returncode == 0 and "step=2" in r6.stdout
          and os.path.isfile(joint_out), tail(r6))
    os.remove(joint_out)
    r8 = run_script("train_joint.py", "--export-only", "--init", small, "--random", "--ckpt-dir", joint)
    check("stage C --export-only writes the checkpoint of the saved state", r8.returncode == 0
          and "resumed" in r8.stdout and os.path.isfile(joint_out), tail(r8))
    r7 = run_script("probe_speed.py", "--model", joint_out, "--data", data, "--clips", 4, "--frames", 8,
                    "--threads", 1)
    check("probe_speed reports the three heads", r7.returncode == 0 and "aux_step" in r7.stdout and "pi3" in r7.stdout,
          tail(r7))
    r9 = run_script("train_pi3_head.py", "--init", small, "--data", data, "--ckpt-dir", os.path.join(work, "ckpt_ph"),
                    "--steps", 2, "--threads", 1, "--log-every", 1)
    check("train_pi3_head (the control) trains and exports", r9.returncode == 0 and "step=2" in r9.stdout
          and os.path.isfile(os.path.join(work, "ckpt_ph", "ffvo_small.safetensors")), tail(r9))
    r5 = run_script("train_stage_a.py", "--data", data, "--ckpt-dir", os.path.join(work, "ckpt_ft"), "--steps", 1,
                    "--threads", 1, "--log-every", 1, "--init-from", backbone, "--photo-prob", 1)
    check("stage A fine-tunes from a finished backbone (--init-from)",
          r5.returncode == 0 and "initialised from" in r5.stdout and "step=1" in r5.stdout, tail(r5))
    if not torch.cuda.is_available():
        r4 = run_script("train_stage_b.py", "--backbone", "x", "--random", "--ckpt-dir",
                        os.path.join(work, "ckpt_cuda"), "--device", "cuda")
        check("--device cuda without CUDA: a clear error", r4.returncode == 2 and "not available" in r4.stderr,
              r4.stderr[-300:])
    if not a.keep:
        shutil.rmtree(work)
    print(f"{'FAILED: ' + ', '.join(FAILED) if FAILED else 'all training checks passed'}")
    sys.exit(1 if FAILED else 0)


if __name__ == "__main__":
    main()
