#!/usr/bin/env python3
"""Mitsuba 3 reference values for brdfkit's BSDF tests.

What it produces
----------------
``crates/brdfkit/tests/data/mitsuba_reference.json`` (path relative to the
repository root; override with ``--out``).  For a fixed list of materials it
stores, per direction pair (wo, wi), the BSDF value ``f`` (RGB, cosine factor
EXCLUDED) and the solid-angle pdf of sampling ``wi`` given ``wo``, both
computed by Mitsuba 3 (``scalar_rgb`` variant, i.e. float32 arithmetic).  It
also stores tables of Mitsuba's dielectric and conductor Fresnel terms.

Conventions (brdfkit): local frame with z = normal and x = tangent (alpha_x
is Mitsuba's alpha_u); ``wo`` points to the viewer, ``wi`` to the light, both
away from the surface.  Mitsuba's ``si.wi`` is brdfkit's ``wo`` and the ``wo``
argument of ``BSDF.eval`` / ``BSDF.pdf`` is brdfkit's ``wi``, so

    f_brdfkit(wo, wi)   = bsdf.eval(ctx, si(wi=wo), wo=wi) / |wi.z|
    pdf_brdfkit(wo, wi) = bsdf.pdf(ctx, si(wi=wo), wo=wi)

with ``ctx = mi.BSDFContext()`` (TransportMode.Radiance, all lobes).

Before writing, the script runs self-checks and prints them:
  * Mitsuba's Beckmann ``MicrofacetDistribution.smith_g1`` against the
    Walter et al. 2007 rational approximation (and against the exact erf form);
  * every recorded ``f`` / ``pdf`` against an independent float64 numpy model
    of the brdfkit formulas (with Mitsuba's G1 for Beckmann);
  * rough-dielectric conventions: which side is "inside", eta for wo inside,
    whether transmission carries the radiance 1/eta^2 factor, reciprocity.

How to run
----------
    pip install mitsuba numpy        # tested with mitsuba 3.9.1
    python3 tools/mitsuba/reference.py [--out PATH] [--seed N] [--check-only]

(The scalar_rgb variant does not need LLVM.)
"""

import argparse
import json
import math
import os
import sys

import numpy as np
import mitsuba as mi

VARIANT = "scalar_rgb"
mi.set_variant(VARIANT)
import drjit as dr  # noqa: E402  (must come after set_variant for the aliases)

REPO_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_OUT = os.path.join(REPO_ROOT, "crates", "brdfkit", "tests", "data",
                           "mitsuba_reference.json")
DEFAULT_SEED = 20240613

GOLD = {"eta": [0.143, 0.374, 1.442], "k": [3.983, 2.385, 1.603]}
COPPER = {"eta": [0.200, 0.924, 1.102], "k": [3.912, 2.452, 2.142]}

MIN_COS = 0.02          # no direction closer to the horizon than this
MAX_ZERO_FRACTION = 0.15  # at most this share of a case's samples may be f == 0


# --------------------------------------------------------------------------
# Small vector helpers (numpy, float64)
# --------------------------------------------------------------------------

def normalize(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def dot(a, b):
    return np.sum(a * b, axis=-1)


def from_cos_phi(cos_t, phi):
    cos_t = np.asarray(cos_t, dtype=np.float64)
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t * cos_t))
    return np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=-1)


def to_f32_exact(v):
    """Round a direction to float32 (what Mitsuba sees) and return it as float64."""
    return np.asarray(v, dtype=np.float32).astype(np.float64)


# --------------------------------------------------------------------------
# Direction-pair generation
# --------------------------------------------------------------------------

