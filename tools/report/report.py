#!/usr/bin/python3
"""Turns gimbal_bench's JSON (Google Benchmark, every repetition) into the report: report.md and plots.

    /usr/bin/python3 tools/report/report.py BENCH.json [MORE.json ...] --out DIR [--command "tools/bench-report ..."]
                                            [--set-context KEY=VALUE ...] [--no-plots]

Writes DIR/report.md and DIR/plots/*.svg + *.png (Debian's python3-matplotlib; without it the
report says the plots were skipped). --set-context stores KEY=VALUE in the JSON file's context first
(tools/bench-report records the load average after the run that way), so later comparisons see it.

Rows are grouped by (FAMILY, TYPE, threads, N); every ratio divides two benchmarks of the same run,
size and thread count. Rates are medians over the repetitions; each ratio carries a 95% bootstrap
interval (resampling the repetitions of both rows). Each kernel's bytes/s is divided by the best
memory ceiling measured for its read:write shape on the same thread count (rows of at least
gimbal_ceiling_min_bytes of traffic only: memory, not cache); above 1 the ceiling is wrong and the
report says so. Standard library only, apart from the plots.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchdata as bd  # noqa: E402

# What each row is compared with, in column order: (impl, column title, how the ratio reads).
PEER_COLUMNS = [
    ("memcpy", "÷ memcpy", "items/s over glibc memcpy of the same bytes (a familiar reference, not the ceiling)"),
    ("naive", "× naive", "speed-up over the naive std::sin/std::cos loop"),
    ("reference", "× reference", "speed-up over gimbal::reference in a loop"),
    ("eigen", "× Eigen", "speed-up over Eigen"),
    ("glm", "× GLM", "speed-up over GLM"),
]
ORDER = bd.TARGETS + bd.PEERS + ["memcpy"]

from goals import GOALS, HEADLINE, HEADLINE_PEERS, incache_n  # noqa: E402

NOISE = 0.05  # a streaming choice "wins" when it is both outside the interval and more than 5% ahead


# ---- formatting ----------------------------------------------------------------------------------

def si(value, unit=""):
    if value is None:
        return "–"
    for scale, prefix in ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= scale:
            return f"{value / scale:.3g} {prefix}{unit}"
    return f"{value:.3g} {unit}".rstrip()


def gbs(value):
    return "–" if value is None else f"{value / 1e9:.1f}"


def num(r):
    if r is None:
        return "–"
    return f"{r:.3f}" if abs(r) < 10 else f"{r:.1f}"


def with_interval(value, interval):
    if value is None:
        return "–"
    if not interval or interval[0] is None:
        return num(value)
    return f"{num(value)} ({num(interval[0])}–{num(interval[1])})"


def fmt_cv(cv):
    return "–" if cv is None else f"{100 * cv:.1f}%"


def n_label(n):
    for exp in range(3, 10):
        if n == 10**exp:
            return f"10^{exp}"
    return str(n)


def sort_key(row):
    base = row.base_impl
    rank = ORDER.index(base) if base in ORDER else len(ORDER)
    return (row.family, row.type, row.threads, row.n, rank, row.impl)


# ---- analysis ------------------------------------------------------------------------------------

class Analysis:
    """Everything the tables and plots need, computed once."""

    def __init__(self, context, rows):
        self.context = context
        # A large row's repetition is its fastest call (Row.fastest_calls): its mean meets the
        # memory's sub-second dips, which its kernel and its ceiling, run back to back, do not meet
        # alike (in one run of the goals' blocks the intervals of quat_multiply and matrix_multiply
        # at 10^7 were +-8.9% and +-9.3% of the means, +-4.0% and +-3.4% of the fastest calls).
        rows = [r.fastest_calls() for r in rows]
        self.rows = [r for r in rows if r.family != "ceiling"]
        self.ceilings = [r for r in rows if r.family == "ceiling"]
        self.by_group = {}
        for r in self.rows:
            self.by_group.setdefault(r.group, {})[r.impl] = r
        self.all_cores = int(context.get("gimbal_all_cores") or context.get("num_cpus") or 1)
        self.active = context.get("gimbal_active_target", "")
        self.min_bytes = float(context.get("gimbal_ceiling_min_bytes") or 200e6)
        self.ceiling_errors = []  # (row, fraction, ceiling)
        self.states = bd.MemoryStates(self.ceilings)
        self._fraction_cache = {}

    def threads_of(self, spec):
        return self.all_cores if spec == "all" else spec

    def memory_bound(self, row):
        return bool(row.bytes_per_item) and row.n * row.bytes_per_item >= self.min_bytes

    def best_ceiling(self, row):
        """The fastest ceiling (median bytes/s) of the row's read:write proportion on its thread count;
        (ceiling, exact) where exact is False when no ceiling of that shape was measured and the
        non-temporal copy stands in."""
        shape = row.shape()
        candidates = [c for c in self.ceilings if c.threads == row.threads and c.samples and not c.error]
        if shape and sum(shape) > 0:
            q = shape[0] / (shape[0] + shape[1])
            same = [c for c in candidates if c.shape() and abs(c.read_planes / sum(c.shape()) - q) < 1e-9]
            if same:
                return max(same, key=lambda c: c.items_per_second), True
        copy = [c for c in candidates if c.type == "copy" and c.impl == "nt"]
        return (copy[0], False) if copy else (None, False)

    def shape_ceilings(self, row):
        """The ceilings (every store kind) of the row's read:write proportion on its thread count."""
        shape = row.shape()
        if not shape or sum(shape) <= 0:
            return []
        q = shape[0] / (shape[0] + shape[1])
        return [c for c in self.ceilings if c.threads == row.threads and c.samples and not c.error and c.shape()
                and abs(c.read_planes / sum(c.shape()) - q) < 1e-9]

    def ceiling(self, shape_name, stores, threads):
        for c in self.ceilings:
            if c.type == shape_name and c.impl == stores and c.threads == threads and c.samples:
                return c
        return None

    def fraction(self, row, ceiling=None):
        """(fraction, interval, ceiling row, exact shape) of row's bytes/s over a ceiling's bytes/s."""
        if not self.memory_bound(row) or not row.samples:
            return None, None, None, False
        exact = True
        if ceiling is None:
            ceiling, exact = self.best_ceiling(row)
        if ceiling is None:
            return None, None, None, False
        key = (row.key, ceiling.key)
        if key not in self._fraction_cache:
            # bytes/s = items/s * bytes_per_item for the kernel; ceilings count bytes as items.
            value, interval = bd.row_ratio(row, ceiling, row.bytes_per_item)
            self._fraction_cache[key] = (value, interval)
            if value is not None and value > 1:
                self.ceiling_errors.append((row, value, ceiling))
        value, interval = self._fraction_cache[key]
        return value, interval, ceiling, exact

    def versus(self, row, impl):
        other = self.by_group.get(row.group, {}).get(impl)
        if other is None or other is row or not other.samples or not row.samples:
            return None, None
        return bd.row_ratio(row, other)


