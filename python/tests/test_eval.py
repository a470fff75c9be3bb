"""eval, pdf and sample through Python against the Rust path (`brdfkit eval`, `brdfkit sample`):
dtypes, strides, broadcasting, and every bad input raising ValueError with its message."""

import io
import json

import numpy as np
import pytest

import brdfkit
from conftest import GGX_GOLD, MATERIALS, directions


def cli_eval(cli, desc, wo, wi):
    """(f (N,3), pdf (N,)) as `brdfkit eval --pdf` prints them (10 significant digits)."""
    text = "\n".join(" ".join(repr(float(x)) for x in (*a, *b)) for a, b in zip(wo, wi))
    out = cli("eval", json.dumps(desc), "--pairs", "-", "--pdf", stdin=text).stdout
    v = np.loadtxt(io.StringIO(out)).reshape(-1, 4)
    return v[:, :3], v[:, 3]


@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_float64_equals_cli(cli, name):
    rng = np.random.default_rng(1)
    lower = name == "rough-glass"
    wo, wi = directions(rng, 400), directions(rng, 400, lower=lower)
    m = brdfkit.Material(MATERIALS[name])
    f, p = m.eval(wo, wi), m.pdf(wo, wi)
    assert f.dtype == np.float64 and f.shape == (400, 3)
    assert p.dtype == np.float64 and p.shape == (400,)
    rf, rp = cli_eval(cli, MATERIALS[name], wo, wi)
    np.testing.assert_allclose(f, rf, rtol=1e-6, atol=1e-300)
    np.testing.assert_allclose(p, rp, rtol=1e-6, atol=1e-300)
    assert np.any(f > 0)


@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_float32_batch_path_matches(cli, name):
    """float32 inputs run the f32 SIMD batch path: equal to the f64 path evaluated at the same
    (f32) directions to f32 precision."""
    rng = np.random.default_rng(2)
    lower = name == "rough-glass"
    wo = directions(rng, 400).astype(np.float32)
    wi = directions(rng, 400, lower=lower).astype(np.float32)
    m = brdfkit.Material(MATERIALS[name])
    f, p = m.eval(wo, wi), m.pdf(wo, wi)
    assert f.dtype == np.float32 and f.shape == (400, 3)
    assert p.dtype == np.float32 and p.shape == (400,)
    rf, rp = cli_eval(cli, MATERIALS[name], wo.astype(np.float64), wi.astype(np.float64))
    scale = np.abs(rf).max()
    np.testing.assert_allclose(f, rf, rtol=2e-4, atol=1e-6 * scale)
    np.testing.assert_allclose(p, rp, rtol=2e-4, atol=1e-6 * np.abs(rp).max())


def test_float32_relative_error_is_small(cli):
    """The f32 path's typical error on a GGX conductor, against the f64 command line."""
    rng = np.random.default_rng(3)
    wo, wi = directions(rng, 2000).astype(np.float32), directions(rng, 2000).astype(np.float32)
    f = brdfkit.Material(GGX_GOLD).eval(wo, wi)
    rf, _ = cli_eval(cli, GGX_GOLD, wo.astype(np.float64), wi.astype(np.float64))
    ok = rf > 1e-3
    rel = np.abs(f[ok] - rf[ok]) / rf[ok]
    assert np.median(rel) < 1e-6, np.median(rel)


def test_non_contiguous_and_fortran_inputs():
    rng = np.random.default_rng(4)
    wo, wi = directions(rng, 300), directions(rng, 300)
    m = brdfkit.Material(GGX_GOLD)
    for dt in (np.float32, np.float64):
        a, b = wo.astype(dt), wi.astype(dt)
        ref = m.eval(a, b)
        big = np.zeros((600, 5), dtype=dt)
        big[::2, 1:4] = a
        strided = big[::2, 1:4]
        assert not strided.flags.c_contiguous
        np.testing.assert_array_equal(m.eval(strided, b), ref)
        np.testing.assert_array_equal(m.eval(np.asfortranarray(a), np.asfortranarray(b)), ref)
        np.testing.assert_array_equal(m.eval(a, np.ascontiguousarray(b.T).T), ref)
        np.testing.assert_array_equal(m.pdf(strided, b), m.pdf(a, b))
        rev = a[::-1]
        np.testing.assert_array_equal(m.eval(rev, b[::-1]), ref[::-1])


