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
import plan  # noqa: E402
import report  # noqa: E402

DATA = os.path.join(HERE, "data", "bench_small.json")
# A goal's verdict cell: pass or fail (maybe marginal), or a ceiling error.
VERDICT = r"\| (pass|\*\*fail\*\*)( \(marginal[^|]*\))? \||\| \*\*ceiling error\*\* \(> 1\) \|$"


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
        for heading in ("## Verdict", "## Headline", "## Machine", "## Summary", "## Streaming stores", "## One core vs all cores",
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
        goals = table_rows(self.md, "## Verdict")[1:]
        self.assertEqual(len(goals), len(report.GOALS))
        verdicts = {g["family"] + str(g["n"]) + str(g["threads"]): row for g, row in zip(report.GOALS, goals)}
        self.assertIn("× `naive`", verdicts["matrix327681"])
        self.assertRegex(verdicts["matrix327681"], VERDICT)
        self.assertRegex(verdicts["matrix10000000all"], VERDICT)
        self.assertIn("memory-bound: `copy/nt`", verdicts["matrix10000000all"])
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
        goal = [r for r in table_rows(md, "## Verdict") if r.startswith("| euler_to_matrix, 10^7")][0]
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
        # A goal pairs each repetition of its kernel with the peer's nearest: 41.6, 42.3, 42.3.
        goal = [r for r in table_rows(md, "## Verdict") if r.startswith("| euler_to_matrix in cache")][0]
        self.assertIn("| 42.3 (41.6–42.3) |", goal)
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
        goal = [r for r in table_rows(md, "## Verdict") if r.startswith("| matrix_to_euler, 10^7")][0]
        self.assertFalse(goal.endswith("| not measured |"), goal)
        self.assertRegex(goal, VERDICT)
        self.assertIn("its shape was not measured", goal)
        self.assertIn("matrix_to_euler (matrices → angles), float", md)


def synthetic(rows, **context):
    """A gimbal_bench JSON of the given rows: {name: (items/s samples, end times)}, with the counters
    the real rows carry (bytes per item and their split from the family's shape)."""
    ctx = {"gimbal_all_cores": "2", "gimbal_active_target": "avx512", "gimbal_ceiling_min_bytes": "200000000",
           "date": "2026-12-22T10:00:00+00:00", "gimbal_cpu_model": "Test CPU"}
    ctx.update(context)
    benchmarks = []
    for name, row in rows.items():
        samples, times = row[0], row[1]
        best = row[2] if len(row) > 2 else [None] * len(samples)  # each repetition's fastest call
        m = benchdata.NAME.match(name)
        family, type_ = m["family"], m["type"]
        extra = {"bytes_per_item": 1}
        if family in benchdata.KNOWN_SHAPES:
            read, written = benchdata.KNOWN_SHAPES[family]
            size = 4 if type_ == "float" else 8
            extra = {"bytes_per_item": (read + written) * size, "read_bytes_per_item": read * size,
                     "write_bytes_per_item": written * size}
        run_name = name + ("/real_time" if int(m["threads"]) > 1 else "")
        for k, (x, t, f) in enumerate(zip(samples, times, best)):
            b = dict(name=run_name, run_name=run_name, run_type="iteration", repetition_index=k,
                     items_per_second=x, gimbal_t=t, **extra)
            if f is not None:
                b["gimbal_best_items_per_second"] = f
            benchmarks.append(b)
    return {"context": ctx, "benchmarks": benchmarks}


def rounds(rates, states, start=0.0):
    """Per row, the samples of len(states) rounds: rate x the machine's speed in that round, ended a
    second apart within the round (the rows of one goal run back to back)."""
    out = {}
    for i, (name, rate) in enumerate(rates.items()):
        out[name] = ([rate * f for f in states], [start + 10.0 * r + i for r in range(len(states))])
    return out


# The machine flips between a fast and a slow state (every row feels it): 11 rounds.
STATES = [1.0, 0.8, 0.8, 1.0, 1.0, 0.8, 1.0, 0.8, 0.8, 1.0, 1.0]
QUAT = "euler_to_quat/float/avx512/threads:2/N:10000000"
QUAT_INCACHE = "euler_to_quat/float/avx512/threads:1/N:32768"


def quat_rows(ceiling_gbs, incache_rate, kernel_rate):
    """euler_to_quat's goal rows: the kernel at 10^7 on 2 cores, its r3w4 ceilings, its one-core rate in cache."""
    return rounds({QUAT: kernel_rate, "ceiling/r3w4/nt/threads:2/N:480000000": ceiling_gbs * 1e9,
                   "ceiling/r3w4/normal/threads:2/N:480000000": 0.7 * ceiling_gbs * 1e9,
                   QUAT_INCACHE: incache_rate}, STATES)


def goal_row(md, prefix):
    return [r for r in table_rows(md, "## Verdict") if r.startswith("| " + prefix)][0]


class Goals(unittest.TestCase):
    """The verdict: each goal against the limit that applies, paired in time (the machine's speed states
    cancel: every result below is exact although the rates move by 20%), and no verdict when busy."""

    def report(self, rows, **context):
        with tempfile.TemporaryDirectory() as tmp:
            status, md, out = run_report(tmp, synthetic(rows, gimbal_others_cpu="0.001", gimbal_steal="0", **context))
            self.assertEqual(status, 0)
            self.headline = None
            if os.path.exists(os.path.join(out, "headline.md")):
                with open(os.path.join(out, "headline.md"), encoding="utf-8") as f:
                    self.headline = f.read()
        return md

    def test_memory_bound_kernel_is_judged_against_the_ceiling(self):
        # 28 GB/s of 28 B orientations is 1 G/s; two cores of 1 G/s in cache could do 2 G/s.
        md = self.report(quat_rows(28, 1.0e9, 0.93e9))
        row = goal_row(md, "euler_to_quat, 10^7")
        self.assertIn("| 0.930 (0.930–0.930) | 0.0% | ≥ 0.9 | memory-bound: `r3w4/nt`", row)
        self.assertTrue(row.endswith("| pass |"), row)
        self.assertIn(f"**1 of 1 goals pass** ({len(report.GOALS) - 1} not measured in this run); every interval "
                      "is within ±5%", md)
        self.assertIn("The machine was quiet: other processes took 0.1%", md)

    def test_compute_bound_kernel_is_judged_against_its_cores(self):
        # Memory allows 2 G/s, the two cores 2 x 0.6 G/s: 1.1 G/s is 0.917 of what they can do
        # (against the memory alone it would be 0.55, a fail the kernel cannot help on this machine).
        md = self.report(quat_rows(56, 0.6e9, 1.1e9))
        row = goal_row(md, "euler_to_quat, 10^7")
        self.assertIn("| 0.917 (0.917–0.917) |", row)
        self.assertIn("compute-bound: 2 × 600 M/s in cache", row)
        self.assertTrue(row.endswith("| pass |"), row)
        md = self.report(quat_rows(56, 0.6e9, 0.9e9))
        self.assertTrue(goal_row(md, "euler_to_quat, 10^7").endswith("| **fail** |"))

    def test_a_noisy_goal_is_flagged_and_a_marginal_one_says_so(self):
        rows = quat_rows(28, 1.0e9, 0.9e9)
        samples, times = rows[QUAT]
        noise = [1.12, 0.9, 1.1, 0.88, 1.0, 1.13, 0.87, 1.1, 0.9, 1.0, 1.02]
        rows[QUAT] = ([x * e for x, e in zip(samples, noise)], times)
        md = self.report(rows)
        row = goal_row(md, "euler_to_quat, 10^7")
        self.assertIn("(marginal: the interval spans the bar)", row)
        self.assertIn("1 of them without an interval within ±5% of the median", md)

    def test_two_memory_states_are_judged_apart(self):
        # 26 rounds with the memory fast, then 16 with it at half speed (every ceiling feels it): the
        # kernel reaches 0.8 of its ceiling in the fast state and 0.97 in the slow one. Pooled, the
        # median would fall between; judged apart, each state's value is exact and the verdict is the
        # state most repetitions met, the other given beside it.
        states = [1.0] * 26 + [0.5] * 16
        ceiling = 28e9
        rows = rounds({"ceiling/r3w4/nt/threads:2/N:480000000": ceiling,
                       "ceiling/r3w4/normal/threads:2/N:480000000": 0.7 * ceiling, QUAT_INCACHE: 5e9}, states)
        rows[QUAT] = ([0.8e9 * f if f == 1.0 else 0.97e9 * f for f in states],
                      [10.0 * r + 3 for r in range(len(states))])
        md = self.report(rows)
        row = goal_row(md, "euler_to_quat, 10^7")
        self.assertIn("| 0.800 (0.800–0.800) | 0.0% |", row)
        self.assertIn("judged in the fast memory state (26 repetitions); in the slow state 0.970 (0.970–0.970) (16)", row)
        self.assertTrue(row.endswith("| **fail** |"), row)
        self.assertIn("The memory changed speed during the run", md)
        # Fewer than STATE_MIN_REPS in the slow state: judged in the fast one, the rest counted.
        short = {name: (samples[:30], times[:30]) for name, (samples, times) in rows.items()}
        row = goal_row(self.report(short), "euler_to_quat, 10^7")
        self.assertIn("| 0.800 (0.800–0.800) |", row)
        self.assertIn("4 in the slow state, too few to judge", row)
        # One state (the 20% flips of STATES are below STATE_GAP): no split, no sentence.
        md = self.report(quat_rows(28, 1.0e9, 0.93e9))
        self.assertNotIn("memory state", goal_row(md, "euler_to_quat, 10^7"))
        self.assertNotIn("The memory changed speed", md)

    def test_a_large_rows_repetition_is_its_fastest_call(self):
        # Sub-second dips slow the means of six of the kernel's eleven repetitions and one of the
        # ceiling's, not their fastest calls: judged on those, the goal is exact.
        rows = quat_rows(28, 1.0e9, 0.93e9)
        kernel_dips = {1: 0.5, 2: 0.6, 4: 0.7, 5: 0.6, 6: 0.8, 8: 0.5}
        for name, dips in ((QUAT, kernel_dips), ("ceiling/r3w4/nt/threads:2/N:480000000", {7: 0.4})):
            samples, times = rows[name]
            rows[name] = ([x * dips.get(k, 1.0) for k, x in enumerate(samples)], times, list(samples))
        row = goal_row(self.report(rows), "euler_to_quat, 10^7")
        self.assertIn("| 0.930 (0.930–0.930) | 0.0% |", row)
        # A row that did not time its calls keeps its means.
        samples, times, _ = rows[QUAT]
        rows[QUAT] = (samples, times)
        self.assertNotIn("| 0.930 (0.930–0.930) |", goal_row(self.report(rows), "euler_to_quat, 10^7"))

    def test_a_ceiling_measured_elsewhere_is_no_pair(self):
        # A ceiling of the same proportion (r6w8 is 3:4) measured once, far from the goal's block (the
        # grid), in a fast moment: it is no pair for the block's repetitions, which keep their own.
        rows = quat_rows(28, 1.0e9, 0.93e9)
        rows["ceiling/r6w8/nt/threads:2/N:480000000"] = ([60e9], [500.0])
        row = goal_row(self.report(rows), "euler_to_quat, 10^7")
        self.assertIn("| 0.930 (0.930–0.930) |", row)
        # Within the window it is the best ceiling of the proportion, and the limit.
        rows["ceiling/r6w8/nt/threads:2/N:480000000"] = ([40e9 * f for f in STATES], [10.0 * r + 2.5 for r in range(11)])
        row = goal_row(self.report(rows), "euler_to_quat, 10^7")
        self.assertIn("| 0.651 (0.651–0.651) |", row)  # 0.93 G/s of 40 GB/s / 28 B
        self.assertIn("memory-bound: `r6w8/nt` 40.0 GB/s", row)

    def test_a_busy_machine_gets_no_verdict(self):
        with tempfile.TemporaryDirectory() as tmp:
            _, md, _ = run_report(tmp, synthetic(quat_rows(28, 1.0e9, 0.93e9), gimbal_others_cpu="0.31"))
        verdict = md.split("## Verdict", 1)[1]
        self.assertTrue(verdict.lstrip().startswith("**Inconclusive: other processes took 31.0% of the CPUs**"),
                        verdict[:200])
        self.assertNotIn("goals pass", verdict.split("## ", 1)[0])
        self.assertTrue(goal_row(md, "euler_to_quat, 10^7").endswith("| no verdict (busy machine) |"))

    def test_goal_of_another_tools_rows(self):
        # A tool that is not gimbal_bench (the Python package's benchmark, say) writes its rows in the
        # same layout; report.py BENCH.json MORE.json judges its goals, one entry each in goals.py.
        extra = rounds({"python_as_euler/double/gimbal/threads:2/N:1000000": 5e7,
                        "python_as_euler/double/scipy/threads:2/N:1000000": 4e5}, STATES)
        benchmarks = synthetic(extra)["benchmarks"]
        goal = dict(what="as_euler('ZYX'), N = 10^6 float64: × scipy", family="python_as_euler", type="double",
                    threads="all", n=1_000_000, impl="gimbal", versus=("impl", "scipy"), minimum=100,
                    source="bench_python")
        saved = list(report.GOALS)
        report.GOALS.append(goal)
        try:
            with tempfile.TemporaryDirectory() as tmp:
                more = write(tmp, "python.json", {"context": {}, "benchmarks": benchmarks})
                main = write(tmp, "bench.json", synthetic(quat_rows(28, 1.0e9, 0.93e9), gimbal_others_cpu="0"))
                quiet(report.main, [main, more, "--out", tmp, "--no-plots"])
                with open(os.path.join(tmp, "report.md"), encoding="utf-8") as f:
                    md = f.read()
                with open(os.path.join(tmp, "verdict.json"), encoding="utf-8") as f:
                    verdict = json.load(f)
        finally:
            report.GOALS[:] = saved
        row = goal_row(md, "as_euler('ZYX')")
        self.assertIn("| 125.0 (125.0–125.0) |", row)
        self.assertTrue(row.endswith("| pass |"), row)
        self.assertEqual([g["source"] for g in verdict["goals"]][-1], "bench_python")

    def test_headline_table_for_the_readme(self):
        rows = quat_rows(28, 1.0e9, 0.93e9)
        rows.update(rounds({"matrix/float/avx512/threads:1/N:32768": 1.3e9, "matrix/float/naive/threads:1/N:32768": 3e7,
                            "matrix/float/eigen/threads:1/N:32768": 2.6e7}, STATES, start=1000))
        self.report(rows)
        self.assertIn("| `euler_to_matrix`, N = 32768, one core | 1.3 G/s (", self.headline)
        self.assertIn("| 43.3 (43.3–43.3)× | 50.0 (50.0–50.0)× |\n", self.headline)
        self.assertNotIn("scipy", self.headline)  # no scipy rows in this run: no empty column
        self.assertIn("other processes 0.1% of the CPUs during the run", self.headline)


NAMES = """matrix/float/avx512/threads:1/N:1000
matrix/float/avx512/threads:1/N:32768
matrix/float/avx2/threads:1/N:32768
matrix/float/scalar/threads:1/N:32768
matrix/float/naive/threads:1/N:32768
matrix/float/naive/threads:1/N:10000000
matrix/float/memcpy/threads:1/N:32768
matrix/float/avx512/threads:2/N:32768/real_time
matrix/float/avx512/threads:2/N:10000000/real_time
matrix/float/avx512-stream/threads:2/N:10000000/real_time
matrix/float/scalar/threads:2/N:10000000/real_time
matrix/double/avx512-stream/threads:2/N:10000000/real_time
matrix/float/avx512/threads:2/N:100000/real_time
ceiling/copy/nt/threads:2/N:480000000/real_time
ceiling/copy/normal/threads:2/N:480000000/real_time
ceiling/r3w9/nt/threads:2/N:480000000/real_time
ceiling/r3w9/normal/threads:2/N:480000000/real_time
ceiling/read/load/threads:2/N:480000000/real_time
ceiling/r9w3/nt/threads:2/N:480000000/real_time
""".split()


class Plan(unittest.TestCase):
    """What tools/bench-report schedules: the goals' pairs back to back, the grid around them."""

    def plan(self, mode="default", **kw):
        index = plan.parse_names(NAMES)
        return plan.plan(index, "avx512", 2, mode, **kw)

    def test_goal_blocks_run_back_to_back_and_alternate(self):
        schedule, blocks = self.plan(goal_repetitions=4, repetitions=1)
        names = [n for n, _ in schedule]
        by_what = {g["what"].split(",")[0] + str(g["n"]): rows for g, rows in blocks}
        # euler_to_matrix at 10^7 divides by the copy/nt ceiling and its one-core rate in cache;
        # the in-cache goal by the naive loop. The others' rows are not in this grid.
        self.assertEqual(by_what["euler_to_matrix10000000"], ["matrix/float/avx512/threads:2/N:10000000",
                                                              "ceiling/copy/nt/threads:2/N:480000000",
                                                              "matrix/float/avx512/threads:1/N:32768"])
        self.assertEqual(by_what["euler_to_matrix in cache (N = 32768 float32768"],
                         ["matrix/float/avx512/threads:1/N:32768", "matrix/float/naive/threads:1/N:32768"])
        self.assertEqual(len(blocks), 2)
        taken = set()  # positions of the runs found, longest blocks first and left to right: a block's
        # rows can also occur across its boundary with a neighbour (another block, the grid's rows)
        for _, rows in sorted(blocks, key=lambda b: -len(b[1])):
            runs = []
            for i in range(len(names) - len(rows) + 1):
                span = set(range(i, i + len(rows)))
                if names[i:i + len(rows)] in (rows, rows[::-1]) and not taken & span:
                    runs.append(i)
                    taken |= span
            self.assertEqual(len(runs), 4, rows)  # one block a round, adjacent
            orders = [names[i:i + len(rows)] == rows for i in runs]
            self.assertEqual(orders, [True, False, True, False])  # A B C, C B A, ...
        self.assertTrue(all(t == plan.MODES["default"][3] for n, t in schedule[:3]))

    def test_default_grid(self):
        schedule, _ = self.plan(goal_repetitions=0, repetitions=2)
        grid = {n for n, _ in schedule}
        for name in ("matrix/float/avx512/threads:1/N:32768", "matrix/float/scalar/threads:1/N:32768",
                     "matrix/float/naive/threads:1/N:32768", "matrix/float/avx512-stream/threads:2/N:10000000",
                     "ceiling/r3w9/nt/threads:2/N:480000000", "ceiling/read/load/threads:2/N:480000000"):
            self.assertIn(name, grid)
        for name in ("matrix/float/avx512/threads:1/N:1000",          # neither in cache nor large
                     "matrix/float/naive/threads:1/N:10000000",       # the peers run in cache only
                     "matrix/float/scalar/threads:2/N:10000000",      # and so does the scalar target
                     "matrix/double/avx512-stream/threads:2/N:10000000",  # streaming: float only
                     "matrix/float/avx512/threads:2/N:100000",
                     "ceiling/r9w3/nt/threads:2/N:480000000"):        # no large row of that shape
            self.assertNotIn(name, grid)
        self.assertEqual(len(schedule), 2 * len(grid))
        # a group's rows run next to each other
        names = [n for n, _ in schedule]
        group = [i for i, n in enumerate(names) if plan.group_key(n) == ("matrix", "float", 1, 32768)]
        self.assertEqual(len(group), 2 * 5)
        self.assertEqual(group[:5], list(range(group[0], group[0] + 5)))

    def test_filter_and_full(self):
        schedule, blocks = self.plan(pattern="threads:1/N:32768")
        self.assertEqual([g["n"] for g, _ in blocks], [32768])
        self.assertTrue(all("threads:1/N:32768" in n for n, _ in schedule))
        schedule, _ = self.plan("full", goal_repetitions=0, repetitions=1)
        self.assertEqual({n for n, _ in schedule}, {n.replace("/real_time", "") for n in NAMES})
        # The large groups run their ceilings with them (and the ceilings run by themselves too).
        names = [n for n, _ in schedule]
        i = names.index("matrix/float/avx512/threads:2/N:10000000")
        self.assertIn("ceiling/r3w9/nt/threads:2/N:480000000", names[i:i + 6])
        self.assertEqual(len(schedule), len(NAMES) + 2 * 2)  # r3w9 normal and nt in the two large groups at 2 threads

    def test_goal_with_the_shape_of_its_family(self):
        # matrix_to_euler's shape is 9:3 (r9w3 here); its kernel row is missing, so no block.
        index = plan.parse_names(NAMES + ["matrix_to_euler/float/avx512/threads:2/N:10000000/real_time"])
        goal = next(g for g in plan.goal_table.GOALS if g["family"] == "matrix_to_euler" and g["threads"] == "all")
        self.assertEqual(plan.goal_rows(goal, index, "avx512", 2),
                         ["matrix_to_euler/float/avx512/threads:2/N:10000000", "ceiling/r9w3/nt/threads:2/N:480000000"])


    def test_large_grid_rows_run_once_and_blocks_hold_every_ceiling_of_the_proportion(self):
        index = plan.parse_names(NAMES + ["ceiling/r1w3/nt/threads:2/N:480000000/real_time",
                                          "ceiling/r1w3/normal/threads:2/N:480000000/real_time"])
        schedule, blocks = plan.plan(index, "avx512", 2, "default", goal_repetitions=0)
        count = {}
        for name, _ in schedule:
            count[name] = count.get(name, 0) + 1
        self.assertEqual(count["matrix/float/avx512/threads:1/N:32768"], 2)
        self.assertEqual(count["matrix/float/avx512-stream/threads:2/N:10000000"], 1)
        self.assertEqual(count["ceiling/r3w9/nt/threads:2/N:480000000"], 1)
        # euler_to_matrix's goals divide by copy/nt, named; a goal of the family's shape (3:9) takes
        # every ceiling of that proportion, r1w3 included.
        goal = dict(next(g for g in plan.goal_table.GOALS if g["family"] == "matrix" and g["n"] == 10**7),
                    versus=("limit",))
        rows = plan.goal_rows(goal, index, "avx512", 2)
        self.assertEqual(rows[1:-1], ["ceiling/r1w3/normal/threads:2/N:480000000", "ceiling/r1w3/nt/threads:2/N:480000000",
                                      "ceiling/r3w9/normal/threads:2/N:480000000", "ceiling/r3w9/nt/threads:2/N:480000000"])

    def test_top_up_runs_more_rounds_of_the_wide_goals_only(self):
        index = plan.parse_names(NAMES)
        _, blocks = plan.plan(index, "avx512", 2, "default")
        wide_goal, wide_rows = next((g, r) for g, r in blocks if g["n"] == 10**7)
        narrow_goal = next(g for g, _ in blocks if g["n"] != 10**7)
        with tempfile.TemporaryDirectory() as tmp:
            verdict = {"goals": [dict(what=wide_goal["what"], source="gimbal_bench", value=0.8, half_width=0.09),
                                 dict(what=narrow_goal["what"], source="gimbal_bench", value=40, half_width=0.01)]}
            verdict_path = write(tmp, "verdict.json", verdict)
            # The first run: each repetition 0.1 s after the one before, the first of each row 1 s (setup).
            benchmarks, t = [], 0.0
            for k in range(3):
                for name in wide_rows:
                    t += 1.0 if k == 0 else 0.1
                    benchmarks.append(dict(name=name, run_name=name, run_type="iteration", gimbal_t=t))
            bench_path = write(tmp, "bench.json", {"benchmarks": benchmarks})
            # The same costs estimate a schedule: each row's first repetition at its costliest.
            seconds, unknown = plan.estimate([(n, 0.03) for n in wide_rows] * 3 + [("new/row", 0.03)],
                                             plan.row_costs(bench_path))
            self.assertAlmostEqual(seconds, plan.PROCESS_START + len(wide_rows) * (1.0 + 2 * 0.1) + 0.1)
            self.assertEqual(unknown, 1)
            schedule, blocks, count = plan.top_up(index, "avx512", 2, verdict_path, bench_path, 12.05 + plan.PROCESS_START, 0.03)
            # The process's start and 3 s of setup, then 0.3 s a round: 30 rounds in 12 s more.
            self.assertEqual(count, 30)
            self.assertEqual([g["what"] for g, _ in blocks], [wide_goal["what"]])
            names = [n for n, _ in schedule]
            self.assertEqual(names[:6], wide_rows + wide_rows[::-1])
            self.assertEqual(len(names), 30 * len(wide_rows))
            self.assertTrue(all(t == 0.03 for _, t in schedule))
            # Nothing wide, or no two rounds in the budget: no top-up.
            self.assertEqual(plan.top_up(index, "avx512", 2, verdict_path, bench_path, 3.5 + plan.PROCESS_START, 0.03)[0], [])
            verdict["goals"][0]["half_width"] = 0.04
            write(tmp, "verdict.json", verdict)
            self.assertEqual(plan.top_up(index, "avx512", 2, verdict_path, bench_path, 12.0, 0.03)[:2], ([], []))

    def test_a_top_up_run_is_appended_after_the_first(self):
        with tempfile.TemporaryDirectory() as tmp:
            first = write(tmp, "bench.json", {"context": {"a": "1"}, "benchmarks": [
                dict(name="x", run_type="iteration", gimbal_t=5.0), dict(name="y", run_type="iteration", gimbal_t=9.0)]})
            second = write(tmp, "top-up.json", {"context": {"a": "2"}, "benchmarks": [
                dict(name="x", run_type="iteration", gimbal_t=2.0)]})
            report.append_run(first, second)
            with open(first, encoding="utf-8") as f:
                data = json.load(f)
            self.assertEqual([b["gimbal_t"] for b in data["benchmarks"]], [5.0, 9.0, 12.0])
            self.assertEqual(data["context"]["a"], "1")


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