# ---- sections ------------------------------------------------------------------------------------

def machine_block(a, command):
    c = a.context
    load = c.get("load_avg") or []
    load_after = c.get("gimbal_load_after", "")
    out = ["## Machine\n", "| | |", "|---|---|"]
    items = [
        ("CPU", f"{c.get('gimbal_cpu_model', '?')}, {c.get('num_cpus', '?')} CPUs at {c.get('mhz_per_cpu', '?')} MHz "
                f"(host `{c.get('host_name', '?')}`); all cores = {a.all_cores} threads"),
        ("caches", f"{c.get('gimbal_caches', '?')} (as the CPU reports them; a virtual machine may report odd sizes)"),
        ("SIMD", f"compiled: `{c.get('gimbal_targets', '?')}`; used by default: **`{a.active}`**; "
                 f"CPU features: `{c.get('gimbal_cpu_features', '?')}`"),
        ("memory ceilings", ceiling_summary(a)),
        ("governor", c.get("gimbal_governor", "?")),
        ("load average", f"before the run {', '.join(f'{x:.2f}' for x in load) or '?'}"
                         + (f"; after {load_after} (this run's own threads included)" if load_after else "")),
        ("other CPU use", other_cpu_use(c)),
        ("compiler, flags", f"{c.get('gimbal_compiler', '?')}; library `{c.get('gimbal_build_flags', '?')}` "
                            "(+ per-target -m flags, no -ffast-math); peers "
                            f"`{c.get('gimbal_bench_peer_flags', '?')}` ({c.get('gimbal_bench_peers', '?')})"),
        ("gimbal", f"{c.get('gimbal_version', '?')}, commit `{c.get('gimbal_git_commit', 'unknown')}`; streaming "
                   f"threshold of the point kernels {si(float(c.get('gimbal_stream_threshold_bytes') or 0), 'B')}"),
        ("run", f"{c.get('date', '?')}" + (f", `{command}`" if command else "")),
    ]
    out += [f"| {k} | {v} |" for k, v in items]
    out.append("")
    warnings = busy_warnings(a)
    out += [f"> **warning:** {w}" for w in warnings]
    if warnings:
        out.append("")
    return out


# Shares of the CPUs' time during the run taken by other processes and by the hypervisor (steal), as
# tools/bench-report measures them from /proc/stat (None where the run did not record them).
def cpu_shares(context):
    def share(key):
        try:
            return float(context[key])
        except (KeyError, TypeError, ValueError):
            return None
    return share("gimbal_others_cpu"), share("gimbal_steal")


def other_cpu_use(context):
    others, steal = cpu_shares(context)
    if others is None:
        return "not measured (tools/bench-report measures it on runs of 5 s or more)"
    text = f"{others:.1%} of the CPUs' time by other processes during the run"
    if steal is not None:
        text += f", {steal:.1%} taken by the hypervisor (steal)"
    return text + " (/proc/stat around the run, less the benchmark's own CPU time)"


# Other processes (or other virtual machines) sharing the cores during the run: measured where the
# run recorded it (more than 10% of the CPUs' time), else guessed from the load average before the
# run. The load average after the run is no evidence: it counts the run's own threads, above 1 on
# 2 cores after every run.
busy_share = 0.10


