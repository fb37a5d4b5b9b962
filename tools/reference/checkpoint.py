"""Load / save reference models from / to safetensors with the config in __metadata__['ffvo_config']."""
import json

import torch

from ffvo_ref import FFVO, PoseDecoderConfig
from pi3_ref import Pi3, Pi3Config, config_json
from safetensors_io import load_file, load_metadata, save_file


def read_config(path):
    """Flat config dict of a checkpoint; {} when the file has no ffvo_config (released pi3 = full)."""
    meta = load_metadata(path)
    return json.loads(meta["ffvo_config"]) if "ffvo_config" in meta else {}


def load_model(path, pose_path=None, dtype=torch.float32):
    """Pi3 (or FFVO when pose_decoder tensors are present in path or pose_path), strict load."""
    cfg_d = read_config(path)
    tensors = load_file(path, to_float32=True)
    if pose_path:
        cfg_d.update(read_config(pose_path))
        tensors.update(load_file(pose_path, to_float32=True))
    cfg = Pi3Config.from_dict(cfg_d) if cfg_d else Pi3Config.full()
    has_pd = any(k.startswith("pose_decoder.") for k in tensors)
    if has_pd:
        model = FFVO(cfg, PoseDecoderConfig.from_dict(cfg_d))
    else:
        model = Pi3(cfg)
    missing, unexpected = model.load_state_dict(tensors, strict=False)
    if missing or unexpected:
        raise RuntimeError(f"{path}: state dict mismatch: missing {missing[:5]}, unexpected {unexpected[:5]}")
    return model.to(dtype).eval()


def save_model(model, path, dtype=torch.float32, only_prefix=None, extra_meta=None):
    """Write model's state dict (optionally only keys starting with only_prefix) with its config."""
    dicts = [model.cfg.to_dict()]
    if hasattr(model, "pose_decoder"):
        dicts.append(model.pose_decoder.cfg.to_dict())
    sd = {}
    for k, v in model.state_dict().items():
        if only_prefix is not None and not k.startswith(only_prefix):
            continue
        sd[k] = v.detach().cpu().to(torch.float32 if k.startswith("image_") else dtype).contiguous()
    if only_prefix == "pose_decoder.":
        dicts = dicts[1:]
    meta = {"ffvo_config": config_json(dicts), "format": "pt"}
    meta.update(extra_meta or {})
    save_file(sd, path, meta)