class PairGenerator:
    """Generates (wo, wi) pairs; every direction has |cos theta| >= MIN_COS."""

    def __init__(self, rng, alpha_x, alpha_y):
        self.rng = rng
        self.ax = alpha_x
        self.ay = alpha_y

    def phi(self, n):
        return self.rng.uniform(0.0, 2.0 * math.pi, n)

    def cos_range(self, n, lo, hi):
        return self.rng.uniform(lo, hi, n)

    def uniform(self, n):
        """Uniform on the upper hemisphere (restricted to cos >= MIN_COS)."""
        return from_cos_phi(self.cos_range(n, MIN_COS, 1.0), self.phi(n))

    def near_normal(self, n):
        return from_cos_phi(self.cos_range(n, 0.995, 1.0), self.phi(n))

    def grazing(self, n):
        return from_cos_phi(self.cos_range(n, 0.02, 0.05), self.phi(n))

    def signs(self, n):
        return np.where(self.rng.uniform(size=n) < 0.5, -1.0, 1.0)

    def flip(self, v, s):
        v = v.copy()
        v[:, 2] *= s
        return v

    def microfacet_normal(self, spread=1.0):
        """A normal roughly distributed like a Beckmann lobe of the material."""
        sx = self.ax * spread * self.rng.standard_normal() / math.sqrt(2.0)
        sy = self.ay * spread * self.rng.standard_normal() / math.sqrt(2.0)
        return normalize(np.array([-sx, -sy, 1.0]))

    def near_specular_reflection(self, n, two_sided=False):
        """wo random, wi = wo mirrored about a microfacet normal (same side)."""
        out = []
        while len(out) < n:
            wo = self.uniform(1)[0]
            if self.rng.uniform() < 0.15:
                wo = self.grazing(1)[0]
            m = self.microfacet_normal(spread=self.rng.choice([0.5, 1.0, 2.0]))
            wi = 2.0 * dot(wo, m) * m - wo
            if wi[2] < MIN_COS:
                continue
            if two_sided and self.rng.uniform() < 0.5:
                wo, wi = wo * [1, 1, -1], wi * [1, 1, -1]
            out.append((wo, wi))
        return out

    def near_specular_refraction(self, n, eta):
        """wo on a random side, wi = wo refracted through a microfacet normal."""
        out = []
        while len(out) < n:
            side = 1.0 if self.rng.uniform() < 0.5 else -1.0
            wo = self.uniform(1)[0]
            if self.rng.uniform() < 0.15:
                wo = self.grazing(1)[0]
            wo = wo * [1, 1, side]
            m = self.microfacet_normal(spread=self.rng.choice([0.5, 1.0, 2.0]))
            m_side = m * np.sign(dot(wo, m))          # normal on wo's side
            ratio = 1.0 / eta if side > 0 else eta    # n(wo side) / n(other)
            c = dot(wo, m_side)
            sin2_t = ratio * ratio * (1.0 - c * c)
            if sin2_t >= 1.0:
                continue                              # total internal reflection
            wi = -ratio * wo + (ratio * c - math.sqrt(1.0 - sin2_t)) * m_side
            wi = normalize(wi)
            if wi[2] * wo[2] >= 0.0 or abs(wi[2]) < MIN_COS:
                continue
            out.append((wo, wi))
        return out

    def pairs(self, nwo, nwi):
        return list(zip(nwo, nwi))

    def reflection_set(self):
        """Pairs for one-sided BRDFs: both directions in the upper hemisphere."""
        p = []
        up = np.array([0.0, 0.0, 1.0])
        p += [(up, up)]
        p += self.pairs([up] * 4, self.uniform(4))
        p += self.pairs(self.near_normal(10), self.uniform(10))
        p += self.pairs(self.uniform(10), self.near_normal(10))
        p += self.pairs(self.near_normal(4), self.near_normal(4))
        p += self.pairs(self.grazing(12), self.uniform(12))
        p += self.pairs(self.uniform(12), self.grazing(12))
        p += self.pairs(self.grazing(8), self.grazing(8))
        # both grazing, roughly opposite azimuth (close to the mirror direction)
        go = self.grazing(6)
        gi = go * [-1, -1, 1]
        gi[:, :2] += self.rng.normal(0.0, 0.02, (6, 2))
        gi = from_cos_phi(self.cos_range(6, 0.02, 0.05),
                          np.arctan2(gi[:, 1], gi[:, 0]))
        p += self.pairs(go, gi)
        p += self.pairs(self.uniform(70), self.uniform(70))
        p += self.near_specular_reflection(70)
        return p

    def dielectric_set(self, eta):
        """Pairs for rough dielectrics: wo and wi on both sides."""
        p = []
        up = np.array([0.0, 0.0, 1.0])
        for s_o in (1.0, -1.0):
            for s_i in (1.0, -1.0):
                p.append((up * s_o, up * s_i))
                p += self.pairs([up * s_o] * 2, self.flip(self.uniform(2), s_i))
        p += self.pairs(self.flip(self.near_normal(10), self.signs(10)),
                        self.flip(self.uniform(10), self.signs(10)))
        p += self.pairs(self.flip(self.uniform(10), self.signs(10)),
                        self.flip(self.near_normal(10), self.signs(10)))
        p += self.pairs(self.flip(self.grazing(12), self.signs(12)),
                        self.flip(self.uniform(12), self.signs(12)))
        p += self.pairs(self.flip(self.uniform(12), self.signs(12)),
                        self.flip(self.grazing(12), self.signs(12)))
        p += self.pairs(self.flip(self.grazing(8), self.signs(8)),
                        self.flip(self.grazing(8), self.signs(8)))
        for s_o in (1.0, -1.0):
            for s_i in (1.0, -1.0):
                p += self.pairs(self.flip(self.uniform(25), np.full(25, s_o)),
                                self.flip(self.uniform(25), np.full(25, s_i)))
        p += self.near_specular_reflection(40, two_sided=True)
        p += self.near_specular_refraction(70, eta)
        return p


# --------------------------------------------------------------------------
# Mitsuba evaluation
# --------------------------------------------------------------------------

def mitsuba_eval(bsdf, wo, wi, mode=None):
    """(f, pdf) in brdfkit convention, from Mitsuba's eval/pdf (float32 inside)."""
    ctx = mi.BSDFContext() if mode is None else mi.BSDFContext(mode)
    si = dr.zeros(mi.SurfaceInteraction3f)
    si.sh_frame = mi.Frame3f(mi.Vector3f(0.0, 0.0, 1.0))
    si.wi = mi.Vector3f(*[float(x) for x in wo])
    mwo = mi.Vector3f(*[float(x) for x in wi])
    value = bsdf.eval(ctx, si, mwo)
    pdf = bsdf.pdf(ctx, si, mwo)
    cos_i = abs(float(mwo.z))
    f = [float(value[c]) / cos_i for c in range(3)]
    return f, float(pdf)