def test_broadcast_single_direction():
    rng = np.random.default_rng(5)
    wi = directions(rng, 50)
    wo = np.array([0.3, 0.1, 0.9])
    m = brdfkit.Material(MATERIALS["mix"])
    for dt in (np.float32, np.float64):
        tiled = np.tile(wo, (50, 1)).astype(dt)
        np.testing.assert_array_equal(m.eval(wo.astype(dt), wi.astype(dt)), m.eval(tiled, wi.astype(dt)))
        np.testing.assert_array_equal(m.eval(wi.astype(dt), wo.astype(dt)), m.eval(wi.astype(dt), tiled))
        np.testing.assert_array_equal(m.pdf(wo.astype(dt), wi.astype(dt)), m.pdf(tiled, wi.astype(dt)))
        np.testing.assert_array_equal(m.eval(wo[None, :].astype(dt), wi.astype(dt)), m.eval(tiled, wi.astype(dt)))
    assert m.eval(wo, wo).shape == (1, 3)


def test_unnormalised_directions_and_lists():
    m = brdfkit.Material(GGX_GOLD)
    wo, wi = np.array([[0.0, 0.6, 0.8]]), np.array([[0.1, -0.5, 0.86]])
    np.testing.assert_allclose(m.eval(wo * 7.0, wi * 0.01), m.eval(wo, wi), rtol=1e-12)
    np.testing.assert_allclose(m.eval((wo * 7.0).astype(np.float32), wi.astype(np.float32)), m.eval(wo, wi), rtol=1e-5)
    np.testing.assert_array_equal(m.eval([0.0, 0.6, 0.8], [[0.1, -0.5, 0.86]]), m.eval(wo, wi))
    # float32 and float64 together run in f64.
    assert m.eval(wo.astype(np.float32), wi).dtype == np.float64


def test_float32_rows_in_place_normalise_and_fall_back():
    # Contiguous float32 rows take the batch path's row entry point: scaled rows are normalised,
    # rows whose square overflows float32 (finite, over 1.8e19) take the checked gather, and a
    # bad row far into a long array is still found and named. 150 000 rows span three of the
    # row path's tasks (65 536 rows each), and a refused task falls back in blocks of 4096.
    m = brdfkit.Material(GGX_GOLD)
    rng = np.random.default_rng(11)
    n = 150_000
    wo = directions(rng, n).astype(np.float32)
    wi = directions(rng, n).astype(np.float32)
    f = m.eval(wo, wi)
    p = m.pdf(wo, wi)
    scale = rng.uniform(0.1, 10.0, size=(n, 1)).astype(np.float32)
    np.testing.assert_allclose(m.eval(wo * scale, wi), f, rtol=2e-3, atol=1e-5 * f.max())
    np.testing.assert_allclose(m.pdf(wo, wi * scale), p, rtol=2e-3, atol=1e-5 * p.max())
    big = wi.copy()
    big[77_777] *= np.float32(1e25)
    np.testing.assert_allclose(m.eval(wo, big), f, rtol=2e-3, atol=1e-5 * f.max())
    np.testing.assert_allclose(m.pdf(wo, big), p, rtol=2e-3, atol=1e-5 * p.max())
    bad = wi.copy()
    bad[140_001] = 0
    raises("wi[140001] has zero length", m.eval, wo, bad)
    raises("wi[140001] has zero length", m.pdf, wo, bad)
    # The f64 path agrees with the rows to float32 precision.
    np.testing.assert_allclose(f, m.eval(wo.astype(np.float64), wi.astype(np.float64)), rtol=2e-3, atol=1e-5 * f.max())


