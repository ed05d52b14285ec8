"""Reading gimbal_bench's JSON and the statistics the report and the comparison share.

Benchmarks are named FAMILY/TYPE/IMPL/threads:T/N:N (bench/common.hpp), "/real_time" appended when
T > 1. The JSON holds every repetition (run_type "iteration") and, usually, the aggregates; the
samples are the repetitions' items/s. Older files with aggregates only give one sample (the median).

The memory ceilings are rows of the family "ceiling": TYPE is the shape ("read", "write", "copy",
or rRwW: R planes read, W written), IMPL the stores ("load", "normal", "nt"), N the bytes per call,
items = bytes.

Python 3 standard library only.
"""
from __future__ import annotations

import bisect
import json
import math
import random
import re
from dataclasses import dataclass, field, replace

NAME = re.compile(r"^(?P<family>[^/]+)/(?P<type>[^/]+)/(?P<impl>[^/]+)/threads:(?P<threads>\d+)/N:(?P<n>\d+)")
SHAPE = re.compile(r"^r(?P<r>\d+)w(?P<w>\d+)$")
SETTINGS = re.compile(r"/(min_time|min_warmup_time|repeats|iterations):[^/]+")

# gimbal's own implementations (the targets), best first.
TARGETS = ["avx512", "avx2", "sse2", "scalar"]
PEERS = ["reference", "naive", "eigen", "glm"]

# Elements read and written per item of the known families, for rows that give only a total
# (set_rates(state, n, bytes_per_item)); the bench's own rows say it in counters.
KNOWN_SHAPES = {
    "matrix": (3, 9), "points_packed": (3, 3), "points_soa": (3, 3), "points_vertices32": (8, 8),
    "points_each": (12, 3), "points_euler": (6, 3), "points_instances": (6, 16),
    "euler_to_quat": (3, 4), "quat_to_matrix": (4, 9), "matrix_to_quat": (9, 4),
    "matrix_to_euler": (9, 3), "quat_to_euler": (4, 3), "convert_euler": (3, 3), "slerp": (9, 4),
    "map_euler": (3, 3), "map_quats": (4, 4), "map_matrices": (9, 9), "convert_preset": (3, 3),
    # the rotation algebra (bench_algebra.cpp) and estimation (bench_estimation.cpp)
    "quat_multiply": (8, 4), "rotvec_to_quat": (3, 4), "quat_to_rotvec": (4, 3), "mrp_to_quat": (3, 4),
    "quat_to_mrp": (4, 3), "quat_inverse": (4, 4), "matrix_multiply": (18, 9), "rotate_each_by_quat": (7, 3),
    "rotation_angle": (4, 1), "angle_between": (8, 1),
    "mean": (5, 0), "align_vectors": (7, 0), "random_rotations": (0, 4), "nearest_rotation": (9, 4),
}


def ceiling_shape_name(read, written):
    """The ceiling gimbal_bench measures for a kernel reading `read` and writing `written` elements per
    item (request_ceiling in bench/common.cpp): equal counts are a copy, more than 13 planes are
    reduced by their common divisor."""
    if read == written:
        read = written = 1
    if read + written > 13:
        g = math.gcd(read, written)
        read, written = read // g, written // g
    if read + written == 0 or read + written > 13:
        read = written = 1
    if (read, written) == (1, 0):
        return "read"
    if (read, written) == (0, 1):
        return "write"
    if (read, written) == (1, 1):
        return "copy"
    return f"r{read}w{written}"

