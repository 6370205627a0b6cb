"""The face-cue network: one multi-task CNN for smile (2 classes), yaw and
pitch (regressions, degrees / ANGLE_SCALE) and the 3-class head pose.

Only the layers rapport's C++ forward pass runs (perception/learning/cnn.hpp):
conv3x3 (padding 1) + batch norm + ReLU, 2x2 max-pool, flatten or global
average pool, linear (+ ReLU). Batch norm is folded into the convolutions on
export.
"""
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

# The output vector: smile logits (not, yes), yaw / 10, pitch / 10, pose logits (A, B, C).
OUTPUTS = ["smile_not", "smile_yes", "yaw", "pitch", "pose_a", "pose_b", "pose_c"]
ANGLE_SCALE = 10.0

ARCHS = {
    "S": dict(h=32, w=32, widths=(8, 16, 24, 32), fc=64, pool="flatten"),
    "M": dict(h=32, w=32, widths=(8, 16, 32, 64), fc=64, pool="flatten"),
    "L": dict(h=40, w=40, widths=(8, 16, 32, 64), fc=64, pool="flatten"),
}


class FaceNet(nn.Module):
    def __init__(self, h, w, widths, fc, pool):
        super().__init__()
        self.cfg = dict(h=h, w=w, widths=tuple(widths), fc=fc, pool=pool)
        cin, convs, bns = 1, [], []
        for c in widths:
            convs.append(nn.Conv2d(cin, c, 3, padding=1, bias=False))
            bns.append(nn.BatchNorm2d(c))
            cin = c
        self.convs, self.bns = nn.ModuleList(convs), nn.ModuleList(bns)
        n = len(widths)
        self.feat = (cin, h >> (n - 1), w >> (n - 1))
        flat = cin * self.feat[1] * self.feat[2] if pool == "flatten" else cin
        self.fc1 = nn.Linear(flat, fc)
        self.out = nn.Linear(fc, len(OUTPUTS))

    def forward(self, x):
        n = len(self.convs)
        for i, (c, b) in enumerate(zip(self.convs, self.bns)):
            x = F.relu(b(c(x)))
            if i < n - 1:
                x = F.max_pool2d(x, 2)
        x = x.mean(dim=(2, 3)) if self.cfg["pool"] == "gap" else x.flatten(1)
        return self.out(F.relu(self.fc1(x)))

    def multiply_adds(self):
        h, w, cin, macs = self.cfg["h"], self.cfg["w"], 1, 0
        for i, c in enumerate(self.cfg["widths"]):
            macs += h * w * 9 * cin * c
            cin = c
            if i < len(self.cfg["widths"]) - 1:
                h, w = h // 2, w // 2
        return macs + self.fc1.in_features * self.fc1.out_features + self.out.in_features * self.out.out_features


def standardise(x):
    """x: (N,1,H,W) in [0,1]; as the C++ crop's Standardise: (x - mean) / (sd + 1/255)."""
    m = x.mean(dim=(1, 2, 3), keepdim=True)
    s = x.std(dim=(1, 2, 3), keepdim=True, unbiased=False)
    return (x - m) / (s + 1.0 / 255.0)


def decode(out):
    out = out.detach().numpy() if torch.is_tensor(out) else out
    return dict(p_smile=1.0 / (1.0 + np.exp(out[:, 0] - out[:, 1])), smile=(out[:, 1] > out[:, 0]).astype(int),
                yaw=out[:, 2] * ANGLE_SCALE, pitch=out[:, 3] * ANGLE_SCALE, pose=out[:, 4:7].argmax(1))


def folded_layers(model):
    """The network as rapport's layer list, batch norm folded into the convolutions."""
    model = model.eval()
    layers = []
    n = len(model.convs)
    for i, (c, b) in enumerate(zip(model.convs, model.bns)):
        s = (b.weight / torch.sqrt(b.running_var + b.eps)).detach()
        layers.append(dict(type="conv3x3", inp=c.in_channels, out=c.out_channels, relu=1,
                           weights=(c.weight.detach() * s[:, None, None, None]).numpy(),
                           bias=(b.bias - b.running_mean * s).detach().numpy()))
        if i < n - 1:
            layers.append(dict(type="maxpool2"))
    layers.append(dict(type="gap" if model.cfg["pool"] == "gap" else "flatten"))
    for lin, relu in ((model.fc1, 1), (model.out, 0)):
        layers.append(dict(type="linear", inp=lin.in_features, out=lin.out_features, relu=relu,
                           weights=lin.weight.detach().numpy(), bias=lin.bias.detach().numpy()))
    return layers
