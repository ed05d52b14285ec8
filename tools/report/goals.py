"""The goals gimbal holds itself to, and the rows of the README's headline table: data only, one
entry each. tools/report/report.py judges them, tools/report/plan.py schedules their rows.

A goal is one dict:
    what      the sentence the report prints
    family, type, threads ("all" or a number), n
              the kernel's row FAMILY/TYPE/IMPL/threads:T/N:n, IMPL the run's active target
    versus    ("impl", IMPL)            x another row of the same group ("naive", "eigen", ...)
              ("ceiling", SHAPE, STORES) bytes/s over the kernel's limit, whose memory term is
                                         that ceiling (e.g. "copy", "nt": the non-temporal copy)
              ("shape",)                 bytes/s over the kernel's limit, whose memory term is the
                                         best ceiling of the kernel's own read:write shape
    minimum   the bar: the goal passes when the measured ratio is at least this
  optional:
    impl      the kernel's IMPL instead of the active target (rows that are not a SIMD target's,
              e.g. another tool's benchmark JSON merged into the report)
    incache_n the size whose one-core rate in cache gives the compute term (default INCACHE_N)
    source    the tool that measures the goal's rows when it is not gimbal_bench (e.g. "bench_python"
              for the Python package's script): tools/check's smoke run then does not require it
    rounds    how many times the mode's goal repetitions this goal gets (default 1): a goal whose
              repetitions scatter more needs more for the same interval

The limit of a "ceiling" or "shape" goal is the roofline min(memory ceiling, cores x the kernel's
own one-core rate in cache), both measured in the same run, back to back with the kernel: a
memory-bound kernel is judged against the memory, a compute-bound one (a 2-core machine whose
memory is fast) against what its cores can compute, and the report says which bound it. So the
same goal means something on a 2-core laptop and on a 64-core server.
"""
import re

# The in-cache size of each family's compute term (the one-core rate that cores x ... scales).
# The point families have no 32768 row; their 10^5 (2.4 MB) stays in the last-level cache.
INCACHE_N = {
    "points_packed": 100_000, "points_soa": 100_000, "points_vertices32": 100_000, "points_each": 100_000,
    "points_euler": 100_000, "points_instances": 100_000,
}
DEFAULT_INCACHE_N = 32768
LARGE_N = 10_000_000  # the memory-bound size of every family


def python_family(case):
    """The row family of one of bench_python.py's cases: 'from_euler+as_matrix' -> 'python_from_euler_as_matrix'."""
    return "python_" + "_".join(part for part in re.split(r"[^a-z0-9]+", case.lower()) if part)