# What each family computes, for the report's headings (a new family without an entry shows its name).
FAMILY_TITLES = {
    "matrix": "euler_to_matrix (angles → 9 matrix planes)",
    "points_packed": "rotate_packed (one R, packed xyz points)",
    "points_soa": "rotate_soa (one R, xyz planes)",
    "points_vertices32": "transform_vertices (32-byte vertices, in place)",
    "points_each": "rotate_each_packed (one matrix per point)",
    "points_euler": "rotate_euler (angles + points → points)",
    "points_instances": "instance_matrices (angles + translations → 4x4)",
    "euler_to_quat": "euler_to_quat (angles → quaternions)",
    "quat_to_matrix": "quat_to_matrix (quaternions → matrices)",
    "matrix_to_quat": "matrix_to_quat (matrices → quaternions)",
    "matrix_to_euler": "matrix_to_euler (matrices → angles)",
    "quat_to_euler": "quat_to_euler (quaternions → angles)",
    "convert_euler": "convert_euler (ZYX angles → zxz angles)",
    "slerp": "slerp (two quaternions and t → quaternions)",
    "map_euler": "map_euler (ZYX in Unity's frame → ZYX in ROS's)",
    "map_quats": "map_quats (quaternions, Unity's frame → ROS's)",
    "map_matrices": "map_matrices (S R S^T, Unity's frame → ROS's)",
    "convert_preset": "convert_euler between presets (Unreal's degrees → Unity's)",
    "mean": "mean (weighted quaternions → their chordal L2 mean)",
    "align_vectors": "align_vectors (weighted vector pairs → Wahba's rotation)",
    "nearest_rotation": "nearest_rotation (matrices off by 1e-3 → quaternions)",
    "random_rotations": "random_rotations (seed, index → Haar-uniform quaternions)",
    # The rotation algebra (bench/bench_algebra.cpp)
    "quat_multiply": "quat_multiply (a b, element-wise)",
    "rotvec_to_quat": "rotvec_to_quat (rotation vectors → quaternions)",
    "quat_to_rotvec": "quat_to_rotvec (quaternions → rotation vectors)",
    "mrp_to_quat": "mrp_to_quat (MRPs → quaternions)",
    "quat_to_mrp": "quat_to_mrp (quaternions → MRPs)",
    "quat_inverse": "quat_inverse",
    "matrix_multiply": "matrix_multiply (A B of 3x3 matrices)",
    "rotate_each_by_quat": "rotate_each_by_quat (point i by quaternion i, packed xyz)",
    "rotation_angle": "rotation_angle",
    "angle_between": "angle_between (angle of a^-1 b)",
}


def median(values):
    values = sorted(v for v in values if v is not None)
    if not values:
        return None
    mid = len(values) // 2
    return values[mid] if len(values) % 2 else (values[mid - 1] + values[mid]) / 2


@dataclass
class Row:
    family: str
    type: str
    impl: str
    threads: int
    n: int
    name: str = ""
    samples: list = field(default_factory=list)  # items/s of each repetition
    times: list = field(default_factory=list)  # when each repetition ended (s, gimbal_t), None if not recorded
    best: list = field(default_factory=list)  # items/s of each repetition's fastest call, None if not timed
    bytes_per_item: float | None = None
    read_bytes: float | None = None  # per item, when the benchmark says
    write_bytes: float | None = None
    read_planes: int | None = None  # ceilings
    write_planes: int | None = None
    error: str | None = None

    @property
    def key(self):
        return (self.family, self.type, self.impl, self.threads, self.n)

    def fastest_calls(self):
        """This row with each repetition's fastest call as its sample (gimbal_bench times each call
        of at least 16 MiB of traffic: bench/common.hpp, timed_loop), or the row itself when some
        repetition did not record one."""
        if not self.best or len(self.best) != len(self.samples) or any(b is None for b in self.best):
            return self
        return replace(self, samples=list(self.best))

    @property
    def group(self):
        return (self.family, self.type, self.threads, self.n)

    @property
    def items_per_second(self):
        return median(self.samples)

    @property
    def bytes_per_second(self):
        m = self.items_per_second
        return None if m is None or not self.bytes_per_item else m * self.bytes_per_item

    @property
    def cv(self):
        if len(self.samples) < 2:
            return None
        mean = sum(self.samples) / len(self.samples)
        var = sum((x - mean) ** 2 for x in self.samples) / (len(self.samples) - 1)
        return math.sqrt(var) / mean if mean else None

    @property
    def base_impl(self):
        """'avx512' for 'avx512', 'avx512-stream', 'avx512-nostream'."""
        return self.impl.split("-")[0]

    def shape(self):
        """(read, written) proportion of the traffic, or None when unknown."""
        if self.family == "ceiling":
            return (self.read_planes, self.write_planes) if self.read_planes is not None else None
        if self.impl == "memcpy" and self.bytes_per_item:
            return (self.bytes_per_item / 2, self.bytes_per_item / 2)  # reads half, writes half
        if self.read_bytes is not None and self.write_bytes is not None:
            return (self.read_bytes, self.write_bytes)
        known = KNOWN_SHAPES.get(self.family)
        if known and self.bytes_per_item:
            size = self.bytes_per_item / (known[0] + known[1])
            return (known[0] * size, known[1] * size)
        return None


