"""Shared fixtures: the `brdfkit` command line (the Rust path the Python results are compared
against), random directions, and the gallery materials."""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cli() -> str:
    exe = os.environ.get("BRDFKIT_BIN") or str(ROOT / "target" / "release" / "brdfkit")
    if not os.path.exists(exe):
        exe = shutil.which("brdfkit") or exe
    if not os.path.exists(exe):
        # Not a skip: these tests compare against the command line and must not pass without it.
        raise RuntimeError(
            f"the brdfkit command line is needed at {exe} (cargo build --release -p brdfkit-cli, or set BRDFKIT_BIN)"
        )
    return exe


@pytest.fixture(scope="session")
def cli():
    exe = _cli()

    def run(*args, stdin=None, check=True):
        p = subprocess.run([exe, *args], input=stdin, capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"brdfkit {' '.join(args)} failed ({p.returncode}): {p.stderr}")
        return p

    return run


def directions(rng, n, lower=False):
    """n unit directions, uniform on the upper hemisphere (or the sphere with lower)."""
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    if not lower:
        v[:, 2] = np.abs(v[:, 2])
    return v


GGX_GOLD = {
    "type": "microfacet",
    "distribution": {"type": "ggx", "alpha": 0.2},
    "fresnel": {"type": "conductor", "material": "Au"},
}

# Materials the comparisons run over: one of each kind of lobe and a mix.
MATERIALS = {
    "lambertian": {"type": "lambertian", "reflectance": [0.8, 0.6, 0.4]},
    "ggx-gold": GGX_GOLD,
    "ggx-aniso": {
        "type": "microfacet",
        "distribution": {"type": "ggx", "alpha_x": 0.1, "alpha_y": 0.4},
        "fresnel": {"type": "conductor", "material": "Ag"},
        "masking": "smith-correlated",
    },
    "rough-glass": {"type": "rough-dielectric", "eta": 1.5, "distribution": {"type": "ggx", "alpha": 0.2}},
    "phong": {"type": "phong", "diffuse": [0.5, 0.2, 0.1], "specular": 0.3, "exponent": 40, "normalized": True},
    "oren-nayar": {"type": "oren-nayar", "reflectance": 0.8, "sigma": 20},
    "mix": {
        "type": "mix",
        "components": [
            {"weight": 0.7, "bsdf": {"type": "lambertian", "reflectance": [0.1, 0.3, 0.6]}},
            {
                "weight": 0.3,
                "bsdf": {
                    "type": "microfacet",
                    "distribution": {"type": "ggx", "alpha": 0.1},
                    "fresnel": {"type": "dielectric", "eta": 1.5},
                },
            },
        ],
    },
}
