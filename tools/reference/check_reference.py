#!/usr/bin/python3
"""Self-checks of the PyTorch reference. Exit status 1 if any check fails.

  /usr/bin/python3 tools/reference/check_reference.py [--full-forward]

--full-forward also builds the full-size model with random weights (about 4 GB of memory, a minute) and
checks that activations stay O(1) through all 24 + 36 blocks.
"""
import argparse
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402

from ffvo_ref import FFVO, PoseDecoderConfig, camera_regions, gram_schmidt  # noqa: E402
from pi3_ref import Pi3, Pi3Config, blocked_attention, describe_state_dict, rot9_to_so3  # noqa: E402
from random_init import init_module  # noqa: E402
from safetensors_io import load_file, save_file  # noqa: E402

TSV = "/work/shared/spec/pi3_state_dict.tsv"
RESULTS = []


def check(name, ok, detail):
    RESULTS.append((name, bool(ok), detail))
    print(f"[{'PASS' if ok else 'FAIL'}] {name}: {detail}")


def check_state_dict():
    rows = [ln.rstrip("\n").split("\t") for ln in open(TSV) if not ln.startswith("#") and ln.strip()]
    tsv = [(r[0], tuple(int(x) for x in r[1].strip("()").split(",") if x.strip())) for r in rows]
    mine = describe_state_dict(Pi3, Pi3Config.full())
    same_set = dict(tsv) == dict(mine)
    check("full-size state dict == pi3_state_dict.tsv (names + shapes)", same_set and len(mine) == len(tsv),
          f"{len(mine)} entries, tsv {len(tsv)}")
    n = sum(math.prod(s) for k, s in mine if not k.startswith("image_"))
    check("full-size parameter count", n == 958_696_732, f"{n:,} (expected 958,696,732)")


def aa_bicubic_weights(n_in, n_out):
    """Antialiased bicubic (a = -0.5) resampling matrix written from spec/pi3.md section 3.3."""
    scale = n_in / n_out
    support = 2.0 * scale if scale >= 1 else 2.0
    inv = 1.0 / scale if scale >= 1 else 1.0

    def k(x):
        x = abs(x)
        if x < 1:
            return 1.5 * x ** 3 - 2.5 * x ** 2 + 1
        if x < 2:
            return -0.5 * x ** 3 + 2.5 * x ** 2 - 4 * x + 2
        return 0.0

    m = np.zeros((n_out, n_in))
    for i in range(n_out):
        c = scale * (i + 0.5)
        lo, hi = max(0, int(c - support + 0.5)), min(n_in, int(c + support + 0.5))
        w = np.array([k((j - c + 0.5) * inv) for j in range(lo, hi)])
        m[i, lo:hi] = w / w.sum()
    return m


def check_resize():
    g = torch.Generator().manual_seed(0)
    worst = 0.0
    for (gi, (h, w)) in [(37, (19, 66)), (37, (11, 37)), (37, (5, 7)), (37, (40, 50)), (37, (27, 36)),
                         (37, (4, 12)), (6, (3, 8)), (12, (3, 8))]:
        src = torch.randn(1, 8, gi, gi, generator=g, dtype=torch.float64)
        ref = F.interpolate(src, size=(h, w), mode="bicubic", antialias=True, align_corners=False)
        mine = np.einsum("hi,wj,cij->chw", aa_bicubic_weights(gi, h), aa_bicubic_weights(gi, w), src[0].numpy())
        worst = max(worst, float(np.abs(mine - ref[0].numpy()).max()))
    check("pos-embed resize: spec formula == torch bicubic antialias", worst < 1e-9, f"max |diff| {worst:.2e}")


def tiny_model(cls_pd=True, dtype=torch.float64, seed=3):
    cfg = Pi3Config.tiny()
    m = FFVO(cfg, PoseDecoderConfig.tiny(2 * cfg.dec_dim)) if cls_pd else Pi3(cfg)
    return init_module(m, seed).to(dtype).eval()