def ceiling_planes(shape_name):
    if shape_name == "read":
        return (1, 0)
    if shape_name == "write":
        return (0, 1)
    if shape_name == "copy":
        return (1, 1)
    m = SHAPE.match(shape_name)
    return (int(m["r"]), int(m["w"])) if m else None


def load(path):
    """(context, [Row]) from a gimbal_bench JSON file."""
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    return parse(data)


def parse(data):
    rows: dict[tuple, Row] = {}
    medians: dict[tuple, float] = {}
    for b in data.get("benchmarks", []):
        # Settings Google Benchmark appends to a name set per benchmark (tools/bench-report's schedule
        # gives each repetition its minimum time) are not part of what the row measures.
        run_name = SETTINGS.sub("", b.get("run_name", b["name"]))
        m = NAME.match(run_name)
        if not m:
            continue
        key = (m["family"], m["type"], m["impl"], int(m["threads"]), int(m["n"]))
        row = rows.setdefault(key, Row(*key, name=run_name))
        if b.get("error_occurred"):
            row.error = b.get("error_message", "error")
            continue
        aggregate = b.get("run_type") == "aggregate"
        if aggregate and b.get("aggregate_name") != "median":
            continue  # stddev, cv, mean: the counters there are statistics of the counters
        if b.get("bytes_per_item") is not None:
            row.bytes_per_item = b["bytes_per_item"]
        if b.get("read_bytes_per_item") is not None:
            row.read_bytes = b["read_bytes_per_item"]
            row.write_bytes = b.get("write_bytes_per_item")
        if row.family == "ceiling":
            planes = ceiling_planes(row.type)
            if planes:
                row.read_planes, row.write_planes = planes
        if aggregate:
            if b.get("items_per_second") is not None:
                medians[key] = b["items_per_second"]
        elif b.get("items_per_second") is not None:
            row.samples.append(b["items_per_second"])
            row.times.append(b.get("gimbal_t"))
            row.best.append(b.get("gimbal_best_items_per_second"))
    for key, value in medians.items():
        if not rows[key].samples:
            rows[key].samples = [value]
            rows[key].times = [None]
    return data.get("context", {}), list(rows.values())


# ---- statistics -----------------------------------------------------------------------------------

BOOTSTRAP = 1000
_cache: dict = {}


def _resampled_medians(samples):
    """BOOTSTRAP medians of resamples (with replacement) of `samples`, seeded by the samples themselves
    (deterministic: the same file gives the same report; two different rows get independent streams)."""
    key = tuple(samples)
    if key not in _cache:
        rng = random.Random(repr(key))
        n = len(samples)
        _cache[key] = [median([samples[rng.randrange(n)] for _ in range(n)]) for _ in range(BOOTSTRAP)]
    return _cache[key]


def percentile(sorted_values, q):
    if not sorted_values:
        return None
    pos = q * (len(sorted_values) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(sorted_values) - 1)
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * (pos - lo)


def median_interval(samples, seed=""):
    """95% bootstrap percentile interval of the median, or None with fewer than 2 samples."""
    if len(samples) < 2:
        return None
    values = sorted(_resampled_medians(samples))
    return (percentile(values, 0.025), percentile(values, 0.975))


def ratio_interval(num, den, seed=""):
    """(ratio of medians, (lo, hi)) with a 95% bootstrap interval of the ratio of medians, the two sets
    resampled independently; the interval is None when either has fewer than 2 samples."""
    mn, md = median(num), median(den)
    if mn is None or not md:
        return None, None
    if len(num) < 2 or len(den) < 2:
        return mn / md, None
    a = _resampled_medians(num)
    b = _resampled_medians(den)
    if tuple(num) == tuple(den):
        b = b[1:] + b[:1]  # the same samples twice: keep the two resamplings independent
    values = sorted(x / y for x, y in zip(a, b) if y)
    return mn / md, (percentile(values, 0.025), percentile(values, 0.975))