def test_large_results_reuse_freed_memory_and_never_live_memory():
    # Results of 4 MiB or more are backed by buffers that return to a pool when numpy frees
    # them; the next call of the same size takes the freed buffer, never one a live array holds.
    # 2**19 float32 rows of three: 6 MiB; streamed stores start at 64 MiB, so 6 * 2**20 rows
    # (72 MiB) take them too.
    from brdfkit import _brdfkit

    brdfkit.release_buffers()
    assert _brdfkit.pool_state() == (0, 0)
    m = brdfkit.Material(GGX_GOLD)
    rng = np.random.default_rng(5)
    for n in (1 << 19, 6 << 20):
        wo = directions(rng, n).astype(np.float32)
        wi = directions(rng, n).astype(np.float32)
        want = np.empty((n, 3), np.float32)
        m.eval(wo, wi, out=want)
        f = m.eval(wo, wi)
        addr = f.__array_interface__["data"][0]
        np.testing.assert_array_equal(f, want)
        assert f.flags.c_contiguous and f.flags.writeable and f.flags.owndata is False
        g = m.eval(wo, wi)  # f is alive: a new buffer
        assert g.__array_interface__["data"][0] != addr
        np.testing.assert_array_equal(f, want)
        view = f[:, 1]
        del f  # the view keeps the buffer
        h = m.eval(wo, wi)
        assert h.__array_interface__["data"][0] != addr
        np.testing.assert_array_equal(view, want[:, 1])
        del view, g, h
        assert _brdfkit.pool_state()[0] == 2
        k = m.eval(wo, wi)
        np.testing.assert_array_equal(k, want)
        p64 = m.pdf(wo.astype(np.float64), wi.astype(np.float64))
        assert p64.dtype == np.float64
        np.testing.assert_allclose(p64, m.pdf(wo, wi), rtol=2e-3, atol=1e-5 * p64.max())
        del k, p64
    brdfkit.release_buffers()
    assert _brdfkit.pool_state() == (0, 0)
    # Small results come from numpy's allocator.
    small = m.eval(directions(rng, 10).astype(np.float32), directions(rng, 10).astype(np.float32))
    assert small.flags.owndata


def test_empty_input():
    m = brdfkit.Material(GGX_GOLD)
    assert m.eval(np.zeros((0, 3)), np.zeros((0, 3))).shape == (0, 3)
    assert m.pdf(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32)).shape == (0,)


def test_importance_mode_differs_for_transmission():
    m = brdfkit.Material(MATERIALS["rough-glass"])
    wo, wi = np.array([0.2, 0.0, 0.98]), np.array([-0.3, 0.1, -0.95])
    assert not np.allclose(m.eval(wo, wi, mode="importance"), m.eval(wo, wi))


# ---- sampling ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["ggx-gold", "mix", "rough-glass", "lambertian"])
def test_sample_equals_cli(cli, name):
    wo = [0.3, -0.2, 0.93]
    m = brdfkit.Material(MATERIALS[name])
    s = m.sample(np.array(wo), seed=3, n=300)
    assert s.wi.shape == (300, 3) and s.weight.shape == (300, 3) and s.pdf.shape == (300,) and s.flags.shape == (300,)
    out = cli("sample", json.dumps(MATERIALS[name]), "--wo", ",".join(map(str, wo)), "--n", "300", "--seed", "3").stdout
    ref = np.loadtxt(io.StringIO(out)).reshape(-1, 7)
    np.testing.assert_allclose(s.wi, ref[:, :3], rtol=1e-6, atol=1e-9)
    ok = ref[:, 6] > 0
    np.testing.assert_allclose(s.pdf[ok], ref[ok, 6], rtol=1e-6)
    # The command prints f; the weight is f |cos theta_i| / pdf.
    w = ref[ok, 3:6] * np.abs(ref[ok, 2:3]) / ref[ok, 6:7]
    np.testing.assert_allclose(s.weight[ok], w, rtol=1e-6)
    assert np.all(s.flags[ok] > 0)
    if name == "rough-glass":
        assert np.any(s.flags & brdfkit.TRANSMISSION) and np.any(s.wi[:, 2] < 0)


def test_sample_with_given_numbers_is_consistent_with_eval_and_pdf():
    rng = np.random.default_rng(6)
    wo = directions(rng, 1000)
    u = rng.random((1000, 3))
    m = brdfkit.Material(MATERIALS["mix"])
    s = m.sample(wo, u)
    ok = s.pdf > 0
    assert ok.mean() > 0.5
    np.testing.assert_allclose(s.pdf[ok], m.pdf(wo[ok], s.wi[ok]), rtol=1e-9)
    f = m.eval(wo[ok], s.wi[ok])
    np.testing.assert_allclose(s.weight[ok], f * np.abs(s.wi[ok, 2:3]) / s.pdf[ok, None], rtol=1e-9)
    # The same numbers give the same samples, strided or not.
    big = np.zeros((1000, 6))
    big[:, ::2] = u
    np.testing.assert_array_equal(m.sample(wo, big[:, ::2]).wi, s.wi)


def test_specular_sample_flags():
    m = brdfkit.Material({"type": "specular-reflection", "fresnel": {"type": "conductor", "material": "Ag"}})
    s = m.sample([0.0, 0.6, 0.8], n=4)
    np.testing.assert_allclose(s.wi, np.tile([0.0, -0.6, 0.8], (4, 1)), atol=1e-12)
    assert np.all(s.flags == brdfkit.SPECULAR | brdfkit.REFLECTION)
    assert brdfkit.flag_names(int(s.flags[0])) == ["reflection", "specular"]


