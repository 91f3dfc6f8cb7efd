"""The validation suite's cache and resume logic, and the quick path of one Taylor experiment."""

import json

import pytest

from solver.cli import main
from solver.validation import cache, campaign, execute
from solver.validation.suite import QUICK, build_suite, select
from solver.validation.taylor_run import taylor_case

STEEL = "Steel4340-JC1985"


def test_store_and_load_by_key(tmp_path):
    cache.store(tmp_path, "a", "k1", {"v_bl": 150.0, "nan": float("nan")})
    record = cache.load(tmp_path, "a", "k1")
    assert record["result"] == {"v_bl": 150.0, "nan": None} and record["error"] is None
    assert cache.load(tmp_path, "a", "k2") is None      # another key: stale
    assert cache.load(tmp_path, "b", "k1") is None      # never stored
    cache.path_of(tmp_path, "a").write_text("{not json")
    assert cache.load(tmp_path, "a", "k1") is None      # unreadable: run again
    cache.store(tmp_path, "c", "k1", None, error="neither end perforates")
    assert cache.load(tmp_path, "c", "k1")["error"] == "neither end perforates"


def test_key_follows_parameters_materials_and_code():
    argv = ("taylor", "--v0", "208")
    base = taylor_case(STEEL, 208.0, 25.4, 7.62, spacing_mm=1.0)
    key = cache.experiment_key(argv, base, code="c1")
    assert key == cache.experiment_key(argv, taylor_case(STEEL, 208.0, 25.4, 7.62,
                                                         spacing_mm=1.0), code="c1")
    assert key != cache.experiment_key(argv, base, code="c2")            # the physics source
    halved = taylor_case(STEEL, 208.0, 25.4, 7.62, spacing_mm=1.0, sph={"alpha": 0.5})
    assert key != cache.experiment_key(argv, halved, code="c1")          # an SPH parameter
    other = taylor_case("Steel4340", 208.0, 25.4, 7.62, spacing_mm=1.0)
    assert key != cache.experiment_key(argv, other, code="c1")           # the material set
    assert key != cache.experiment_key((*argv, "--quarter"), base, code="c1")
    # the resolved defaults are in the key, not only the overrides
    assert cache.case_inputs(base)["sph"]["alpha"] == 1.0


def _fake_source(root):
    """One small module for each entry of the fingerprint (a folder's as its core.py)."""
    for entry in cache.CODE_FILES + tuple(f for files in cache.KIND_CODE_FILES.values()
                                          for f in files):
        path = root / (entry if entry.endswith(".py") else f"{entry}/core.py")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("x = 1\n")


def test_code_fingerprint_reads_the_physics_source(tmp_path):
    _fake_source(tmp_path)
    before = cache.code_fingerprint(tmp_path)
    (tmp_path / "sph" / "core.py").write_text("y = 3\n")
    assert cache.code_fingerprint(tmp_path) != before


def test_code_fingerprint_ignores_docstrings_comments_and_layout(tmp_path):
    _fake_source(tmp_path)
    core = tmp_path / "sph" / "core.py"
    core.write_text('"""Module doc."""\n\ndef f(a):\n    """Doc."""\n    return a * 2\n')
    before = cache.code_fingerprint(tmp_path)
    core.write_text('"""Another doc."""\n# a comment\ndef f(a):\n    return a*2  # why\n')
    assert cache.code_fingerprint(tmp_path) == before
    core.write_text('def f(a):\n    return a * 3\n')
    assert cache.code_fingerprint(tmp_path) != before


def test_a_kinds_measures_change_only_that_kinds_key(tmp_path):
    _fake_source(tmp_path)
    before = {k: cache.code_fingerprint(tmp_path, kind=k) for k in ("taylor", "ballistic-limit")}
    everything = cache.code_fingerprint(tmp_path)
    (tmp_path / "validation" / "taylor.py").write_text("x = 2\n")      # the rod's measures
    assert cache.code_fingerprint(tmp_path, kind="taylor") != before["taylor"]
    assert cache.code_fingerprint(tmp_path, kind="ballistic-limit") == before["ballistic-limit"]
    assert cache.code_fingerprint(tmp_path) != everything
    (tmp_path / "sph" / "core.py").write_text("y = 2\n")               # the physics: both
    assert cache.code_fingerprint(tmp_path, kind="ballistic-limit") != before["ballistic-limit"]
    with pytest.raises(ValueError, match="unknown experiment kind"):
        cache.code_fingerprint(tmp_path, kind="plate")