def busy_warnings(a):
    out = []
    cores = a.all_cores or 1
    others, steal = cpu_shares(a.context)
    if others is not None:
        taken = [f"other processes {others:.1%}"] if others > busy_share else []
        if steal is not None and steal > busy_share:
            taken.append(f"the hypervisor (steal) {steal:.1%}")
        if taken:
            out.append(f"the machine was busy during the run ({' and '.join(taken)} of the CPUs' time): "
                       "they shared the cores and memory, so absolute rates are low and noisy; "
                       "ratios within this run are still comparable")
    else:
        before = list(a.context.get("load_avg") or [])[:1]
        if any(x > 0.3 * cores for x in before):
            out.append(f"the machine looked busy (load average {before[0]:.2f} before the run on {cores} cores; "
                       "the run did not measure other processes' CPU use): they shared the cores and memory, so "
                       "absolute rates are low and noisy; ratios within this run are still comparable")
    noisy = sorted((r for r in a.rows + a.ceilings if r.cv is not None and r.cv > 0.05), key=lambda r: -r.cv)
    if noisy:
        worst = ", ".join(f"`{r.name}` {fmt_cv(r.cv)}" for r in noisy[:3])
        out.append(f"{len(noisy)} of {len(a.rows) + len(a.ceilings)} benchmarks vary by more than 5% between "
                   f"repetitions (cv; worst: {worst})")
    return out


def ceiling_summary(a):
    parts = []
    for threads in sorted({c.threads for c in a.ceilings}):
        copy = a.ceiling("copy", "nt", threads)
        read = a.ceiling("read", "load", threads)
        if copy or read:
            parts.append(f"{threads} thread{'s' if threads > 1 else ''}: read {gbs(read and read.items_per_second)}, "
                         f"non-temporal copy {gbs(copy and copy.items_per_second)} GB/s")
    return "; ".join(parts) + " (see Memory ceilings)" if parts else "not measured in this run"


def ceilings_section(a):
    out = ["## Memory ceilings\n",
           "Plain loops that only move bytes (bench/ceilings_loop.inc, "
           f"{a.context.get('gimbal_ceiling_vector', '?')} vectors), run interleaved with the kernels in this run, "
           "in 16 contiguous pieces of every plane a thread, each taken by whichever thread is free. Explicit bytes only: the read-for-ownership "
           "that normal stores cause is not counted (as in STREAM), so normal-store ceilings read low for "
           "what the memory moved. Shapes: `read` one plane read, `write` one plane written, `copy` 1:1, "
           "`rRwW` R planes read and W written (the kernels' proportions). A kernel is divided by the best "
           "ceiling of its proportion on the same thread count.\n"]
    if not a.ceilings:
        out += ["Not measured in this run (no benchmark with at least "
                f"{si(a.min_bytes, 'B')} of traffic was selected).", ""]
        return out
    out += ["| shape | stores | threads | GB/s (95% interval) | cv | bytes per call |", "|---|---|---:|---:|---:|---:|"]
    for c in sorted(a.ceilings, key=lambda c: (c.threads, c.type != "read", c.type != "write", c.type != "copy",
                                                c.type, c.impl)):
        if c.error:
            out.append(f"| {c.type} | {c.impl} | {c.threads} | error: {c.error} | | |")
            continue
        ci = bd.median_interval(c.samples)
        cell = f"{gbs(c.items_per_second)}" + (f" ({gbs(ci[0])}–{gbs(ci[1])})" if ci else "")
        out.append(f"| {c.type} | {c.impl} | {c.threads} | {cell} | {fmt_cv(c.cv)} | {si(c.n, 'B')} |")
    out.append("")
    return out


QUIET_SHARE = 0.02  # other processes above this share of the CPUs: no verdict
WIDE = 0.05  # a goal's interval wider than +-5% of its median is flagged


class Judged:
    """One goal measured: value, interval, the limit that bound it and the verdict."""

    def __init__(self, goal):
        self.goal = goal
        self.value = self.interval = None
        self.limit = ""  # what the value was divided by
        self.bound = ""  # "memory" or "compute" for the limit goals
        self.verdict = "not measured"
        self.state = None  # the memory state judged, when the run had two (by_state)
        self.states = []

    @property
    def half_width(self):
        if self.value is None or not self.interval or not self.value:
            return None
        return max(self.interval[1] - self.value, self.value - self.interval[0]) / abs(self.value)

    @property
    def passed(self):
        return self.verdict.startswith("pass")


PAIR_WINDOW = 5.0  # seconds: a limit's term measured further from the repetition is not its pair
STATE_MIN_REPS = 12  # repetitions a memory state needs for a goal to be judged in it


