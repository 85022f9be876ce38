"""perf/run-benchmarks.sh and perf/tables.py on this build, at 1,000 fish: every part's JSON is
written, every table is made from it, and the tables' figures are the JSON's (so a counter the
benchmarks rename, or a table that reads the wrong one, fails here rather than on the docs' page).
The scripts' parts on tiny sizes: one round of thread-scaling, one movie of 1,000 fish, a sweep of
2 runs, the cost check on one run of 1,000 fish without the refit, the FMM's accuracy at 1,000.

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
    study = out.parent / "tiny-cost.toml"
    study.write_text('name = "tiny-cost"\n[run]\nsave-every = 100\n[[grid]]\nN = 1000\nT = 20\n')
    env = dict(os.environ, SHOAL_BENCH_MIN_TIME="0.01", SHOAL_BENCH_ROUNDS="1",
               SHOAL_BENCH_FILTER="/1000/[0-9]*/?[0-9]*/?m|/100/100/|/1000/600/|memory_chase/1/1|memory_triad"
               "|_leaf<.*>/10000/(8|16)/(32|64)/",
               SHOAL_MOVIE_SIZES="1000", SHOAL_SWEEP_RUNS="2", SHOAL_ACCURACY_SIZES="1000", SHOAL_COST_STUDY=str(study),
               SHOAL_COST_FIT="0")
    done = subprocess.run([os.path.join(HERE, "run-benchmarks.sh"), build, "all", str(out)],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    return str(out)


def _json(folder, part):
    with open(os.path.join(folder, f"{part}.json")) as f:
        return json.load(f)


THREADS = {"t1": "1", "t2": "2", "fmm": "2", "analysis": "2", "delaunay": "2", "delaunay-t1": "1",
           "delaunay-aged": "2", "order": "1", "threads": "1, 2", "memory": "1, 2",
           "movies": str(os.cpu_count()), "sweep-overhead": "1", "sweep-cost": "1",
           "fmm-accuracy": "2", "fmm-leaf": "2"}


def _records(folder, part):
    return _json(folder, part)["records"]


def test_every_part_is_written_whole_and_names_what_made_it(folder):
    assert sorted(os.listdir(folder)) == sorted(f"{part}.json" for part in THREADS)
    assert set(THREADS) == set(tables.PARTS) == {part for _, part in tables.TABLES.values()} | {"t2", "delaunay-t1"}
    for part, threads in THREADS.items():
        m = tables.machine(folder, part)
        assert m["compiler"] and m["flags"] and m["kokkos"].startswith("Kokkos"), part
        assert m["command"] == tables.PARTS[part], part
        assert m["threads"] == threads, part
        assert m["commit"] and m["date"][:4].isdigit(), part
    assert "perf/run-benchmarks.sh build core" in tables.describe(folder, "t1")
    assert "perf/run-benchmarks.sh build movies" in tables.describe(folder, "movies")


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


def _bench(folder, part, prefix, aggregate=None):
    return [b for b in _json(folder, part)["benchmarks"] if b["name"].startswith(prefix)
            and b.get("aggregate_name") == aggregate]


def _close(cell, value, rel=5e-3):
    """A cell of 3 significant figures (or 1-2 decimals) against the JSON's value."""
    return float(cell.replace(",", "").rstrip("×")) == pytest.approx(value, rel=rel, abs=0.051)


def test_a_repeated_benchmark_is_read_at_its_median():
    runs = [{"name": "b/10/manual_time", "run_name": "b/10/manual_time", "run_type": "iteration",
             "real_time": t} for t in (3.0, 1.0, 2.0)]
    median = {"name": "b/10/manual_time_median", "run_name": "b/10/manual_time",
              "run_type": "aggregate", "aggregate_name": "median", "real_time": 2.0}
    assert tables._median(runs + [median]) == [median]


def test_the_delaunay_table_gives_the_median_of_each_thread_count(folder):
    header, rows = tables.delaunay(folder)
    assert header[:3] == ["N", "rebuild ms", "repair ms"]
    two = _bench(folder, "delaunay", "delaunay_repair_vs_rebuild/1000/", "median")
    one = _bench(folder, "delaunay-t1", "delaunay_repair_vs_rebuild/1000/", "median")
    assert len(two) == len(one) == 1
    assert len(_bench(folder, "delaunay", "delaunay_repair_vs_rebuild/1000/")) == 3  # repetitions
    (row,) = rows
    assert row[0] == "10^3"
    assert _close(row[1], two[0]["rebuild_ms"]) and _close(row[2], two[0]["repair_ms"])
    assert _close(row[3], two[0]["speedup"], rel=0.05) and _close(row[4], one[0]["speedup"], rel=0.05)
    assert _close(row[5], two[0]["flips_per_step"]) and two[0]["flips_per_step"] > 0


