#!/usr/bin/python3
"""rapport-train's CNN: the face-cue network (facenet.py) trained on the crops
`rapport-train crops` cut (crops.npy, context.npy, labels.npy, crops.yml),
with grouped k-fold cross-validation and a model directory for the daemon:

  model.yml      task face, method cnn, the crop, the output layout, the
                 manifest (data, command, seed, cross-validated figures)
  cnn.yml        the layers, batch norm folded (perception/learning/cnn.hpp)
  reference.yml  a few inputs and this script's outputs, for the C++ parity test

usage: train_cnn.py CROPS_DIR --out MODEL_DIR [--arch L] [--epochs 40]
                    [--folds 5] [--seed 20240601] [--no-cv]
Runs on one thread; the same arguments give the same weights.
Debian packages: python3-numpy, python3-torch.
"""
import argparse
import math
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np
import torch
import torch.nn.functional as F

import filestorage
from facenet import ANGLE_SCALE, ARCHS, OUTPUTS, FaceNet, decode, folded_layers, standardise

torch.set_num_threads(1)
# one thread makes the training reproducible (same seed, same weights)

# Augmentation: mirror (yaw negated), rotation (deg), scale (factor), shift
# (of the crop side), gamma (log range), noise (of the [0,1] range).
AUG = dict(rot=10.0, scale=1.08, shift=0.06, gamma=0.35, noise=0.02)
CITATION = "http://mplab.ucsd.edu, The MPLab GENKI-4K Dataset."


def pose_class(yaw, pitch):
    """A below 10 degrees of max(|yaw|, |pitch|), B below 25, C beyond (learning::pose_class)."""
    m = np.maximum(np.abs(yaw), np.abs(pitch))
    return np.where(m < 10, 0, np.where(m < 25, 1, 2))


def grouped_folds(groups, k, seed):
    """Each face's fold; a duplicate group stays in one fold."""
    ug = np.unique(groups)
    order = np.random.RandomState(seed).permutation(len(ug))
    fold_of = np.empty(len(ug), int)
    fold_of[order] = np.arange(len(ug)) % k
    return fold_of[np.searchsorted(ug, groups)]


def pose_weights(groups, yaw, pitch):
    """0 for faces whose copies carry other pose labels (GENKI-4K has such pairs)."""
    w = np.ones(len(groups), np.float32)
    for g in np.unique(groups):
        rows = np.where(groups == g)[0]
        if len(rows) > 1 and (np.ptp(yaw[rows]) > 3 or np.ptp(pitch[rows]) > 3):
            w[rows] = 0
    return w


def thetas(n, box, rng):
    """Affine maps from the output crop into the context image, with augmentation."""
    rot = torch.from_numpy(rng.uniform(-AUG["rot"], AUG["rot"], n) * math.pi / 180).float()
    sc = torch.from_numpy(np.exp(rng.uniform(-math.log(AUG["scale"]), math.log(AUG["scale"]), n))).float()
    dx = torch.from_numpy(rng.uniform(-AUG["shift"], AUG["shift"], n)).float()
    dy = torch.from_numpy(rng.uniform(-AUG["shift"], AUG["shift"], n)).float()
    flip = torch.from_numpy(np.where(rng.rand(n) < 0.5, -1.0, 1.0)).float()
    c, s = torch.cos(rot) * sc, torch.sin(rot) * sc
    th = torch.zeros(n, 2, 3)
    th[:, 0, 0], th[:, 0, 1], th[:, 0, 2] = box * c * flip, -box * s, box * dx
    th[:, 1, 0], th[:, 1, 1], th[:, 1, 2] = box * s * flip, box * c, box * dy
    return th, flip


def train(context, box, labels, rows, cfg, epochs, seed, bs=64, lr=3e-3, wd=5e-4):
    torch.manual_seed(seed)
    rng = np.random.RandomState(seed)
    model = FaceNet(**cfg)
    opt = torch.optim.AdamW(model.parameters(), lr=lr, weight_decay=wd)
    steps = epochs * int(math.ceil(len(rows) / bs))
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=lr, total_steps=steps, pct_start=0.15)
    smile, yaw, pitch, pose, pw = labels
    for _ in range(epochs):
        model.train()
        perm = rows[rng.permutation(len(rows))]
        for k in range(0, len(perm), bs):
            bi = torch.from_numpy(perm[k:k + bs])
            th, flip = thetas(len(bi), box, rng)
            grid = F.affine_grid(th, (len(bi), 1, cfg["h"], cfg["w"]), align_corners=False)
            x = F.grid_sample(context[bi], grid, mode="bilinear", padding_mode="border", align_corners=False)
            g = torch.from_numpy(np.exp(rng.uniform(-AUG["gamma"], AUG["gamma"], len(bi)))).float()
            x = x.clamp(1e-4, 1) ** g[:, None, None, None]
            x = standardise(x + AUG["noise"] * torch.from_numpy(rng.randn(*x.shape).astype(np.float32)))
            out = model(x)
            w = pw[bi]
            lpose = (F.smooth_l1_loss(out[:, 2], yaw[bi] * flip / ANGLE_SCALE, beta=0.1, reduction="none") +
                     F.smooth_l1_loss(out[:, 3], pitch[bi] / ANGLE_SCALE, beta=0.1, reduction="none") +
                     0.5 * F.cross_entropy(out[:, 4:7], pose[bi], reduction="none"))
            loss = F.cross_entropy(out[:, :2], smile[bi]) + (lpose * w).sum() / w.sum().clamp(min=1.0)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
    return model.eval()