def limit_of(a, kernel, ceilings, incache):
    """Per repetition of `kernel` (items/s), the kernel over its limit min(best of `ceilings` (bytes/s)
    / bytes per item, cores x `incache` (items/s, one core)), each term taken from the repetition
    nearest in time and within PAIR_WINDOW (the goal's block: a ceiling of the same proportion
    measured elsewhere in the run is left out of that repetition's best; when no term is that near,
    as in files from before the blocks, the nearest stands); returns (ratios, memory, compute)."""
    bpi = kernel.bytes_per_item
    others = list(ceilings) + ([incache] if incache else [])
    near = bd.nearest_samples(kernel, others, PAIR_WINDOW)
    nearest = bd.nearest_samples(kernel, others)
    ratios, memory, compute = [], [], []
    for t, fallback in zip(near, nearest):
        terms = [c for c in t[1:1 + len(ceilings)] if c is not None] or list(fallback[1:1 + len(ceilings)])
        mem = max(c / bpi for c in terms)
        comp = a.all_cores * (t[-1] if t[-1] is not None else fallback[-1]) if incache else float("inf")
        memory.append(mem)
        compute.append(comp)
        ratios.append(t[0] / min(mem, comp) if min(mem, comp) > 0 else None)
    return ratios, memory, compute


def by_state(a, kernel, ratios, memory, compute):
    """The repetitions to judge a limit goal on: (state, ratios, memory, compute, others) where state is
    None when the run had one memory state (all repetitions), else the state judged, and others
    [(state, value, interval, count, judged)] describes every state the goal's repetitions met. The
    state that held the memory longer during the run gives every goal's verdict (one state for the
    whole table: a median over both states' repetitions falls between their two values), unless
    the goal has fewer than STATE_MIN_REPS repetitions there; the other state is judged beside it
    when it has STATE_MIN_REPS, and its count is said otherwise. (Not the state with more of the
    goal's repetitions: the top-up adds a goal's repetitions in whichever state it meets.)"""
    if not a.states.two or len(kernel.times) != len(ratios):
        return None, ratios, memory, compute, []
    split = {}
    for i, t in enumerate(kernel.times):
        split.setdefault(a.states.state(t), []).append(i)
    if None in split or len(split) < 2:
        return None, ratios, memory, compute, []
    enough = {s: idx for s, idx in split.items() if len(idx) >= STATE_MIN_REPS}
    if not enough:
        return None, ratios, memory, compute, []
    others = []
    for s in ("fast", "slow"):
        idx = split.get(s, [])
        value, interval = bd.median_with_interval([ratios[i] for i in idx]) if s in enough else (None, None)
        others.append((s, value, interval, len(idx), s in enough))
    judged = max((o for o in others if o[4]), key=lambda o: (o[0] == a.states.main, o[3]))
    idx = split[judged[0]]
    return (judged[0], [ratios[i] for i in idx], [memory[i] for i in idx], [compute[i] for i in idx], others)


def limit_text(a, ceilings, incache, memory, compute, n_incache):
    """(bound, description) of the limit from the medians of its two terms."""
    mem, comp = bd.median(memory), bd.median(compute)
    best = max(ceilings, key=lambda c: c.items_per_second)
    mem_text = f"`{best.type}/{best.impl}` {gbs(best.items_per_second)} GB/s"
    if incache is None:
        return "memory", f"memory: {mem_text} (compute term not measured: no one-core row at N = {n_label(n_incache)})"
    comp_text = f"{a.all_cores} × {si(incache.items_per_second, '/s')} in cache"
    if mem <= comp:
        return "memory", f"memory-bound: {mem_text} ({si(mem, '/s')}; compute {comp_text})"
    return "compute", f"compute-bound: {comp_text} ({si(comp, '/s')}; memory {mem_text} = {si(mem, '/s')})"


def state_text(j):
    """What the limit column says of the memory states a goal's repetitions met."""
    parts = []
    for s, value, interval, count, judged in j.states:
        if s == j.state:
            parts.insert(0, f"judged in the {s} memory state ({count} repetitions)")
        elif judged:
            below = " (**below the bar**)" if value is not None and value < j.goal["minimum"] else ""
            parts.append(f"in the {s} state {with_interval(value, interval)}{below} ({count})")
        elif count:
            parts.append(f"{count} in the {s} state, too few to judge")
    return "; ".join(parts)


