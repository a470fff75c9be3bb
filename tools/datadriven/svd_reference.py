#!/usr/bin/env python3
"""Independent singular values of the data-driven model's matrix, with numpy.

For the first N materials of ../shared/data/merl-fits/materials.jsonl (N = 12 by default: the
whole 100-material matrix, 100 x 3.3 million, is heavy for a plain numpy SVD and the test has
to build its side in seconds), this script

1. tabulates each material with `brdfkit tabulate` (the release binary) into a temporary folder,
2. reads the MERL .binary tables with numpy (value = stored x scale; negative = missing),
3. keeps the bins valid (all three channels non-negative) in every table, bin-major with the
   channels fastest,
4. applies each mapping in float64, independently of the Rust code:
     log:     x = ln(rho + 0.001)
     nielsen: x = ln((rho c + 0.001) / (rho_med c + 0.001)), c = clamp(cos th_i cos th_o, 0.01, 1)
              at the bin centre (computed here from the half/difference angles), rho_med the
              per-column median (numpy's: the mean of the two middle values for even N),
5. mean-centres the columns and takes the SVD with numpy.linalg.svd (LAPACK, not the Gram
   matrix), and writes the singular values to
   crates/brdfkit-datadriven/tests/data/svd_reference.json.

Run from the repository root after `cargo build --release -p brdfkit-cli`:

    python3 tools/datadriven/svd_reference.py [--count 12]

The test crates/brdfkit-datadriven/tests/svd_reference.rs builds the same database through the
library and compares its singular values to these to 1e-4 relative.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

RES = (90, 90, 180)
SCALE = np.array([1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0])
EPS = 0.001


def read_merl(path):
    with open(path, "rb") as f:
        dims = np.frombuffer(f.read(12), dtype="<i4")
        assert tuple(dims) == RES, (path, dims)
        n = int(np.prod(dims))
        vals = np.frombuffer(f.read(), dtype="<f8")
    assert vals.size == 3 * n, path
    vals = vals.reshape(3, n).T.copy()  # bins x channels
    missing = vals < 0
    return vals * SCALE, missing


def cos_weights():
    """clamp(cos theta_i cos theta_o, 0.01, 1) at every bin centre (flattened theta_h, theta_d, phi_d)."""
    th = ((np.arange(RES[0]) + 0.5) / RES[0]) ** 2 * np.pi / 2  # square-root index mapping
    td = (np.arange(RES[1]) + 0.5) / RES[1] * np.pi / 2
    pd = (np.arange(RES[2]) + 0.5) / RES[2] * np.pi
    TH, TD, PD = np.meshgrid(th, td, pd, indexing="ij")
    # The difference vector, rotated by theta_h about y back into the local frame (phi_h = 0).
    dx, dy, dz = np.sin(TD) * np.cos(PD), np.sin(TD) * np.sin(PD), np.cos(TD)
    ch, sh = np.cos(TH), np.sin(TH)
    wi = np.stack([dx * ch + dz * sh, dy, dz * ch - dx * sh], -1)
    h = np.stack([sh, np.zeros_like(sh), ch], -1)
    wo = 2 * (wi * h).sum(-1, keepdims=True) * h - wi
    c = np.clip(wi[..., 2], 0, None) * np.clip(wo[..., 2], 0, None)
    return np.clip(c, 0.01, 1.0).reshape(-1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=12)
    ap.add_argument("--materials", default="../shared/data/merl-fits/materials.jsonl")
    ap.add_argument("--brdfkit", default="target/release/brdfkit")
    ap.add_argument("--out", default="crates/brdfkit-datadriven/tests/data/svd_reference.json")
    a = ap.parse_args()
    lines = [json.loads(l) for l in open(a.materials) if l.strip()][: a.count]
    names = [l["name"] for l in lines]
    with tempfile.TemporaryDirectory() as tmp:
        tables = []
        for l in lines:
            path = os.path.join(tmp, l["name"] + ".binary")
            subprocess.run([a.brdfkit, "tabulate", json.dumps(l["material"]), "--out", path, "--quiet"],
                           check=True, stdout=subprocess.DEVNULL)
            tables.append(read_merl(path))
            print("tabulated", l["name"], file=sys.stderr)
    valid = ~np.any(np.stack([m.any(axis=1) for _, m in tables]), axis=0)
    rho = np.stack([v[valid].reshape(-1) for v, _ in tables])  # N x (3 x bins), channels fastest
    c = np.repeat(cos_weights()[valid], 3)
    out = {"materials": names, "bins_used": int(valid.sum()), "mappings": {}}
    for mapping in ("log", "nielsen"):
        if mapping == "log":
            x = np.log(rho + EPS)
        else:
            med = np.median(rho, axis=0)
            x = np.log((rho * c + EPS) / (med * c + EPS))
        x = x - x.mean(axis=0)
        s = np.linalg.svd(x, full_matrices=False, compute_uv=False)
        out["mappings"][mapping] = [float(v) for v in s[: len(names) - 1]]
        print(mapping, s[:4], file=sys.stderr)
    with open(a.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print("wrote", a.out, file=sys.stderr)


if __name__ == "__main__":
    main()
