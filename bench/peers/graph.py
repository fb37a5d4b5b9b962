"""The network every peer runs, as one traceable torch module around the reference
(tools/reference: pi3_ref.Pi3 + ffvo_ref.PoseDecoder): the same weights, the same computation,
with the three steps ONNX cannot express moved out of the graph or made constant:
  * the encoder's pos-embed resize (bicubic with antialias: ONNX Resize in opset <= 17 has no
    antialias) depends only on the patch grid, so it is computed once in eager mode and baked in
    as a constant - our runtime caches it per grid too;
  * the pi3 camera head's SVD projection (torch.linalg.svd: no ONNX operator) and the pose
    head's Gram-Schmidt (torch.cross) run on the tiny (T, 9) / (T, 6) outputs in numpy
    (peer_common.canonical_outputs), for every Python peer alike.
Outputs: local_points (1,T,H,W,3), conf (1,T,H,W,1), pi3_t (T,3), pi3_r9 (T,9), pd_t (T,3), pd_r6 (T,6).
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tools", "reference"))

import torch  # noqa: E402
import torch.nn as nn  # noqa: E402

from checkpoint import load_model  # noqa: E402
from ffvo_ref import camera_regions  # noqa: E402
from pi3_ref import patch_positions  # noqa: E402

OUTPUT_NAMES = ["local_points", "conf", "pi3_t", "pi3_r9", "pd_t", "pd_r6"]


class PeerGraph(nn.Module):
    def __init__(self, model, t, height, width):
        super().__init__()
        self.m = model
        self.t = t
        p = model.cfg.patch_size
        self.h, self.w = height // p, width // p
        with torch.no_grad():
            pe = model.encoder.patch_pos_embed(self.h, self.w, torch.float32).detach().clone()
        self.register_buffer("pos_embed_grid", pe)
        model.encoder.patch_pos_embed = lambda h, w, dtype: self.pos_embed_grid.to(dtype)

    def _pose_decoder(self, feat):
        """ffvo_ref.PoseDecoder.forward up to the head's (t, r6), without the aux head's reshape
        bookkeeping (the aux output is not part of the product)."""
        pd = self.m.pose_decoder
        cfg = pd.cfg
        b, t_len, h, w = 1, self.t, self.h, self.w
        x = pd.projects(feat)
        s, d = x.shape[1], x.shape[2]
        grid = x[:, pd.n_reg:].reshape(b * t_len, h, w, d)
        regions = camera_regions(h, w, cfg.pd_cam_grid_h, cfg.pd_cam_grid_w)
        c = torch.stack([grid[:, r0:r1, c0:c1].mean(dim=(1, 2)) for r0, r1, c0, c1 in regions], dim=1)
        c = (c + pd.cam_embed).reshape(b, t_len, -1, d)
        x = x.reshape(b, t_len, s, d)
        pos = patch_positions(h, w, pd.n_reg, cfg.num_cam)
        for i, st in enumerate(pd.stages):
            x, c = pd._frame(st.frame, x, c, pos)
            c = st.temporal(x, c, cfg.pd_window if i < cfg.pd_local_stages else None)
        for blk in pd.frame_blocks:
            x, c = pd._frame(blk, x, c, pos)
        g = pd.linear_out(c.mean(dim=2).reshape(b * t_len, d))
        return pd.head(g)

    def forward(self, imgs):
        m = self.m
        feat, h, w = m.backbone(imgs)
        pos = patch_positions(h, w, m.cfg.dec_registers)
        raw = m.point_head(m.point_decoder(feat, pos), h, w)
        z = torch.exp(raw[..., 2:3])
        local = torch.cat([raw[..., :2] * z, z], dim=-1)
        conf = m.conf_head(m.conf_decoder(feat, pos), h, w)
        pi3_t, pi3_r9 = m.camera_head(m.camera_decoder(feat, pos))
        pd_t, pd_r6 = self._pose_decoder(feat)
        hh, ww = h * m.cfg.patch_size, w * m.cfg.patch_size
        return (local.reshape(1, self.t, hh, ww, 3), conf.reshape(1, self.t, hh, ww, 1),
                pi3_t, pi3_r9, pd_t, pd_r6)


def build_graph(ckpt, pose_ckpt, t, height, width):
    model = load_model(ckpt, pose_ckpt or None)
    if not hasattr(model, "pose_decoder"):
        raise SystemExit(f"{ckpt}: no pose_decoder tensors (give --pose-ckpt)")
    return PeerGraph(model, t, height, width).eval()
