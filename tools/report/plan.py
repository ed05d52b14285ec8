#!/usr/bin/python3
"""Which benchmarks tools/bench-report runs, how often and in which order: the schedule file that
gimbal_bench --gimbal_schedule=FILE runs line by line.

    /usr/bin/python3 tools/report/plan.py --names NAMES.txt --active avx512 --cores 2 --mode default
                                          --out SCHEDULE.txt [--filter REGEX] [--repetitions N]
                                          [--goal-repetitions N] [--min-time S] [--goal-min-time S]

NAMES.txt is `gimbal_bench --benchmark_list_tests` (every benchmark of the full grid). Modes:
  default  the goals (goals.py), each repeated --goal-repetitions times, and a representative grid:
           every family and type at one in-cache and one large size, 1 and all threads; in cache the
           active and scalar targets and the peers (every target for the families of EVERY_TARGET),
           at the large size the active target; memcpy, both streaming choices where they are
           documented (euler_to_matrix and rotate_packed, float), and the ceilings of the large rows'
           shapes, each --repetitions times in cache and once at the large size
  full     the goals as above and every benchmark of the grid
  quick    a smoke run for CI: the goals and a few rows, two repetitions, short times (no verdict)
With --filter, only the benchmarks matching REGEX run, and only the goals whose rows all match.

Order. A goal's rows (its kernel and what it divides by: a peer, or the ceilings and the kernel's
one-core row in cache) form a block that runs back to back, A B C, reversed every other round
(C B A), so that the machine's speed states and drifts cancel in the ratio; each round runs every
goal's block once, in a shuffled order, then a slice of the grid. The grid's rows of one group
(family, type, threads, N: the kernel, its targets, peers and memcpy) run next to each other too,
since the report divides them by each other. The order is seeded: the same names give the same
schedule.
"""
from __future__ import annotations

import argparse
import os
import random
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchdata as bd  # noqa: E402
import goals as goal_table  # noqa: E402

TARGETS = set(bd.TARGETS)
SLOW = {"scalar", "reference", "naive", "eigen", "glm"}  # in cache only in the default grid
# Where the streaming choice is documented (docs/design.md): both choices run in the default grid.
STREAMING_SHOWN = {("matrix", "float"), ("points_packed", "float")}
# The families whose every target the default grid shows in cache (the headline's and the way
# back's); the others show the active target, the scalar one and the peers there. At the large size
# the default grid runs the active target only: there every target meets the same memory.
EVERY_TARGET = {"matrix", "matrix_to_euler", "euler_to_quat", "quat_to_matrix", "matrix_to_quat", "points_packed"}

# (grid repetitions, goal repetitions, grid min time, goal min time) of each mode, in seconds.
# The default's goals: many short repetitions rather than a few long ones. This VM flips between
# memory speed states for fractions of a second, so a repetition's kernel and its ceiling, measured
# back to back, sometimes meet different states; the median over the repetitions is what settles
# that, and its interval narrows with their number. A repetition costs about twice its minimum
# time (Google Benchmark's search for the iteration count), so 60 of 0.03 s cost less than the
# 20 of 0.1 s they replaced (0.057 s against 0.206 s a repetition in cache, 0.08 against 0.24 at
# 10^7, measured in one default run). 50 leave room for the top-up (tools/bench-report), which
# gives more rounds to the goals that need them.
MODES = {
    "default": (2, 50, 0.03, 0.03),
    "full": (5, 15, 0.2, 0.1),
    "quick": (2, 2, 0.01, 0.01),
}
# The default grid's rows at the large size (and the grid's ceilings) run once: their setup (making
# 10^7 inputs, 1-10 s for a double family) is most of their cost, two samples give no interval worth
# the name, and the goals' blocks are where the large rows are judged. In cache, twice.
LARGE_GRID_REPETITIONS = {"default": 1}


def parse_names(lines):
    """{key: name} of gimbal_bench's list (names without Google Benchmark's /real_time)."""
    out = {}
    for line in lines:
        name = line.strip()
        if name.endswith("/real_time"):
            name = name[: -len("/real_time")]
        m = bd.NAME.match(name)
        if m:
            out[(m["family"], m["type"], m["impl"], int(m["threads"]), int(m["n"]))] = name
    return out


def ceiling_rows(index, shape, threads):
    return sorted(name for (family, type_, _, t, _), name in index.items()
                  if family == "ceiling" and type_ == shape and t == threads)


