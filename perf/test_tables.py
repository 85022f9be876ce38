"""perf/run-benchmarks.sh and perf/tables.py on this build, at 1,000 fish: every part's JSON is
written, every table is made from it, and the tables' figures are the JSON's (so a counter the
benchmarks rename, or a table that reads the wrong one, fails here rather than on the docs' page).

    SHOAL_BENCH=build/perf/shoal_bench python3 -m pytest perf/test_tables.py
"""
import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import tables  # noqa: E402


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("results") / "2026-01-01_abc_test"
    bench = os.environ["SHOAL_BENCH"]
    build = os.path.dirname(os.path.dirname(bench))
    env = dict(os.environ, SHOAL_BENCH_MIN_TIME="0.01",
               SHOAL_BENCH_FILTER="/1000/[0-9]*/?[0-9]*/?m|/100/100/")
    done = subprocess.run([os.path.join(HERE, "run-benchmarks.sh"), build, "all", str(out)],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    return str(out)


def _json(folder, part):
    with open(os.path.join(folder, f"{part}.json")) as f:
        return json.load(f)


def test_every_part_is_written_whole_and_names_what_made_it(folder):
    assert sorted(os.listdir(folder)) == ["analysis.json", "fmm.json", "t1.json", "t2.json"]
    for part in ("t1", "t2", "fmm", "analysis"):
        m = tables.machine(folder, part)
        assert m["compiler"] and m["flags"] and m["kokkos"].startswith("Kokkos")
        assert m["command"].startswith("perf/run-benchmarks.sh build ")
        assert m["threads"] == ("1" if part == "t1" else "2")
    assert "perf/run-benchmarks.sh build core" in tables.describe(folder, "t1")


def test_the_flow_kernel_table_gives_each_space_its_ns_per_pair(folder):
    header, rows = tables.flow_kernel(folder)
    by_space = {r[0]: float(r[2]) for r in rows}
    assert sorted(by_space) == ["OpenMP 1", "OpenMP 2", "Serial"]
    for part, space in (("t1", "Serial"), ("t1", "OpenMP 1"), ("t2", "OpenMP 2")):
        kokkos = "Serial" if space == "Serial" else "OpenMP"
        b = next(b for b in _json(folder, part)["benchmarks"]
                 if b["name"].startswith(f"flow_kernel<Kokkos::{kokkos}>/1000/"))
        assert by_space[space] == pytest.approx(b["ns_per_pair"], abs=5e-4)


def test_the_fmm_tables_carry_the_order_and_the_step_per_fish(folder):
    header, rows = tables.fmm(folder)
    benchmarks = [b for b in _json(folder, "fmm")["benchmarks"] if b["name"].startswith("flow_fmm<")]
    assert len(rows) == len(benchmarks) and rows
    for b in benchmarks:
        n, decade, school = b["name"].split("/")[1:4]
        row = next(r for r in rows if r[0] == tables.SCHOOLS[school] and r[2] == f"1e-{decade}")
        assert int(row[3]) == round(b["order"]) and float(row[4]) == pytest.approx(b["real_time"], abs=0.05)
    header, rows = tables.fmm_step(folder)
    assert [r[0] for r in rows] == ["1000"]
    step = next(b for b in _json(folder, "fmm")["benchmarks"] if b["name"].startswith("whole_step_fmm<"))
    assert rows[0][1] == f"{step['tolerance']:.0e}" and 0 < step["tolerance"] < 1
    assert float(rows[0][7]) == pytest.approx(float(rows[0][2]), abs=0.006)  # µs per fish at 1,000


def test_the_analysis_table_names_each_analysis_with_its_rate(folder):
    header, rows = tables.analysis(folder)
    kinds = [r[0] for r in rows]
    assert "correlation_frame" in kinds and "turn_delays" in kinds
    assert any(k.startswith("hdbscan_frame") for k in kinds)
    assert all(r[3].split()[0].replace(".", "").isdigit() for r in rows)


def test_newest_is_the_latest_date_and_a_folder_without_json_is_refused(tmp_path):
    for name in ("2026-01-02_b_m", "2025-12-31_a_m", "notes"):
        (tmp_path / name).mkdir()
    assert os.path.basename(tables.newest(str(tmp_path))) == "2026-01-02_b_m"
    with pytest.raises(FileNotFoundError):
        tables.load(str(tmp_path / "2026-01-02_b_m"), "t1")
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(FileNotFoundError, match="no results folder"):
        tables.newest(str(empty))


def test_a_repeated_benchmark_is_read_at_its_median():
    runs = [{"name": "b/10/manual_time", "run_name": "b/10/manual_time", "run_type": "iteration",
             "real_time": t} for t in (3.0, 1.0, 2.0)]
    median = {"name": "b/10/manual_time_median", "run_name": "b/10/manual_time",
              "run_type": "aggregate", "aggregate_name": "median", "real_time": 2.0}
    assert tables._median(runs + [median]) == [median]