def test_the_aged_delaunay_table_sets_never_beside_every_p(folder):
    header, rows = tables.delaunay_aged(folder)
    (b,) = _bench(folder, "delaunay-aged", "delaunay_repair_aged/1000/600/250/")
    (row,) = rows
    assert row[:3] == ["10^3", "250", "600"]
    assert _close(row[3], b["never_ms"]) and _close(row[4], b["every_ms"])
    change = 100 * (b["every_ms"] / b["never_ms"] - 1)
    assert float(row[5].replace("−", "-").rstrip(" %")) == pytest.approx(change, abs=0.51)


def test_the_order_table_has_index_order_and_a_resort_every_10(folder):
    header, rows = tables.order(folder)
    assert [r[:2] for r in rows] == [["10^3", "index"], ["10^3", "Morton, every 10"]]
    for row, every in zip(rows, (0, 10)):
        (b,) = _bench(folder, "order", f"whole_step_order<Kokkos::OpenMP>/1000/{every}/")
        assert _close(row[2], b["real_time"])
        for cell, key in zip(row[3:7], ("delaunay_ms", "vision_ms", "flow_ms", "update_ms")):
            assert _close(cell, b[key]), key
        assert row[7] == "" if every == 0 else _close(row[7], b["sort_ms"])


def test_the_threads_table_reads_thread_scalings_medians_and_ratios(folder):
    header, rows = tables.threads(folder)
    records = {r["threads"]: r for r in _records(folder, "threads")}
    one, two = records[1], records[2]
    (row,) = rows
    assert row[:2] == ["10^3", "1"] and one["rounds"] == two["rounds"] == 1
    step_one, step_two = row[2].split(" → ")
    assert _close(step_one, one["real_time"]) and _close(step_two, two["real_time"])
    # one round: the speed-up is that round's ratio, as thread-scaling.sh computes it
    assert two["speedup"]["real_time"] == pytest.approx(one["real_time"] / two["real_time"], rel=1e-9)
    assert _close(row[3], two["speedup"]["real_time"], rel=0.01)
    dt_one, dt_two = row[4].split(" → ")
    assert _close(dt_one, one["counters"]["delaunay_ms"]) and _close(dt_two, two["counters"]["delaunay_ms"])
    assert _close(row[5], two["speedup"]["delaunay_ms"], rel=0.01)
    assert _close(row[6], two["counters"]["dt_serial_ms"]) and _close(row[7], two["counters"]["dt_busy_ms"])


def test_the_projection_divides_each_part_as_its_scaling_says(folder):
    header, rows = tables.projection(folder, cores=56, smallest=0)
    records = {r["threads"]: r for r in _records(folder, "threads")}
    two = records[2]["counters"]
    (row,) = rows
    delaunay = two["dt_serial_ms"] + two["dt_busy_ms"] / 56
    flow = two["flow_ms"] / 28
    other = (two["vision_ms"] + two["update_ms"] + two["copies_ms"]) / 28
    assert row[0] == "10^3" and _close(row[2], delaunay) and _close(row[3], flow)
    assert _close(row[4], other)
    # the step is the sum of the parts (no re-sort below 10^5 fish: the sort's cell is empty)
    assert row[5] == "" and _close(row[1], delaunay + flow + other)
    assert tables.projection(folder) == (header, [])  # below 10^4 fish: not projected


def test_the_memory_table_gives_each_counter_and_its_ratio(folder):
    header, rows = tables.memory(folder)
    by = {}
    for r in _records(folder, "memory"):
        by.setdefault(tables._name(r), {})[r["threads"]] = r
    assert sorted(by) == ["memory_chase/1/1", "memory_triad/256"]
    assert [r[0] for r in rows] == ["1 MB, 1 chain a thread (in cache: the control)",
                                    "streaming triad, 3 × 256 MB"]
    for row, (name, counter) in zip(rows, (("memory_chase/1/1", "loads_per_us"),
                                           ("memory_triad/256", "GB_per_s"))):
        one, two = by[name][1]["counters"][counter], by[name][2]["counters"][counter]
        assert _close(row[1].split()[0], one) and _close(row[2].split()[0], two)
        assert by[name][2]["ratio"][counter] == pytest.approx(two / one, rel=1e-9)
        assert _close(row[3], two / one, rel=0.01)


def test_the_movies_table_gives_the_rate_and_the_cpu_per_frame(folder):
    header, rows = tables.movies(folder)
    (r,) = _records(folder, "movies")
    assert r["fish"] == 1000 and r["frames"] == 61
    assert rows == [["10^3", f"{r['frames_per_s']:.1f}", f"{r['cpu_s_per_frame']:.3f}"]]
    assert 0 < r["frames_per_s"] and 0 < r["cpu_s_per_frame"]


def test_the_sweep_overhead_table_sets_the_sweep_beside_the_loop(folder):
    header, rows = tables.sweep_overhead(folder)
    by = {r["what"]: r for r in _records(folder, "sweep-overhead")}
    assert sorted(by) == ["loop", "nothing-left", "summary", "sweep"]
    assert all(r["runs"] == 2 for r in by.values())
    assert rows[0][0].endswith(", 2 runs") and rows[3][0] == "`--summary-only` over the 2"
    for row, what in zip(rows, ("sweep", "loop", None, "summary", "nothing-left")):
        if what:
            assert _close(row[1], by[what]["wall_s"], rel=0) and _close(row[2], by[what]["cpu_s"], rel=0)
    per_run = 1e3 * (by["sweep"]["cpu_s"] - by["loop"]["cpu_s"]) / 2
    assert float(rows[2][2]) == pytest.approx(per_run, abs=0.051)


