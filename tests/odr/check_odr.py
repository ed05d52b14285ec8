#!/usr/bin/env python3
"""Checks the static library for the two ways per-target compilation goes wrong.

1. ODR: an inline function or template instantiation emitted as a weak symbol by a target TU
   (avx2.cpp, avx512.cpp: compiled with -mavx2/-mavx512*) and also defined by another member of the
   archive. The linker keeps one copy, possibly the AVX-512 one, and every caller then runs it:
   a crash on a CPU without AVX-512.
2. Leaked ISA: a member that is not a target TU using ymm/zmm registers, i.e. compiled with AVX
   flags it must not have: the library has to run on any x86-64.
Usage: check_odr.py LIBRARY.a"""
import re
import subprocess
import sys
from collections import defaultdict

TARGET_MEMBERS = ("avx2.cpp.o", "avx512.cpp.o")
HARMLESS = {"DW.ref.__gxx_personality_v0"}  # data: a pointer to the C++ personality routine


def main(archive):
    nm = subprocess.run(["nm", "-A", "--defined-only", archive], check=True, capture_output=True, text=True).stdout
    defined_in = defaultdict(set)
    weak_in_target = defaultdict(set)
    for line in nm.splitlines():
        # "archive.a:member.o:0000000000000000 W symbol"
        m = re.match(r"^.*?:([^:]+\.o):\s*[0-9a-fA-F]*\s+(\S)\s+(\S+)$", line)
        if not m:
            continue
        member, kind, name = m.groups()
        defined_in[name].add(member)
        # Weak code only ("W"; "i" for ifuncs): weak data ("V", "u": e.g. a template's
        # static constexpr table, emitted by unoptimised builds) is the same bytes in every TU.
        if member in TARGET_MEMBERS and kind in ("W", "i"):
            weak_in_target[member].add(name)
    problems = []
    for member, names in weak_in_target.items():
        for name in sorted(names - HARMLESS):
            others = defined_in[name] - {member}
            if others:
                problems.append(f"{member} and {', '.join(sorted(others))} both define weak {name}")
    members = subprocess.run(["ar", "t", archive], check=True, capture_output=True, text=True).stdout.split()
    dis = subprocess.run(["objdump", "-d", archive], check=True, capture_output=True, text=True).stdout
    current = None
    avx_users = set()
    for line in dis.splitlines():
        header = re.match(r"^(\S+\.o):\s+file format", line)
        if header:
            current = header.group(1)
        elif current and ("%ymm" in line or "%zmm" in line):
            avx_users.add(current)
    for member in sorted(avx_users - set(TARGET_MEMBERS)):
        problems.append(f"{member} uses AVX registers but is not a target translation unit")
    checked = sum(len(v) for v in weak_in_target.values())
    if problems:
        demangled = subprocess.run(["c++filt"], input="\n".join(problems), capture_output=True, text=True).stdout
        print(demangled)
        print(f"FAILED: {len(problems)} problem(s)")
        return 1
    print(f"ok: {checked} weak symbols in {', '.join(TARGET_MEMBERS)} are defined nowhere else; "
          f"{len(members) - len(TARGET_MEMBERS)} other members use no AVX registers")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
