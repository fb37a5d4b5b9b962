"""Losses of stage A (pi3: local points, confidence, relative camera poses) and stage B (FFVO L_rel + L_aux).

Ground truth is normalised as pi3 does (spec/pi3.md 6): poses expressed relative to frame 0, and one
scale per clip so that the mean distance of the valid ground-truth points (in the frame-0 world) is 1.
"""
import torch


def rigid_inverse(p):
    r = p[..., :3, :3].transpose(-1, -2)
    out = torch.zeros_like(p)
    out[..., :3, :3] = r
    out[..., :3, 3] = -(r @ p[..., :3, 3:4])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def normalise_gt(batch):
    """Returns (local points (B,T,H,W,3) scaled, poses (B,T,4,4) relative to frame 0 and scaled)."""
    poses = rigid_inverse(batch["poses"][:, :1]) @ batch["poses"]
    pts, valid = batch["points"], batch["valid"]
    world = torch.einsum("btij,bthwj->bthwi", poses[..., :3, :3], pts) + poses[:, :, None, None, :3, 3]
    dist = world.norm(dim=-1)
    n = valid.flatten(1).sum(1).clamp_min(1)
    mean = (dist * valid).flatten(1).sum(1) / n                       # (B,)
    scale = 1.0 / mean.clamp_min(1e-6)
    poses = poses.clone()
    poses[..., :3, 3] *= scale[:, None, None]
    return pts * scale[:, None, None, None, None], poses


def relative_poses(p):
    """(B, T, 4, 4) camera-to-world -> (B, T, T, 4, 4) with [b, t', t] = T_{t' <- t} = P_t'^-1 P_t."""
    return rigid_inverse(p)[:, :, None] @ p[:, None, :]


def geodesic(ra, rb):
    """Angle of ra^T rb, via atan2(|sin|, cos) (finite gradient everywhere, unlike arccos at 0 / pi)."""
    m = ra.transpose(-1, -2) @ rb
    cos = (m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2] - 1.0) * 0.5
    vee = torch.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1)
    sin = 0.5 * torch.sqrt((vee * vee).sum(-1) + 1e-12)
    return torch.atan2(sin, cos)


def pose_pair_loss(pred_rel, gt_rel, mask, lambda_r=1.0, lambda_t=100.0):
    """Mean over the masked pairs of lambda_R * geodesic + lambda_t * |t_pred - t_gt|_1."""
    rot = geodesic(pred_rel[..., :3, :3], gt_rel[..., :3, :3])
    tr = (pred_rel[..., :3, 3] - gt_rel[..., :3, 3]).abs().sum(-1)
    n = mask.sum().clamp_min(1)
    l_r, l_t = (rot * mask).sum() / n, (tr * mask).sum() / n
    return lambda_r * l_r + lambda_t * l_t, {"rot_deg": float(l_r) * 57.29578, "trans": float(l_t)}


def all_pairs_mask(b, t, device):
    m = ~torch.eye(t, dtype=torch.bool, device=device)
    return m.expand(b, t, t).float()


def point_alignment_scale(pred, gt, valid, lo=0.1, hi=10.0):
    """Per-clip s* minimising sum (1/z) |s pred - gt|^2 over valid pixels (closed form, detached),
    clamped to [lo, hi]: the camera loss multiplies predicted translations by s*, and an unbounded s*
    (predicted points collapsing towards 0) fed back into ever larger translation gradients and
    diverged in a test run."""
    w = valid.float() / gt[..., 2].clamp_min(1e-6)
    num = (w * (pred * gt).sum(-1)).flatten(1).sum(1)
    den = (w * (pred * pred).sum(-1)).flatten(1).sum(1).clamp_min(1e-12)
    return (num / den).detach().clamp(lo, hi)


