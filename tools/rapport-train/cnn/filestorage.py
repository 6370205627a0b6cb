"""Writes OpenCV FileStorage YAML (what cv::FileStorage reads) without OpenCV."""
import numpy as np


def _matrix(a, indent):
    a = np.ascontiguousarray(a, dtype=np.float32).reshape(1, -1)
    pad = " " * indent
    data = ", ".join("%.9g" % v for v in a[0])
    return "!!opencv-matrix\n%srows: 1\n%scols: %d\n%sdt: f\n%sdata: [ %s ]\n" % (pad, pad, a.shape[1], pad, pad, data)


def _value(v, indent):
    if isinstance(v, np.ndarray):
        return _matrix(v, indent)
    if isinstance(v, bool):
        return "%d\n" % int(v)
    if isinstance(v, (int, np.integer)):
        return "%d\n" % v
    if isinstance(v, (float, np.floating)):
        return "%.9g\n" % v
    s = str(v).replace("\\", "\\\\").replace('"', '\\"')
    return '"%s"\n' % s


def _mapping(d, indent):
    out = ""
    pad = " " * indent
    for k, v in d.items():
        if isinstance(v, dict):
            out += "%s%s:\n%s" % (pad, k, _mapping(v, indent + 3))
        elif isinstance(v, list):
            out += "%s%s:\n" % (pad, k)
            for item in v:
                out += "%s   -\n%s" % (pad, _mapping(item, indent + 6))
        else:
            out += "%s%s: %s" % (pad, k, _value(v, indent + 3))
    return out


def write(path, d):
    with open(path, "w") as f:
        f.write("%YAML:1.0\n---\n" + _mapping(d, 0))


def read_crop(path):
    """The crop mapping of rapport-train's crops.yml (simple 'key: value' lines)."""
    crop, inside = {}, False
    for line in open(path):
        if line.startswith("crop:"):
            inside = True
        elif inside and line.startswith("   "):
            k, v = line.strip().split(":", 1)
            v = v.strip()
            crop[k] = int(v) if k in ("width", "height") else (v if k == "normalisation" else float(v))
        elif inside:
            break
    return crop