# --------------------------------------------------------------------------
# Independent float64 model of the brdfkit formulas (for the self-check)
# --------------------------------------------------------------------------

def np_erf(x):
    return np.vectorize(math.erf)(x)


def model_D(kind, ax, ay, m):
    cz2 = m[..., 2] ** 2
    t = (m[..., 0] / ax) ** 2 + (m[..., 1] / ay) ** 2
    if kind == "ggx":
        return 1.0 / (math.pi * ax * ay * (t + cz2) ** 2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return np.exp(-t / cz2) / (math.pi * ax * ay * cz2 * cz2)


def beckmann_g1_rational(a):
    a = np.asarray(a, dtype=np.float64)
    r = (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a)
    return np.where(a >= 1.6, 1.0, r)


def beckmann_g1_exact(a):
    a = np.asarray(a, dtype=np.float64)
    lam = 0.5 * (np_erf(a) - 1.0) + np.exp(-a * a) / (2.0 * a * math.sqrt(math.pi))
    return 1.0 / (1.0 + lam)


def model_G1(kind, ax, ay, v, m, beckmann_form="walter-rational"):
    """Smith G1 with anisotropic alpha; zero when v sees the back of m."""
    xy = (ax * v[..., 0]) ** 2 + (ay * v[..., 1]) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        tan2 = xy / v[..., 2] ** 2            # (alpha(phi) tan theta)^2
        if kind == "ggx":
            g = 2.0 / (1.0 + np.sqrt(1.0 + tan2))
        else:
            a = 1.0 / np.sqrt(tan2)
            g = (beckmann_g1_rational(a) if beckmann_form == "walter-rational"
                 else beckmann_g1_exact(a))
    g = np.where(xy == 0.0, 1.0, g)
    return np.where(dot(v, m) * v[..., 2] <= 0.0, 0.0, g)


def model_fresnel_dielectric(cos_i, eta):
    """brdfkit/Mitsuba convention: eta = n_in/n_out, cos_i < 0 means inside."""
    cos_i = np.asarray(cos_i, dtype=np.float64)
    eta = np.where(cos_i >= 0.0, eta, 1.0 / eta)
    c = np.abs(cos_i)
    sin2_t = (1.0 - c * c) / (eta * eta)
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin2_t))
    with np.errstate(divide="ignore", invalid="ignore"):
        rs = (c - eta * cos_t) / (c + eta * cos_t)
        rp = (eta * c - cos_t) / (eta * c + cos_t)
    return np.where(sin2_t >= 1.0, 1.0, 0.5 * (rs * rs + rp * rp))


def model_fresnel_conductor(cos_i, eta, k):
    c = np.asarray(cos_i, dtype=np.float64)
    n2 = (np.asarray(eta) + 1j * np.asarray(k)) ** 2
    t = np.sqrt(n2 - (1.0 - c * c))
    rs = (c - t) / (c + t)
    rp = (n2 * c - t) / (n2 * c + t)
    return 0.5 * (np.abs(rs) ** 2 + np.abs(rp) ** 2)