def judge(a, goal):
    j = Judged(goal)
    threads = a.threads_of(goal["threads"])
    group = a.by_group.get((goal["family"], goal["type"], threads, goal["n"]), {})
    kernel = group.get(goal.get("impl") or a.active)
    if kernel is None or not kernel.samples:
        return j
    kind = goal["versus"][0]
    stand_in = False
    if kind == "impl":
        peer = group.get(goal["versus"][1])
        if peer is None or not peer.samples:
            return j
        j.value, j.interval = bd.median_with_interval([k / p for k, p in bd.nearest_samples(kernel, [peer]) if p])
        j.limit = f"× `{peer.impl}`"
    else:
        if not kernel.bytes_per_item:
            return j
        if kind == "ceiling":
            c = a.ceiling(goal["versus"][1], goal["versus"][2], threads)
            ceilings = [c] if c is not None else []
        else:
            ceilings = a.shape_ceilings(kernel)
            if not ceilings:  # its shape was not measured: the non-temporal copy stands in, and says so
                copy = a.ceiling("copy", "nt", threads)
                ceilings = [copy] if copy is not None else []
                stand_in = True
        if not ceilings:
            return j
        incache = a.by_group.get((goal["family"], goal["type"], 1, incache_n(goal)), {}).get(kernel.impl)
        if incache is not None and not incache.samples:
            incache = None
        ratios, memory, compute = limit_of(a, kernel, ceilings, incache)
        j.state, ratios, memory, compute, j.states = by_state(a, kernel, ratios, memory, compute)
        j.value, j.interval = bd.median_with_interval(ratios)
        j.bound, j.limit = limit_text(a, ceilings, incache, memory, compute, incache_n(goal))
        if stand_in:
            j.limit += " (its shape was not measured: the copy ceiling stands in)"
        if j.state:
            j.limit += "; " + state_text(j)
    if j.value is None:
        return j
    if kind != "impl" and j.value > 1:
        j.verdict = "**ceiling error** (> 1)" if j.bound == "memory" else "**limit error** (> 1)"
        return j
    j.verdict = "pass" if j.value >= goal["minimum"] else "**fail**"
    if j.interval and j.interval[0] < goal["minimum"] <= j.interval[1]:
        j.verdict += " (marginal: the interval spans the bar)"
    return j


def quiet_state(a):
    """(quiet, sentence): whether the run may give verdicts, and what the report says first."""
    others, steal = cpu_shares(a.context)
    if others is not None and others > QUIET_SHARE:
        return False, (f"**Inconclusive: other processes took {others:.1%} of the CPUs** during the run (more than "
                       f"{QUIET_SHARE:.0%}), so no verdict is given: run it again on a quiet machine.")
    if others is None:
        return True, ("Other processes' share of the CPUs was not measured (runs under 5 s, or no /proc/stat): the "
                      "verdicts assume a quiet machine.")
    text = f"The machine was quiet: other processes took {others:.1%} of the CPUs during the run"
    if steal is not None and steal > QUIET_SHARE:
        text += f", but the hypervisor took {steal:.1%} (steal: other virtual machines on these cores)"
    return True, text + "."


def states_sentence(a):
    st = a.states
    return (f"The memory changed speed during the run: in its slow state, {st.slow_seconds:.0f} s of "
            f"{st.seconds:.0f}, the ceilings ran at {st.speed:.2f} of the fast state's. A kernel's share of its "
            f"limit is not the same in both, so each goal is judged in the {st.main} state, which held the memory "
            f"longer (in the other if it has fewer than {STATE_MIN_REPS} repetitions there), and its value in the "
            "other state, with at least as many, is given beside it (docs/benchmarks.md, Memory states).")


def verdict_section(a):
    """The first screen: whether the run may judge, the goals table, how many pass."""
    quiet, sentence = quiet_state(a)
    judged = [judge(a, g) for g in GOALS]
    measured = [j for j in judged if j.value is not None]
    out = ["## Verdict\n"]
    if quiet and measured:
        passed = sum(1 for j in measured if j.passed)
        wide = [j for j in measured if j.half_width is not None and j.half_width > WIDE]
        untimed = [j for j in measured if j.interval is None]
        line = f"**{passed} of {len(measured)} goals pass**"
        if len(measured) < len(judged):
            line += f" ({len(judged) - len(measured)} not measured in this run)"
        line += "; " + ("every interval is within ±5% of its median." if not wide and not untimed else
                        f"{len(wide) + len(untimed)} of them without an interval within ±5% of the median "
                        "(more repetitions, or a quieter machine, would settle them).")
        out += [line, ""]
    out += [sentence, ""]
    if a.states.two:
        out += [states_sentence(a), ""]
    out += ["| goal | measured (95% interval) | ± | bar | limit | verdict |", "|---|---:|---:|---:|---|---|"]
    for j in judged:
        width = "–" if j.half_width is None else f"{j.half_width:.1%}"
        verdict = j.verdict if quiet or j.value is None else "no verdict (busy machine)"
        out.append(f"| {j.goal['what']} | {with_interval(j.value, j.interval)} | {width} | ≥ {j.goal['minimum']:g} | "
                   f"{j.limit or '–'} | {verdict} |")
    out += ["", "A limit is min(memory ceiling, cores × the kernel's own one-core rate in cache), measured back to back "
            "with the kernel; each repetition is divided by the terms measured nearest in time to it, and the "
            "interval is a 95% bootstrap interval of the median over the repetitions "
            "(docs/benchmarks.md, The goals).", ""]
    return out, judged


