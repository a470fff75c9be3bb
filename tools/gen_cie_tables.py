#!/usr/bin/env python3
"""Generate ``crates/brdfkit/src/spectrum/cie_tables.rs``.

The generated Rust file holds, at 1 nm steps from 360 nm to 830 nm (471
samples):

* ``CIE_X``, ``CIE_Y``, ``CIE_Z``: the CIE 1931 2-degree colour-matching
  functions x-bar, y-bar, z-bar, taken unchanged from colour-science's
  ``MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]`` (1 nm data, 360-830
  nm, as published by the CIE and distributed by the CVRL database).
* ``CIE_D65``: the relative spectral power distribution of CIE standard
  illuminant D65 (normalised to 100 at 560 nm).

colour-science tabulates D65 at 5 nm from 300 nm to 780 nm
(``SDS_ILLUMINANTS["D65"]``, CIE 15:2004 tables).  The CIE table itself runs
to 830 nm; the 785-830 nm values are computed here with colour-science's
``sd_CIE_illuminant_D_series`` (the CIE 015 daylight method: S0 + M1 S1 + M2
S2, with M1 and M2 rounded to three decimals), the same method that produced
the tabulated values; the script checks that the method reproduces the 5 nm
table to better than 1e-3 before using it.  The 5 nm values are then linearly
interpolated to 1 nm, which is the interpolation CIE 015 prescribes for D65
(it reproduces the CIE's own 1 nm D65 table, e.g. 47.1834 at 361 nm).

Usage (from the repository root)::

    python3 tools/gen_cie_tables.py            # writes the file
    python3 tools/gen_cie_tables.py --check    # exits 1 if the file differs

Requires ``colour-science`` (``pip install colour-science``) and numpy.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")  # colour warns about optional SciPy/Matplotlib

import colour  # noqa: E402
from colour.temperature import CCT_to_xy_CIE_D  # noqa: E402

LAMBDA_MIN = 360
LAMBDA_MAX = 830
OUT = pathlib.Path(__file__).resolve().parent.parent / "crates/brdfkit/src/spectrum/cie_tables.rs"


def cmfs() -> np.ndarray:
    """(471, 3) array of x-bar, y-bar, z-bar at 360..=830 nm."""
    data = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    w = np.asarray(data.wavelengths)
    expected = np.arange(LAMBDA_MIN, LAMBDA_MAX + 1, dtype=float)
    # The data set is 1 nm from 360 nm to 830 nm: take it as is, no resampling.
    assert np.array_equal(w, expected), (w[0], w[-1], len(w))
    return np.asarray(data.values, dtype=float)


def d65_5nm() -> tuple[np.ndarray, np.ndarray]:
    """D65 at 5 nm, 300..=830 nm: colour's table, extended past 780 nm."""
    table = colour.SDS_ILLUMINANTS["D65"]
    tw = np.asarray(table.wavelengths, dtype=float)
    tv = np.asarray(table.values, dtype=float)
    assert tw[0] == 300 and tw[-1] == 780 and np.all(np.diff(tw) == 5), (tw[0], tw[-1])

    # CIE 015: nominal D65 chromaticity from CCT 6500 K * 1.4388 / 1.4380.
    xy = CCT_to_xy_CIE_D(6500 * 1.4388 / 1.4380)
    series = colour.sd_CIE_illuminant_D_series(xy, M1_M2_rounding=True)
    sw = np.asarray(series.wavelengths, dtype=float)
    sv = np.asarray(series.values, dtype=float)
    assert sw[0] == 300 and sw[-1] == 830 and np.all(np.diff(sw) == 5)

    overlap = np.abs(sv[: len(tv)] - tv).max()
    assert overlap < 1e-3, f"D series method differs from the D65 table by {overlap}"

    # The tabulated values have 4 decimals and the D series ones 5 (S_i have 2, M1 and M2 3):
    # round away the binary noise of the arithmetic so the values are the exact decimals.
    v = np.round(np.concatenate([tv, sv[len(tv):]]), 5)
    return sw, v