def same_proportion_rows(index, shape, threads):
    """The ceilings of `shape`'s read:write proportion on `threads` (every shape and store kind): the
    report takes the best of them as a kernel's memory term (report.py, Analysis.shape_ceilings), so
    a goal's block runs them all, each repetition next to the kernel's."""
    planes = bd.ceiling_planes(shape)
    if not planes or sum(planes) == 0:
        return ceiling_rows(index, shape, threads)
    q = planes[0] / sum(planes)
    out = []
    for (family, type_, _, t, _), name in index.items():
        other = bd.ceiling_planes(type_) if family == "ceiling" and t == threads else None
        if other and sum(other) and abs(other[0] / sum(other) - q) < 1e-9:
            out.append(name)
    return sorted(out)


def shape_of(family, type_):
    known = bd.KNOWN_SHAPES.get(family)
    return bd.ceiling_shape_name(*known) if known else "copy"


def goal_rows(goal, index, active, cores):
    """The names a goal divides, kernel first, or None when one of them is not in the grid."""
    threads = cores if goal["threads"] == "all" else goal["threads"]
    impl = goal.get("impl") or active
    family, type_, n = goal["family"], goal["type"], goal["n"]
    kernel = index.get((family, type_, impl, threads, n))
    if kernel is None:
        return None
    kind = goal["versus"][0]
    if kind == "impl":
        peer = index.get((family, type_, goal["versus"][1], threads, n))
        return [kernel, peer] if peer else None
    if kind == "ceiling":
        ceilings = [name for name in ceiling_rows(index, goal["versus"][1], threads)
                    if name.split("/")[2] == goal["versus"][2]]
    else:
        ceilings = same_proportion_rows(index, shape_of(family, type_), threads) or \
            [name for name in ceiling_rows(index, "copy", threads) if name.split("/")[2] == "nt"]
    if not ceilings:
        return None
    incache = index.get((family, type_, impl, 1, goal_table.incache_n(goal)))
    return [kernel] + ceilings + ([incache] if incache else [])


def default_grid(index, cores, active):
    """The representative grid: see the module's docstring."""
    picked = set()
    large_shapes = set()
    for (family, type_, impl, threads, n), name in index.items():
        if family == "ceiling" or threads not in (1, cores):
            continue
        incache = goal_table.INCACHE_N.get(family, goal_table.DEFAULT_INCACHE_N)
        if n not in (incache, goal_table.LARGE_N):
            continue
        base, _, variant = impl.partition("-")
        large = n == goal_table.LARGE_N
        if variant and not (large and (family, type_) in STREAMING_SHOWN):
            continue
        if large and base in SLOW:
            continue
        if base in TARGETS and base not in (active, "scalar") and (large or family not in EVERY_TARGET):
            continue
        if base in TARGETS or base in SLOW or base == "memcpy" or variant:
            picked.add(name)
            if large:
                large_shapes.add((shape_of(family, type_), threads))
    # The ceilings of the large rows' shapes run inside those rows' groups (plan(), with_ceilings);
    # the machine block's read and copy ceilings also by themselves.
    for threads in {t for _, t in large_shapes}:
        picked.update(ceiling_rows(index, "read", threads) + ceiling_rows(index, "copy", threads))
    return picked


def with_ceilings(groups, index):
    """Adds to each large group of kernel rows (N = LARGE_N) the ceilings the report divides them by
    (every ceiling of the family's read:write proportion on that thread count; the non-temporal
    copy where none is measured), so that each repetition of a kernel has its ceilings' next to it:
    measured elsewhere in the run, a ceiling meets another state of the machine (one default run
    with the grid's ceilings in their own groups reported 75 rows above their ceilings)."""
    for key, names in groups.items():
        family, type_, threads, n = key
        if family == "ceiling" or n != goal_table.LARGE_N:
            continue
        extra = same_proportion_rows(index, shape_of(family, type_), threads) or \
            [name for name in ceiling_rows(index, "copy", threads) if name.split("/")[2] == "nt"]
        names += [c for c in extra if c not in names]


def quick_grid(index, active):
    """A smoke run: every part of the report sees a row (targets, peers, streaming, ceilings, plots)."""
    return {name for (family, type_, impl, threads, n), name in index.items()
            if (family == "matrix" and type_ == "float" and threads == 1 and n in (1000, 32768)
                and impl.split("-")[0] in TARGETS | {"naive", "memcpy"})
            or (family == "matrix" and type_ == "float" and n == goal_table.LARGE_N and impl == f"{active}-stream")
            or (family in ("euler_to_quat", "matrix_to_euler") and type_ == "float" and threads == 1 and n == 32768)}


def group_key(name):
    m = bd.NAME.match(name)
    return (m["family"], m["type"], int(m["threads"]), int(m["n"]))


