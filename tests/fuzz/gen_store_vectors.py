#!/usr/bin/env python3
"""Independent encoder of the store record (include/zcal_store.h).

Written from the documented table, not from src/store.c, so that the golden
vectors in tests/test_store.c check the C code against the documentation.
The payloads come from gen_blob_vectors.py (the blob's own encoder).

  gen_store_vectors.py c          print the golden C arrays for tests/test_store.c
  gen_store_vectors.py seeds DIR  write the store fuzzer's seed corpus into DIR

A fuzz input (tests/fuzz/fuzz_store.c) is: one byte choosing the geometry
(GEOMETRIES below, the same table as the harness's, index modulo its
length; bit 7 makes the harness's save binary64), one byte choosing whether
and where that save's power is cut, two bytes of the cut's argument, then
the flash image from address 0; bytes beyond the input read as erased (0xFF).
"""
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_blob_vectors as gbv  # noqa: E402

MAGIC = 0x5253435A          # 'Z' 'C' 'S' 'R'
COMMIT = 0x4B4F435A         # 'Z' 'C' 'O' 'K'
VERSION = 1
HEADER = 24
COMMIT_BYTES = 8

# (unit, erase block, slot 0 offset, slot 1 offset, slot bytes): fuzz_store.c's table.
GEOMETRIES = (
    (8, 256, 0, 512, 512),
    (1, 128, 0, 384, 384),
    (16, 512, 512, 0, 512),
    (256, 1024, 0, 1024, 1024),
    (4, 64, 64, 1024, 640),
)


def crc(b):
    return zlib.crc32(b) & 0xFFFFFFFF


def up(n, u):
    return (n + u - 1) // u * u


def record(blob, seq, unit):
    """Header, payload, zero padding to the unit, commit area (table of zcal_store.h)."""
    head = struct.pack('<IHHIII', MAGIC, VERSION, unit, seq, len(blob), crc(blob))
    hcrc = crc(head)
    head += struct.pack('<I', hcrc)
    assert len(head) == HEADER
    body = head + blob
    body += b'\0' * (up(len(body), unit) - len(body))
    commit = struct.pack('<II', COMMIT, hcrc)
    commit += b'\0' * (up(COMMIT_BYTES, unit) - COMMIT_BYTES)
    return body + commit


def image(geo, slots):
    """The flash image of a geometry: slots = {slot index: bytes}, the rest erased."""
    unit, erase, s0, s1, sb = geo
    size = max(s0, s1) + sb
    img = bytearray(b'\xff' * size)
    for k, data in slots.items():
        at = (s0, s1)[k]
        assert len(data) <= sb
        img[at:at + len(data)] = data
    return bytes(img)


def seeds(d):
    os.makedirs(d, exist_ok=True)
    g = gbv.GOLDEN
    minimal = dict(g, dist=0, flags=0, init=2, stop=0, iterations=0,
                   camera=[500.0, 500.0, 320.0, 240.0] + [0.0] * 6,
                   std=[0.0] * 10, rms=0.0, sigma=0.0, tag=[0, 0, 0, 0],
                   valid_radius=0.0, result_flags=0)
    b32 = gbv.encode_v2(g, 4)
    b64 = gbv.encode_v2(g, 8)
    m32 = gbv.encode_v2(minimal, 4)
    v1 = gbv.encode_v1(g, 4)
    for gi, geo in enumerate(GEOMETRIES):
        unit = geo[0]
        rec = lambda blob, seq: record(blob, seq, unit)  # noqa: E731
        bad = bytearray(rec(m32, 3))
        bad[HEADER + 40] ^= 0x10                       # a payload bit: payload CRC fails
        half = rec(b64, 9)[:HEADER + 100]               # a save cut during its program
        cases = (
            ('empty', {}),
            ('one_f32', {0: rec(b32, 1)}),
            ('one_in_slot1_f64', {1: rec(b64, 7)}),
            ('two', {0: rec(m32, 1), 1: rec(b64, 2)}),
            ('two_newest_slot0', {0: rec(b64, 5), 1: rec(b32, 4)}),
            ('wrap', {0: rec(b32, 0xFFFFFFFF), 1: rec(m32, 0)}),
            ('corrupt_other', {0: rec(b32, 2), 1: bytes(bad)}),
            ('interrupted', {0: rec(m32, 8), 1: half}),
            ('v1_payload', {1: rec(v1, 1)}),
        )
        # (format bit, cut byte, cut argument): no cut; program cut after 100 bytes at
        # call 1; a half-programmed byte 7 at call 2; erase prefix of 50 bytes at call
        # 0; a random erase mix at call 0; a cut before call 2
        actions = ((0, 0, 0), (0x80, 0, 0), (0, 0x11, 100), (0x80, 0x22, 7), (0, 0x30, 50),
                   (0x80, 0x40, 3), (0, 0x02, 0))
        for ci, (name, slots) in enumerate(cases):
            # each case whole, and with one of the cuts (in turn); trailing erased
            # bytes are left out (the harness reads them as erased)
            for fbit, action, arg in (actions[0], actions[1 + (gi + ci) % (len(actions) - 1)]):
                data = bytes([gi | fbit, action, arg & 0xFF, arg >> 8]) + image(geo, slots).rstrip(b'\xff')
                fname = 'g%d_%s_%s_a%02x' % (gi, name, 'f64' if fbit else 'f32', action)
                with open(os.path.join(d, fname), 'wb') as f:
                    f.write(data)


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == 'c':
        # what zcal_store_save() writes for the blob golden record: binary32 with a
        # program unit of 8 as the first record (sequence 1); binary64 with a unit
        # of 32 as the second (sequence 2, in slot 1)
        print(gbv.c_array('golden_store_f32_u8', record(gbv.encode_v2(gbv.GOLDEN, 4), 1, 8)))
        print(gbv.c_array('golden_store_f64_u32', record(gbv.encode_v2(gbv.GOLDEN, 8), 2, 32)))
    elif len(sys.argv) == 3 and sys.argv[1] == 'seeds':
        seeds(sys.argv[2])
    else:
        sys.exit(__doc__)


if __name__ == '__main__':
    main()