def headline_section(a):
    """The README's headline table (goals.HEADLINE), as Markdown lines, or [] when none of its rows ran."""
    rows = []
    for h in HEADLINE:
        threads = a.threads_of(h["threads"])
        group = a.by_group.get((h["family"], h["type"], threads, h["n"]), {})
        kernel = group.get(h.get("impl") or a.active)
        if kernel is None or not kernel.samples:
            continue
        cells = [f"`{h['call']}`, {h['label']}",
                 si(kernel.items_per_second, "/s") + (lambda ci: f" ({si(ci[0])}–{si(ci[1])})" if ci else "")(
                     bd.median_interval(kernel.samples))]
        for impl, _ in HEADLINE_PEERS:
            peer = group.get(impl)
            if peer is None or not peer.samples or peer is kernel:
                cells.append("")
                continue
            cells.append(with_interval(*bd.median_with_interval(
                [k / p for k, p in bd.nearest_samples(kernel, [peer]) if p])) + "×")
        limit = ""
        if a.memory_bound(kernel):  # the limit as the goals compute it (the ceiling of its shape by default)
            j = judge(a, dict(h, versus=h.get("versus", ("shape",)), minimum=0))
            if j.value is not None:
                limit = f"{with_interval(j.value, j.interval)} ({j.bound}-bound)"
        rows.append(cells + [limit])
    if not rows:
        return []
    # Columns no row has a value for (a peer this run did not measure) are left out.
    titles = ["", "gimbal items/s"] + [f"× {title}" for _, title in HEADLINE_PEERS] + ["of its limit"]
    keep = [k for k in range(len(titles)) if k < 2 or any(r[k] for r in rows)]
    titles[0] = f"float, `{a.active}`"
    c = a.context
    others, _ = cpu_shares(c)
    out = ["| " + " | ".join(titles[k] for k in keep) + " |", "|---|" + "---:|" * (len(keep) - 1)]
    out += ["| " + " | ".join(r[k] for k in keep) + " |" for r in rows]
    out += ["", f"*{c.get('gimbal_cpu_model', '?')}, {a.all_cores} cores; `{c.get('gimbal_command', 'tools/bench-report')}`"
            f", {c.get('date', '?')}, commit `{c.get('gimbal_git_commit', 'unknown')}`; other processes "
            + (f"{others:.1%}" if others is not None else "not measured")
            + " of the CPUs during the run. Medians with 95% intervals; × peer: how many times faster; limit: min(memory ceiling, "
              "cores × one-core rate in cache).*"]
    return out


def ratio_cells(a, row):
    cells = []
    value, interval, ceiling, exact = a.fraction(row)
    flag = " ⚠" if value is not None and value > 1 else ""
    cells.append(with_interval(value, interval) + flag + ("" if value is None or exact else " (copy)"))
    for impl, _, _ in PEER_COLUMNS:
        cells.append(with_interval(*a.versus(row, impl)) if impl != row.impl else "–")
    return cells


HEADER = ("| threads | N | impl | items/s (95% interval) | GB/s | cv | ÷ ceiling | "
          + " | ".join(title for _, title, _ in PEER_COLUMNS) + " |")
RULE = "|---:|---:|---|---:|---:|---:|---:|" + "---:|" * len(PEER_COLUMNS)


def row_line(a, r, bold=False):
    impl = f"**{r.impl}**" if bold else r.impl
    if r.error:
        return f"| {r.threads} | {n_label(r.n)} | {impl} | error: {r.error} |"
    ci = bd.median_interval(r.samples)
    rate = si(r.items_per_second, "/s") + (f" ({si(ci[0])}–{si(ci[1])})" if ci else "")
    return (f"| {r.threads} | {n_label(r.n)} | {impl} | {rate} | {gbs(r.bytes_per_second)} | {fmt_cv(r.cv)} | "
            + " | ".join(ratio_cells(a, r)) + " |")


def families(a):
    return sorted({(r.family, r.type) for r in a.rows})


def summary_section(a):
    out = [f"## Summary: `{a.active}` (the default) per kernel\n",
           "Ratios are items/s of the row over items/s of the column's benchmark in the same run, size and thread "
           "count: where the run recorded when each repetition ended, the median of each repetition over the other "
           "row's nearest in time (so that a change of the machine's speed during the run divides like by like), "
           "else the ratio of the medians; with a 95% bootstrap interval over the repetitions. ÷ ceiling: bytes/s "
           "over the best memory ceiling "
           f"of the kernel's shape, for calls of at least {si(a.min_bytes, 'B')} (in cache it does not apply); "
           "⚠ marks a value above 1 (a ceiling error).\n"]
    any_row = False
    for family, type_ in families(a):
        rows = sorted((r for r in a.rows if r.family == family and r.type == type_ and r.impl == a.active),
                      key=sort_key)
        if not rows:
            continue
        any_row = True
        out += [f"### {bd.FAMILY_TITLES.get(family, family)}, {type_}\n", HEADER, RULE]
        out += [row_line(a, r) for r in rows]
        out.append("")
    if not any_row:
        out += [f"No row of the active target `{a.active}` in this run.", ""]
    return out


