#!/usr/bin/python3
"""Tests of the benchmark report (tools/report/report.py, plots.py) and the comparison (compare.py) on a
recorded run: tests/report/data/bench_small.json is a real `tools/bench-report --quick --filter ...`
output (see tests/report/data/README.md). The cases that need other data derive it from that file in a
temporary folder (an injected slowdown, a ceiling made too low, another machine).

    /usr/bin/python3 tests/report/test_report.py [Report|Compare|-v ...]
"""
from __future__ import annotations

import copy
import io
import json
import os
import re
import struct
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET
from contextlib import redirect_stdout, redirect_stderr

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools", "report"))

import benchdata  # noqa: E402
import compare  # noqa: E402
import report  # noqa: E402

DATA = os.path.join(HERE, "data", "bench_small.json")


def load_data():
    with open(DATA, encoding="utf-8") as f:
        return json.load(f)


def write(folder, name, data):
    path = os.path.join(folder, name)
    with open(path, "w", encoding="utf-8") as f:
        json.dump(data, f)
    return path


def scale(data, pattern, factor):
    """Multiplies items/s (and bytes/s) of every run whose name matches `pattern`."""
    for b in data["benchmarks"]:
        if re.search(pattern, b.get("run_name", b["name"])):
            for key in ("items_per_second", "bytes_per_second"):
                if key in b and b.get("aggregate_name") not in ("cv",):
                    b[key] *= factor
    return data


def quiet(fn, *args):
    with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
        return fn(*args)


def run_report(folder, data):
    path = write(folder, "bench.json", data)
    out = os.path.join(folder, "report")
    status = quiet(report.main, [path, "--out", out, "--command", "test"])
    with open(os.path.join(out, "report.md"), encoding="utf-8") as f:
        return status, f.read(), out


def table_rows(markdown, heading):
    """The table lines of the section starting at `heading`."""
    section = markdown.split(heading, 1)[1].split("\n## ", 1)[0]
    return [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("|---")]