# rounds=2: rotate_packed's and rotate_each_by_quat's ratios to their ceilings scatter most of the
# 10^7 goals (each repetition's kernel rate varied by +-13% in one default run while its ceiling's
# held within 4%): with the default's 50 repetitions their intervals were +-3.2% to +-5.5% in four
# quiet default runs, the others' within +-4.4%.
GOALS = [
    dict(what="rotate_packed, 10^7 float points, all cores: bytes/s ÷ limit (non-temporal copy ceiling)",
         family="points_packed", type="float", threads="all", n=10_000_000, versus=("ceiling", "copy", "nt"),
         minimum=0.9, rounds=2),
    dict(what="euler_to_matrix, 10^7 float, all cores: bytes/s ÷ limit (non-temporal copy ceiling)",
         family="matrix", type="float", threads="all", n=10_000_000, versus=("ceiling", "copy", "nt"), minimum=0.8),
    dict(what="euler_to_matrix in cache (N = 32768 float, one core): × naive std::sin/std::cos loop",
         family="matrix", type="float", threads=1, n=32768, versus=("impl", "naive"), minimum=40),
    dict(what="matrix_to_euler, 10^7 float, all cores: bytes/s ÷ limit (best ceiling of its shape, 48 B: 36 read, 12 written)",
         family="matrix_to_euler", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.9),
    dict(what="matrix_to_euler in cache (N = 32768 float, one core): × Eigen's eulerAngles",
         family="matrix_to_euler", type="float", threads=1, n=32768, versus=("impl", "eigen"), minimum=50),
    dict(what="euler_to_quat, 10^7 float, all cores: bytes/s ÷ limit (best ceiling of its shape, 28 B: 12 read, 16 written)",
         family="euler_to_quat", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.9),
    dict(what="mean, 10^7 float, all cores: bytes/s ÷ limit (best ceiling of its shape, 20 B read: quaternions and weights)",
         family="mean", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.8),
    # Compute-bound here: the limit's compute term (cores x the one-core rate in cache) is the one
    # that binds, and the report says so.
    dict(what="random_rotations, 10^7 float, all cores: items/s ÷ limit (cores × its in-cache rate, or the write ceiling)",
         family="random_rotations", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.85),
    dict(what="nearest_rotation, 10^7 float, all cores: items/s ÷ limit (cores × its in-cache rate, or its shape's ceiling)",
         family="nearest_rotation", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.85),
    # The rotation algebra (bench/bench_algebra.cpp): the two in-cache ones against Eigen, and the
    # three memory-bound calls against their limit. The other algebra rows (rotation vectors, MRPs,
    # inverse, angles) are in the default grid, and each divides by its limit in the full report.
    dict(what="quat_multiply in cache (N = 32768 float, one core): × Eigen's Quaternionf product loop",
         family="quat_multiply", type="float", threads=1, n=32768, versus=("impl", "eigen"), minimum=20),
    dict(what="rotvec_to_quat in cache (N = 32768 float, one core): × Eigen's AngleAxisf to Quaternionf",
         family="rotvec_to_quat", type="float", threads=1, n=32768, versus=("impl", "eigen"), minimum=10),
    dict(what="quat_multiply, 10^7 float, all cores: bytes/s ÷ limit (best ceiling of its shape, 48 B: 32 read, 16 written)",
         family="quat_multiply", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.8),
    dict(what="matrix_multiply, 10^7 float, all cores: bytes/s ÷ limit (best ceiling of its shape, 108 B: 72 read, 36 written)",
         family="matrix_multiply", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.85),
    dict(what="rotate_each_by_quat, 10^7 float points, all cores: bytes/s ÷ limit (best ceiling of its shape, 40 B: 28 read, 12 written)",
         family="rotate_each_by_quat", type="float", threads="all", n=10_000_000, versus=("shape",), minimum=0.85,
         rounds=2),
    # The Python package against scipy 1.10 (tools/report/bench_python.py, run by tools/bench-report
    # --python): wall time of the whole Python call, float64, both on the same arrays. Their rows are
    # python_CASE/double/gimbal|scipy/threads:CORES/N:n, CASE the script's case name in snake case.
    *[dict(what=what, family=python_family(case), type="double", threads="all", n=n, impl="gimbal",
           versus=("impl", "scipy"), minimum=minimum, source="bench_python")
      for case, n, minimum, what in [
          ("from_euler+as_matrix", 10**6, 50, "Python `Rotation.from_euler('ZYX', a).as_matrix()`, N = 10^6 float64: × scipy"),
          ("as_euler", 10**6, 100, "Python `r.as_euler('ZYX')`, N = 10^6 float64: × scipy"),
          ("r*r", 10**6, 30, "Python `r * r`, N = 10^6 float64: × scipy"),
          ("apply", 10**6, 10, "Python `r.apply(points)`, one rotation per point, N = 10^6 float64: × scipy"),
          ("mean", 10**6, 5, "Python `r.mean()`, N = 10^6 float64: × scipy"),
          ("slerp", 10**6, 20, "Python `Slerp(times, keys)(t)`, 10^6 query times, float64: × scipy"),
          ("from_euler+as_matrix", 1, 1, "Python `from_euler(...).as_matrix()`, one rotation: × scipy (no slower)"),
      ]],
]

# The README's headline table: one row each, gimbal's rate and its ratios over the peers present in
# the row's group, and for memory-sized rows the fraction of its limit, computed as for a goal
# (`versus`, default ("shape",): the best ceiling of the kernel's shape).
HEADLINE = [
    dict(call="euler_to_matrix", label="N = 32768, one core", family="matrix", type="float", threads=1, n=32768),
    dict(call="euler_to_matrix", label="N = 10^7, all cores", family="matrix", type="float", threads="all",
         n=10_000_000, versus=("ceiling", "copy", "nt")),
    dict(call="matrix_to_euler", label="N = 32768, one core", family="matrix_to_euler", type="float", threads=1,
         n=32768),
    dict(call="matrix_to_euler", label="N = 10^7, all cores", family="matrix_to_euler", type="float",
         threads="all", n=10_000_000),
    dict(call="rotate_packed", label="points, N = 10^7, all cores", family="points_packed", type="float",
         threads="all", n=10_000_000, versus=("ceiling", "copy", "nt")),
    # with tools/bench-report --python: the Python package against scipy (float64, its only type)
    dict(call="Rotation.from_euler().as_matrix()", label="Python, float64, N = 10^6", impl="gimbal",
         family="python_from_euler_as_matrix", type="double", threads="all", n=10**6),
    dict(call="Rotation.as_euler()", label="Python, float64, N = 10^6", impl="gimbal",
         family="python_as_euler", type="double", threads="all", n=10**6),
]
# The peers a headline row is compared with, in column order (absent peers leave their cell empty).
HEADLINE_PEERS = [("naive", "naive loop"), ("eigen", "Eigen"), ("scipy", "scipy")]


def incache_n(goal):
    return goal.get("incache_n") or INCACHE_N.get(goal["family"], DEFAULT_INCACHE_N)
