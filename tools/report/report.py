#!/usr/bin/env python3
"""Turns gimbal_bench's JSON (Google Benchmark, with repetitions) into the Markdown report.

    python3 tools/report/report.py BENCH.json [--markdown OUT.md] [--command "tools/bench-report ..."]

Benchmarks are named FAMILY/TYPE/IMPL/threads:T/N:N (bench/common.hpp). Rows are grouped by
(FAMILY, TYPE, threads, N); within a group every row is divided by the rows of the reference impls
(memcpy, naive, reference, eigen, glm ...) of the same group, so every ratio compares two
benchmarks of the same run, the same size and the same thread count. Rates are the medians over
the repetitions; "cv" is the coefficient of variation of items/s over them (the noise).

Python 3 standard library only.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass, field

NAME = re.compile(r"^(?P<family>[^/]+)/(?P<type>[^/]+)/(?P<impl>[^/]+)/threads:(?P<threads>\d+)/N:(?P<n>\d+)")

# gimbal's own implementations (the targets), best first.
TARGETS = ["avx512", "avx2", "sse2", "scalar"]
# What each row is compared with, in column order: (impl, column title, how the ratio reads).
BASELINES = [
    ("memcpy", "÷ memcpy", "fraction of the memcpy roofline (same bytes)"),
    ("naive", "× naive", "speed-up over the naive std::sin/std::cos loop"),
    ("reference", "× reference", "speed-up over gimbal::reference in a loop"),
    ("eigen", "× Eigen", "speed-up over Eigen"),
    ("glm", "× GLM", "speed-up over GLM"),
]
ORDER = TARGETS + ["reference", "naive", "eigen", "glm", "memcpy"]

# The bars of the issues: (label, family, type, threads ('all' or a number), N, versus, minimum).
# The kernel is the active (automatic) target of the run. Later families add theirs here.
BARS = [
    ("issue 2: float, N=10^7, all cores, kernel / memcpy", "matrix", "float", "all", 10_000_000, "memcpy", 0.95),
    ("issue 2: double, N=10^7, all cores, kernel / memcpy", "matrix", "double", "all", 10_000_000, "memcpy", 0.90),
    ("issue 2: float, N=32768, one core, kernel / naive", "matrix", "float", 1, 32768, "naive", 40.0),
]


@dataclass
class Row:
    family: str
    type: str
    impl: str
    threads: int
    n: int
    items_per_second: float | None = None
    bytes_per_second: float | None = None
    bytes_per_item: float | None = None
    cv: float | None = None
    real_time: bool = False
    error: str | None = None
    repetitions: int = 1
    extra: dict = field(default_factory=dict)

    @property
    def group(self):
        return (self.family, self.type, self.threads, self.n)


def load(path):
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    rows: dict[tuple, Row] = {}
    plain: dict[tuple, list] = {}  # iteration runs, used when there are no aggregates
    for b in data.get("benchmarks", []):
        run_name = b.get("run_name", b["name"])
        m = NAME.match(run_name)
        if not m:
            continue
        key = (m["family"], m["type"], m["impl"], int(m["threads"]), int(m["n"]))
        row = rows.setdefault(key, Row(*key))
        row.real_time = run_name.endswith("/real_time")
        row.repetitions = b.get("repetitions", 1)
        if b.get("error_occurred"):
            row.error = b.get("error_message", "error")
            continue
        if b.get("run_type") == "aggregate":
            agg = b.get("aggregate_name")
            if agg == "median":
                row.items_per_second = b.get("items_per_second")
                row.bytes_per_second = b.get("bytes_per_second")
                row.bytes_per_item = b.get("bytes_per_item")
            elif agg == "cv":
                row.cv = b.get("items_per_second")
        else:
            plain.setdefault(key, []).append(b)
    for key, runs in plain.items():
        row = rows[key]
        if row.items_per_second is None and runs:
            # No aggregates (one repetition, or aggregates not reported): median of the runs.
            def median(values):
                values = sorted(v for v in values if v is not None)
                if not values:
                    return None
                mid = len(values) // 2
                return values[mid] if len(values) % 2 else (values[mid - 1] + values[mid]) / 2

            row.items_per_second = median(r.get("items_per_second") for r in runs)
            row.bytes_per_second = median(r.get("bytes_per_second") for r in runs)
            row.bytes_per_item = runs[0].get("bytes_per_item")
    return data.get("context", {}), list(rows.values())


def si(value, unit=""):
    if value is None:
        return "–"
    for scale, prefix in ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= scale:
            return f"{value / scale:.3g} {prefix}{unit}"
    return f"{value:.3g} {unit}".rstrip()


def ratio(a, b):
    if a is None or b is None or b == 0:
        return None
    return a / b


def fmt_ratio(r):
    if r is None:
        return "–"
    return f"{r:.3f}" if r < 10 else f"{r:.1f}"


def n_label(n):
    for exp in range(3, 10):
        if n == 10**exp:
            return f"10^{exp}"
    return str(n)


def sort_key(row):
    base = row.impl.split("-")[0]  # "avx512-nostream" sorts after "avx512"
    impl_rank = ORDER.index(base) if base in ORDER else len(ORDER)
    return (row.family, row.type, row.threads, row.n, impl_rank, row.impl)


def build(context, rows, command=None):
    by_group: dict[tuple, dict[str, Row]] = {}
    for row in rows:
        by_group.setdefault(row.group, {})[row.impl] = row
    all_cores = int(context.get("gimbal_all_cores") or context.get("num_cpus") or 1)
    active = context.get("gimbal_active_target", "")

    def baseline_ratios(row):
        group = by_group[row.group]
        return [ratio(row.items_per_second, group[b].items_per_second) if b in group and b != row.impl else None
                for b, _, _ in BASELINES]

    out = []
    out.append("# gimbal benchmarks\n")
    out.append(f"- run: {context.get('date', '?')} on `{context.get('host_name', '?')}`, "
               f"{context.get('num_cpus', '?')} CPUs at {context.get('mhz_per_cpu', '?')} MHz, "
               f"load average before the run {', '.join(f'{x:.2f}' for x in context.get('load_avg', []))}")
    if command:
        out.append(f"- command: `{command}`")
    reps = max((r.repetitions for r in rows), default=1)
    out.append(f"- {reps} repetitions per benchmark; rates are medians; cv = coefficient of variation of items/s "
               "over the repetitions (above a few % the machine was busy: compare ratios, not absolute rates)")
    threshold = float(context.get("gimbal_stream_threshold_bytes", 0) or 0)
    out.append(f"- gimbal {context.get('gimbal_version', '?')}, active target `{active}`, targets "
               f"`{context.get('gimbal_targets', '?')}`, CPU features `{context.get('gimbal_cpu_features', '?')}`, "
               f"streaming stores from {si(threshold, 'B')} of output")
    out.append(f"- peers (naive, Eigen, GLM) built with `{context.get('gimbal_bench_peer_flags', '?')}` "
               f"({context.get('gimbal_bench_peers', '?')}); the library is portable and dispatches at run time; "
               "no -ffast-math anywhere")
    out.append("- bytes/s counts memory traffic, read + write: 12 elements per orientation for euler_to_matrix "
               "(48 B float, 96 B double); memcpy copies half of that per item, so its items/s is the roofline")
    out.append("- one-thread rows are timed in CPU time of the calling thread, multi-thread rows in wall-clock time")
    if context.get("library_build_type") == "debug":
        out.append("- Google Benchmark says its library was built as debug: Debian's package reports that; "
                   "it does not affect the code measured")
    out.append("")

    # Bars.
    bar_rows = []
    for label, family, type_, threads, n, versus, minimum in BARS:
        t = all_cores if threads == "all" else threads
        group = by_group.get((family, type_, t, n), {})
        kernel, base = group.get(active), group.get(versus)
        if kernel is None or base is None:
            continue
        value = ratio(kernel.items_per_second, base.items_per_second)
        verdict = "–" if value is None else ("pass" if value >= minimum else "**below**")
        bar_rows.append(f"| {label} | {fmt_ratio(value)} | ≥ {minimum:g} | {verdict} | "
                        f"{si(kernel.items_per_second, '/s')} vs {si(base.items_per_second, '/s')} |")
    if bar_rows:
        out.append(f"## Bars (kernel = active target `{active}`)\n")
        out.append("| bar | measured | needed | | items/s kernel vs baseline |")
        out.append("|---|---:|---:|---|---|")
        out.extend(bar_rows)
        out.append("")

    # Summary: the active target per group.
    summary = [r for r in rows if r.impl == active]
    if summary:
        out.append(f"## Summary: `{active}` against each baseline\n")
        out.append("| family | type | threads | N | items/s | bytes/s | cv | " +
                   " | ".join(title for _, title, _ in BASELINES) + " |")
        out.append("|---|---|---:|---:|---:|---:|---:|" + "---:|" * len(BASELINES))
        for r in sorted(summary, key=sort_key):
            if r.error:
                out.append(f"| {r.family} | {r.type} | {r.threads} | {n_label(r.n)} | error: {r.error} |")
                continue
            out.append(f"| {r.family} | {r.type} | {r.threads} | {n_label(r.n)} | {si(r.items_per_second, '/s')} | "
                       f"{si(r.bytes_per_second, 'B/s')} | {fmt_cv(r.cv)} | " +
                       " | ".join(fmt_ratio(x) for x in baseline_ratios(r)) + " |")
        out.append("")

    # Everything.
    out.append("## All benchmarks\n")
    out.append("Ratios are items/s of the row over items/s of the column's benchmark in the same group "
               "(same family, type, N and threads): " +
               "; ".join(f"{title}: {meaning}" for _, title, meaning in BASELINES) + ".\n")
    families = sorted({(r.family, r.type) for r in rows})
    for family, type_ in families:
        members = sorted((r for r in rows if r.family == family and r.type == type_), key=sort_key)
        bpi = next((r.bytes_per_item for r in members if r.bytes_per_item), None)
        out.append(f"### {family} / {type_}" + (f" ({bpi:g} B per item)" if bpi else "") + "\n")
        out.append("| threads | N | impl | items/s | bytes/s | cv | " +
                   " | ".join(title for _, title, _ in BASELINES) + " |")
        out.append("|---:|---:|---|---:|---:|---:|" + "---:|" * len(BASELINES))
        for r in members:
            impl = f"**{r.impl}**" if r.impl == active else r.impl
            if r.error:
                out.append(f"| {r.threads} | {n_label(r.n)} | {impl} | error: {r.error} |")
                continue
            out.append(f"| {r.threads} | {n_label(r.n)} | {impl} | {si(r.items_per_second, '/s')} | "
                       f"{si(r.bytes_per_second, 'B/s')} | {fmt_cv(r.cv)} | " +
                       " | ".join(fmt_ratio(x) for x in baseline_ratios(r)) + " |")
        out.append("")
    return "\n".join(out)


def fmt_cv(cv):
    return "–" if cv is None else f"{100 * cv:.1f}%"


def summary_text(markdown):
    """The part printed on the terminal: everything before the full tables."""
    head, _, _ = markdown.partition("## All benchmarks")
    return head.rstrip() + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="gimbal_bench --benchmark_out=... --benchmark_out_format=json")
    parser.add_argument("--markdown", help="write the report here (default: stdout only)")
    parser.add_argument("--command", help="the command line to quote in the report")
    args = parser.parse_args(argv)
    context, rows = load(args.json)
    if not rows:
        print(f"report.py: no gimbal benchmarks in {args.json}", file=sys.stderr)
        return 1
    markdown = build(context, rows, args.command)
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(markdown + "\n")
        sys.stdout.write(summary_text(markdown))
    else:
        sys.stdout.write(markdown + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
