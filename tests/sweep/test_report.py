"""The results report from a small synthetic summary, and the convergence table."""

import math
import re

import numpy as np
import pytest

from solver import report, sweep
from solver.cli import main
from solver.cli.convergence import convergence_table, read_table, write_table
from solver.paper import paper_table
from solver.sweep import SweepCase

V0 = [350.0, 420.0, 500.0, 560.0, 675.0, 730.0, 800.0, 866.0]


def ri(v, a, p, v_bl):
    return a * (v**p - v_bl**p) ** (1.0 / p) if v > v_bl else 0.0


@pytest.fixture
def synthetic(tmp_path):
    """3/7 mm: V_r on a known Recht-Ipson curve, 866 m/s unfinished; 6/4 mm: paper SPH + 5."""
    rows = []
    for v in V0:
        if v == 866.0:
            s = {"v_r": None, "status": "unfinished", "particles": 100, "wall_s": 2.0}
        else:
            s = {"v_r": ri(v, 0.95, 2.2, 300.0), "status": "perforated", "particles": 100,
                 "wall_s": 2.0, "e_abs_j": 400.0, "cone_radius_mm": 12.0}
        rows.append(sweep.summary_row(SweepCase(3.0, 7.0, v, 1.0), s, process_wall_s=3.0))
    t5 = paper_table(5)
    for v, vr in zip(t5["v0"], t5["v_r_sph"], strict=True):
        rows.append(sweep.summary_row(SweepCase(6.0, 4.0, float(v), 1.0),
                                      {"v_r": float(vr) + 5.0, "status": "perforated",
                                       "particles": 120, "wall_s": 3.0}, process_wall_s=4.0))
    d = tmp_path / "sweep"
    d.mkdir()
    sweep.write_summary(d / "summary.csv", rows)
    sweep.write_manifest(d, ["sweep", "--ceramic-mm", "3,6", "--out", str(d)],
                         [SweepCase(3.0, 7.0, 350.0, 1.0)], ["--quarter"], 1)
    conv = [sweep.summary_row(SweepCase(3.0, 7.0, 675.0, dx),
                              {"v_r": vr, "status": "perforated", "particles": n,
                               "peak_von_mises_backing_mpa": vm, "wall_s": 1.0})
            for dx, vr, n, vm in [(2.0, 600.0, 1000, 400.0), (1.0, 630.0, 8000, 420.0)]]
    write_table(tmp_path / "convergence.csv", convergence_table(conv))
    return d, tmp_path / "convergence.csv"


def test_convergence_table_changes():
    rows = [sweep.summary_row(SweepCase(3.0, 7.0, 675.0, dx),
                              {"v_r": vr, "status": "perforated", "particles": 1,
                               "peak_von_mises_backing_mpa": vm})
            for dx, vr, vm in [(1.0, 630.0, 420.0), (2.0, 600.0, 400.0), (1.5, 615.0, 410.0)]]
    table = convergence_table(rows)
    assert [r["spacing_mm"] for r in table] == [2.0, 1.5, 1.0]
    assert math.isnan(table[0]["vm_change_pct"])
    assert table[1]["vm_change_pct"] == pytest.approx(2.5)         # 400 -> 410
    assert table[2]["v_r_change_pct"] == pytest.approx(100 * 15 / 615)


