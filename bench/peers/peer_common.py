"""Pieces every peer-benchmark process shares, with numpy only (no torch: a worker's peak RSS
must be its runtime's, not torch's): F32 safetensors read/write, the synthetic frames, the pose
post-processing that stays outside the exported graph, and the error metrics."""
import json
import os
import resource
import struct

import numpy as np


def save_f32(path, tensors):
    """{name: float32 array} -> safetensors (F32), written to a temporary name then renamed."""
    header, blobs, off = {}, [], 0
    for name, a in tensors.items():
        a = np.ascontiguousarray(a, dtype="<f4")
        header[name] = {"dtype": "F32", "shape": list(a.shape), "data_offsets": [off, off + a.nbytes]}
        blobs.append(a.tobytes())
        off += a.nbytes
    text = json.dumps(header).encode()
    text += b" " * ((8 - len(text) % 8) % 8)
    tmp = path + ".tmp.%d" % os.getpid()
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text)
        for b in blobs:
            f.write(b)
    os.replace(tmp, path)


def load_f32(path):
    with open(path, "rb") as f:
        data = f.read()
    n = struct.unpack("<Q", data[:8])[0]
    header = json.loads(data[8:8 + n])
    out = {}
    for name, e in header.items():
        if name == "__metadata__":
            continue
        if e["dtype"] != "F32":
            raise ValueError(f"{path}: tensor {name}: dtype {e['dtype']}, expected F32")
        b, end = e["data_offsets"]
        out[name] = np.frombuffer(data[8 + n + b:8 + n + end], dtype="<f4").reshape(e["shape"]).copy()
    return out


def synthetic_frames(t, h, w, seed=1):
    """(T, 3, H, W) in [0, 1]: smooth colour patterns drifting from frame to frame plus a little
    texture, so attention and the heads see structured, frame-varying input."""
    rng = np.random.default_rng(seed)
    yy, xx = np.meshgrid(np.linspace(0, 1, h), np.linspace(0, 1, w), indexing="ij")
    frames = np.empty((t, 3, h, w), np.float32)
    phase = rng.uniform(0, 2 * np.pi, size=(3, 3))
    for i in range(t):
        s = 0.15 * i
        for c in range(3):
            v = (np.sin(2 * np.pi * (1.5 + c) * (xx + s) + phase[c, 0]) *
                 np.cos(2 * np.pi * (1 + 0.5 * c) * yy + phase[c, 1]))
            frames[i, c] = 0.5 + 0.35 * v
    frames += 0.05 * rng.standard_normal(frames.shape).astype(np.float32)
    return np.clip(frames, 0.0, 1.0)


def gram_schmidt(r6):
    """(N, 6) [a1, a2] -> (N, 3, 3) with columns b1, b2, b3 (tools/reference/ffvo_ref.py)."""
    a1, a2 = r6[:, 0:3].astype(np.float64), r6[:, 3:6].astype(np.float64)
    b1 = a1 / np.maximum(np.linalg.norm(a1, axis=-1, keepdims=True), 1e-12)
    u = a2 - (b1 * a2).sum(-1, keepdims=True) * b1
    b2 = u / np.maximum(np.linalg.norm(u, axis=-1, keepdims=True), 1e-12)
    return np.stack([b1, b2, np.cross(b1, b2)], axis=-1)


def rot9_to_so3(r9):
    """Row-normalised 3x3 projected to SO(3) by SVD (tools/reference/pi3_ref.py): ONNX has no
    SVD operator, so the pi3 camera head's last step runs here for every Python peer."""
    m = r9.reshape(-1, 3, 3).astype(np.float64)
    m = m / np.maximum(np.linalg.norm(m, axis=-1, keepdims=True), 1e-12)
    u, _, vh = np.linalg.svd(m)
    d = np.ones((m.shape[0], 3))
    d[:, 2] = np.linalg.det(u @ vh)
    return u @ (d[:, :, None] * vh)


def make_poses(rot, t):
    p = np.zeros((rot.shape[0], 4, 4), np.float32)
    p[:, :3, :3] = rot
    p[:, :3, 3] = t
    p[:, 3, 3] = 1
    return p


def canonical_outputs(raw):
    """Graph outputs (local_points (1,T,H,W,3), conf (1,T,H,W,1), pi3_t, pi3_r9, pd_t, pd_r6) ->
    the fields `ffvo bench --dump` writes: local_points (T,H,W,3), conf (T,H,W), poses, pi3_poses."""
    local, conf, pt, pr9, dt, dr6 = raw
    t = local.shape[1]
    return {"local_points": local.reshape(t, *local.shape[2:]),
            "conf": conf.reshape(t, *conf.shape[2:4]),
            "poses": make_poses(gram_schmidt(dr6.reshape(t, 6)), dt.reshape(t, 3)),
            "pi3_poses": make_poses(rot9_to_so3(pr9.reshape(t, 9)), pt.reshape(t, 3))}


def output_errors(ref, out):
    """Errors of `out` against the PyTorch f32 outputs `ref` (both canonical)."""
    e = {}
    lr, lo = ref["local_points"].astype(np.float64), out["local_points"].astype(np.float64)
    e["points_rel"] = float(np.linalg.norm(lo - lr) / max(np.linalg.norm(lr), 1e-30))
    cr, co = ref["conf"].astype(np.float64), out["conf"].astype(np.float64)
    e["conf_rel"] = float(np.linalg.norm(co - cr) / max(np.linalg.norm(cr), 1e-30))
    for key, tag in (("poses", "pose"), ("pi3_poses", "pi3_pose")):
        if key not in out or key not in ref:
            continue
        pr, po = ref[key].astype(np.float64), out[key].astype(np.float64)
        # Angle of R_ref^T R from ||R - R_ref||_F = 2 sqrt(2) sin(angle / 2): unlike arccos of
        # the trace it stays accurate for the tiny angles of an f32 runtime.
        diff = np.linalg.norm((po[:, :3, :3] - pr[:, :3, :3]).reshape(-1, 9), axis=1)
        ang = np.degrees(2 * np.arcsin(np.clip(diff / (2 * np.sqrt(2)), 0, 1)))
        dt = np.linalg.norm(po[:, :3, 3] - pr[:, :3, 3], axis=1)
        e[tag + "_rot_deg_mean"] = float(ang.mean())
        e[tag + "_rot_deg_max"] = float(ang.max())
        e[tag + "_trans_rel"] = float(dt.mean() / max(np.linalg.norm(pr[:, :3, 3], axis=1).mean(), 1e-30))
    return e


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