def test_chi_square_of_sample_against_pdf():
    """Histogram of sampled directions against the pdf integrated over the same bins (all
    through the Python API); a wrong pdf (another roughness) must be rejected."""
    m = brdfkit.Material(GGX_GOLD)
    other = brdfkit.Material({**GGX_GOLD, "distribution": {"type": "ggx", "alpha": 0.26}})
    wo = np.array([0.5, 0.0, np.sqrt(0.75)])
    n = 200_000
    s = m.sample(wo, seed=11, n=n)
    # Visible-normal sampling can leave the hemisphere (no sample: pdf 0); the pdf's mass
    # above it is what is left.
    ok = s.pdf > 0
    assert 0.9 * n < ok.sum() < n
    nt, nphi = 20, 40
    # Bins in (cos theta, phi): equal solid angle 2 pi / (nt nphi) each.
    ct = s.wi[ok, 2]
    phi = np.mod(np.arctan2(s.wi[ok, 1], s.wi[ok, 0]), 2 * np.pi)
    obs, _, _ = np.histogram2d(ct, phi, bins=[nt, nphi], range=[[0, 1], [0, 2 * np.pi]])
    # Expected: the pdf integrated over each bin by a 6 x 6 midpoint rule.
    k = 6
    cg = (np.arange(nt * k) + 0.5) / (nt * k)
    pg = (np.arange(nphi * k) + 0.5) / (nphi * k) * 2 * np.pi
    C, P = np.meshgrid(cg, pg, indexing="ij")
    st = np.sqrt(1 - C**2)
    wi = np.stack([st * np.cos(P), st * np.sin(P), C], axis=-1).reshape(-1, 3)
    dA = (1.0 / (nt * k)) * (2 * np.pi / (nphi * k))

    def expected(mat):
        p = mat.pdf(wo, wi).reshape(nt * k, nphi * k) * dA
        return p.reshape(nt, k, nphi, k).sum(axis=(1, 3)) * n

    def chi2_pvalue(obs, exp):
        o, e = obs.ravel(), exp.ravel()
        order = np.argsort(e)
        o, e = o[order], e[order]
        # Pool the smallest bins until each has an expected count of at least 5.
        po, pe, acc_o, acc_e = [], [], 0.0, 0.0
        for oi, ei in zip(o, e):
            acc_o += oi
            acc_e += ei
            if acc_e >= 5:
                po.append(acc_o)
                pe.append(acc_e)
                acc_o = acc_e = 0.0
        if acc_e > 0:
            po[-1] += acc_o
            pe[-1] += acc_e
        po, pe = np.array(po), np.array(pe)
        stat = np.sum((po - pe) ** 2 / pe)
        dof = len(pe) - 1
        # Wilson-Hilferty: (X/k)^(1/3) is nearly normal with mean 1 - 2/(9k), variance 2/(9k).
        z = ((stat / dof) ** (1 / 3) - (1 - 2 / (9 * dof))) / np.sqrt(2 / (9 * dof))
        from math import erfc, sqrt

        return 0.5 * erfc(z / sqrt(2)), stat, dof

    e = expected(m)
    assert abs(e.sum() - ok.sum()) / n < 0.005  # the pdf's mass above the horizon
    p, stat, dof = chi2_pvalue(obs, e)
    assert p > 1e-3, (p, stat, dof)
    p_wrong, stat_w, _ = chi2_pvalue(obs, expected(other))
    assert p_wrong < 1e-6, (p_wrong, stat_w)


# ---- errors ------------------------------------------------------------------------------


def raises(match, f, *a, **k):
    with pytest.raises(ValueError) as e:
        f(*a, **k)
    assert match in str(e.value), str(e.value)
    return str(e.value)


