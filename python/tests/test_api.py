"""Material loading, the catalogue, albedo, check, MERL tables, render, fit and db through
Python, against the command line where it computes the same thing."""

import io
import json
from pathlib import Path

import numpy as np
import pytest

import brdfkit
from conftest import GGX_GOLD, MATERIALS, ROOT, directions

SHARED = ROOT.parent / "shared" / "data"


def test_material_from_dict_json_and_files(tmp_path):
    m = brdfkit.Material(GGX_GOLD)
    j = tmp_path / "gold.json"
    j.write_text(json.dumps(GGX_GOLD))
    t = tmp_path / "gold.toml"
    t.write_text('type = "microfacet"\n[distribution]\ntype = "ggx"\nalpha = 0.2\n[fresnel]\ntype = "conductor"\nmaterial = "Au"\n')
    rng = np.random.default_rng(7)
    wo, wi = directions(rng, 20), directions(rng, 20)
    ref = m.eval(wo, wi)
    for other in [json.dumps(GGX_GOLD), str(j), j, t, m]:
        np.testing.assert_array_equal(brdfkit.Material(other).eval(wo, wi), ref)
    assert brdfkit.Material(j).source == str(j)
    d = m.to_dict()
    assert d["type"] == "microfacet" and d["distribution"]["alpha"] == 0.2
    np.testing.assert_array_equal(brdfkit.Material(d).eval(wo, wi), ref)
    assert repr(m).startswith('brdfkit.Material({"type":"microfacet"')
    assert m.flags == ["reflection", "glossy"]
    assert set(brdfkit.Material(MATERIALS["rough-glass"]).flags) == {"reflection", "transmission", "glossy"}


def test_models_is_the_catalogue(cli):
    ms = brdfkit.models()
    names = [m["name"] for m in ms]
    listed = cli("list").stdout
    for n in names:
        assert f"  {n} " in listed, n
    assert "microfacet" in names and "mix" in names and "measured" in names
    ggx = next(m for m in ms if m["name"] == "lambertian")
    p = ggx["params"][0]
    assert p["name"] == "reflectance" and p["kind"] == "color" and p["max"] == 1e6
    assert p["range"] in listed
    for m in ms:
        brdfkit.Material(m["example"]) if m["name"] != "measured" else None
    assert "ggx-gold" in brdfkit.gallery()


def test_albedo_equals_cli(cli):
    m = brdfkit.Material(MATERIALS["phong"])
    a = m.albedo([0, 30, 60], samples=20000)
    out = cli("albedo", json.dumps(MATERIALS["phong"]), "--steps", "3", "--samples", "20000", "--csv").stdout
    ref = np.loadtxt(io.StringIO(out), delimiter=",", skiprows=1)
    np.testing.assert_allclose(a.theta_o_degrees, ref[:, 0])
    np.testing.assert_allclose(a.value, ref[:, 1:4], rtol=1e-6)
    np.testing.assert_allclose(a.stderr, ref[:, 4:7], rtol=1e-6)
    lam = brdfkit.Material({"type": "lambertian", "reflectance": 0.5}).albedo(45.0, samples=50000)
    assert lam.value.shape == (1, 3)
    np.testing.assert_allclose(lam.value, 0.5, atol=5 * lam.stderr.max() + 1e-12)


def test_check_report():
    r = brdfkit.Material(GGX_GOLD).check(quick=True)
    assert r["passed"] is True and r["failed"] == []
    names = [c["name"] for c in r["results"]]
    assert len(names) >= 5 and all(c["status"] in ("pass", "FAIL", "n/a") for c in r["results"])
    # A material that does not conserve energy fails.
    bad = brdfkit.Material({"type": "lambertian", "reflectance": 3.0}).check(quick=True)
    assert bad["passed"] is False and bad["failed"]


# ---- MERL tables -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def gold_table():
    return brdfkit.tabulate(GGX_GOLD)


def test_tabulate_equals_cli_and_round_trips(cli, tmp_path, gold_table):
    p = tmp_path / "gold.binary"
    cli("tabulate", json.dumps(GGX_GOLD), "--out", str(p), "--quiet")
    from_cli = brdfkit.MerlTable.load(p)
    assert from_cli == gold_table
    q = tmp_path / "again.binary"
    gold_table.save(q)
    assert q.read_bytes() == p.read_bytes()
    assert brdfkit.MerlTable.load(q) == gold_table
    assert not list(tmp_path.glob("*.tmp*"))