def check_permutation():
    for dtype, tol in ((torch.float64, 1e-12), (torch.float32, 2e-5)):
        m = tiny_model(False, dtype)
        g = torch.Generator().manual_seed(1)
        imgs = torch.rand(2, 4, 3, 42, 112, generator=g, dtype=torch.float64).to(dtype)
        perm = torch.tensor([2, 0, 3, 1])
        with torch.no_grad():
            a, b = m(imgs), m(imgs[:, perm])
        worst = 0.0
        for key in ("points", "local_points", "conf", "camera_poses"):
            d = (a[key][:, perm] - b[key]).abs().max() / a[key].abs().max().clamp_min(1e-30)
            worst = max(worst, float(d))
        check(f"pi3 permutation equivariance ({str(dtype)[6:]}, B=2, N=4)", worst < tol,
              f"max relative diff {worst:.1e}")


def check_batch_independence():
    m = tiny_model(True)
    g = torch.Generator().manual_seed(2)
    imgs = torch.rand(2, 3, 3, 42, 112, generator=g, dtype=torch.float64)
    with torch.no_grad():
        both = m(imgs)
        one = m(imgs[1:])
    d = max(float((both[k][1:] - one[k]).abs().max()) for k in ("points", "camera_poses", "ffvo_poses", "aux"))
    check("batch items independent (B=2 vs B=1)", d < 1e-12, f"max diff {d:.1e}")


def check_window():
    """Local temporal stages: a frame outside N(t) must not change frame t; w >= T equals global."""
    cfg = Pi3Config.tiny()
    pdc = PoseDecoderConfig.tiny(2 * cfg.dec_dim, window=2)
    m = init_module(FFVO(cfg, pdc), 4).double().eval()
    pd = m.pose_decoder
    g = torch.Generator().manual_seed(5)
    t_len, h, w = 7, 3, 8
    feat = torch.randn(t_len, 5 + h * w, 128, generator=g, dtype=torch.float64)
    with torch.no_grad():
        s0 = {}
        pd(feat, 1, t_len, h, w, s0)
        f2 = feat.clone()
        f2[6] += 1.0
        s1 = {}
        pd(f2, 1, t_len, h, w, s1)
    c0, c1 = s0["pd.stages.0.temporal_c"], s1["pd.stages.0.temporal_c"]
    outside = float((c0[:4] - c1[:4]).abs().max())     # frames 0..3 have 6 outside their window
    inside = float((c0[4:] - c1[4:]).abs().max())
    check("temporal window: frames outside N(t) have no effect (stage 0)", outside == 0.0 and inside > 1e-3,
          f"outside {outside:.1e}, inside {inside:.2e}")
    with torch.no_grad():
        c = s0["pd.stages.0.frame_c"].reshape(1, t_len, -1, pdc.pd_dim)
        x = s0["pd.stages.0.frame_x"].reshape(1, t_len, -1, pdc.pd_dim)
        diff = float((pd.stages[0].temporal(x, c, None) - pd.stages[0].temporal(x, c, t_len)).abs().max())
    check("temporal window w >= T equals global attention", diff < 1e-12, f"max diff {diff:.1e}")


def check_rotations():
    g = torch.Generator().manual_seed(6)
    r9 = torch.randn(200, 9, generator=g, dtype=torch.float64)
    r = rot9_to_so3(r9)
    e1 = float((r @ r.transpose(1, 2) - torch.eye(3, dtype=r.dtype)).abs().max())
    e2 = float((torch.det(r) - 1).abs().max())
    r6 = gram_schmidt(torch.randn(200, 6, generator=g, dtype=torch.float64))
    e3 = float((r6 @ r6.transpose(1, 2) - torch.eye(3, dtype=r6.dtype)).abs().max())
    e4 = float((torch.det(r6) - 1).abs().max())
    check("rotation outputs in SO(3) (SVD 9-D and Gram-Schmidt 6-D)", max(e1, e2, e3, e4) < 1e-12,
          f"orthogonality {max(e1, e3):.1e}, det {max(e2, e4):.1e}")
    # A 9-D input that already is a rotation must be returned unchanged.
    e5 = float((rot9_to_so3(r.reshape(-1, 9)) - r).abs().max())
    check("SVD projection is the identity on rotations", e5 < 1e-12, f"{e5:.1e}")


def check_blocked_attention():
    g = torch.Generator().manual_seed(7)
    q, k, v = (torch.randn(1, 2, 2500, 16, generator=g, dtype=torch.float64) for _ in range(3))
    a = blocked_attention(q, k, v, block=700)
    b = torch.softmax(q @ k.transpose(-1, -2) / 4.0, -1) @ v
    check("query-blocked attention == dense attention", float((a - b).abs().max()) < 1e-12,
          f"{float((a - b).abs().max()):.1e}")


