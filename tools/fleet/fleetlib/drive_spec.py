"""A drive's `ffvo run` command line and the hash that names its settings.

The hash covers everything that changes the outputs (input, stride, options, ground truth, the
model's identity), so a done marker is only trusted for the same settings; the thread count is
left out because ffvo's poses are bitwise the same at any thread count (tests/cli/run_e2e.sh).
"""
import hashlib
import json
import os


def model_identity(model_path):
    """Size + hash of the blob's first 64 KiB: header, tensor directory (with every tensor's
    crc32c) and metadata, i.e. the content, without reading a 1 GiB file per fleet run."""
    st = os.stat(model_path)
    with open(model_path, "rb") as f:
        head = f.read(65536)
    return {"path": os.path.abspath(model_path), "bytes": st.st_size,
            "head_sha256": hashlib.sha256(head).hexdigest()}


def settings_hash(drive_json, model_id):
    keep = {k: drive_json[k] for k in ("path", "stride", "gt", "gt_format", "options")}
    blob = json.dumps({"drive": keep, "model": model_id}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def run_command(ffvo, model, out_dir, drive_json, threads, resume):
    cmd = [ffvo, "run", drive_json["path"], "--model", model, "--out", out_dir,
           "--stride", str(drive_json["stride"]), "--threads", str(threads)]
    if drive_json["gt"]:
        cmd += ["--gt", drive_json["gt"]]
        if drive_json["gt_format"]:
            cmd += ["--gt-format", drive_json["gt_format"]]
    for key, value in sorted(drive_json["options"].items()):
        cmd += [f"--{key}"] if value is True else [f"--{key}", str(value)]
    if resume:
        cmd.append("--resume")
    return cmd