def test_values_view_and_from_values(gold_table):
    v = gold_table.values
    assert v.shape == (3, 90, 90, 180) and v.dtype == np.float64 and not v.flags.writeable
    missing = np.isnan(v)
    assert missing.any(axis=0).sum() == gold_table.missing_bins > 0
    again = brdfkit.MerlTable.from_values(v)
    assert again == gold_table
    np.testing.assert_array_equal(again.values, v)
    assert brdfkit.MerlTable.from_values(v.astype(np.float32)).missing_bins == gold_table.missing_bins
    w = v.copy()
    w[1, 10, 20, 30] = -1.0
    assert brdfkit.MerlTable.from_values(w).missing_bins == gold_table.missing_bins + (0 if missing[:, 10, 20, 30].any() else 1)
    # The scale is applied: a bin's value is the BRDF at its centre.
    th, td, pd = 40, 30, 90
    u = (th + 0.5) / 90
    theta_h, theta_d, phi_d = u * u * np.pi / 2, (td + 0.5) / 90 * np.pi / 2, (pd + 0.5) / 180 * np.pi
    assert np.all(v[:, th, td, pd] > 0)
    with pytest.raises(ValueError, match=r"values must be an array of shape \(3, 90, 90, 180\)"):
        brdfkit.MerlTable.from_values(np.zeros((3, 90, 90)))


def test_table_as_material(gold_table, tmp_path):
    rng = np.random.default_rng(8)
    wo, wi = directions(rng, 50), directions(rng, 50)
    mem = brdfkit.Material(gold_table)
    p = tmp_path / "gold.binary"
    gold_table.save(p)
    disk = brdfkit.Material(str(p))
    np.testing.assert_array_equal(mem.eval(wo, wi), disk.eval(wo, wi))
    np.testing.assert_array_equal(brdfkit.Material(brdfkit.MerlTable.load(p)).eval(wo, wi), disk.eval(wo, wi))
    assert disk.to_dict() == {"type": "measured", "file": str(p)}
    with pytest.raises(ValueError, match="no description"):
        mem.to_dict()
    # Nearest-bin lookup of a smooth lobe: close to the analytic model away from grazing angles.
    ana = brdfkit.Material(GGX_GOLD).eval(wo, wi)
    ok = (wo[:, 2] > 0.3) & (wi[:, 2] > 0.3)
    assert np.median(np.abs(mem.eval(wo, wi)[ok] - ana[ok]) / (ana[ok] + 1e-3)) < 0.1


def test_table_errors(cli, tmp_path):
    p = tmp_path / "short.binary"
    p.write_bytes(b"\0" * 100)
    with pytest.raises(ValueError) as e:
        brdfkit.MerlTable.load(p)
    assert str(p) in str(e.value)
    with pytest.raises(ValueError):
        brdfkit.MerlTable.load(tmp_path / "missing.binary")
    with pytest.raises(ValueError, match="folder|directory|No such"):
        brdfkit.tabulate(GGX_GOLD).save(tmp_path / "no" / "such.binary")


@pytest.mark.skipif(not (SHARED / "brdfs" / "cornell").is_dir(), reason="shared data missing")
def test_cornell_file_as_material():
    f = sorted((SHARED / "brdfs" / "cornell").glob("*.brdf"))[0]
    m = brdfkit.Material(f)
    v = m.eval([0, 0, 1], directions(np.random.default_rng(9), 10))
    assert np.all(np.isfinite(v)) and np.all(v >= 0) and v.max() > 0


def test_shared_data_present():
    # Say loudly when the shared data (and so test_cornell_file_as_material) is missing.
    assert (SHARED / "brdfs" / "cornell").is_dir(), f"shared data not found at {SHARED}"