def streaming_section(a):
    out = ["## Streaming stores: both choices at the large sizes\n",
           "`-stream` forces non-temporal stores (`streaming_min_bytes = 0`), `-nostream` forbids them; the "
           "plain row is the library's default. `-pages`: the same calls on output planes that each start on a "
           "4 KiB page (the other rows write into a `matrix_buffer`, whose planes sit at different offsets "
           "within a page). A choice wins when the ratio's interval excludes 1 and it is more "
           f"than {NOISE:.0%} ahead; otherwise they tie within noise.\n",
           "| kernel | threads | N | stream items/s | no stream items/s | stream ÷ no stream | winner | default ÷ winner |",
           "|---|---:|---:|---:|---:|---:|---|---:|"]
    found = False
    for r in sorted(a.rows, key=sort_key):
        if "-stream" not in r.impl:
            continue
        base = r.impl.replace("-stream", "")  # "avx512", or "avx512-pages" (page-aligned output planes)
        group = a.by_group.get(r.group, {})
        nostream, default = group.get(r.impl.replace("-stream", "-nostream")), group.get(base)
        if nostream is None or not r.samples or not nostream.samples:
            continue
        found = True
        value, interval = bd.row_ratio(r, nostream)
        if value is not None and interval and interval[0] > 1 and value > 1 + NOISE:
            winner, best = "stream", r
        elif value is not None and interval and interval[1] < 1 and value < 1 - NOISE:
            winner, best = "no stream", nostream
        else:
            winner, best = "tie (within noise)", r if (value or 0) >= 1 else nostream
        d = with_interval(*bd.row_ratio(default, best)) if default and default.samples else "–"
        out.append(f"| {r.family}/{r.type} `{base}` | {r.threads} | {n_label(r.n)} | {si(r.items_per_second, '/s')} | "
                   f"{si(nostream.items_per_second, '/s')} | {with_interval(value, interval)} | {winner} | {d} |")
    if not found:
        out = out[:3] + ["Not measured in this run (the -stream / -nostream rows run at N ≥ 10^6)."]
    out.append("")
    return out


def scaling_section(a):
    out = ["## One core vs all cores\n",
           f"| kernel | N | 1 thread items/s | {a.all_cores} threads items/s | speed-up (95% interval) |",
           "|---|---:|---:|---:|---:|"]
    found = False
    for family, type_ in families(a):
        for n in sorted({r.n for r in a.rows if r.family == family and r.type == type_}):
            one = a.by_group.get((family, type_, 1, n), {}).get(a.active)
            all_ = a.by_group.get((family, type_, a.all_cores, n), {}).get(a.active)
            if a.all_cores == 1 or one is None or all_ is None or not one.samples or not all_.samples:
                continue
            found = True
            out.append(f"| {family}/{type_} | {n_label(n)} | {si(one.items_per_second, '/s')} | "
                       f"{si(all_.items_per_second, '/s')} | {with_interval(*bd.row_ratio(all_, one))} |")
    if not found:
        return []
    out.append("")
    return out


def ceiling_errors_section(a):
    if not a.ceiling_errors:
        return []
    out = ["## Ceiling errors\n",
           "These kernels moved their bytes faster than the ceiling measured for the same traffic, which a real "
           "ceiling forbids: the ceiling loop is not the fastest way to move those bytes on this machine, or "
           "the machine's speed changed between them (see the cv and the load warnings). transform_vertices "
           "works in place (each line read, then written back: normal stores need no read-for-ownership), a shape no "
           "ceiling here measures yet, so it is held against the copy ceilings and can exceed them.\n"]
    seen = set()
    for row, value, ceiling in a.ceiling_errors:
        if row.key in seen:
            continue
        seen.add(row.key)
        out.append(f"- `{row.name}`: {num(value)} of `{ceiling.name}`")
    out.append("")
    return out


def all_section(a):
    out = ["## All benchmarks\n",
           "; ".join(f"{title}: {meaning}" for _, title, meaning in PEER_COLUMNS) + ". Bold: the default target.\n"]
    for family, type_ in families(a):
        members = sorted((r for r in a.rows if r.family == family and r.type == type_), key=sort_key)
        bpi = next((r.bytes_per_item for r in members if r.bytes_per_item), None)
        shape = next((r.shape() for r in members if r.shape()), None)
        detail = ""
        if bpi:
            detail = f" ({bpi:g} B per item" + (f": {shape[0]:g} read, {shape[1]:g} written" if shape else "") + ")"
        out += [f"### {bd.FAMILY_TITLES.get(family, family)}, {type_}{detail}\n", HEADER, RULE]
        out += [row_line(a, r, bold=r.impl == a.active) for r in members]
        out.append("")
    return out


def build(context, rows, command=None, plots=None, plot_note=None):
    """(report.md's text, the headline table's lines, the analysis)."""
    a = Analysis(context, rows)
    out = ["# gimbal benchmark report\n"]
    verdict, _ = verdict_section(a)
    out += verdict
    headline = headline_section(a)
    if headline:
        out += ["## Headline\n", "The README's table (also written to headline.md beside this report):\n"] + headline + [""]
    reps = max((len(r.samples) for r in a.rows), default=0)
    out.append(f"Up to {reps} repetitions per benchmark, in the order tools/bench-report scheduled them (the pairs a "
               "goal divides back to back); rates are medians over the repetitions of each repetition's rate, which "
               "for calls of 16 MiB of traffic or more (the large rows and the ceilings) is its fastest call's, as "
               "STREAM reports its best trial; one-thread rows are timed in the calling thread's CPU time, "
               "multi-thread rows and the fastest calls in wall-clock time. Bytes are memory traffic, read + "
               "written, counted explicitly. GB = 10^9 bytes.\n")
    out += machine_block(a, command)
    summary = summary_section(a)  # computes the fractions (and the ceiling errors) used below
    full = all_section(a)
    out += ceiling_errors_section(a)
    out += summary
    out += streaming_section(a)
    out += scaling_section(a)
    out += ceilings_section(a)
    out += ["## Plots\n"]
    if plots:
        out += [f"![{title}]({path})\n" for title, path in plots]
    out += [plot_note or "", "Accuracy against the peers is not measured by the benchmarks (see docs/accuracy.md "
            "and tests/).", ""]
    out += full
    return "\n".join(out), headline, a