def test_report_tables_stats_fits_and_figures(synthetic, tmp_path):
    sweep_dir, conv = synthetic
    out = tmp_path / "docs" / "results.md"
    assert main(["report", str(sweep_dir), "--out", str(out), "--convergence", str(conv)]) == 0
    text = out.read_text()
    # the commands from sweep.json are quoted
    assert f"python -m solver sweep --ceramic-mm 3,6 --out {sweep_dir}" in text
    # 6/4 mm: ours = paper SPH + 5 m/s at all 8 speeds
    sec64 = text.split("## SiC 6 mm")[1].split("## ")[1]
    assert "vs the paper's SPH (8 points): max |diff| 5.0 m/s" in sec64
    assert "mean |diff| 5.0 m/s" in sec64
    # the overall summary, by hand: 7 valid 3/7 points on the curve and 8 at +5 m/s
    t4 = paper_table(4)
    d37 = [abs(ri(v, 0.95, 2.2, 300.0) - p) for v, p in zip(t4["v0"], t4["v_r_sph"],
                                                                strict=True) if v != 866.0]
    d = np.array(d37 + [5.0] * 8)
    summary = text.split("## Summary of the residual-velocity differences")[1].split("## ")[0]
    assert (f"vs the paper's SPH columns (tables 4-5) (15 points): max |diff| {d.max():.1f} m/s"
            in summary)
    assert f"mean |diff| {d.mean():.1f} m/s" in summary
    # the unfinished row is shown, not compared
    assert re.search(r"\| 866 \| - \| unfinished \| 815\.6 \| - \|", text)
    # the Recht-Ipson fit to the 3/7 points recovers the curve they were made from
    fits = text.split("## Recht-Ipson fits")[1]
    assert re.search(r"\| 3/7 mm, dx 1 mm \| 2\.20 \| 0\.950 \| 300 \| 0\.0 \| 7 \|", fits)
    # convergence section and every linked figure exists
    assert "## Resolution study" in text and "| 2 | 1000 | 400.0 | - | 600.0 |" in text
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(links) == 5  # 2 groups x (V_r, E_abs) + convergence
    for link in links:
        png = out.parent / link
        assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_reads_a_bare_csv_and_rejects_a_foreign_one(synthetic, tmp_path):
    sweep_dir, _ = synthetic
    alone = tmp_path / "alone"
    alone.mkdir()
    (alone / "sweep_1mm.csv").write_text((sweep_dir / "summary.csv").read_text())
    out = report.write_report(alone / "sweep_1mm.csv", tmp_path / "r.md")
    assert "the commands are not recorded" in out.read_text()
    assert "## SiC 6 mm / Al 6061-T651 4 mm, spacing 1 mm" in out.read_text()
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a sweep summary"):
        report.write_report(bad, tmp_path / "r2.md")
    assert main(["report", str(tmp_path / "missing")]) == 2


def test_convergence_csv_round_trip(tmp_path):
    rows = [sweep.summary_row(SweepCase(3.0, 7.0, 675.0, 1.0),
                              {"v_r": 1.0, "status": "stopped", "particles": 3,
                               "peak_von_mises_backing_mpa": 2.0})]
    write_table(tmp_path / "c.csv", convergence_table(rows))
    back = read_table(tmp_path / "c.csv")
    assert back[0]["status"] == "stopped" and back[0]["particles"] == 3.0
    assert math.isnan(back[0]["vm_change_pct"])


def test_rebound_counts_as_zero_in_the_differences():
    rows = [sweep.summary_row(SweepCase(3.0, 7.0, 350.0, 1.0),
                              {"v_r": -30.0, "status": "rebound"}),
            sweep.summary_row(SweepCase(3.0, 7.0, 420.0, 1.0),
                              {"v_r": 350.1, "status": "perforated"})]
    (group,) = report.group_rows(rows)
    text = report.velocity_section(group)
    assert "| 350 | -30.0 | rebound | 280.3 | -280.3 |" in text  # table 4: 280.3 at 350 m/s
    # |0 - 280.3| and |350.1 - 360.1|: max 280.3, mean 145.15
    assert "max |diff| 280.3 m/s" in text and "mean |diff| 145.2 m/s" in text


def test_momentum_section_counts_the_points_above_the_plug_bound():
    # 3/7 mm at 675 m/s, by hand: plug of the projectile's radius 6.35 mm through 3 mm SiC
    # (3215 kg/m^3) and 7 mm Al 6061-T651 (2703 kg/m^3): pi 6.35e-3^2 (9.645 + 18.921) kg/m^2
    # = 3.6195 g; projectile 14.92 g -> bound 675 * 14.92 / 18.54 = 543.2 m/s (the paper's
    # 625.4 m/s lies above it); least absorbed energy 0.5 * 14.92e-3 (675^2 - 543.2^2) = 1197 J
    plug = math.pi * 6.35e-3**2 * (3e-3 * 3215.0 + 7e-3 * 2703.0)
    m_p = 14.92e-3
    bound = 675.0 * m_p / (m_p + plug)
    assert bound == pytest.approx(543.2, abs=0.1)
    rows = [sweep.summary_row(SweepCase(3.0, 7.0, 675.0, 1.0),
                              {"v_r": bound + 1.0, "status": "perforated",
                               "e_abs_j": 1000.0}),
            sweep.summary_row(SweepCase(3.0, 7.0, 800.0, 1.0),
                              {"v_r": 300.0, "status": "perforated", "e_abs_j": 3000.0})]
    text = report.momentum_section(report.group_rows(rows))
    assert "| 3/7 | 675 | 543.2 |" in text
    assert "| 1197 | 481 | 1000 |" in text  # least E_abs, the paper's (table 6), ours
    # the paper's tables 4: 625.4 and 748.9 m/s, both above their bounds (543.2, 643.8)
    assert "above the bound of the SiC+Al plug at 2 of its 2 speeds" in text
    assert "1 of 2 points above the bound (by up to 1.0 m/s)" in text