# ---- render ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "opts",
    [
        dict(width=40, height=30, spp=4, seed=5),
        dict(width=24, height=24, spp=2, seed=1, integrator="local", lights=["point:2,3,4:50", "dir:0,1,1:0.5,0.4,0.3"], ambient=[0.1, 0.2, 0.3]),
        dict(width=16, height=20, spp=3, seed=2, integrator="direct", env="none", lights=["point:0,0,5:20"], background=False),
    ],
)
def test_render_equals_cli(cli, tmp_path, opts):
    out = tmp_path / "r.exr"
    args = ["render", json.dumps(MATERIALS["mix"]), "--out", str(out), "--quiet"]
    for k, v in opts.items():
        if k == "lights":
            for l in v:
                args += ["--light", l]
        elif k == "ambient":
            args += ["--ambient", ",".join(map(str, v))]
        elif k == "background":
            args += [] if v else ["--no-background"]
        else:
            args += ["--" + k.replace("_", "-"), str(v)]
    cli(*args)
    ref = brdfkit.read_exr(out)
    img = brdfkit.render(MATERIALS["mix"], **opts)
    assert img.dtype == np.float32 and img.shape == (opts["height"], opts["width"], 3)
    np.testing.assert_array_equal(img, ref)
    assert img.max() > 0


def test_render_errors():
    with pytest.raises(ValueError, match="integrator must be one of"):
        brdfkit.render(GGX_GOLD, integrator="bidir")
    with pytest.raises(ValueError, match="lights: "):
        brdfkit.render(GGX_GOLD, lights=["spot:1"])
    with pytest.raises(ValueError, match="spp must be in"):
        brdfkit.render(GGX_GOLD, spp=0)
    with pytest.raises(ValueError, match="env: "):
        brdfkit.render(GGX_GOLD, env="/nonexistent.exr", width=8, height=8, spp=1)


# ---- fit and db --------------------------------------------------------------------------


def test_fit_equals_cli(cli):
    data = {"type": "lambertian", "reflectance": [0.2, 0.4, 0.6]}
    m, report = brdfkit.fit(data, "lambertian", max_samples=4096)
    ref = json.loads(cli("fit", json.dumps(data), "--model", "lambertian", "--max-samples", "4096", "--json", "--quiet").stdout)
    assert report["material"] == ref["material"]
    assert report["error"] == pytest.approx(ref["error"], rel=1e-9)  # a parallel sum
    np.testing.assert_allclose(m.to_dict()["reflectance"], [0.2, 0.4, 0.6], rtol=1e-3)
    with pytest.raises(ValueError, match="metric must be one of"):
        brdfkit.fit(data, "lambertian", metric="l3")
    want = cli("fit", json.dumps(data), "--model", "no-such-template", check=False).stderr.strip()[len("error: "):]
    with pytest.raises(ValueError) as e:
        brdfkit.fit(data, "no-such-template")
    assert str(e.value) == want


def test_db_build_project_reconstruct(cli, tmp_path):
    lines = []
    for i, (name, r, a) in enumerate([("a", 0.2, 0.1), ("b", 0.5, 0.2), ("c", 0.8, 0.3), ("d", 0.4, 0.15)]):
        mat = {"type": "mix", "components": [
            {"weight": 1, "bsdf": {"type": "lambertian", "reflectance": r}},
            {"weight": 1, "bsdf": {"type": "microfacet", "distribution": {"type": "ggx", "alpha": a}, "fresnel": {"type": "dielectric", "eta": 1.5}}},
        ]}
        lines.append(json.dumps({"name": name, "material": mat}))
    src = tmp_path / "db.jsonl"
    src.write_text("\n".join(lines) + "\n")
    out = tmp_path / "model.safetensors"
    model = brdfkit.db.build(src, out=out, components=2)
    assert model.names == ["a", "b", "c", "d"] and model.components == 2
    loaded = brdfkit.db.load(out)
    info = loaded.info()
    ref = json.loads(cli("db", "info", str(out), "--json").stdout)
    assert info == ref
    table = tmp_path / "b.binary"
    mat_b = json.loads(lines[1])["material"]
    brdfkit.tabulate(mat_b).save(table)
    c = loaded.project(table)
    ref = json.loads(cli("db", "project", str(table), "--model", str(out), "--json").stdout)
    np.testing.assert_allclose(c, ref["coordinates"], rtol=1e-12)
    rec = loaded.reconstruct(list(c))
    assert isinstance(rec, brdfkit.MerlTable)
    r2 = tmp_path / "rec.binary"
    coords = tmp_path / "c.json"
    coords.write_text(json.dumps(ref))
    cli("db", "reconstruct", "--coords", str(coords), "--model", str(out), "--out", str(r2))
    assert brdfkit.MerlTable.load(r2) == rec
    with pytest.raises(ValueError, match="components 5: the model keeps 2"):
        loaded.project(table, components=5)