class Report(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.status, cls.md, cls.out = run_report(cls.tmp.name, load_data())

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_section_and_table_is_there(self):
        self.assertEqual(self.status, 0)
        for heading in ("## Machine", "## Goals", "## Summary", "## Streaming stores", "## One core vs all cores",
                        "## Memory ceilings", "## Plots", "## All benchmarks"):
            self.assertIn(heading, self.md)
            if heading != "## Plots":
                self.assertGreater(len(table_rows(self.md, heading)), 1, heading)
        # The machine block names what the issue asks for.
        machine = "\n".join(table_rows(self.md, "## Machine"))
        for label in ("CPU", "caches", "SIMD", "memory ceilings", "governor", "load average", "compiler, flags",
                      "gimbal"):
            self.assertIn(f"| {label} |", machine)
        self.assertIn("after", machine)  # the load average after the run (tools/bench-report --set-context)

    def test_busy_warning_from_the_measured_cpu_use(self):
        # tools/bench-report measures the other processes' share of the CPUs' time during the run: that
        # decides, not the load average after the run, which counts the run's own threads.
        data = load_data()
        data["context"].update({"load_avg": [0.1, 0.2, 0.3], "gimbal_load_after": "1.90 1.20 0.80",
                                "gimbal_others_cpu": "0.012", "gimbal_steal": "0.0000"})
        a = report.Analysis(*benchdata.parse(data))
        self.assertFalse([w for w in report.busy_warnings(a) if "busy" in w])
        machine = "\n".join(report.machine_block(a, "test"))
        self.assertIn("| other CPU use | 1.2% of the CPUs' time by other processes during the run, 0.0% taken by "
                      "the hypervisor (steal)", machine)
        self.assertIn("after 1.90 1.20 0.80 (this run's own threads included)", machine)
        data["context"].update({"gimbal_others_cpu": "0.25", "gimbal_steal": "0.15"})
        busy = [w for w in report.busy_warnings(report.Analysis(*benchdata.parse(data))) if "busy" in w]
        self.assertEqual(len(busy), 1)
        self.assertIn("busy during the run (other processes 25.0% and the hypervisor (steal) 15.0% of the CPUs' time)",
                      busy[0])
        data["context"].update({"gimbal_others_cpu": "0.05", "gimbal_steal": "0.12"})
        busy = [w for w in report.busy_warnings(report.Analysis(*benchdata.parse(data))) if "busy" in w]
        self.assertEqual(len(busy), 1)
        self.assertIn("(the hypervisor (steal) 12.0% of the CPUs' time)", busy[0])

    def test_busy_warning_without_a_measurement_reads_the_load_before_the_run(self):
        data = load_data()  # recorded before the run measured other processes: load 5.8 before and after
        a = report.Analysis(*benchdata.parse(data))
        self.assertTrue([w for w in report.busy_warnings(a) if "looked busy (load average 5.81 before the run" in w])
        self.assertIn("| other CPU use | not measured (", "\n".join(report.machine_block(a, "test")))
        data["context"]["load_avg"] = [0.1, 0.2, 0.3]  # the load after the run (5.83) alone is no evidence
        self.assertFalse([w for w in report.busy_warnings(report.Analysis(*benchdata.parse(data))) if "busy" in w])

    def test_rows_carry_intervals_and_user_facing_names(self):
        self.assertNotRegex(self.md, r"issue \d")
        summary = table_rows(self.md, "## Summary")
        kernel = [r for r in summary if "| avx512 |" in r and "| 32768 |" in r]
        self.assertTrue(kernel)
        # items/s and the ratio against the naive loop each with a (lo–hi) interval
        self.assertGreaterEqual(kernel[0].count("–"), 2)
        self.assertRegex(kernel[0], r"\d \(\d[^)]*–[^)]*\)")

    def test_goals_table_names_what_it_measures(self):
        goals = table_rows(self.md, "## Goals")[1:]
        self.assertEqual(len(goals), len(report.GOALS))
        verdicts = {g["family"] + str(g["n"]) + str(g["threads"]): row for g, row in zip(report.GOALS, goals)}
        self.assertIn("× naive", verdicts["matrix327681"])
        self.assertRegex(verdicts["matrix327681"], r"\| (pass|\*\*fail\*\*) \|$")
        self.assertRegex(verdicts["matrix10000000all"], r"\| (pass|\*\*fail\*\*|\*\*ceiling error\*\* \(> 1\)) \|$")
        # Families this run did not measure say so.
        self.assertTrue(verdicts["matrix_to_euler10000000all"].endswith("| not measured |"))
        self.assertTrue(verdicts["euler_to_quat10000000all"].endswith("| not measured |"))

    def test_streaming_section_says_which_wins(self):
        rows = table_rows(self.md, "## Streaming stores")[1:]
        self.assertTrue(rows)
        for row in rows:
            self.assertRegex(row, r"\| (stream|no stream|tie \(within noise\)) \|")

    def test_plots_are_valid_svg_and_png(self):
        plots = os.path.join(self.out, "plots")
        names = sorted(os.listdir(plots))
        for stem in ("throughput_matrix_float", "speedup_matrix_float", "targets_matrix_float", "threads"):
            self.assertIn(stem + ".svg", names)
            self.assertIn(stem + ".png", names)
            self.assertIn(f"plots/{stem}.svg", self.md)
        for name in names:
            path = os.path.join(plots, name)
            if name.endswith(".svg"):
                root = ET.parse(path).getroot()
                self.assertTrue(root.tag.endswith("svg"), name)
                self.assertGreater(len(list(root.iter())), 50, name)  # drawn, not empty
            else:
                with open(path, "rb") as f:
                    head = f.read(24)
                self.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n", name)
                width, height = struct.unpack(">II", head[16:24])
                self.assertGreater(width, 200)
                self.assertGreater(height, 200)

    def test_ratio_above_a_ceiling_is_flagged(self):
        # Make the ceilings three times too slow: every memory-bound kernel then "beats" memory.
        data = scale(load_data(), r"^ceiling/", 1 / 3)
        with tempfile.TemporaryDirectory() as tmp:
            _, md, _ = run_report(tmp, data)
        self.assertIn("## Ceiling errors", md)
        errors = [line for line in md.split("## Ceiling errors", 1)[1].split("\n## ", 1)[0].splitlines()
                  if line.startswith("- `")]
        self.assertTrue(any("matrix/float/avx512/threads:2/N:10000000" in e for e in errors), errors)
        self.assertIn("⚠", md)
        goal = [r for r in table_rows(md, "## Goals") if r.startswith("| euler_to_matrix, 10^7")][0]
        self.assertIn("**ceiling error**", goal)
        # and the unchanged run has no flag for that row if its ratio is below 1
        a = report.Analysis(*benchdata.parse(load_data()))
        row = a.by_group[("matrix", "float", a.all_cores, 10_000_000)]["avx512"]
        value = a.fraction(row)[0]
        self.assertEqual(value > 1, "⚠" in [line for line in table_rows(self.md, "## Summary")
                                             if "| avx512 |" in line and "| 10^7 |" in line and "| 2 |" in line][0])

    def test_ratios_pair_repetitions_in_time(self):
        # The machine flips between a fast and a slow state that every row feels (measured here: the
        # kernel at 1.65 or 1.29 G/s, the naive loop at 39.7 or 30.5 M/s, in one run). With the times
        # gimbal_bench records, each repetition is divided by the other row's nearest in time: like
        # by like, 41.6-42.3. The ratio of the medians mixes the states: 1.29 G / 39.7 M = 32.5.
        data = load_data()
        states = {"matrix/float/avx512/threads:1/N:32768": [(1.65e9, 1.0), (1.29e9, 10.0), (1.29e9, 11.0)],
                  "matrix/float/naive/threads:1/N:32768": [(39.7e6, 1.5), (39.7e6, 2.0), (30.5e6, 10.5)]}
        seen = {name: 0 for name in states}
        for b in data["benchmarks"]:
            if b["run_type"] == "iteration" and b["name"] in states:
                b["items_per_second"], b["gimbal_t"] = states[b["name"]][seen[b["name"]]]
                seen[b["name"]] += 1
        self.assertEqual(set(seen.values()), {3})
        a = report.Analysis(*benchdata.parse(data))
        kernel = a.by_group[("matrix", "float", 1, 32768)]["avx512"]
        value, (lo, hi) = a.versus(kernel, "naive")
        self.assertAlmostEqual(value, (1.65e9 / 39.7e6 + 1.29e9 / 30.5e6) / 2, places=6)
        self.assertTrue(41.5 < lo <= value <= hi < 42.4, (value, lo, hi))
        unpaired, _ = benchdata.ratio_interval(kernel.samples, a.by_group[("matrix", "float", 1, 32768)]["naive"].samples)
        self.assertAlmostEqual(unpaired, 1.29e9 / 39.7e6, places=6)
        with tempfile.TemporaryDirectory() as tmp:
            _, md, _ = run_report(tmp, data)
        goal = [r for r in table_rows(md, "## Goals") if r.startswith("| euler_to_matrix in cache")][0]
        self.assertIn("| 41.9 (", goal)
        self.assertTrue(goal.endswith("| pass |"), goal)
        # A row without times (older files, or a repetition without gimbal_t) keeps the ratio of medians.
        for b in data["benchmarks"]:
            if b["name"] == "matrix/float/naive/threads:1/N:32768" and b["run_type"] == "iteration":
                del b["gimbal_t"]
                break
        a = report.Analysis(*benchdata.parse(data))
        value, _ = a.versus(a.by_group[("matrix", "float", 1, 32768)]["avx512"], "naive")
        self.assertAlmostEqual(value, unpaired, places=6)

    def test_a_new_family_gets_its_goal_without_code_changes(self):
        # A matrix_to_euler row (48 B per orientation, the other engineer's family) appears: its goal is
        # computed against the ceilings (its own shape is not in this run, so the copy stands in).
        data = load_data()
        template = next(b for b in data["benchmarks"]
                        if b["name"].startswith("matrix/float/avx512/threads:2/N:10000000") and b["run_type"] == "iteration")
        for k in range(3):
            b = copy.deepcopy(template)
            b["name"] = b["run_name"] = "matrix_to_euler/float/avx512/threads:2/N:10000000/real_time"
            b.pop("read_bytes_per_item", None)
            b.pop("write_bytes_per_item", None)
            b["repetition_index"] = k
            data["benchmarks"].append(b)
        with tempfile.TemporaryDirectory() as tmp:
            _, md, _ = run_report(tmp, data)
        goal = [r for r in table_rows(md, "## Goals") if r.startswith("| matrix_to_euler, 10^7")][0]
        self.assertFalse(goal.endswith("| not measured |"), goal)
        self.assertRegex(goal, r"\| (pass|\*\*fail\*\*|\*\*ceiling error\*\* \(> 1\)) \|$")
        self.assertIn("its shape was not measured", goal)
        self.assertIn("matrix_to_euler (matrices → angles), float", md)


class Compare(unittest.TestCase):
    def run_compare(self, old, new, *extra):
        with tempfile.TemporaryDirectory() as tmp:
            old_path, new_path = write(tmp, "old.json", old), write(tmp, "new.json", new)
            status = quiet(compare.main, [old_path, new_path, "--out", tmp, *extra])
            with open(os.path.join(tmp, "compare.md"), encoding="utf-8") as f:
                md = f.read()
            svg = os.path.join(tmp, "plots", "compare.svg")
            self.assertTrue(ET.parse(svg).getroot().tag.endswith("svg"))
        self.assertEqual(status, 0)
        verdicts = {}
        for line in md.split("## Every benchmark", 1)[1].splitlines():
            m = re.match(r"\| `([^`]+)` \|.*\| \**(faster|slower|same)\** \|$", line)
            if m:
                verdicts[m[1]] = m[2]
        return md, verdicts

    def test_a_2x_slowdown_is_slower_and_2_percent_is_same(self):
        old = load_data()
        new = scale(scale(load_data(), r"^matrix/float/avx512/", 0.5), r"^points_packed/", 0.98)
        md, verdicts = self.run_compare(old, new)
        _, rows = benchdata.parse(old)
        # A 2x slowdown must be found wherever the run's own spread (max/min of the repetitions) is
        # below 2, i.e. wherever a 2x change is distinguishable from the noise at all.
        halved = [r for r in rows if r.name.startswith("matrix/float/avx512/") and len(r.samples) > 1
                  and max(r.samples) / min(r.samples) < 1.9]
        self.assertGreaterEqual(len(halved), 3)
        for r in halved:
            self.assertEqual(verdicts[r.name], "slower", r.name)
        two_percent = [name for name in verdicts if name.startswith("points_packed/")]
        self.assertTrue(two_percent)
        for name in two_percent:
            self.assertEqual(verdicts[name], "same", name)
        for name, v in verdicts.items():
            if not name.startswith(("matrix/float/avx512/", "points_packed/")):
                self.assertEqual(v, "same", name)
        self.assertIn("## Changes beyond the noise", md)
        self.assertNotIn("warning", md)  # same machine, same build

    def test_identical_runs_are_the_same_with_geometric_mean_one(self):
        md, verdicts = self.run_compare(load_data(), load_data())
        self.assertTrue(verdicts)
        self.assertEqual(set(verdicts.values()), {"same"})
        self.assertRegex(md, r"\| kernels and peers \| \d+ \| 0 \| 0 \| \d+ \| 1\.000 \|")

    def test_machine_mismatch_is_warned(self):
        new = load_data()
        new["context"]["gimbal_cpu_model"] = "Some Other CPU"
        new["context"]["host_name"] = "elsewhere"
        md, _ = self.run_compare(load_data(), new)
        self.assertIn("warning: the two runs come from different machines", md)
        self.assertIn("Some Other CPU", md)
        new = load_data()
        new["context"]["gimbal_build_flags"] = "Release: -O2"
        md, _ = self.run_compare(load_data(), new)
        self.assertIn("different builds", md)

    def test_threshold_option(self):
        # A 20% slowdown is `slower` at the default 5% threshold and `same` with --threshold 0.5.
        old = load_data()
        new = scale(load_data(), r"^matrix/float/avx512/threads:1/N:32768", 0.8)
        name = "matrix/float/avx512/threads:1/N:32768"
        row = next(r for r in benchdata.parse(old)[1] if r.name == name)
        _, verdicts = self.run_compare(old, new, "--threshold", "0.5")
        self.assertEqual(verdicts[name], "same")
        if max(row.samples) / min(row.samples) < 1.15:
            _, verdicts = self.run_compare(old, new)
            self.assertEqual(verdicts[name], "slower")


if __name__ == "__main__":
    unittest.main()
