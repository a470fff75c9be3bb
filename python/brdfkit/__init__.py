"""brdfkit: reflection models (BRDFs and BSDFs) from Python, numpy in and out.

>>> import numpy as np, brdfkit
>>> m = brdfkit.Material({"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.2},
...                       "fresnel": {"type": "conductor", "material": "Au"}})
>>> wo = np.array([0.0, 0.6, 0.8]); wi = np.array([[0.0, -0.6, 0.8], [0.3, 0.0, 0.95]])
>>> m.eval(wo, wi).shape
(2, 3)

Local frame: z is the normal, x the tangent; wo (towards the viewer) and wi (towards the light)
both point away from the surface; f excludes the cosine.
"""

from . import db
from ._brdfkit import (
    DIFFUSE,
    GLOSSY,
    REFLECTION,
    SPECULAR,
    TRANSMISSION,
    Material,
    MerlTable,
    __version__,
    fit,
    fit_all,
    flag_names,
    gallery,
    models,
    read_exr,
    release_buffers,
    render,
    simd_level,
    tabulate,
)
from ._types import Albedo, Sample

__all__ = [
    "Albedo",
    "DIFFUSE",
    "GLOSSY",
    "Material",
    "MerlTable",
    "REFLECTION",
    "SPECULAR",
    "Sample",
    "TRANSMISSION",
    "__version__",
    "db",
    "fit",
    "fit_all",
    "flag_names",
    "gallery",
    "models",
    "read_exr",
    "release_buffers",
    "render",
    "simd_level",
    "tabulate",
]