def test_the_cost_check_table_sets_the_estimate_beside_the_cpu_seconds(folder):
    header, rows = tables.sweep_cost(folder)
    (r,) = _records(folder, "sweep-cost")
    assert r["run"] == "T20_seed1" and r["N"] == 1000 and r["steps"] == 2000
    assert r["cpu_s"] > 0 and r["estimate_over_cpu"] == pytest.approx(r["estimated_s"] / r["cpu_s"])
    assert rows == [["`T20_seed1`", "1,000", "2,000", f"{r['estimated_s']} s",
                     f"{r['cpu_s']:.1f} s", f"{r['estimate_over_cpu']:.2f}"]]


def test_folders_of_one_day_are_ordered_by_when_they_were_measured(tmp_path):
    # the later measurement's commit sorts first by name
    for name, when in (("2026-12-25_8d9edbc_m", "2026-12-25T03:00:00+00:00"),
                       ("2026-12-25_33fdfb5_m", "2026-12-25T06:00:00+00:00"),
                       ("2026-12-24_ffff_m", "2026-12-24T23:00:00+00:00")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "fmm.json").write_text(json.dumps({"context": {"date": when}}))
    assert os.path.basename(tables.newest(str(tmp_path), part="fmm")) == "2026-12-25_33fdfb5_m"
    assert os.path.basename(tables.newest(str(tmp_path))) == "2026-12-25_33fdfb5_m"


def test_a_table_is_read_from_the_newest_folder_that_holds_its_file(tmp_path):
    for name in ("2026-01-01_a_m", "2026-02-01_b_m", "2026-03-01_c_m"):
        (tmp_path / name).mkdir()
    (tmp_path / "2026-01-01_a_m" / "movies.json").write_text("{}")
    (tmp_path / "2026-02-01_b_m" / "movies.json").write_text("{}")
    (tmp_path / "2026-03-01_c_m" / "t1.json").write_text("{}")
    assert os.path.basename(tables.newest(str(tmp_path), part="movies")) == "2026-02-01_b_m"
    assert os.path.basename(tables.newest(str(tmp_path), part="t1")) == "2026-03-01_c_m"
    with pytest.raises(FileNotFoundError,
                       match=r"holds order\.json: `perf/run-benchmarks\.sh build order` makes it"):
        tables.newest(str(tmp_path), part="order")
    with pytest.raises(FileNotFoundError, match=r"threads\.json is missing: `perf/run-benchmarks\.sh build threads`"):
        tables.load(str(tmp_path / "2026-03-01_c_m"), "threads")


def test_the_accuracy_table_gives_each_tolerance_its_order_and_its_largest_errors(folder):
    header, rows = tables.fmm_accuracy(folder)
    records = _records(folder, "fmm-accuracy")
    assert [r[0] for r in rows] == [f"`1e-{d}`" for d in range(3, 13)]
    orders = [int(r[1]) for r in rows]
    assert orders == sorted(orders) and len(set(orders)) == len(orders)  # finer: a higher order
    for row in rows:
        tol = float(row[0].strip("`"))
        mine = {r["case"]: r for r in records if r["tolerance"] == tol}
        assert sorted(mine) == ["clusters", "disc", "file"]
        assert {r["order"] for r in mine.values()} == {int(row[1])}
        for cell, key in ((row[2], "err_U"), (row[3], "err_dw")):
            for value, case in zip(cell.split(", "), ("disc", "clusters", "file")):
                assert float(value) == pytest.approx(mine[case][key], rel=0.06), (tol, case, key)
                assert 0 < mine[case][key] <= tol, (tol, case, key)  # what --flow-tol promises


def test_the_leaf_table_gives_each_order_its_fastest_leaf_and_the_defaults_ratio(folder):
    header, rows = tables.fmm_leaf(folder)
    assert header == ["backend", "N", "p = 8", "p = 16"]
    assert [r[:2] for r in rows] == [["OpenMP", "10^4"], ["Serial", "10^4"]]
    for space, row in zip(("OpenMP", "Serial"), rows):
        for p, cell in zip((8, 16), row[2:]):
            mine = {int(b["name"].split("/")[3]): b for b in _json(folder, "fmm-leaf")["benchmarks"]
                    if b["name"].startswith(f"flow_fmm_leaf<Kokkos::{space}>/10000/{p}/")}
            assert sorted(mine) == [32, 64]
            fastest = min(mine, key=lambda leaf: mine[leaf]["best_ms"])
            default = int(mine[32]["default_leaf"])
            assert default == int(mine[64]["default_leaf"])
            ratio = mine[default]["best_ms"] / mine[fastest]["best_ms"]
            assert cell == f"{fastest}: {ratio:.2f}" and ratio >= 1
