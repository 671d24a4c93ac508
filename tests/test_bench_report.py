"""scripts/bench_report.py: merging the benchmark JSON files (no timing here)."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
import bench_report  # noqa: E402

ROW = {"name": "x per call vs y", "ours": 2.0, "baseline": 4.0, "unit": "us", "ratio": 0.5, "target": 3.0, "met": True}


def test_merge_and_table(tmp_path):
    d = tmp_path / "bench"; d.mkdir()
    (d / "qp.json").write_text(json.dumps([ROW, {**ROW, "name": "z", "target": None, "met": None}]))
    (d / "hj.json").write_text(json.dumps([{**ROW, "ours": 5.0, "ratio": 1.25, "met": False}]))
    out = tmp_path / "bench.json"
    assert bench_report.main(["--dir", str(d), "--out", str(out)]) == 0
    rows = json.loads(out.read_text())
    assert [r["topic"] for r in rows] == ["hj", "qp", "qp"]
    assert set(rows[0]) == {"topic", "name", "ours", "baseline", "unit", "ratio", "target", "met"}
    text = bench_report.table(rows)
    assert "x per call vs y" in text and text.splitlines()[1].split()[-1] == "no"   # hj: met False
    assert bench_report.table(rows, markdown=True).startswith("| topic |")


def test_malformed_file_is_one_line_error(tmp_path):
    d = tmp_path / "bench"; d.mkdir()
    (d / "bad.json").write_text(json.dumps({"name": "not a list"}))
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_report.py"), "--dir", str(d),
                        "--out", str(tmp_path / "o.json")], capture_output=True, text=True)
    assert p.returncode == 2 and "bad.json" in p.stderr and "Traceback" not in p.stderr
    with pytest.raises(ValueError, match="bad.json"):
        bench_report.load(d)


def test_passes_take_each_figure_from_its_least_pass(tmp_path):
    """make bench's passes: a figure comes from the pass with the least ours (with that pass's
    baseline and ratio); a violation in any pass makes the target not met."""
    d = tmp_path / "bench"
    rows = {1: [{**ROW, "ours": 3.5, "baseline": 7.0, "ratio": 0.5, "met": False},
                {**ROW, "name": "robots", "ours": 2.0, "met": True, "violations": 0}],
            2: [{**ROW, "ours": 2.5, "baseline": 4.5, "ratio": 2.5 / 4.5, "met": True},
                {**ROW, "name": "robots", "ours": 1.0, "met": True, "violations": 1}]}
    for p, r in rows.items():
        (d / f"pass{p}").mkdir(parents=True)
        (d / f"pass{p}" / "qp.json").write_text(json.dumps(r))
    out = tmp_path / "bench.json"
    assert bench_report.main(["--dir", str(d), "--out", str(out)]) == 0
    a, b = json.loads(out.read_text())
    assert (a["ours"], a["baseline"], a["met"], a["ours_passes"]) == (2.5, 4.5, True, [3.5, 2.5])
    assert (b["ours"], b["met"]) == (1.0, False)