@torch.no_grad()
def predict(model, crops, rows):
    return model(standardise(crops[torch.from_numpy(rows)])).numpy()


def metrics(out, smile, yaw, pitch):
    d = decode(out)
    return dict(smile_accuracy=float((d["smile"] == smile).mean()),
                yaw_mae_deg=float(np.abs(d["yaw"] - yaw).mean()),
                pitch_mae_deg=float(np.abs(d["pitch"] - pitch).mean()),
                pose_accuracy=float((d["pose"] == pose_class(yaw, pitch)).mean()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("crops", help="a directory from `rapport-train crops`")
    ap.add_argument("--out", required=True)
    ap.add_argument("--arch", default="L", choices=sorted(ARCHS))
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument("--no-cv", action="store_true", help="skip the cross-validation (the manifest then has none)")
    ap.add_argument("--data", default="genki", help="what the crops were cut from, for the manifest")
    a = ap.parse_args()
    cfg = ARCHS[a.arch]
    crop = filestorage.read_crop(os.path.join(a.crops, "crops.yml"))
    if (crop["height"], crop["width"]) != (cfg["h"], cfg["w"]) or crop["normalisation"] != "standardise":
        sys.exit("train_cnn: arch %s needs %dx%d standardised crops, crops.yml has %s" % (a.arch, cfg["w"], cfg["h"], crop))
    crops_u8 = np.load(os.path.join(a.crops, "crops.npy"))
    context_u8 = np.load(os.path.join(a.crops, "context.npy"))
    lab = np.load(os.path.join(a.crops, "labels.npy"))
    smile, yaw, pitch, groups = lab[:, 0].astype(np.int64), lab[:, 1], lab[:, 2], lab[:, 3].astype(np.int64)
    pose = pose_class(yaw, pitch)
    crops = torch.from_numpy(crops_u8.astype(np.float32) / 255.0)[:, None]
    context = torch.from_numpy(context_u8.astype(np.float32) / 255.0)[:, None]
    box = crops_u8.shape[1] / context_u8.shape[1]  # the crop's side in the context's
    pw = pose_weights(groups, yaw, pitch)
    labels = (torch.from_numpy(smile), torch.from_numpy(yaw.astype(np.float32)),
              torch.from_numpy(pitch.astype(np.float32)), torch.from_numpy(pose.astype(np.int64)), torch.from_numpy(pw))
    n = len(crops_u8)
    print("train_cnn: %d faces, %d groups, %d without pose loss; arch %s, %d multiply-adds" %
          (n, len(np.unique(groups)), int((pw == 0).sum()), a.arch, FaceNet(**cfg).multiply_adds()), flush=True)
    cv = {}
    if not a.no_cv:
        fold = grouped_folds(groups, a.folds, a.seed)
        out = np.zeros((n, len(OUTPUTS)), np.float32)
        for k in range(a.folds):
            t0 = time.time()
            tr, te = np.where(fold != k)[0], np.where(fold == k)[0]
            out[te] = predict(train(context, box, labels, tr, cfg, a.epochs, a.seed + k), crops, te)
            print("fold %d/%d: %s (%.0f s)" % (k + 1, a.folds, metrics(out[te], smile[te], yaw[te], pitch[te]),
                                               time.time() - t0), flush=True)
        cv = metrics(out, smile, yaw, pitch)
        print("cross-validated:", cv, flush=True)
    t0 = time.time()
    model = train(context, box, labels, np.arange(n), cfg, a.epochs, a.seed)
    print("trained on all %d faces in %.0f s" % (n, time.time() - t0), flush=True)
    os.makedirs(a.out, exist_ok=True)
    layers = [{("in" if k == "inp" else k): v for k, v in l.items()} for l in folded_layers(model)]
    filestorage.write(os.path.join(a.out, "cnn.yml"),
                      dict(input_channels=1, input_height=cfg["h"], input_width=cfg["w"], layers=layers))
    manifest = dict(data="%s:%s" % (a.data, a.crops), command="train_cnn.py " + " ".join(sys.argv[1:]),
                    citation=CITATION, seed=a.seed, folds=0 if a.no_cv else a.folds, samples=n, epochs=a.epochs)
    manifest.update({"cv_" + k: v for k, v in cv.items()})
    filestorage.write(os.path.join(a.out, "model.yml"),
                      dict(task="face", method="cnn", crop=crop, angle_scale=ANGLE_SCALE,
                           outputs=" ".join(OUTPUTS), manifest=manifest))
    ref_rows = np.arange(0, n, max(1, n // 8))[:8]
    ref_in = standardise(crops[torch.from_numpy(ref_rows)])
    with torch.no_grad():
        ref_out = model(ref_in).numpy()
    filestorage.write(os.path.join(a.out, "reference.yml"),
                      dict(inputs=ref_in.numpy().reshape(-1), outputs=ref_out.reshape(-1), count=len(ref_rows)))
    print("wrote", a.out)


if __name__ == "__main__":
    main()