def summary_text(markdown):
    """The part printed on the terminal: the verdict and the headline (the first screen)."""
    head, _, _ = markdown.partition("\nUp to ")
    return head.rstrip() + "\n"


def write_verdict(a, path):
    """verdict.json: the first screen for programs (tools/check's smoke run reads it)."""
    quiet, sentence = quiet_state(a)
    others, steal = cpu_shares(a.context)
    goals = []
    for j in (judge(a, g) for g in GOALS):
        goals.append({"what": j.goal["what"], "source": j.goal.get("source", "gimbal_bench"),
                      "value": j.value, "interval": list(j.interval) if j.interval else None,
                      "half_width": j.half_width, "minimum": j.goal["minimum"], "bound": j.bound or None,
                      "limit": j.limit or None, "verdict": j.verdict.replace("**", "") if quiet else "no verdict"})
    with open(path, "w", encoding="utf-8") as f:
        json.dump({"quiet": quiet, "others_cpu": others, "steal": steal, "sentence": sentence, "goals": goals}, f,
                  indent=2)


def set_context(path, pairs):
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    for pair in pairs:
        key, _, value = pair.partition("=")
        data.setdefault("context", {})[key] = value
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=2)
    os.replace(tmp, path)


def append_run(path, extra_path, gap=1.0):
    """Appends the repetitions of a second gimbal_bench run (bench-report's top-up) to the JSON at
    `path`, its end times moved past the first run's (plus `gap` seconds), so that pairing by time
    stays within each run and the memory states see one timeline."""
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    with open(extra_path, encoding="utf-8") as f:
        extra = json.load(f)
    ends = [b["gimbal_t"] for b in data.get("benchmarks", []) if b.get("gimbal_t") is not None]
    offset = (max(ends) if ends else 0.0) + gap
    for b in extra.get("benchmarks", []):
        if b.get("gimbal_t") is not None:
            b["gimbal_t"] += offset
        data.setdefault("benchmarks", []).append(b)
    data.setdefault("context", {})["gimbal_top_up_offset"] = f"{offset:.3f}"
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=2)
    os.replace(tmp, path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="gimbal_bench --benchmark_out=... --benchmark_out_format=json")
    parser.add_argument("more", nargs="*", metavar="MORE.json",
                        help="rows measured by other tools, in the same layout (names FAMILY/TYPE/IMPL/threads:T/N:N, "
                             "items_per_second and gimbal_t per repetition): their goals (goals.py, source=...) are "
                             "judged with the others")
    parser.add_argument("--out", required=True, help="folder for report.md and plots/")
    parser.add_argument("--command", help="the command line to quote in the report")
    parser.add_argument("--set-context", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--append", metavar="RUN.json",
                        help="first append a second gimbal_bench run's repetitions to JSON (tools/bench-report's "
                             "top-up), its times after the first run's")
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--verdict-only", action="store_true",
                        help="write only OUT/verdict.json (the goals; tools/bench-report's top-up reads it)")
    args = parser.parse_args(argv)
    if args.append:
        append_run(args.json, args.append)
    if args.set_context:
        set_context(args.json, args.set_context)
    context, rows = bd.load(args.json)
    for path in args.more:
        rows += bd.load(path)[1]
    if not rows:
        print(f"report.py: no gimbal benchmarks in {args.json}", file=sys.stderr)
        return 1
    os.makedirs(args.out, exist_ok=True)
    if args.verdict_only:
        write_verdict(Analysis(context, rows), os.path.join(args.out, "verdict.json"))
        return 0
    plots, note = [], None
    if not args.no_plots:
        try:
            import plots as plotting
        except ImportError as e:  # matplotlib missing
            note = f"Plots skipped: {e} (install python3-matplotlib and run with /usr/bin/python3)."
        else:
            analysis = Analysis(context, rows)
            plots = plotting.make_all(analysis, os.path.join(args.out, "plots"))
    else:
        note = "Plots skipped (--no-plots)."
    markdown, headline, analysis = build(context, rows, args.command, plots, note)
    write_verdict(analysis, os.path.join(args.out, "verdict.json"))
    path = os.path.join(args.out, "report.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write(markdown + "\n")
    if headline:
        with open(os.path.join(args.out, "headline.md"), "w", encoding="utf-8") as f:
            f.write("\n".join(headline) + "\n")
    sys.stdout.write(summary_text(markdown))
    return 0


if __name__ == "__main__":
    sys.exit(main())