def plan(index, active, cores, mode, pattern=None, repetitions=None, goal_repetitions=None, min_time=None,
         goal_min_time=None, seed=1):
    """[(name, min_time)] in run order, and the goals' blocks [(goal, names)]."""
    grid_reps, goal_reps, grid_time, goal_time = MODES[mode]
    grid_reps = grid_reps if repetitions is None else repetitions
    goal_reps = goal_reps if goal_repetitions is None else goal_repetitions
    grid_time = grid_time if min_time is None else min_time
    goal_time = goal_time if goal_min_time is None else goal_min_time
    selected = re.compile(pattern) if pattern else None

    def wanted(name):
        return selected is None or selected.search(name) is not None

    blocks = []
    for goal in goal_table.GOALS:
        names = goal_rows(goal, index, active, cores)
        if names and all(wanted(n) for n in names):
            blocks.append((goal, list(dict.fromkeys(names))))
    if selected is not None:
        grid = {name for name in index.values() if wanted(name)}
    elif mode == "full":
        grid = set(index.values())
    elif mode == "quick":
        grid = quick_grid(index, active)
    else:
        grid = default_grid(index, cores, active)

    rng = random.Random(seed)
    groups = {}
    for name in sorted(grid):
        groups.setdefault(group_key(name), []).append(name)
    if mode != "quick" and selected is None:
        with_ceilings(groups, index)
    large_reps = LARGE_GRID_REPETITIONS.get(mode, grid_reps) if repetitions is None else grid_reps

    def reps_of(key):
        family, _, _, n = key
        return large_reps if family == "ceiling" or n == goal_table.LARGE_N else grid_reps

    grid_order = []
    for r in range(grid_reps):
        keys = sorted(k for k in groups if r < reps_of(k))
        rng.shuffle(keys)
        for key in keys:
            grid_order += groups[key]
    reps_of_goal = [goal_reps * goal.get("rounds", 1) for goal, _ in blocks]
    rounds = max(max(reps_of_goal, default=0), 1 if grid_order else 0)
    out = []
    for r in range(rounds):
        order = [block for block, reps in zip(blocks, reps_of_goal) if r < reps]
        rng.shuffle(order)
        for _, names in order:
            out += [(n, goal_time) for n in (names if r % 2 == 0 else reversed(names))]
        begin, end = len(grid_order) * r // rounds, len(grid_order) * (r + 1) // rounds
        out += [(n, grid_time) for n in grid_order[begin:end]]
    return out, blocks


def row_costs(path):
    """{name: (seconds a repetition, seconds of its first)} of a run's JSON, from the end times
    gimbal_bench records (each repetition's time is from the end of the one before it: its setup, its
    iteration-count search and its timed iterations). The first repetition of a row in a process
    makes its inputs, the later ones reuse them (bench/common.hpp, cached)."""
    import json
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    spans = {}
    before = 0.0
    for b in data.get("benchmarks", []):
        if b.get("run_type") != "iteration" or b.get("gimbal_t") is None:
            continue
        name = bd.SETTINGS.sub("", b.get("run_name", b["name"])).replace("/real_time", "")
        spans.setdefault(name, []).append(max(b["gimbal_t"] - before, 0.0))
        before = b["gimbal_t"]
    return {name: (bd.median(v), max(v)) for name, v in spans.items()}


PROCESS_START = 2.0  # seconds from starting gimbal_bench to its first repetition (measured: 1-2)


