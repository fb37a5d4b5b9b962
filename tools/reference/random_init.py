"""Deterministic random weights for pi3 / pose-decoder state dicts, by tensor name.

Each tensor gets its own generator seeded from (seed, crc32(name)), so the value of a tensor does not
depend on the order of writing (the full-size checkpoint is streamed tensor by tensor). Scales keep
activations O(1) through any depth and make every term of the fidelity test matter:
* linear weights ~ N(0, 1/fan_in) (q.k logits O(1): attention is neither uniform nor one-hot),
* LayerScale gammas in [0.1, 0.5] (residual branches visible but not dominant over 60 blocks),
* LayerNorm / QK-norm weights 1 + N(0, 0.2..0.3) and biases N(0, 0.1..0.2) (affine part exercised),
* the point head at half scale so exp(log-depth) stays moderate.
"""
import zlib

import torch

IMAGE_MEAN = (0.485, 0.456, 0.406)
IMAGE_STD = (0.229, 0.224, 0.225)

_NORM_TAGS = ("norm1.", "norm2.", "norm.", "norm_q.", "norm_kv.")


def _gen(seed, name):
    g = torch.Generator()
    g.manual_seed((int(seed) * 1000003 + zlib.crc32(name.encode())) % (2 ** 63))
    return g


def random_tensor(name, shape, seed):
    shape = tuple(shape)
    g = _gen(seed, name)

    def normal(std, mean=0.0):
        return torch.randn(shape, generator=g) * std + mean

    if name.endswith("image_mean"):
        return torch.tensor(IMAGE_MEAN).view(shape)
    if name.endswith("image_std"):
        return torch.tensor(IMAGE_STD).view(shape)
    if name.endswith(".gamma"):
        return torch.rand(shape, generator=g) * 0.4 + 0.1
    if "q_norm." in name or "k_norm." in name:
        return normal(0.3, 1.0) if name.endswith("weight") else normal(0.2)
    if any(tag in name for tag in _NORM_TAGS):
        return normal(0.2, 1.0) if name.endswith("weight") else normal(0.1)
    if name.endswith(("cls_token", "register_tokens", "register_token", "pos_embed", "cam_embed")):
        return normal(0.5)
    if name.endswith(".bias"):
        return normal(0.1)
    if name.endswith(".weight"):
        fan_in = 1
        for s in shape[1:]:
            fan_in *= s
        gain = 0.5 if name.startswith("point_head.") else 1.0
        return normal(gain / fan_in ** 0.5)
    raise ValueError(f"random_tensor: no rule for tensor {name} {shape}")


def init_module(module, seed, prefix=""):
    """Overwrite every state-dict entry of module with random_tensor values."""
    with torch.no_grad():
        for name, t in module.state_dict().items():
            t.copy_(random_tensor(prefix + name, t.shape, seed).to(t.dtype))
    return module