def test_run_suite_resumes_and_reruns_on_a_changed_key(tmp_path, monkeypatch):
    suite = build_suite(QUICK)
    chosen = select(suite, ["taylor-4340-L25.4-V208", "v50-*6.4mm"])
    calls = []

    def fake_run(experiment, folder=None):
        calls.append(experiment.name)
        if experiment.kind == "taylor":
            return {"final_length_mm": 22.0, "mushroom_diameter_mm": 11.0, "w_mm": 8.3,
                    "status": "stopped", "particles": 100, "wall_s": 1.0,
                    "profile": {"z_mm": [0.5, 10.0], "radius_mm": [5.5, 3.9]}}
        raise execute.ExperimentFailed("neither end perforates", {"runs": []})

    monkeypatch.setattr(execute, "run_experiment", fake_run)
    log = []
    kwargs = dict(settings=QUICK, command="python -m solver validate --quick",
                  log=log.append)
    report = tmp_path / "validation.md"
    campaign.run_suite(suite, chosen, tmp_path / "out", report, **kwargs)
    assert calls == ["taylor-4340-L25.4-V208", "v50-Al6061-T651-6.4mm"]
    text = report.read_text()
    assert "`taylor-4340-L25.4-V208` | 208 | 25.4" in text and "neither end perforates" in text
    # a rerun finds both current (the failure too: it is the search's answer) and runs nothing
    pairs = campaign.run_suite(suite, chosen, tmp_path / "out", report, **kwargs)
    assert len(calls) == 2 and sum("skipped" in line for line in log) == 2
    done = {e.name: r for e, r in pairs if r is not None}
    assert set(done) == {"taylor-4340-L25.4-V208", "v50-Al6061-T651-6.4mm"}
    # a change of the physics source gives new keys: both run again
    monkeypatch.setattr(cache, "code_fingerprint", lambda root=None, kind=None: "changed")
    campaign.run_suite(suite, chosen, tmp_path / "out", report, **kwargs)
    assert len(calls) == 4


def test_one_parameter_set_is_enforced(monkeypatch):
    suite = build_suite(QUICK)[:2]
    campaign.one_parameter_set(suite)
    tuned = suite[1].__class__(**{**suite[1].__dict__,
                                  "argv": (*suite[1].argv, "--sph", "alpha=0.5")})
    with pytest.raises(ValueError, match="one set of numerical parameters"):
        campaign.one_parameter_set([suite[0], tuned])


def test_quick_taylor_experiment_end_to_end(tmp_path, capsys):
    """The 208 m/s 4340 shot (Lf 22.479 mm measured) through ``validate --quick`` at D0/8
    (0.95 mm, about 350 particles): L_f within -10 %/+10 % of the measured, in the cache and
    in the report; a second call runs nothing."""
    out, report = tmp_path / "cache", tmp_path / "validation.md"
    argv = ["validate", "--quick", "--out", str(out), "--report", str(report), "--only",
            "taylor-4340-L25.4-V208"]
    assert main(argv) == 0
    record = json.loads((out / "taylor-4340-L25.4-V208.json").read_text())
    result = record["result"]
    assert record["error"] is None and result["status"] in ("stopped", "rebound")
    assert 0.9 * 22.479 <= result["final_length_mm"] <= 1.1 * 22.479
    assert result["spacing_mm"] == pytest.approx(7.62 / 8)
    text = report.read_text()
    diff = 100 * (result["final_length_mm"] - 22.479) / 22.479
    assert f"| {result['final_length_mm']:.2f} | {diff:+.1f} % |" in text
    assert (tmp_path / "figures" / "validation" / "taylor_4340_lf_over_l0.png").is_file()
    capsys.readouterr()
    mtime = (out / "taylor-4340-L25.4-V208.json").stat().st_mtime_ns
    assert main(argv) == 0
    assert "skipped" in capsys.readouterr().err
    assert (out / "taylor-4340-L25.4-V208.json").stat().st_mtime_ns == mtime
    # the report alone, from the cache: nothing runs, not even what is missing
    report.unlink()
    assert main(["validate", "--quick", "--out", str(out), "--report", str(report),
                 "--report-only"]) == 0
    assert "running" not in capsys.readouterr().err
    assert f"| {result['final_length_mm']:.2f} | {diff:+.1f} % |" in report.read_text()
