"""Type stubs of brdfkit (the native module brdfkit._brdfkit and its Python wrappers)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import db as db
from ._types import Albedo as Albedo
from ._types import Sample as Sample

__version__: str

REFLECTION: int
TRANSMISSION: int
DIFFUSE: int
GLOSSY: int
SPECULAR: int

PathLike = Union[str, "os.PathLike[str]"]
MaterialLike = Union["Material", "MerlTable", Mapping[str, Any], str, "os.PathLike[str]"]
Directions = npt.ArrayLike  # (N, 3) or (3,), float32 or float64

class Material:
    """A material: one reflection model with its parameters, or a mix, built and validated.

    ``desc`` is a dict, a JSON string, the path of a .json or .toml description, the path of
    measured data (.binary, .brdf, .csv), a MerlTable or a Material. Any error of the
    description raises ValueError with the command line's one-line message.
    """

    def __init__(self, desc: MaterialLike) -> None: ...
    @property
    def flags(self) -> List[str]:
        """The lobes: some of 'reflection', 'transmission', 'diffuse', 'glossy', 'specular'."""
    @property
    def source(self) -> str:
        """The file, "inline JSON" or "a MerlTable in memory"."""
    def to_dict(self) -> Dict[str, Any]:
        """The description as a dict (what Material(d) accepts back)."""
    def eval(self, wo: Directions, wi: Directions, mode: str = "radiance") -> np.ndarray:
        """f(wo, wi) per pair, (N, 3): float32 inputs run the float32 SIMD batch path, float64
        inputs the f64 path (what `brdfkit eval` prints); both on all cores without the GIL."""
    def pdf(self, wo: Directions, wi: Directions) -> np.ndarray:
        """The solid-angle density of sampling wi given wo per pair, (N,)."""
    def sample(
        self,
        wo: Directions,
        u: Optional[npt.ArrayLike] = None,
        seed: int = 0,
        n: Optional[int] = None,
        mode: str = "radiance",
    ) -> Sample:
        """One sample of wi per row of wo from u (N, 3) in [0, 1), or from `seed` as
        `brdfkit sample --seed` draws them (n samples when wo is one direction)."""
    def albedo(
        self,
        theta_o_degrees: Union[float, npt.ArrayLike],
        samples: int = 100000,
        phi: float = 0.0,
        seed: int = 1,
        mode: str = "radiance",
    ) -> Albedo:
        """rho(theta_o) with standard errors, as `brdfkit albedo` (seed + i for the i-th angle)."""
    def check(self, quick: bool = False, samples: Optional[int] = None, seed: int = 1) -> Dict[str, Any]:
        """The validation suite of `brdfkit check MATERIAL` as a dict."""

class MerlTable:
    """A MERL BRDF table: 90 theta_h x 90 theta_d x 180 phi_d bins of RGB."""

    @staticmethod
    def load(path: PathLike) -> "MerlTable": ...
    @staticmethod
    def from_values(values: npt.ArrayLike) -> "MerlTable":
        """From (3, 90, 90, 180) BRDF values; NaN or negative marks a missing bin."""
    def save(self, path: PathLike) -> None: ...
    @property
    def values(self) -> np.ndarray:
        """(3, 90, 90, 180) float64, read-only, scale applied, NaN where missing."""
    @property
    def missing_bins(self) -> int: ...
    @property
    def path(self) -> Optional[str]: ...

def models() -> List[Dict[str, Any]]:
    """The catalogue: name, summary, example, params (name, kind, range, doc, min/max/default...)."""

def gallery() -> Dict[str, Dict[str, Any]]:
    """The built-in gallery: {name: description}."""

def flag_names(bits: int) -> List[str]: ...
def tabulate(material: MaterialLike) -> MerlTable:
    """`brdfkit tabulate MATERIAL`: f at each bin centre."""

def read_exr(path: PathLike) -> np.ndarray:
    """A linear-RGB OpenEXR file as (H, W, 3) float32."""

def render(
    material: MaterialLike,
    env: Optional[PathLike] = None,
    width: int = 256,
    height: int = 256,
    spp: int = 64,
    lights: Sequence[str] = (),
    ambient: Optional[Sequence[float]] = None,
    integrator: str = "path",
    max_depth: int = 3,
    seed: int = 0,
    background: bool = True,
) -> np.ndarray:
    """The sphere image of `brdfkit render` with the same options, (H, W, 3) float32."""

def fit(
    data: Union[MaterialLike, PathLike],
    template: Union[str, Mapping[str, Any]],
    metric: str = "ngan",
    starts: int = 2,
    seed: int = 0,
    max_samples: int = 32768,
    report: Optional[PathLike] = None,
) -> Tuple[Material, Dict[str, Any]]:
    """`brdfkit fit DATA --model TEMPLATE [--report F.png]`: the fitted material and the --json report."""

def fit_all(
    data: Union[MaterialLike, PathLike],
    metric: str = "ngan",
    starts: int = 2,
    seed: int = 0,
    max_samples: int = 32768,
) -> List[Dict[str, Any]]:
    """`brdfkit fit DATA --all-models`: every built-in template's fit, sorted by error (data may be a folder)."""

def release_buffers() -> None:
    """Free the memory kept for reuse: the buffers of freed `eval`/`pdf` results of 4 MiB or more
    (two at most), which the next call of the same size would take instead of new pages."""

def simd_level() -> str:
    """The SIMD level of the float32 batch path and the thread count."""