def test_bad_arrays_raise_value_error_naming_the_argument():
    m = brdfkit.Material(GGX_GOLD)
    good = np.array([[0.0, 0.0, 1.0]] * 4)
    raises("wo must be an array of shape (N, 3) or (3,) of float32 or float64, got shape (4, 2)", m.eval, good[:, :2], good)
    raises("wi must be an array of shape (N, 3) or (3,)", m.eval, good, np.zeros((2, 3, 3)))
    raises("wi must be an array of shape (N, 3) or (3,)", m.pdf, good, np.zeros(4))
    raises("wi must be float32 or float64, got dtype int64", m.eval, good, np.ones((4, 3), dtype=np.int64))
    raises("wo must be float32 or float64, got dtype float16", m.pdf, good.astype(np.float16), good)
    raises("wo must be an array of shape", m.eval, "up", good)
    raises("wo has 4 rows and wi has 3", m.eval, good, good[:3])
    z = good.copy()
    z[2] = 0
    raises("wi[2] has zero length and cannot be normalised (got [0, 0, 0])", m.eval, good, z)
    raises("wi[2] has zero length", m.eval, good.astype(np.float32), z.astype(np.float32))
    raises("wi[2] has zero length", m.pdf, good.astype(np.float32), z.astype(np.float32))
    nan = good.copy()
    nan[1, 0] = np.nan
    raises("wo[1] is not finite", m.eval, nan, good)
    raises("wo[1] is not finite", m.pdf, nan.astype(np.float32), good.astype(np.float32))
    raises("wo is not finite", m.eval, np.array([np.inf, 0, 1]), good)
    raises("wo[1] is not finite", m.sample, nan, n=4)
    raises("mode must be 'radiance' or 'importance', got 'light'", m.eval, good, good, mode="light")
    raises("u[1] must hold numbers in [0, 1), got [0.5, 1, 0.5]", m.sample, good[:2], np.array([[0.5] * 3, [0.5, 1, 0.5]]))
    raises("wo has 4 rows and u has 2", m.sample, good, np.full((2, 3), 0.5))
    raises("n is 3 but wo has 4 rows", m.sample, good, n=3)
    raises("theta_o_degrees must be angles in [0, 90), got 90", m.albedo, [0, 90])
    raises("samples must be in [1, 1e9], got 0", m.albedo, 10, samples=0)
    raises("samples must be in [1000, 1e9], got 10", m.check, samples=10)


def cli_error(cli, *args):
    p = cli(*args, check=False, stdin="")
    assert p.returncode == 2, p
    line = p.stderr.strip()
    assert line.startswith("error: ") and "\n" not in line, line
    return line[len("error: "):]


@pytest.mark.parametrize(
    "desc",
    [
        {"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.2}},
        {"type": "microfacet", "distribution": {"type": "ggx", "alpha": -1}, "fresnel": {"type": "dielectric", "eta": 1.5}},
        {"type": "lambertian", "reflectance": [0.5, 0.5]},
        {"type": "lambertian", "reflectance": 0.5, "colour": 1},
        {"type": "no-such-model"},
        {"type": "mix", "components": []},
        {"type": "mix", "components": [{"weight": -1, "bsdf": {"type": "lambertian", "reflectance": 0.5}}]},
        {"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.2}, "fresnel": {"type": "conductor", "material": "unobtainium"}},
    ],
)
def test_description_errors_match_the_command_line(cli, desc):
    want = cli_error(cli, "eval", json.dumps(desc), "--pairs", "-")
    got = raises("", brdfkit.Material, desc)
    assert got == want
    assert raises("", brdfkit.Material, json.dumps(desc)) == want


def test_quoted_input_is_escaped_and_cut_as_on_the_command_line(cli):
    # An ESC sequence, a NUL and a newline in a model name, and a name of 5000 characters.
    for desc in [{"type": "lamb\x1b[2Jert\x00ian\nx"}, {"type": "y" * 5000}]:
        want = cli_error(cli, "eval", json.dumps(desc), "--pairs", "-")
        got = raises("", brdfkit.Material, desc)
        assert got == want
        assert not any(ord(c) < 32 for c in got), repr(got)
        assert len(got) <= 1003, len(got)
    assert "\\u{1b}" in raises("", brdfkit.Material, {"type": "a\x1bb"})


def test_file_errors_match_the_command_line(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('type = "lambertian"\nreflectance = "red"\n')
    for arg in [str(bad), str(tmp_path / "missing.json"), str(tmp_path / "material.yaml"), "{not json"]:
        want = cli_error(cli, "eval", arg, "--pairs", "-")
        assert raises("", brdfkit.Material, arg) == want
    assert raises("", brdfkit.Material, bad) == cli_error(cli, "eval", str(bad), "--pairs", "-")  # a pathlib.Path
    raises("a material is a dict, a JSON string", brdfkit.Material, 3)
    raises("Out of range float values are not JSON compliant", brdfkit.Material, {"type": "lambertian", "reflectance": float("nan")})