def d65() -> np.ndarray:
    w5, v5 = d65_5nm()
    w1 = np.arange(LAMBDA_MIN, LAMBDA_MAX + 1, dtype=float)
    d = np.interp(w1, w5, v5)
    # A fifth of a 5-decimal difference has at most 6 decimals: rounding to 6 decimals leaves the
    # exact decimal result of the interpolation (it moves values by binary rounding noise only).
    r = np.round(d, 6)
    assert np.abs(r - d).max() < 1e-9
    return r


def lit(x: float) -> str:
    """A Rust f64 literal that round-trips to exactly the same double."""
    s = repr(float(x))
    if not np.isfinite(x):
        raise ValueError(f"non-finite table value {x}")
    if "e" in s or "E" in s:
        mant, exp = s.lower().split("e")
        if "." not in mant:
            mant += ".0"
        s = f"{mant}e{int(exp)}"
    elif "." not in s:
        s += ".0"
    assert float(s) == float(x)
    return s


def rust_array(name: str, doc: str, values: np.ndarray, width: int = 100) -> str:
    out = [f"/// {doc}", "#[rustfmt::skip]", f"pub const {name}: [f64; CIE_SAMPLES] = ["]
    line = "   "
    for v in values:
        tok = " " + lit(v) + ","
        if len(line) + len(tok) > width:
            out.append(line)
            line = "   "
        line += tok
    out.append(line)
    out.append("];")
    return "\n".join(out)


def render() -> str:
    c = cmfs()
    d = d65()
    n = LAMBDA_MAX - LAMBDA_MIN + 1
    assert c.shape == (n, 3) and d.shape == (n,)
    header = f"""\
//! CIE colorimetric tables at 1 nm steps, {LAMBDA_MIN} nm to {LAMBDA_MAX} nm ({n} samples).
//!
//! GENERATED FILE, do not edit: regenerate from the repository root with
//! `python3 tools/gen_cie_tables.py` (colour-science {colour.__version__}).
//!
//! - `CIE_X`, `CIE_Y`, `CIE_Z`: CIE 1931 2-degree standard observer colour-matching functions,
//!   the CIE's 1 nm data as distributed by colour-science
//!   (`MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]`, from the CVRL database).
//! - `CIE_D65`: relative spectral power of CIE standard illuminant D65 (100 at 560 nm). The CIE
//!   015:2004 5 nm table (colour-science `SDS_ILLUMINANTS["D65"]`, 300-780 nm), extended to
//!   830 nm with the CIE daylight method (`sd_CIE_illuminant_D_series`, M1/M2 rounded to three
//!   decimals, which reproduces the 5 nm table to 1e-3), then linearly interpolated to 1 nm
//!   as CIE 015 prescribes for D65.
//!
//! Sample `i` is at `CIE_LAMBDA_MIN + i` nm."""
    parts = [
        header,
        "",
        "/// First tabulated wavelength, nm.",
        f"pub const CIE_LAMBDA_MIN: f64 = {LAMBDA_MIN}.0;",
        "/// Last tabulated wavelength, nm.",
        f"pub const CIE_LAMBDA_MAX: f64 = {LAMBDA_MAX}.0;",
        "/// Spacing of the samples, nm.",
        "pub const CIE_LAMBDA_STEP: f64 = 1.0;",
        "/// Number of samples in each table.",
        f"pub const CIE_SAMPLES: usize = {n};",
        "",
        rust_array("CIE_X", "CIE 1931 2-degree x-bar.", c[:, 0]),
        "",
        rust_array("CIE_Y", "CIE 1931 2-degree y-bar (the photopic luminous efficiency V).", c[:, 1]),
        "",
        rust_array("CIE_Z", "CIE 1931 2-degree z-bar.", c[:, 2]),
        "",
        rust_array("CIE_D65", "CIE standard illuminant D65, relative spectral power (100 at 560 nm).", d),
        "",
    ]
    return "\n".join(parts)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, default=OUT)
    ap.add_argument("--check", action="store_true", help="compare with the existing file instead of writing")
    args = ap.parse_args()
    text = render()
    if args.check:
        old = args.out.read_text() if args.out.exists() else ""
        if old != text:
            print(f"{args.out} is out of date; run python3 tools/gen_cie_tables.py", file=sys.stderr)
            return 1
        print(f"{args.out} is up to date")
        return 0
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