def top_up(index, active, cores, verdict_path, bench_path, budget, goal_time, wide=0.05, seed=2):
    """The schedule of a second, shorter measurement: more rounds of the blocks of the goals whose
    interval in VERDICT (report.py's verdict.json of the first) is wider than +-`wide` of the median,
    as many as fit in `budget` seconds by the first run's costs (a new process makes each row's
    inputs again: that is counted once). Rounds alternate and shuffle as plan() does. Returns
    (schedule, blocks, rounds)."""
    import json
    with open(verdict_path, encoding="utf-8") as f:
        verdict = json.load(f)
    wide_goals = {g["what"] for g in verdict.get("goals", [])
                  if g.get("source") == "gimbal_bench" and g.get("value") is not None
                  and (g.get("half_width") is None or g["half_width"] > wide)}
    blocks = []
    for goal in goal_table.GOALS:
        if goal["what"] in wide_goals:
            names = goal_rows(goal, index, active, cores)
            if names:
                blocks.append((goal, list(dict.fromkeys(names))))
    if not blocks:
        return [], [], 0
    costs = row_costs(bench_path)
    typical = bd.median([c for c, _ in costs.values()]) or 0.1
    names = {n for _, block in blocks for n in block}
    setup = PROCESS_START + sum(costs.get(n, (typical, typical))[1] for n in names)
    per_round = sum(costs.get(n, (typical, typical))[0] for _, block in blocks for n in block)
    rounds = int((budget - setup) // per_round) if per_round > 0 else 0
    if rounds < 2:
        return [], blocks, 0
    rng = random.Random(seed)
    out = []
    for r in range(rounds):
        order = list(blocks)
        rng.shuffle(order)
        for _, block in order:
            out += [(n, goal_time) for n in (block if r % 2 == 0 else reversed(block))]
    return out, blocks, rounds


def estimate(schedule, costs):
    """Seconds the schedule takes on an idle machine by an earlier run's row_costs: each row's first
    repetition in the process as that row's costliest (it makes the inputs), the later ones as its
    median, rows the earlier run did not have as the median row. Returns (seconds, rows not known)."""
    known = sorted(c for c, _ in costs.values())
    typical = known[len(known) // 2] if known else 0.1
    total, unknown, seen = PROCESS_START, set(), set()
    for name, _ in schedule:
        if name not in costs:
            unknown.add(name)
        median_cost, first = costs.get(name, (typical, typical))
        total += median_cost if name in seen else first
        seen.add(name)
    return total, len(unknown)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--names", required=True, help="gimbal_bench --benchmark_list_tests output")
    parser.add_argument("--active", required=True, help="the active target (gimbal_bench --gimbal_describe)")
    parser.add_argument("--cores", required=True, type=int, help="all cores (gimbal_bench --gimbal_describe)")
    parser.add_argument("--mode", choices=sorted(MODES), default="default")
    parser.add_argument("--out", required=True, help="the schedule file to write")
    parser.add_argument("--filter", help="only benchmarks matching this regular expression")
    parser.add_argument("--repetitions", type=int)
    parser.add_argument("--goal-repetitions", type=int)
    parser.add_argument("--min-time", type=float)
    parser.add_argument("--goal-min-time", type=float)
    parser.add_argument("--estimate-from", metavar="BENCH.json",
                        help="an earlier run: print the schedule's expected time on an idle machine to stderr")
    parser.add_argument("--top-up", nargs=2, metavar=("VERDICT.json", "BENCH.json"),
                        help="instead: more rounds of the goals whose interval in VERDICT.json (report.py's, of "
                             "the run BENCH.json) is wider than +-5%%, within --budget seconds")
    parser.add_argument("--budget", type=float, default=60.0, help="seconds the --top-up schedule may take")
    args = parser.parse_args(argv)
    with open(args.names, encoding="utf-8") as f:
        index = parse_names(f)
    if args.top_up:
        goal_time = args.goal_min_time if args.goal_min_time is not None else MODES[args.mode][3]
        schedule, blocks, rounds = top_up(index, args.active, args.cores, *args.top_up, args.budget, goal_time)
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(f"# tools/report/plan.py --top-up: {rounds} more rounds of {len(blocks)} "
                    f"goal{'s' if len(blocks) != 1 else ''} "
                    f"({len(schedule)} repetitions, within {args.budget:.0f} s)\n")
            for name, seconds in schedule:
                f.write(f"{name} {seconds:g}\n")
        if not blocks:
            print("plan: --top-up: every goal's interval is within +-5% of its median", file=sys.stderr)
        elif not schedule:
            print(f"plan: --top-up: {len(blocks)} goals wider than +-5%, but not two rounds of them in "
                  f"{args.budget:.0f} s", file=sys.stderr)
        print(len(schedule))
        return 0
    try:
        schedule, blocks = plan(index, args.active, args.cores, args.mode, args.filter, args.repetitions,
                                args.goal_repetitions, args.min_time, args.goal_min_time)
    except re.error as e:
        print(f"plan: --filter: {e}", file=sys.stderr)
        return 2
    if not schedule:
        print("plan: no benchmark matches" + (f" '{args.filter}'" if args.filter else ""), file=sys.stderr)
        return 1
    with open(args.out, "w", encoding="utf-8") as f:
        f.write(f"# tools/report/plan.py --mode {args.mode}: {len(schedule)} repetitions of "
                f"{len({n for n, _ in schedule})} benchmarks; {len(blocks)} goals run back to back\n")
        for name, seconds in schedule:
            f.write(f"{name} {seconds:g}\n")
    if args.estimate_from and os.path.exists(args.estimate_from):
        try:
            costs = row_costs(args.estimate_from)
        except (OSError, ValueError) as e:  # an earlier run cut short
            print(f"plan: no estimate from {args.estimate_from}: {e}", file=sys.stderr)
            costs = None
        if costs:
            seconds, unknown = estimate(schedule, costs)
            length = f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} minutes"
            print(f"plan: about {length} of benchmarks on an idle machine (from "
                  f"{args.estimate_from}{f'; {unknown} rows not in it' if unknown else ''})", file=sys.stderr)
    print(len(schedule))
    return 0


if __name__ == "__main__":
    sys.exit(main())
