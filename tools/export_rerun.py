#!/usr/bin/env python3
"""A finished `ffvo run` folder as a Rerun recording (issue 18 §4), so `rerun OUT.rrd` plays the
drive back: the estimated trajectory and the fused map (static), and on the `frame` timeline the
camera (pose, pinhole frustum, the input image) and that frame's aligned point map (its depth map
back-projected through the run's intrinsics and placed by its pose).

    python tools/export_rerun.py RUN_DIR OUT.rrd [--ffvo build/tools/ffvo] [--max-map-points 2000000]
                                 [--frame-stride 1] [--pixel-stride 2] [--no-images]

Needs RUN_DIR/depth (`ffvo run --depth`, or `ffvo export depth RUN_DIR`; with --ffvo the script runs
the latter itself). Requirements: tools/requirements-rerun.txt (rerun-sdk, numpy, pillow).
Entity paths: world/trajectory, world/map, world/camera (Transform3D + Pinhole),
world/camera/image, world/frame_points.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np


def fail(msg):
    print(f"export_rerun: error: {msg}", file=sys.stderr)
    sys.exit(1)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail(f"{path}: cannot open ({e.strerror})")
    except json.JSONDecodeError as e:
        fail(f"{path}: not JSON ({e})")


def read_poses_kitti(path):
    try:
        a = np.loadtxt(path, ndmin=2)
    except (OSError, ValueError) as e:
        fail(f"{path}: cannot read KITTI poses ({e})")
    if a.shape[1] != 12 or not np.isfinite(a).all():
        fail(f"{path}: expected 12 finite numbers per line, got {a.shape[1]}")
    T = np.tile(np.eye(4), (len(a), 1, 1))
    T[:, :3, :4] = a.reshape(-1, 3, 4)
    return T


PLY_TYPES = {"float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8", "uchar": "u1", "uint8": "u1",
             "char": "i1", "int8": "i1", "ushort": "<u2", "uint16": "<u2", "short": "<i2", "int16": "<i2",
             "uint": "<u4", "uint32": "<u4", "int": "<i4", "int32": "<i4"}


def read_ply(path):
    """Vertices of a binary little-endian PLY (what `ffvo run` writes): positions and colours."""
    try:
        f = open(path, "rb")
    except OSError as e:
        fail(f"{path}: cannot open ({e.strerror})")
    with f:
        if f.readline().strip() != b"ply":
            fail(f"{path}: not a PLY file")
        fmt, n, props, in_vertex = None, 0, [], False
        while True:
            line = f.readline()
            if not line:
                fail(f"{path}: header has no end_header")
            w = line.decode("ascii", "replace").split()
            if not w or w[0] == "comment":
                continue
            if w[0] == "end_header":
                break
            if w[0] == "format":
                fmt = w[1]
            elif w[0] == "element":
                in_vertex = w[1] == "vertex"
                if in_vertex:
                    n = int(w[2])
            elif w[0] == "property" and in_vertex:
                if w[1] == "list" or w[1] not in PLY_TYPES:
                    fail(f"{path}: vertex property '{' '.join(w[1:])}' is not supported")
                props.append((w[2], PLY_TYPES[w[1]]))
        if fmt != "binary_little_endian":
            fail(f"{path}: format '{fmt}' is not supported (binary_little_endian only)")
        dt = np.dtype(props)
        data = np.frombuffer(f.read(dt.itemsize * n), dtype=dt)
        if len(data) != n:
            fail(f"{path}: {n} vertices declared, {len(data)} present")
    names = dt.names
    if not all(k in names for k in ("x", "y", "z")):
        fail(f"{path}: vertices have no x, y, z")
    xyz = np.stack([data["x"], data["y"], data["z"]], axis=1).astype(np.float32)
    rgb = np.stack([data[k] for k in ("red", "green", "blue")], axis=1) if "red" in names else None
    return xyz, rgb


def read_pfm(path):
    with open(path, "rb") as f:
        if f.readline().strip() != b"Pf":
            fail(f"{path}: not a one-channel PFM")
        w, h = (int(v) for v in f.readline().split())
        scale = float(f.readline())
        a = np.frombuffer(f.read(4 * w * h), dtype="<f4" if scale < 0 else ">f4")
    if a.size != w * h:
        fail(f"{path}: truncated")
    return np.flipud(a.reshape(h, w)).astype(np.float32)


def read_depth(path, fmt, scale):
    if fmt == "pfm_f32":
        return read_pfm(path)
    from PIL import Image
    with Image.open(path) as im:
        return np.asarray(im, dtype=np.float64).astype(np.float32) * np.float32(scale)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("out")
    ap.add_argument("--ffvo", help="ffvo binary: runs `ffvo export depth RUN_DIR` when depth/ is missing")
    ap.add_argument("--max-map-points", type=int, default=2_000_000)
    ap.add_argument("--frame-stride", type=int, default=1)
    ap.add_argument("--pixel-stride", type=int, default=2)
    ap.add_argument("--no-images", action="store_true")
    a = ap.parse_args()
    if a.frame_stride < 1 or a.pixel_stride < 1 or a.max_map_points < 1:
        fail("--frame-stride, --pixel-stride and --max-map-points must be at least 1")
    run = a.run_dir
    if not os.path.isfile(os.path.join(run, "run_frames.json")):
        fail(f"{run}: not an ffvo run folder (no run_frames.json)")
    if not os.path.isfile(os.path.join(run, "depth", "depth.json")):
        if not a.ffvo:
            fail(f"{run}/depth: missing; run `ffvo export depth {run}` first, or pass --ffvo")
        subprocess.run([a.ffvo, "export", "depth", run, "--quiet"], check=True)
    import rerun as rr

    rf = read_json(os.path.join(run, "run_frames.json"))
    dj = read_json(os.path.join(run, "depth", "depth.json"))
    poses = read_poses_kitti(os.path.join(run, "poses_kitti.txt"))
    if len(poses) != len(dj["frames"]):
        fail(f"{run}/poses_kitti.txt has {len(poses)} poses, depth/depth.json {len(dj['frames'])} frames")
    K = dj.get("intrinsics")
    if not K:
        fail(f"{run}/depth/depth.json: no intrinsics (the run estimated none: re-run with --intrinsics)")
    W, H = dj["width"], dj["height"]
    img_dir = rf.get("image_dir") or ""
    if img_dir and not os.path.isabs(img_dir) and not os.path.isdir(img_dir):
        alt = os.path.join(run, "..", img_dir)
        img_dir = alt if os.path.isdir(alt) else ""
    in_w, in_h = rf["input_size"]

    # Write beside the target and rename, so a failed export leaves no half recording.
    out_dir = os.path.dirname(os.path.abspath(a.out))
    fd, tmp = tempfile.mkstemp(prefix=".rerun.", suffix=".rrd", dir=out_dir)
    os.close(fd)
    os.chmod(tmp, 0o644)
    try:
        rr.init("ffvo", spawn=False)
        rr.save(tmp)
        rr.log("world", rr.ViewCoordinates.RIGHT_HAND_Y_DOWN, static=True)
        rr.log("world/trajectory", rr.LineStrips3D([poses[:, :3, 3]], colors=[[255, 140, 0]]), static=True)
        map_path = os.path.join(run, "map.ply")
        n_map = 0
        if os.path.isfile(map_path):
            xyz, rgb = read_ply(map_path)
            if len(xyz) > a.max_map_points:
                keep = np.linspace(0, len(xyz) - 1, a.max_map_points).astype(np.int64)
                xyz, rgb = xyz[keep], (rgb[keep] if rgb is not None else None)
            rr.log("world/map", rr.Points3D(xyz, colors=rgb), static=True)
            n_map = len(xyz)
        s = a.pixel_stride
        v, u = np.mgrid[0:H:s, 0:W:s]
        rays = np.stack([(u - K["cx"]) / K["fx"], (v - K["cy"]) / K["fy"], np.ones_like(u, dtype=np.float64)], -1)
        n_logged = 0
        for f in range(0, len(poses), a.frame_stride):
            e = dj["frames"][f]
            rr.set_time("frame", sequence=f)
            T = poses[f]
            rr.log("world/camera", rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]))
            rr.log("world/camera", rr.Pinhole(focal_length=[K["fx"], K["fy"]], principal_point=[K["cx"], K["cy"]],
                                               width=W, height=H))
            if img_dir and not a.no_images:
                p = os.path.join(img_dir, e["image"])
                if os.path.isfile(p):
                    # The input image, scaled to the pinhole's (network) resolution.
                    from PIL import Image
                    with Image.open(p) as im:
                        rr.log("world/camera/image", rr.Image(np.asarray(im.convert("RGB").resize((W, H)))))
            d = read_depth(os.path.join(run, "depth", e["depth"]), dj["format"], dj["depth_scale"])[::s, ::s]
            ok = d > 0
            pc = rays[ok] * d[ok][:, None]
            pw = pc @ T[:3, :3].T + T[:3, 3]
            rr.log("world/frame_points", rr.Points3D(pw.astype(np.float32)))
            n_logged += 1
        rr.disconnect()
        os.replace(tmp, a.out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    print(f"export_rerun: {a.out}: {n_logged} frames, {n_map} map points, trajectory of {len(poses)} poses "
          f"(in_size {in_w}x{in_h}, point maps {W}x{H})")


if __name__ == "__main__":
    main()