def model_eval(material, wo, wi, beckmann_form="walter-rational", radiance=True):
    """Returns (f[n,3], pdf[n]) for arrays of directions, brdfkit convention."""
    co, ci = wo[:, 2], wi[:, 2]
    t = material["type"]
    if t == "lambertian":
        ok = (co > 0) & (ci > 0)
        f = np.where(ok[:, None], np.array(material["reflectance"]) / math.pi, 0.0)
        return f, np.where(ok, ci / math.pi, 0.0)

    d = material["distribution"]
    kind = d["type"]
    ax = d.get("alpha", d.get("alpha_x"))
    ay = d.get("alpha", d.get("alpha_y"))
    G1 = lambda v, m: model_G1(kind, ax, ay, v, m, beckmann_form)  # noqa: E731

    if t == "microfacet":
        ok = (co > 0) & (ci > 0)
        h = normalize(wo + wi)
        D = model_D(kind, ax, ay, h)
        G = G1(wo, h) * G1(wi, h)
        fr = material["fresnel"]
        F = np.stack([model_fresnel_conductor(dot(wo, h), fr["eta"][c], fr["k"][c])
                      for c in range(3)], axis=-1)
        f = F * (D * G / (4.0 * co * ci))[:, None]
        pdf = G1(wo, h) * dot(wo, h) * D / co / (4.0 * dot(wi, h))
        return np.where(ok[:, None], f, 0.0), np.where(ok, pdf, 0.0)

    assert t == "rough-dielectric"
    eta = material["eta"]
    reflect = co * ci > 0
    eta_rel = np.where(co > 0, eta, 1.0 / eta)           # n(wi side)/n(wo side) for T
    h = normalize(wo + wi * np.where(reflect, 1.0, eta_rel)[:, None])
    h = h * np.sign(h[:, 2])[:, None]
    D = model_D(kind, ax, ay, h)
    G = G1(wo, h) * G1(wi, h)
    F = model_fresnel_dielectric(dot(wo, h), eta)
    ho, hi = dot(wo, h), dot(wi, h)
    denom = ho + eta_rel * hi
    f_r = F * D * G / (4.0 * np.abs(co) * np.abs(ci))
    f_t = ((1.0 - F) * D * G * np.abs(ho * hi) / (np.abs(co) * np.abs(ci) * denom ** 2))
    if not radiance:
        f_t = f_t * eta_rel ** 2
    f = np.where(reflect, f_r, f_t)
    # pdf: visible normals of wo (flipped to the upper side), Fresnel lobe choice
    wo_up = wo * np.sign(co)[:, None]
    ok = (ho * co > 0) & (hi * ci > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        pdf_m = G1(wo_up, h) * np.abs(dot(wo_up, h)) * D / np.abs(co)
        jac = np.where(reflect, 1.0 / (4.0 * np.abs(hi)),
                       eta_rel ** 2 * np.abs(hi) / denom ** 2)
        pdf = pdf_m * np.where(reflect, F, 1.0 - F) * jac
    pdf = np.where(ok, pdf, 0.0)
    return np.repeat(f[:, None], 3, axis=1), pdf


# --------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------

def rgb(v):
    return {"type": "rgb", "value": list(v)}


def distribution_json(kind, ax, ay):
    if ax == ay:
        return {"type": kind, "alpha": ax}
    return {"type": kind, "alpha_x": ax, "alpha_y": ay}


def mitsuba_alpha(ax, ay):
    return {"alpha": ax} if ax == ay else {"alpha_u": ax, "alpha_v": ay}


def conductor_case(name, kind, ax, ay, metal):
    material = {"type": "microfacet", "reflectance": 1,
                "distribution": distribution_json(kind, ax, ay),
                "fresnel": {"type": "conductor", "eta": metal["eta"], "k": metal["k"]},
                "masking": "smith"}
    plugin = {"type": "roughconductor", "distribution": kind, **mitsuba_alpha(ax, ay),
              "eta": rgb(metal["eta"]), "k": rgb(metal["k"]),
              "specular_reflectance": 1.0, "sample_visible": True}
    return name, material, plugin, (ax, ay)


def dielectric_case(name, kind, ax, ay, eta):
    material = {"type": "rough-dielectric", "eta": eta,
                "distribution": distribution_json(kind, ax, ay)}
    plugin = {"type": "roughdielectric", "distribution": kind, **mitsuba_alpha(ax, ay),
              "int_ior": eta, "ext_ior": 1.0, "specular_reflectance": 1.0,
              "specular_transmittance": 1.0, "sample_visible": True}
    return name, material, plugin, (ax, ay)


def case_list():
    lam = ("lambertian-0.2-0.5-0.8",
           {"type": "lambertian", "reflectance": [0.2, 0.5, 0.8]},
           {"type": "diffuse", "reflectance": rgb([0.2, 0.5, 0.8])},
           (0.3, 0.3))  # alphas only shape the near-specular pairs here
    return [
        lam,
        conductor_case("ggx-iso-au-0.1", "ggx", 0.1, 0.1, GOLD),
        conductor_case("ggx-iso-au-0.5", "ggx", 0.5, 0.5, GOLD),
        conductor_case("ggx-iso-cu-0.1", "ggx", 0.1, 0.1, COPPER),
        conductor_case("ggx-iso-cu-0.5", "ggx", 0.5, 0.5, COPPER),
        conductor_case("ggx-aniso-au-0.1-0.4", "ggx", 0.1, 0.4, GOLD),
        conductor_case("ggx-aniso-cu-0.5-0.15", "ggx", 0.5, 0.15, COPPER),
        conductor_case("beckmann-iso-au-0.2", "beckmann", 0.2, 0.2, GOLD),
        conductor_case("beckmann-iso-cu-0.6", "beckmann", 0.6, 0.6, COPPER),
        conductor_case("beckmann-aniso-au-0.3-0.1", "beckmann", 0.3, 0.1, GOLD),
        dielectric_case("dielectric-ggx-0.2-eta-1.5", "ggx", 0.2, 0.2, 1.5),
        dielectric_case("dielectric-ggx-0.5-eta-1.33", "ggx", 0.5, 0.5, 1.33),
        dielectric_case("dielectric-ggx-aniso-0.1-0.3-eta-1.5", "ggx", 0.1, 0.3, 1.5),
        dielectric_case("dielectric-beckmann-0.3-eta-1.5", "beckmann", 0.3, 0.3, 1.5),
        dielectric_case("dielectric-ggx-0.3-eta-0.8", "ggx", 0.3, 0.3, 0.8),
    ]


def build_case(rng, name, material, plugin, alphas):
    bsdf = mi.load_dict(plugin)
    gen = PairGenerator(rng, *alphas)
    if material["type"] == "rough-dielectric":
        pairs = gen.dielectric_set(material["eta"])
    else:
        pairs = gen.reflection_set()

    samples, zeros = [], []
    for wo, wi in pairs:
        wo = to_f32_exact(normalize(wo)) + 0.0   # "+ 0.0" turns -0.0 into 0.0
        wi = to_f32_exact(normalize(wi)) + 0.0
        f, pdf = mitsuba_eval(bsdf, wo, wi)
        s = {"wo": wo.tolist(), "wi": wi.tolist(), "f": f, "pdf": pdf}
        (zeros if max(f) == 0.0 else samples).append(s)
    # Keep some exact zeros (they test the support), but not too many.
    max_zeros = int(MAX_ZERO_FRACTION * (len(samples) + len(zeros)))
    kept_zeros = zeros[:max_zeros]
    all_samples = samples + kept_zeros
    g1 = "walter-rational" if material.get("distribution", {}).get("type") == "beckmann" else None
    # A second, float64 evaluation of the same formulas (numpy, independent of both Mitsuba
    # and brdfkit), to tell float32 rounding in the reference from real disagreements.
    fm, pm = model_eval(material, np.array([x["wo"] for x in all_samples]), np.array([x["wi"] for x in all_samples]))
    for x, fv, pv in zip(all_samples, fm, pm):
        x["f_f64"] = [float(v) for v in fv]
        x["pdf_f64"] = float(pv)
    case = {"name": name, "material": material, "mitsuba": plugin,
            "beckmann_g1": g1, "samples": all_samples}
    return case, bsdf, len(zeros) - len(kept_zeros)


# --------------------------------------------------------------------------
# Fresnel tables
# --------------------------------------------------------------------------

def f32(x):
    return float(np.float32(x))


def fresnel_tables():
    cosines = sorted(set([f32(c) for c in
                          list(np.linspace(-1.0, 1.0, 41))
                          + [-0.999, -0.95, -0.75, -0.6, -0.3, -0.05, -0.02, -0.01,
                             0.01, 0.02, 0.05, 0.3, 0.6, 0.75, 0.95, 0.999]]))
    diel = []
    for eta in [1.5, 1.33, 0.8, 1.0 / 1.5, 2.4, 1.0]:
        for c in cosines:
            # Skip ill-conditioned inputs: within 1e-3 of the critical angle
            # (F has an infinite slope there, float32 vs float64 differ by ~1e-3)
            # and grazing incidence on an index-matched interface (0/0).
            eta_side = eta if c >= 0 else 1.0 / eta
            sin2_t = (1.0 - c * c) / (eta_side * eta_side)
            if abs(sin2_t - 1.0) < 1e-3:
                continue
            F = mi.fresnel(c, f32(eta))[0]
            diel.append({"cos_theta_i": c, "eta": f32(eta), "F": float(F)})

    cond_cos = [f32(c) for c in list(np.linspace(0.05, 1.0, 20)) + [0.0, 0.01, 0.02]]
    cond = []
    pairs = [(GOLD["eta"][c], GOLD["k"][c]) for c in range(3)]
    pairs += [(COPPER["eta"][c], COPPER["k"][c]) for c in range(3)]
    pairs += [(1.5, 0.0), (0.2, 3.0), (2.0, 1.0), (1.0, 0.5)]
    for eta, k in pairs:
        for c in sorted(cond_cos):
            F = mi.fresnel_conductor(c, dr.scalar.Complex2f(f32(eta), f32(k)))
            cond.append({"cos_theta_i": c, "eta": f32(eta), "k": f32(k), "F": float(F)})
    return diel, cond


# --------------------------------------------------------------------------
# Self-checks
# --------------------------------------------------------------------------

def check_beckmann_g1(rng):
    """Mitsuba's Beckmann smith_g1 vs the Walter rational formula and exact erf."""
    print("== Beckmann G1 check (Mitsuba MicrofacetDistribution.smith_g1) ==")
    worst_rational = 0.0
    worst_exact = 0.0
    for ax, ay in [(0.05, 0.05), (0.2, 0.2), (0.6, 0.6), (1.0, 1.0), (0.3, 0.1), (0.1, 0.5)]:
        distr = mi.MicrofacetDistribution(mi.MicrofacetType.Beckmann, ax, ay, True)
        n = 2000
        v = from_cos_phi(np.concatenate([rng.uniform(0.001, 1.0, n - 200),
                                         rng.uniform(0.001, 0.05, 200)]),
                         rng.uniform(0, 2 * math.pi, n))
        v = to_f32_exact(v)
        m = np.array([0.0, 0.0, 1.0])
        got = np.array([distr.smith_g1(mi.Vector3f(*map(float, x)), mi.Vector3f(0, 0, 1))
                        for x in v])
        rat = model_G1("beckmann", ax, ay, v, m, "walter-rational")
        ex = model_G1("beckmann", ax, ay, v, m, "exact")
        dr_ = np.max(np.abs(got - rat))
        de = np.max(np.abs(got - ex))
        worst_rational = max(worst_rational, dr_)
        worst_exact = max(worst_exact, de)
        print(f"  alpha=({ax},{ay}): max|mitsuba - walter_rational| = {dr_:.3e}   "
              f"max|mitsuba - exact_erf| = {de:.3e}")
    print(f"  => max deviation from Walter rational: {worst_rational:.3e} "
          f"(float32 rounding level); from exact erf form: {worst_exact:.3e}")
    return worst_rational, worst_exact


def rel_dev(a, b, floor):
    return np.abs(a - b) / np.maximum(np.abs(b), floor)


def check_case_against_model(case):
    s = case["samples"]
    wo = np.array([x["wo"] for x in s])
    wi = np.array([x["wi"] for x in s])
    f = np.array([x["f"] for x in s])
    pdf = np.array([x["pdf"] for x in s])
    fm, pm = model_eval(case["material"], wo, wi)
    # relative deviation; values far below the case's peak get an absolute floor
    df = rel_dev(f, fm, 1e-6 * np.max(np.abs(fm)) + 1e-30)
    dp = rel_dev(pdf, pm, 1e-6 * np.max(np.abs(pm)) + 1e-30)
    # support mismatch: one side exactly zero while the other is not negligible
    negligible = 1e-12 * np.max(np.abs(fm))
    fz, mz = f.max(axis=1), fm.max(axis=1)
    zero_mismatch = int(np.sum(((fz == 0.0) & (mz > negligible)) | ((mz == 0.0) & (fz > negligible))))
    return float(np.max(df)), float(np.percentile(df, 99)), float(np.max(dp)), zero_mismatch


def check_one_sided(case, bsdf, rng):
    """Number of non-zero f or pdf values when wo and/or wi is below the surface."""
    gen = PairGenerator(rng, 0.3, 0.3)
    nonzero = 0
    for s_o, s_i in [(1, -1), (-1, 1), (-1, -1)]:
        for wo, wi in zip(gen.flip(gen.uniform(20), np.full(20, s_o)),
                          gen.flip(gen.uniform(20), np.full(20, s_i))):
            f, pdf = mitsuba_eval(bsdf, to_f32_exact(wo), to_f32_exact(wi))
            nonzero += int(max(f) != 0.0 or pdf != 0.0)
    return nonzero


def check_dielectric_conventions(case, bsdf):
    """Numerical facts about Mitsuba's roughdielectric (printed)."""
    mat = case["material"]
    eta = mat["eta"]
    s = case["samples"]
    wo = np.array([x["wo"] for x in s])
    wi = np.array([x["wi"] for x in s])
    f = np.array([x["f"][0] for x in s])
    trans = (wo[:, 2] * wi[:, 2] < 0) & (f > 0)
    refl = (wo[:, 2] * wi[:, 2] > 0) & (f > 0)
    out = {}

    # (a) reciprocity: f(wo,wi)/f(wi,wo) vs (n_wo_side/n_wi_side)^2
    n_side = lambda v: np.where(v[:, 2] > 0, 1.0, eta)  # noqa: E731
    swapped = np.array([mitsuba_eval(bsdf, b, a)[0][0] for a, b in zip(wo, wi)])
    ok = (swapped > 0) & (f > 1e-6 * f.max())
    ratio = f[ok] / swapped[ok]
    expect = (n_side(wo[ok]) / n_side(wi[ok])) ** 2
    t_ok = trans[ok]
    # (the swapped evaluation can sit next to the critical angle, where float32
    # Fresnel is ill-conditioned, hence the median as well as the max)
    dev_t = np.abs(ratio[t_ok] / expect[t_ok] - 1.0)
    dev_r = np.abs(ratio[~t_ok] - 1.0)
    out["recip_T"] = (float(np.median(dev_t)), float(np.max(dev_t)))
    out["recip_R"] = (float(np.median(dev_r)), float(np.max(dev_r)))

    # (b) Importance mode differs from Radiance mode exactly by eta_rel^2 on T
    imp = np.array([mitsuba_eval(bsdf, a, b, mi.TransportMode.Importance)[0][0]
                    for a, b in zip(wo[trans], wi[trans])])
    eta_rel = np.where(wo[trans][:, 2] > 0, eta, 1.0 / eta)  # n(wi side)/n(wo side)
    out["importance_over_radiance_vs_eta_rel2"] = float(
        np.max(np.abs(imp / f[trans] / eta_rel ** 2 - 1.0)))

    # (c) which model matches Mitsuba's radiance-mode transmission?
    fm_rad, _ = model_eval(mat, wo, wi, radiance=True)
    fm_imp, _ = model_eval(mat, wo, wi, radiance=False)
    big = trans & (f > 1e-6 * f.max())
    out["T_vs_walter_radiance_model"] = float(np.max(np.abs(f[big] / fm_rad[big, 0] - 1.0)))
    out["T_vs_model_with_extra_eta_rel2"] = float(np.max(np.abs(f[big] / fm_imp[big, 0] - 1.0)))

    # (d) wo inside with eta == wo outside of the mirrored interface with 1/eta
    plugin_inv = dict(case["mitsuba"])
    plugin_inv["int_ior"] = 1.0 / eta
    bsdf_inv = mi.load_dict(plugin_inv)
    inside = (wo[:, 2] < 0) & (f > 1e-6 * f.max())
    mirrored = np.array([mitsuba_eval(bsdf_inv, a * [1, 1, -1], b * [1, 1, -1])[0][0]
                         for a, b in zip(wo[inside], wi[inside])])
    out["inside_eq_mirrored_inv_eta"] = float(np.max(np.abs(mirrored / f[inside] - 1.0)))
    out["n_T"] = int(trans.sum())
    out["n_R"] = int(refl.sum())
    return out


# --------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------

NOTE = (
    "All values computed by Mitsuba 3 in the scalar_rgb variant (float32 arithmetic; "
    "expect ~1e-6..1e-4 relative agreement, worse at near-singular points). "
    "Directions were normalised in float64 and rounded to float32; the recorded "
    "wo/wi are those exact float32 values (|w| = 1 to ~1e-7). "
    "Mapping: Mitsuba si.wi = brdfkit wo (viewer), Mitsuba eval/pdf argument wo = "
    "brdfkit wi (light); si.sh_frame = identity (z = normal, x = tangent, Mitsuba "
    "alpha_u = brdfkit alpha_x). ctx = BSDFContext() = TransportMode.Radiance, all lobes. "
    "f = bsdf.eval(ctx, si, wi) / |wi.z| (cosine removed, division in float64); "
    "pdf = bsdf.pdf(ctx, si, wi) = solid-angle pdf of wi given wo, with "
    "sample_visible = true (visible-normal sampling of wo). "
    "roughconductor and diffuse are one-sided (zero unless wo.z > 0 and wi.z > 0); "
    "only upper-hemisphere pairs are stored for them. "
    "roughdielectric: Mitsuba eta = int_ior/ext_ior = brdfkit eta; wo.z < 0 means wo is "
    "inside, where Mitsuba uses relative eta 1/eta (checked: f with wo inside equals f "
    "of the z-mirrored pair on an interface with eta' = 1/eta). Reflection if "
    "wo.z*wi.z > 0 (half vector wo+wi), else transmission with half vector "
    "wo + eta_rel*wi, eta_rel = n(wi side)/n(wo side), flipped to the upper hemisphere; "
    "Fresnel uses dot(wo, m) with the dielectric convention below. In Radiance mode "
    "Mitsuba multiplies its transmission term by 1/eta_rel^2, so the stored "
    "transmission is f_t = (1-F) D G |wo.m||wi.m| / (|wo.z||wi.z| (wo.m + eta_rel wi.m)^2) "
    "(Walter et al. 2007 BTDF, radiance form), which satisfies "
    "f(wo,wi)/f(wi,wo) = (n(wo side)/n(wi side))^2. "
    "Dielectric pdf = Dvis_wo(m) * (F for reflection, 1-F for transmission) * |dm/dwi|, "
    "with Dvis_wo using wo flipped to the upper side. "
    "Masking: separable Smith G1(wo,m) G1(wi,m) (G1 = 0 when dot(v,m)*v.z <= 0). "
    "GGX G1 is exact. For Beckmann (beckmann_g1 = 'walter-rational') Mitsuba uses "
    "a = 1/(alpha(phi) tan theta), alpha(phi)^2 = (ax^2 vx^2 + ay^2 vy^2)/(vx^2+vy^2), "
    "G1 = 1 if a >= 1.6 else (3.535a + 2.181a^2)/(1 + 2.276a + 2.577a^2), in f (both "
    "G1 factors) AND in the visible-normal pdf (G1(wo) factor), so to compare with the "
    "exact erf form multiply f by G1e(wo)G1e(wi)/(G1w(wo)G1w(wi)) and pdf by "
    "G1e(wo)/G1w(wo). Beckmann D may underflow to exactly 0 in float32 far from the "
    "specular direction. "
    "fresnel_dielectric: mi.fresnel(cos_theta_i, eta)[0], eta = n_inside/n_outside, "
    "cos_theta_i > 0: incident from outside, cos_theta_i < 0: from inside (relative eta "
    "1/eta, total internal reflection gives F = 1); cos_theta_i = 0 is treated as outside. "
    "fresnel_conductor: mi.fresnel_conductor(cos_theta_i, Complex2f(eta, k)), unpolarised "
    "average of |r_s|^2 and |r_p|^2 for relative complex IOR eta + i k, cos_theta_i >= 0. "
    "Table inputs are float32-exact. "
    "At most 15% of a case's samples are exact zeros (f == 0 in all channels)."
    " f_f64 / pdf_f64: the same quantities from an independent float64 numpy model of the formulas above (with Mitsuba's rational Beckmann G1), to separate float32 rounding in the reference from disagreements."
)


def write_json(path, doc):
    """Readable JSON: structure indented, one sample / table row per line."""
    def dumps(x):
        return json.dumps(x, separators=(",", ":"))

    lines = ["{"]
    for key in ["generator", "mitsuba_version", "variant", "seed", "note"]:
        lines.append(f"  {json.dumps(key)}: {json.dumps(doc[key])},")
    lines.append('  "cases": [')
    for ci, case in enumerate(doc["cases"]):
        lines.append("    {")
        for key in ["name", "material", "mitsuba", "beckmann_g1", "selfcheck"]:
            lines.append(f"      {json.dumps(key)}: {dumps(case[key])},")
        lines.append('      "samples": [')
        rows = [f"        {dumps(s)}" for s in case["samples"]]
        lines.append(",\n".join(rows))
        lines.append("      ]")
        lines.append("    }" + ("," if ci + 1 < len(doc["cases"]) else ""))
    lines.append("  ],")
    for ti, key in enumerate(["fresnel_dielectric", "fresnel_conductor"]):
        lines.append(f'  {json.dumps(key)}: [')
        lines.append(",\n".join(f"    {dumps(r)}" for r in doc[key]))
        lines.append("  ]" + ("," if ti == 0 else ""))
    lines.append("}")
    text = "\n".join(lines) + "\n"
    json.loads(text)  # sanity: must parse
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as fh:
        fh.write(text)
    return len(text.encode())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=DEFAULT_OUT)
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--check-only", action="store_true",
                    help="run the self-checks but do not write the JSON")
    args = ap.parse_args()

    rng = np.random.default_rng(args.seed)
    print(f"mitsuba {mi.__version__}, variant {mi.variant()}")

    g1_rat, _ = check_beckmann_g1(np.random.default_rng(args.seed + 1))

    cases = []
    print("== cases (Mitsuba vs independent float64 model of the same formulas) ==")
    worst = 0.0  # p99 of the f deviation over all cases
    for name, material, plugin, alphas in case_list():
        case, bsdf, dropped = build_case(rng, name, material, plugin, alphas)
        cases.append(case)
        n = len(case["samples"])
        nz = sum(1 for s in case["samples"] if max(s["f"]) == 0.0)
        fmax, f99, pmax, zmis = check_case_against_model(case)
        worst = max(worst, f99)
        case["selfcheck"] = {
            "f_max_rel_dev": fmax, "pdf_max_rel_dev": pmax,
            "what": "max |mitsuba - m| / max(|m|, 1e-6 * max_case |m|) over the samples, "
                    "m = float64 model of the same formulas (Walter G1 for Beckmann)"}
        print(f"  {name:40s} n={n:3d} zeros={nz:2d} (dropped {dropped:2d})  "
              f"f: max rel dev {fmax:.2e} (p99 {f99:.2e})  pdf: max rel dev {pmax:.2e}  "
              f"zero-support mismatches {zmis}")
        if material["type"] != "rough-dielectric":
            nz = check_one_sided(case, bsdf, np.random.default_rng(args.seed + 2))
            print(f"      one-sided: {nz} non-zero f/pdf out of 60 pairs with a lower direction")
        else:
            c = check_dielectric_conventions(case, bsdf)
            print(f"      R/T samples {c['n_R']}/{c['n_T']}; "
                  "reciprocity T: |ratio/(n_wo/n_wi)^2 - 1| median %.1e max %.1e, "
                  "R: |ratio - 1| median %.1e max %.1e" % (c["recip_T"] + c["recip_R"]))
            print(f"      T vs Walter radiance model {c['T_vs_walter_radiance_model']:.2e}, "
                  f"vs model with extra eta_rel^2 {c['T_vs_model_with_extra_eta_rel2']:.2e}; "
                  f"Importance/Radiance = eta_rel^2 to {c['importance_over_radiance_vs_eta_rel2']:.2e}; "
                  f"wo-inside == mirrored 1/eta to {c['inside_eq_mirrored_inv_eta']:.2e}")

    diel, cond = fresnel_tables()
    cos = np.array([r["cos_theta_i"] for r in diel])
    d_err = np.max(np.abs(np.array([r["F"] for r in diel])
                          - model_fresnel_dielectric(cos, np.array([r["eta"] for r in diel]))))
    c_err = np.max(np.abs(np.array([r["F"] for r in cond]) - model_fresnel_conductor(
        np.array([r["cos_theta_i"] for r in cond]), np.array([r["eta"] for r in cond]),
        np.array([r["k"] for r in cond]))))
    print(f"== Fresnel tables: {len(diel)} dielectric rows (max abs dev vs model {d_err:.2e}), "
          f"{len(cond)} conductor rows (max abs dev vs model {c_err:.2e}) ==")

    if args.check_only:
        return 0
    doc = {"generator": "tools/mitsuba/reference.py", "mitsuba_version": mi.__version__,
           "variant": VARIANT, "seed": args.seed, "note": NOTE, "cases": cases,
           "fresnel_dielectric": diel, "fresnel_conductor": cond}
    size = write_json(args.out, doc)
    total = sum(len(c["samples"]) for c in cases)
    print(f"wrote {args.out}: {size} bytes, {len(cases)} cases, {total} samples "
          f"(Beckmann G1 vs Walter rational: {g1_rat:.2e})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