def scale_translations(poses, s):
    """poses (B, ..., 4, 4) with their translations multiplied by s (B,)."""
    shape = (s.shape[0],) + (1,) * (poses.dim() - 2)     # s over the translations (B, ..., 3)
    t = poses[..., :3, 3] * s.reshape(shape)
    return torch.cat([torch.cat([poses[..., :3, :3], t[..., None]], -1), poses[..., 3:, :]], -2)


def stage_a_loss(out, batch, lambda_r=1.0, lambda_t=100.0, conf_weight=0.05, cam_weight=0.1):
    """pi3 losses: scale-aligned local-point L1 weighted by 1/depth, confidence BCE (target 1 where
    that error < 0.02, sky 0), relative camera poses over all ordered pairs (translation aligned by s*)."""
    gt_pts, gt_poses = normalise_gt(batch)
    valid, sky = batch["valid"], batch["sky"]
    pred = out["local_points"]
    s = point_alignment_scale(pred, gt_pts, valid)
    err = ((s[:, None, None, None, None] * pred - gt_pts).abs().mean(-1)
           / gt_pts[..., 2].clamp_min(1e-6))                                  # (B,T,H,W)
    nv = valid.sum().clamp_min(1)
    l_pts = (err * valid).sum() / nv
    target = ((err.detach() < 0.02) & valid).float()
    use = (valid | sky).float()
    bce = torch.nn.functional.binary_cross_entropy_with_logits(out["conf"][..., 0], target, reduction="none")
    l_conf = (bce * use).sum() / use.sum().clamp_min(1)
    pp = scale_translations(out["camera_poses"], s)
    b, t = pp.shape[:2]
    l_cam, cam_stats = pose_pair_loss(relative_poses(pp), relative_poses(gt_poses),
                                      all_pairs_mask(b, t, pp.device), lambda_r, lambda_t)
    total = l_pts + conf_weight * l_conf + cam_weight * l_cam
    stats = {"loss": float(total), "pts": float(l_pts), "conf": float(l_conf), "cam": float(l_cam),
             "inlier": float(target.sum() / nv), **{"cam_" + k: v for k, v in cam_stats.items()}}
    return total, stats


def stage_b_loss(poses, aux_poses, batch, window, lambda_r=1.0, lambda_t=100.0, point_scale=None):
    """FFVO L = L_rel (all ordered pairs) + L_aux (each t, t' in N(t) inside the clip).
    point_scale (B,), optional: the frozen backbone's point-alignment scale s* of each clip; the
    predicted translations are multiplied by it before the comparison, as stage A does for pi3's
    camera head, so the decoder answers in the backbone's point units instead of scene units."""
    if point_scale is not None:
        poses, aux_poses = scale_translations(poses, point_scale), scale_translations(aux_poses, point_scale)
    _, gt_poses = normalise_gt(batch)
    gt_rel = relative_poses(gt_poses)                      # [b, t', t]
    b, t = poses.shape[:2]
    l_rel, rel_stats = pose_pair_loss(relative_poses(poses), gt_rel, all_pairs_mask(b, t, poses.device),
                                      lambda_r, lambda_t)
    # aux_poses[b, t, j] = T^aux_{t+k <- t}, k = j - w; compare with gt_rel[b, t+k, t].
    ks = torch.arange(-window, window + 1, device=poses.device)
    tt = torch.arange(t, device=poses.device)
    tgt = tt[:, None] + ks[None, :]                        # (T, 2w+1)
    inside = ((tgt >= 0) & (tgt < t)).float().expand(b, t, 2 * window + 1)
    gt_aux = gt_rel[:, tgt.clamp(0, t - 1), tt[:, None].expand_as(tgt)]   # (B, T, 2w+1, 4, 4)
    l_aux, aux_stats = pose_pair_loss(aux_poses, gt_aux, inside, lambda_r, lambda_t)
    total = l_rel + l_aux
    return total, {"loss": float(total), "rel": float(l_rel), "aux": float(l_aux),
                   **{"rel_" + k: v for k, v in rel_stats.items()}, **{"aux_" + k: v for k, v in aux_stats.items()}}