def time_paired_ratios(num, num_times, den, den_times):
    """Ratios num[i] / den[j] of the repetitions nearest in time: each repetition of either row is
    paired with the other row's nearest (by the end times gimbal_bench records), each pair once. A
    machine whose speed changes during the run (this VM flips between states that last seconds to
    minutes, and every row feels them alike) then divides like by like, which the ratio of the two
    medians does not: its numerator and denominator may come from different states. None unless
    both rows have a time for every repetition."""
    if len(num_times) != len(num) or len(den_times) != len(den) or not num or not den:
        return None
    if any(t is None for t in num_times) or any(t is None for t in den_times):
        return None
    pairs = set()
    for i, t in enumerate(num_times):
        pairs.add((i, min(range(len(den)), key=lambda j: (abs(den_times[j] - t), j))))
    for j, t in enumerate(den_times):
        pairs.add((min(range(len(num)), key=lambda i: (abs(num_times[i] - t), i)), j))
    return [num[i] / den[j] for i, j in sorted(pairs) if den[j]]


def nearest_samples(base, others, window=None):
    """For each repetition of `base`, its sample and the sample of each row of `others` that ended
    nearest in time: [(b, o1, o2, ...)], one tuple per repetition of `base`. With `window` (seconds),
    a row whose nearest repetition ended further away than that gives None in its place: a row
    measured elsewhere in the run (another goal's block, the grid) met another state of the machine
    and is no pair. Rows that did not record their repetitions' times give one tuple of medians
    instead (no pairing, no interval)."""
    rows = [base] + list(others)
    if any(not r.samples for r in rows):
        return []
    timed = all(len(r.times) == len(r.samples) and all(t is not None for t in r.times) for r in rows)
    if not timed:
        return [tuple(r.items_per_second for r in rows)]
    out = []
    for i, t in enumerate(base.times):
        picked = [base.samples[i]]
        for r in others:
            j = min(range(len(r.samples)), key=lambda k: (abs(r.times[k] - t), k))
            picked.append(r.samples[j] if window is None or abs(r.times[j] - t) <= window else None)
        out.append(tuple(picked))
    return out


# ---- the machine's memory speed states --------------------------------------------------------------

STATE_WINDOW = 10.0  # seconds either side of a moment whose ceiling repetitions give its state
STATE_GAP = 0.8  # two states when the slower one's ceilings run below 0.8 of the faster one's
STATE_MIN_ROWS = 10  # ceiling rows with fewer timed repetitions (the grid's) do not give states
STATE_MIN_POINTS = 20  # fewer ceiling repetitions in all: too few moments to tell two states apart


class MemoryStates:
    """When during the run the memory was in its fast or its slow state. This VM's memory changes
    speed for minutes at a time (the non-temporal copy at 124 or 62 GB/s on two cores), and a kernel's
    share of its ceiling is not the same in both (a compute-heavy kernel is memory-bound in one state
    and compute-bound in the other): a median over repetitions from both states falls between two
    values and its interval spans them. Every ceiling repetition, divided by its row's fastest
    (95th percentile), says how fast the memory was when it ran; the median of those within
    STATE_WINDOW seconds is the memory's speed at a moment, and a run whose moments fall into two
    clusters (2-means on the logarithm, the slower centre below STATE_GAP of the faster) had two
    states. `speed` is then the slow state's ceilings over the fast state's, and `main` the state
    that held the memory longer."""

    def __init__(self, ceilings):
        points = []
        for r in ceilings:
            if len(r.samples) < STATE_MIN_ROWS or len(r.times) != len(r.samples) or any(t is None for t in r.times):
                continue
            top = percentile(sorted(r.samples), 0.95)
            if top:
                points += [(t, s / top) for s, t in zip(r.samples, r.times)]
        points.sort()
        self.points = points
        self.threshold = None  # a moment's speed below this is the slow state
        self.speed = None
        self.slow_seconds = self.seconds = 0.0
        self.main = None
        if len(points) < STATE_MIN_POINTS:
            return
        levels = [self.level(t) for t, _ in points]
        logs = sorted(math.log(max(x, 1e-9)) for x in levels)
        best = None  # 1-D 2-means: the split of the sorted values with the least squared error
        prefix = [0.0]
        squares = [0.0]
        for x in logs:
            prefix.append(prefix[-1] + x)
            squares.append(squares[-1] + x * x)
        n = len(logs)
        for k in range(1, n):
            lo_mean, hi_mean = prefix[k] / k, (prefix[n] - prefix[k]) / (n - k)
            err = (squares[k] - k * lo_mean ** 2) + (squares[n] - squares[k] - (n - k) * hi_mean ** 2)
            if best is None or err < best[0]:
                best = (err, k, lo_mean, hi_mean)
        _, k, lo_mean, hi_mean = best
        if math.exp(lo_mean - hi_mean) < STATE_GAP:
            self.threshold = math.exp((logs[k - 1] + logs[k]) / 2)
            self.speed = math.exp(lo_mean - hi_mean)
            times = [t for t, _ in points]
            self.seconds = times[-1] - times[0]
            for a, b, x in zip(times, times[1:], levels):  # each moment until the next
                if x < self.threshold:
                    self.slow_seconds += b - a
            self.main = "slow" if self.slow_seconds > self.seconds / 2 else "fast"

    def level(self, t):
        """The memory's speed at time t: the median ceiling repetition within STATE_WINDOW, over its
        row's fastest."""
        lo = bisect.bisect_left(self.points, (t - STATE_WINDOW, -math.inf))
        hi = bisect.bisect_right(self.points, (t + STATE_WINDOW, math.inf))
        near = [x for _, x in self.points[lo:hi]]
        return median(near) if near else None

    @property
    def two(self):
        return self.threshold is not None

    def state(self, t):
        """"fast" or "slow" at time t, or None when the run had one state (or t is unknown)."""
        if not self.two or t is None:
            return None
        x = self.level(t)
        return None if x is None else ("slow" if x < self.threshold else "fast")


