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


class Directions(NamedTuple):
    """Measurement directions for the data-driven model (`brdfkit.db.Model.directions`)."""

    directions: np.ndarray
    """(n, 6) rows wi_x, wi_y, wi_z, wo_x, wo_y, wo_z: the chosen bins' centres."""
    condition: float
    """The condition number of the chosen design."""
    random_condition: float
    """The condition number of as many bins drawn at random, for comparison."""


class NavigationStep(NamedTuple):
    """One step of `brdfkit.db.Model.navigate`."""

    table: "object"
    """The step's material as a brdfkit.MerlTable (valid: no negative values, albedo at most 1)."""
    score: float
    """The trait's SVM decision value at the step."""
    max_albedo: float
    """The largest hemispherical albedo of the step's table."""
    energy_scale: float
    """The factor the table was scaled by to keep its albedo at most 1 (1: none)."""
    clamped_negative: int
    """Negative values clamped to 0."""
