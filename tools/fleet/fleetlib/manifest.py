"""The drive manifest: JSON lines (.jsonl / .json, one object per line) or CSV with a header.

Fields of one drive:
  path        (required) image folder, KITTI sequence, TUM folder or video file; relative paths
              are relative to the manifest's folder
  id          folder name under the output root (default: the path's last component)
  camera      input kind: auto | kitti | tum | images | video (checked against the path)
  stride      use every n-th frame (ffvo run --stride), default 1
  gt          ground-truth trajectory for ATE / RPE
  gt_format   kitti | tum | euroc (default: from the file)
  source_size frame size WxH of the input (default: read from the first image; videos: unknown)
  options     further `ffvo run` options: JSON object in JSON lines, "key=value;flag" in CSV

Every problem is a ManifestError naming the file and line.
"""
import csv
import json
import os
import re
from dataclasses import dataclass, field

CAMERAS = ("auto", "kitti", "tum", "images", "video")
VIDEO_EXT = (".mp4", ".avi", ".mkv", ".mov", ".webm")
# `ffvo run` options a manifest may set; the fleet owns --model, --out, --resume, --json,
# --gt, --stride and --threads (the task's declared CPUs).
RUN_VALUE_OPTIONS = ("width", "chunk", "overlap", "start", "end", "pose-head", "voxel", "conf",
                     "render-size")
RUN_FLAG_OPTIONS = ("no-edge-filter", "no-loops", "no-map", "quiet", "verbose")
ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,127}$")


class ManifestError(Exception):
    pass


@dataclass
class Drive:
    id: str
    path: str
    camera: str = "auto"
    stride: int = 1
    gt: str = ""
    gt_format: str = ""
    source_size: str = ""
    options: dict = field(default_factory=dict)
    where: str = ""  # manifest file:line, for messages

    def to_json(self):
        return {"id": self.id, "path": self.path, "camera": self.camera, "stride": self.stride,
                "gt": self.gt, "gt_format": self.gt_format, "source_size": self.source_size,
                "options": self.options}


def _parse_csv_options(text, where):
    opts = {}
    for part in filter(None, (p.strip() for p in text.split(";"))):
        key, eq, value = part.partition("=")
        opts[key.strip()] = value.strip() if eq else True
    return opts


def _check_options(opts, where):
    if not isinstance(opts, dict):
        raise ManifestError(f"{where}: options must be an object, got {type(opts).__name__}")
    out = {}
    for key, value in opts.items():
        k = key.lstrip("-")
        if k in RUN_FLAG_OPTIONS:
            if value not in (True, "true", "1", 1):
                raise ManifestError(f"{where}: option '{k}' is a flag; give it as true")
            out[k] = True
        elif k in RUN_VALUE_OPTIONS:
            if isinstance(value, bool) or value in ("", None):
                raise ManifestError(f"{where}: option '{k}' needs a value")
            out[k] = str(value)
        else:
            raise ManifestError(
                f"{where}: unknown or fleet-owned option '{key}' (allowed: "
                f"{', '.join(RUN_VALUE_OPTIONS + RUN_FLAG_OPTIONS)})")
    return out


def _camera_of(path):
    if os.path.isfile(path):
        return "video" if path.lower().endswith(VIDEO_EXT) else "file"
    if os.path.isdir(os.path.join(path, "image_2")):
        return "kitti"
    if os.path.isfile(os.path.join(path, "rgb.txt")):
        return "tum"
    if os.path.isdir(path):
        return "images"
    return "missing"


def _make_drive(rec, base, where):
    if not isinstance(rec, dict):
        raise ManifestError(f"{where}: a drive must be an object")
    unknown = set(rec) - {"id", "path", "camera", "stride", "gt", "gt_format", "source_size", "options"}
    if unknown:
        raise ManifestError(f"{where}: unknown field(s) {', '.join(sorted(unknown))}")
    path = str(rec.get("path") or "").strip()
    if not path:
        raise ManifestError(f"{where}: missing 'path'")
    path = os.path.abspath(os.path.join(base, path))
    drive_id = str(rec.get("id") or "").strip() or os.path.basename(path.rstrip("/"))
    drive_id = os.path.splitext(drive_id)[0] if os.path.isfile(path) and not rec.get("id") else drive_id
    if not ID_RE.match(drive_id):
        raise ManifestError(f"{where}: id '{drive_id}' is not a safe folder name ([A-Za-z0-9._-])")
    camera = str(rec.get("camera") or "auto").strip().lower()
    if camera not in CAMERAS:
        raise ManifestError(f"{where}: camera '{camera}' is not one of {', '.join(CAMERAS)}")
    found = _camera_of(path)
    if found == "missing":
        raise ManifestError(f"{where}: {path}: no such file or folder")
    if camera != "auto" and camera != found and not (camera == "images" and found in ("kitti", "tum")):
        raise ManifestError(f"{where}: {path} looks like '{found}', not camera '{camera}'")
    try:
        raw = rec.get("stride")
        stride = 1 if raw in (None, "") else int(raw)
    except (TypeError, ValueError):
        raise ManifestError(f"{where}: stride '{rec.get('stride')}' is not an integer") from None
    if stride < 1:
        raise ManifestError(f"{where}: stride must be >= 1, got {stride}")
    gt = str(rec.get("gt") or "").strip()
    if gt:
        gt = os.path.abspath(os.path.join(base, gt))
        if not os.path.isfile(gt):
            raise ManifestError(f"{where}: gt {gt}: no such file")
    size = str(rec.get("source_size") or "").strip()
    if size and not re.match(r"^[1-9][0-9]*x[1-9][0-9]*$", size):
        raise ManifestError(f"{where}: source_size '{size}' is not WxH")
    opts = rec.get("options") or {}
    if isinstance(opts, str):
        opts = _parse_csv_options(opts, where)
    return Drive(id=drive_id, path=path, camera=found if camera == "auto" else camera, stride=stride,
                 gt=gt, gt_format=str(rec.get("gt_format") or "").strip(), source_size=size,
                 options=_check_options(opts, where), where=where)


def _records(path):
    with open(path, newline="") as f:
        text = f.read()
    if path.lower().endswith(".csv"):
        rows = csv.DictReader(text.splitlines())
        if not rows.fieldnames or "path" not in [h.strip() for h in rows.fieldnames]:
            raise ManifestError(f"{path}:1: CSV header must name a 'path' column")
        for n, row in enumerate(rows, start=2):
            rec = {k.strip(): (v or "").strip() for k, v in row.items() if k is not None}
            if any(rec.values()):
                yield f"{path}:{n}", rec
        return
    for n, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            yield f"{path}:{n}", json.loads(line)
        except json.JSONDecodeError as e:
            raise ManifestError(f"{path}:{n}: not JSON ({e.msg} at column {e.colno})") from None


def load_manifest(path):
    if not os.path.isfile(path):
        raise ManifestError(f"{path}: no such manifest file")
    base = os.path.dirname(os.path.abspath(path))
    drives, seen = [], {}
    for where, rec in _records(path):
        d = _make_drive(rec, base, where)
        if d.id in seen:
            raise ManifestError(f"{where}: drive id '{d.id}' already used at {seen[d.id]}")
        seen[d.id] = where
        drives.append(d)
    if not drives:
        raise ManifestError(f"{path}: no drives")
    return drives
