#!/usr/bin/env python3
"""Reference linear-sRGB values of a few test spectra, computed with colour-science.

The numbers printed here are pasted into the `colour_science_reference` test of
``crates/brdfkit/src/spectrum/sampled.rs``; they check brdfkit's spectrum-to-RGB
conversion against an independent implementation.

Each test spectrum is treated as a reflectance under CIE D65, exactly as brdfkit
does:

    XYZ = colour.sd_to_XYZ(sd, cmfs=CIE 1931 2 degree, illuminant=D65,
                           method="Integration") / 100
    RGB = colour.XYZ_to_RGB(XYZ, "sRGB")          # linear, no transfer function

colour's stock D65 (``SDS_ILLUMINANTS["D65"]``) stops at 780 nm and is held
constant to 830 nm when aligned to the 1 nm colour-matching functions, and
colour's sRGB XYZ-to-RGB matrix is the one published in IEC 61966-2-1, rounded
to four decimals (it maps colour's own D65 white to (1.0000057, 1.0000753,
0.9998329), not to (1, 1, 1)).  brdfkit extends D65 to 830 nm with the CIE
daylight method and derives its matrix, unrounded, from the primaries and the
white point integrated from its tables, so the RGB values agree to about 2e-4
(the matrix rounding) and the XYZ values to about 1e-6 (the D65 tail).

The spectra (wavelengths in nm, 1 nm samples from 360 to 830 nm):

* ``gauss``: 0.2 + 0.6 exp(-((l - 600) / 40)^2)
* ``wave``:  0.5 + 0.4 sin(l / 23)
* ``nodes``: piecewise linear through NODES below, held constant beyond the ends

Usage: ``python3 tools/spectrum_reference.py`` (needs colour-science and numpy).
"""

from __future__ import annotations

import warnings

import numpy as np

warnings.filterwarnings("ignore")  # optional SciPy/Matplotlib, spectral alignment notices

import colour  # noqa: E402

NODES = [(380.0, 0.9), (450.0, 0.1), (520.0, 0.6), (600.0, 0.05), (700.0, 0.7), (780.0, 0.3)]


def spectra() -> dict[str, colour.SpectralDistribution]:
    w = np.arange(360.0, 831.0)
    out = {
        "gauss": colour.SpectralDistribution(0.2 + 0.6 * np.exp(-(((w - 600.0) / 40.0) ** 2)), w),
        "wave": colour.SpectralDistribution(0.5 + 0.4 * np.sin(w / 23.0), w),
    }
    nw, nv = zip(*NODES)
    sd = colour.SpectralDistribution(
        np.array(nv),
        np.array(nw),
        interpolator=colour.LinearInterpolator,
        extrapolator=colour.Extrapolator,
        extrapolator_kwargs={"method": "Constant", "left": None, "right": None},
    )
    sd = sd.copy().align(colour.SpectralShape(360, 830, 1))
    # colour's linear interpolation + constant extrapolation is numpy's interp.
    assert np.allclose(sd.values, np.interp(w, nw, nv), atol=1e-12, rtol=0)
    out["nodes"] = sd
    return out


def main() -> None:
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    d65 = colour.SDS_ILLUMINANTS["D65"]
    srgb = colour.RGB_COLOURSPACES["sRGB"]
    print(f"colour-science {colour.__version__}")
    print("colour sRGB XYZ->RGB matrix (from white xy 0.3127, 0.3290):")
    print(np.array2string(srgb.matrix_XYZ_to_RGB, precision=10))
    white = colour.sd_to_XYZ(colour.sd_ones(cmfs.shape), cmfs, d65, method="Integration") / 100
    print("white of colour's D65 at 1 nm:", white, "-> linear sRGB", colour.XYZ_to_RGB(white, "sRGB"))
    print()
    print("// name: [r, g, b] (linear sRGB)")
    for name, sd in spectra().items():
        xyz = colour.sd_to_XYZ(sd, cmfs, d65, method="Integration") / 100
        rgb = colour.XYZ_to_RGB(xyz, "sRGB")
        print(f"// {name}: XYZ = {', '.join(f'{v:.12f}' for v in xyz)}")
        print(f'("{name}", [{", ".join(f"{v:.12f}" for v in rgb)}]),')


if __name__ == "__main__":
    main()
