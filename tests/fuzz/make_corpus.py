#!/usr/bin/env python3
"""Writes the seed corpus (corpus/<target>/seed-*) for the fuzz targets: edge cases laid out the way
the targets decode their bytes (see fuzz_support.hpp and each fuzz_*.cpp). Run from anywhere; the
files are committed, and libFuzzer grows its own working copy from them (tools/check --fuzz)."""
import os
import random
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
SPECIALS = 27  # entries in special_value()


def value(tag, payload):
    return struct.pack('<BQ', tag, payload & 0xFFFFFFFFFFFFFFFF)


def special(i):
    return value(7, i)


def size(mode, v):
    return struct.pack('<BH', mode, v)


def write(target, name, data):
    folder = os.path.join(HERE, 'corpus', target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, 'seed-' + name), 'wb') as f:
        f.write(data)


def euler_seeds(rng):
    for is_double in (0, 1):
        t = 'd' if is_double else 'f'
        for conv in range(24):
            # every edge case, in a, b and c, next to ordinary angles: n = 3 * 27 values per plane
            n = SPECIALS
            head = bytes([is_double, conv]) + size(0, n) + bytes(12) + bytes(range(12)) + bytes([conv % 4, 0]) + bytes(15)
            vals = b''.join(special((i + k) % SPECIALS) for k in range(3) for i in range(n))
            write('euler_matrix', f'{t}-special-{conv:02d}', head + vals)
        for mode, v, name in ((6, 0, 'chunk-8192-minus'), (6, 0x0810, 'chunk-8192-plus'), (7, 100, 'threaded-16484'),
                              (4, 1999, 'size-1999'), (0, 1, 'size-1'), (0, 0, 'size-0')):
            head = bytes([is_double, rng.randrange(24)]) + size(mode, v) + bytes(rng.randrange(256) for _ in range(24))
            head += bytes([rng.randrange(4), 3]) + b''.join(struct.pack('<IB', rng.randrange(1 << 32), k) for k in range(3))
            vals = b''.join(value(rng.randrange(8), rng.getrandbits(64)) for _ in range(60))
            write('euler_matrix', f'{t}-{name}', head + vals)
        # raw bit patterns and log-uniform magnitudes only
        for tag in (3, 5, 6):
            head = bytes([is_double, 5]) + size(2, 37) + bytes(24) + bytes([1, 2]) + bytes(15)
            vals = b''.join(value(tag, rng.getrandbits(64)) for _ in range(111))
            write('euler_matrix', f'{t}-tag{tag}', head + vals)


def sincos_seeds(rng):
    for is_double in (0, 1):
        t = 'd' if is_double else 'f'
        head = bytes([is_double]) + size(2, SPECIALS) + struct.pack('<HH', 3, 0x0105) + bytes([1]) + struct.pack('<IB', 5, 0)
        write('sincos', f'{t}-special', head + b''.join(special(i) for i in range(SPECIALS)))
        for tag in (0, 3, 5, 6):
            for mode, v in ((1, 39), (4, 2000), (6, 0x0410), (7, 9000)):
                head = bytes([is_double]) + size(mode, v) + struct.pack('<HH', rng.randrange(65536), rng.randrange(65536))
                head += bytes([rng.randrange(4)]) + struct.pack('<IB', rng.randrange(1 << 32), rng.randrange(5))
                vals = b''.join(value(tag, rng.getrandbits(64)) for _ in range(80))
                write('sincos', f'{t}-tag{tag}-mode{mode}', head + vals)


def validation_seeds(rng):
    elems = {0: 1024, 1: 512, 2: 1024, 3: 512}
    for what in range(4):
        spans = 12 if what < 2 else 3
        for case in ('valid', 'overlap', 'null', 'mismatch', 'unsupported', 'empty', 'inputs-overlap'):
            n = 0 if case == 'empty' else 17
            out = bytes([what])
            if what < 2:
                out += bytes([rng.randrange(24)])
            out += bytes([4 if case == 'unsupported' else 0, n])  # target (avx512 may be unsupported), n
            for s in range(spans):
                mode = 2
                offset = s * 40
                if case == 'overlap' and s == spans - 1:
                    offset = 40 * (spans - 2) + 5
                if case == 'inputs-overlap' and what < 2 and s in (1, 2):
                    offset = 3
                if case == 'null' and s == 1:
                    mode = 1
                if case == 'mismatch' and s == 2:
                    mode = 0
                out += bytes([mode]) + (bytes([5]) if mode == 0 else b'') + struct.pack('<H', offset % elems[what])
            write('validation', f'{what}-{case}', out)


rng = random.Random(20240601)
euler_seeds(rng)
sincos_seeds(rng)
validation_seeds(rng)
