"""The rest of the data-driven model and the fitter against their commands: db error, directions,
compare, map, traits, classify and navigate; fit's report picture and --all-models."""

import csv
import io
import json
import math
import re

from pathlib import Path

import numpy as np
import pytest

import brdfkit

# The measured data beside the repository; these tests fail (not skip) without it.
SHARED = Path(__file__).resolve().parents[3] / "shared" / "data"


def approx_equal(a, b, rel=1e-9, path="$"):
    """Nested JSON-like values equal, numbers to `rel` (parallel sums may reorder)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{path}: keys {a.keys()} != {b.keys()}"
        for k in a:
            approx_equal(a[k], b[k], rel, f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            approx_equal(x, y, rel, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=rel, abs=1e-12), f"{path}: {a} != {b}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


@pytest.fixture(scope="module")
def db8(tmp_path_factory):
    """The first 8 materials of the merl-fits database, their model with a 2-dimensional
    embedding, one of them as a table, and the trait labels of those 8."""
    d = tmp_path_factory.mktemp("db8")
    lines = [l for l in (SHARED / "merl-fits" / "materials.jsonl").read_text().splitlines() if l.strip()][:8]
    src = d / "m8.jsonl"
    src.write_text("\n".join(lines) + "\n")
    out = d / "m8.safetensors"
    model = brdfkit.db.build(src, out=out, embed=2)
    names = model.names
    table = d / "t.binary"
    brdfkit.tabulate(json.loads(lines[1])["material"]).save(table)
    rows = (SHARED / "merl-fits" / "traits.csv").read_text().splitlines()
    labels = d / "labels.csv"
    labels.write_text("\n".join([rows[0]] + [r for r in rows[1:] if r.split(",")[0] in names]) + "\n")
    return {"dir": d, "model": model, "path": out, "names": names, "table": table, "labels": labels}


def test_db_error_equals_cli(cli, db8):
    model, table = db8["model"], db8["table"]
    errs = model.errors(table)
    ref = json.loads(cli("db", "error", "--model", str(db8["path"]), str(table), "--json").stdout)
    assert [e["components"] for e in errs] == list(range(model.components + 1))
    approx_equal(errs, ref[0]["errors"])
    # More components reconstruct the table better than the mean table.
    assert errs[-1]["ngan"] < errs[0]["ngan"]
    approx_equal(model.errors(brdfkit.MerlTable.load(table)), errs)


def test_db_directions_equal_cli(cli, db8, tmp_path):
    d = db8["model"].directions(12, seed=3)
    assert isinstance(d, brdfkit.db.Directions) and d.directions.shape == (12, 6)
    out = tmp_path / "dirs.csv"
    text = cli("db", "directions", "--model", str(db8["path"]), "--n", "12", "--seed", "3", "--out", str(out)).stdout
    np.testing.assert_allclose(d.directions, np.loadtxt(out, delimiter=",", comments="#"), atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(d.directions[:, :3], axis=1), 1.0, rtol=1e-9)
    m = re.search(r"condition number: (\S+) \(random directions: (\S+)\)", text)
    assert m, text
    assert d.condition == pytest.approx(float(m.group(1)), rel=1e-3)
    assert d.random_condition == pytest.approx(float(m.group(2)), rel=1e-3)
    assert math.isfinite(d.condition) and d.condition >= 1.0
    with pytest.raises(ValueError, match=r"n must be in \[1, 100000\], got 0"):
        db8["model"].directions(0)
    with pytest.raises(ValueError, match="candidates must be in"):
        db8["model"].directions(12, candidates=5)


def test_db_compare_equals_cli(cli, db8):
    c = db8["model"].compare(dims=[2], random=3)
    ref = json.loads(cli("db", "compare", "--model", str(db8["path"]), "--dims", "2", "--random", "3", "--json", "--quiet").stdout)
    approx_equal(c, ref)
    assert len(c["leave_one_out"]) == 1 and c["leave_one_out"][0]["dim"] == 2
    want = cli("db", "compare", "--model", str(db8["path"]), "--dims", "9", check=False).stderr.strip()
    assert want.startswith("error: --dims: 9 must be in [1, 5]"), want
    with pytest.raises(ValueError) as e:
        db8["model"].compare(dims=[9])
    assert str(e.value) == "dims: " + want[len("error: --dims: "):]


def test_db_map_equals_cli(cli, db8, tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    db8["model"].map(a, width=400, height=300, cell=24, spp=2)
    cli("db", "map", "--model", str(db8["path"]), "--out", str(b), "--width", "400", "--height", "300", "--cell", "24", "--spp", "2")
    assert a.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert a.read_bytes() == b.read_bytes()
    db8["model"].map(a, embedded=True, width=400, height=300, cell=24, spp=2)
    with pytest.raises(ValueError, match=r"cell must be in \[16, 512\], got 8"):
        db8["model"].map(a, cell=8)
    with pytest.raises(ValueError, match="must end in .png"):
        db8["model"].map(tmp_path / "a.jpg")


def test_db_traits_classify_navigate_equal_cli(cli, db8, tmp_path):
    model, path, names = db8["model"], str(db8["path"]), db8["names"]
    mine = tmp_path / "mine.json"
    tr = model.traits(db8["labels"], out=mine)
    theirs = tmp_path / "theirs.json"
    cli("db", "traits", str(db8["labels"]), "--model", path, "--out", str(theirs), "--quiet")
    approx_equal(json.loads(mine.read_text()), json.loads(theirs.read_text()))
    info = {t["name"]: t for t in tr.info()}
    assert "specularness" in tr.names and info["redness"]["untrained"] and info["redness"]["loo_accuracy"] is None
    loaded = brdfkit.db.Traits.load(theirs, model)
    assert loaded.names == tr.names and loaded.components == tr.components == 5

    scores = model.classify(db8["table"], tr)
    lines = cli("db", "classify", str(db8["table"]), "--model", path, "--traits", str(theirs)).stdout.split("\n")
    ref = {l.split()[0]: float(l.split()[1]) for l in lines if l.strip()}
    assert scores.keys() == ref.keys() and "redness" not in scores
    for k in ref:
        assert scores[k] == pytest.approx(ref[k], abs=1e-6), k

    steps = model.navigate(tr, "specularness", 1.5, material=names[1], steps=2)
    out = tmp_path / "steps"
    text = cli("db", "navigate", "--material", names[1], "--model", path, "--traits", str(theirs),
               "--trait", "specularness", "--amount", "1.5", "--steps", "2", "--out", str(out)).stdout
    assert len(steps) == 2 and all(isinstance(s, brdfkit.db.NavigationStep) for s in steps)
    for i, s in enumerate(steps):
        # The same table to f32 rounding (the projections are parallel sums).
        np.testing.assert_allclose(s.table.values, brdfkit.MerlTable.load(out / f"step-{i + 1}.binary").values, rtol=1e-4, atol=1e-6)
        assert f"step {i + 1}: score {s.score:.4f}, max albedo {s.max_albedo:.4f}" in text
        assert s.max_albedo <= 1.0 + 1e-9
    # Moving towards more of the trait raises its score.
    assert steps[1].score > steps[0].score
    from_table = model.navigate(loaded, "specularness", 1.0, table=db8["table"])
    assert len(from_table) == 1 and from_table[0].score > model.classify(db8["table"], tr)["specularness"]

    with pytest.raises(ValueError, match="the trait 'redness' has no SVM"):
        model.navigate(tr, "redness", 1.0, material=names[1])
    with pytest.raises(ValueError, match="not in the model"):
        model.navigate(tr, "specularness", 1.0, material="no-such-material")
    with pytest.raises(ValueError, match="give a table or a material"):
        model.navigate(tr, "specularness", 1.0)
    with pytest.raises(ValueError, match=r"components must be in \[1, \d+\], got 99"):
        model.traits(db8["labels"], components=99)


def test_fit_report_and_all_models_equal_cli(cli, tmp_path):
    data = {"type": "lambertian", "reflectance": [0.2, 0.4, 0.6]}
    mine, theirs = tmp_path / "mine.png", tmp_path / "theirs.png"
    brdfkit.fit(data, "lambertian", max_samples=4096, report=mine)
    cli("fit", json.dumps(data), "--model", "lambertian", "--max-samples", "4096", "--report", str(theirs), "--quiet")
    assert mine.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and mine.read_bytes() == theirs.read_bytes()
    with pytest.raises(ValueError, match="must end in .png"):
        brdfkit.fit(data, "lambertian", report=tmp_path / "r.jpg")

    rows = brdfkit.fit_all(data, max_samples=4096, starts=0)
    table = cli("fit", json.dumps(data), "--all-models", "--csv", "--max-samples", "4096", "--starts", "0", "--quiet").stdout
    ref = list(csv.DictReader(io.StringIO(table)))
    # The same templates and errors; templates that reproduce a Lambertian exactly tie near 0
    # and may come in either order.
    assert sorted(r["model"] for r in rows) == sorted(r["model"] for r in ref)
    by_model = {c["model"]: c for c in ref}
    for r in rows:
        c = by_model[r["model"]]
        if "failure" in r:
            assert c["error"] != "" and not c["error"][0].isdigit(), (r, c)
            continue
        assert r["error"] == pytest.approx(float(c["error"]), rel=1e-5, abs=1e-9), r["model"]
        assert isinstance(r["material"], brdfkit.Material)
    errors = [r["error"] for r in rows if "error" in r]
    assert errors == sorted(errors) and rows[0]["error"] < 1e-3  # the Lambertian template recovers it