def median_with_interval(values):
    """(median, 95% bootstrap interval of the median or None) of a list of per-repetition values."""
    values = [v for v in values if v is not None]
    if not values:
        return None, None
    if len(values) < 2:
        return median(values), None
    resampled = sorted(_resampled_medians(values))
    return median(values), (percentile(resampled, 0.025), percentile(resampled, 0.975))


def row_ratio(num_row, den_row, num_scale=1.0):
    """(ratio, 95% interval) of two rows of one run: the median of the time-paired ratios with a
    bootstrap interval over the pairs where both rows recorded their repetitions' times (and have
    at least 2), else ratio_interval's ratio of medians. num_scale multiplies the numerator's samples
    (items/s to bytes/s)."""
    num = [x * num_scale for x in num_row.samples]
    ratios = None
    if len(num) >= 2 and len(den_row.samples) >= 2:
        ratios = time_paired_ratios(num, num_row.times, den_row.samples, den_row.times)
    if not ratios:
        return ratio_interval(num, den_row.samples)
    values = sorted(_resampled_medians(ratios))
    return median(ratios), (percentile(values, 0.025), percentile(values, 0.975))


def mann_whitney_p(a, b):
    """Two-sided exact Mann-Whitney U p-value (ties count 1/2) for small samples, normal
    approximation beyond 20 + 20. None when a sample is empty."""
    if not a or not b:
        return None

    def u_of(x, y):
        return sum(1.0 if xi > yi else 0.5 if xi == yi else 0.0 for xi in x for yi in y)

    u = u_of(a, b)
    n1, n2 = len(a), len(b)
    mean = n1 * n2 / 2
    if n1 + n2 > 40:
        sd = math.sqrt(n1 * n2 * (n1 + n2 + 1) / 12)
        z = (abs(u - mean) - 0.5) / sd if sd else 0
        return min(1.0, math.erfc(z / math.sqrt(2)))
    # Exact: every way of choosing which n1 of the pooled values are "a".
    from itertools import combinations
    pooled = list(a) + list(b)
    extreme = 0
    total = 0
    for chosen in combinations(range(n1 + n2), n1):
        s = set(chosen)
        x = [pooled[i] for i in chosen]
        y = [pooled[i] for i in range(n1 + n2) if i not in s]
        total += 1
        if abs(u_of(x, y) - mean) >= abs(u - mean) - 1e-12:
            extreme += 1
    return extreme / total


def geomean(values):
    values = [v for v in values if v and v > 0]
    if not values:
        return None
    return math.exp(sum(math.log(v) for v in values) / len(values))
