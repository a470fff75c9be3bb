"""Named tuples returned by brdfkit."""

from typing import NamedTuple

import numpy as np


class Sample(NamedTuple):
    """One sample of wi per row of wo (`Material.sample`)."""

    wi: np.ndarray
    """(N, 3) sampled directions (0 where no sample was produced)."""
    weight: np.ndarray
    """(N, 3) Monte Carlo weights f |cos theta_i| / pdf."""
    pdf: np.ndarray
    """(N,) solid-angle density; for a specular lobe its discrete probability."""
    flags: np.ndarray
    """(N,) the sampled lobe: a sum of brdfkit.REFLECTION, TRANSMISSION, DIFFUSE, GLOSSY, SPECULAR."""


class Albedo(NamedTuple):
    """rho(theta_o) by Monte Carlo (`Material.albedo`)."""

    theta_o_degrees: np.ndarray
    """(K,) the angles."""
    value: np.ndarray
    """(K, 3) the estimate per RGB channel."""
    stderr: np.ndarray
    """(K, 3) its standard error."""