def check_regions():
    r = camera_regions(3, 8, 2, 7)
    cover = sorted((i, j) for r0, r1, c0, c1 in r for i in range(r0, r1) for j in range(c0, c1))
    ok = cover == [(i, j) for i in range(3) for j in range(8)] and all(r1 > r0 and c1 > c0 for r0, r1, c0, c1 in r)
    try:
        camera_regions(1, 8, 2, 7)
        err = False
    except ValueError:
        err = True
    check("camera-token regions partition the patch grid; too-small grid is an error", ok and err, str(r[:3]))


def check_safetensors():
    g = torch.Generator().manual_seed(8)
    t = {"a": torch.randn(3, 5, generator=g), "b": torch.randn(7, generator=g).half(),
         "c": torch.randn(2, 2, 2, generator=g).bfloat16()}
    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, "x.safetensors")
        save_file(t, p, {"k": "v"})
        r = load_file(p)
        ok = all(r[k].dtype == t[k].dtype and torch.equal(r[k], t[k]) for k in t)
        r32 = load_file(p, to_float32=True)
        ok = ok and torch.equal(r32["c"], t["c"].float()) and r32["c"].dtype == torch.float32
    check("safetensors round trip (F32/F16/BF16)", ok, "exact")


def check_checkpoint_and_golden():
    """Random checkpoint file == in-memory init (config round trip); committed goldens are reproducible."""
    import subprocess
    from checkpoint import load_model
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, "c.safetensors")
        subprocess.run([sys.executable, os.path.join(here, "make_random_checkpoint.py"), "--config", "tiny",
                        "--set", "enc_depth=3", "--combined", "--seed", "9", "--out", p], check=True,
                       capture_output=True)
        m = load_model(p)
        cfg = Pi3Config.tiny()
        cfg.enc_depth = 3
        ref = init_module(FFVO(cfg, PoseDecoderConfig.tiny(2 * cfg.dec_dim)), 9)
        same = all(torch.equal(v, ref.state_dict()[k]) for k, v in m.state_dict().items())
        check("random checkpoint file == in-memory random init (config from metadata)",
              same and len(m.encoder.blocks) == 3, f"{len(m.state_dict())} tensors")
        subprocess.run([sys.executable, os.path.join(here, "make_golden.py"), "--out", d], check=True,
                       capture_output=True)
        golden = os.path.join(here, "..", "..", "tests", "data", "golden")
        names = sorted(f for f in os.listdir(d) if f.startswith("tiny_"))
        same = [open(os.path.join(d, f), "rb").read() == open(os.path.join(golden, f), "rb").read()
                for f in names]
        check("committed goldens are reproduced byte for byte", all(same) and len(names) == 4,
              ", ".join(f"{f}: {'same' if s else 'DIFFERENT'}" for f, s in zip(names, same)))


def check_full_forward():
    torch.manual_seed(0)
    m = init_module(Pi3(Pi3Config.full()), 0).eval()
    imgs = torch.rand(1, 2, 3, 42, 56)
    with torch.no_grad():
        out = m(imgs, return_stages=True)
    st = out["stages"]
    stds = {k: float(st[k].std()) for k in ("enc.block.23", "enc.norm", "dec.block.35", "point_decoder.out",
                                              "camera_decoder.out")}
    ok = all(0.1 < s < 20 for s in stds.values()) and all(torch.isfinite(v).all() for v in out.values()
                                                            if torch.is_tensor(v))
    check("full-size random model: activations O(1) and finite", ok,
          ", ".join(f"{k} std {v:.2f}" for k, v in stds.items()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--full-forward", action="store_true")
    a = ap.parse_args()
    torch.set_num_threads(1)
    check_state_dict()
    check_resize()
    check_permutation()
    check_batch_independence()
    check_window()
    check_rotations()
    check_blocked_attention()
    check_regions()
    check_safetensors()
    check_checkpoint_and_golden()
    if a.full_forward:
        check_full_forward()
    failed = [r for r in RESULTS if not r[1]]
    print(f"{len(RESULTS) - len(failed)}/{len(RESULTS)} checks passed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
