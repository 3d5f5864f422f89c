#!/usr/bin/env python3
"""Independent encoder of the zcal blob layout (include/zcal_blob.h).

Written from the documented table, not from src/blob.c, so that the golden
vectors in tests/test_blob.c check the C code against the documentation.
Both versions: 2 (written by zcal_blob_write) and 1 (still read).

  gen_blob_vectors.py c          print the golden C arrays for tests/test_blob.c
  gen_blob_vectors.py seeds DIR  write the blob fuzzer's seed corpus into DIR
"""
import os
import struct
import sys
import zlib

# The golden record: every value is exactly representable in binary32, so the
# same bytes must come out of a float build and a double build. valid_radius
# and result_flags are only stored by version 2.
GOLDEN = dict(
    width=640, height=480, dist=5, flags=0x01, init=1, stop=3, iterations=17,
    points_used=1080, outliers=3, views_used=20, views_rejected=1,
    tag=[0xDEADBEEF, 20240607, 7, 0x01020304],
    camera=[812.5, 811.25, 319.75, 241.125, 0.5,
            -0.28125, 0.0859375, 0.0009765625, -0.00048828125, 0.015625],
    std=[0.75, 0.625, 0.5, 0.4375, 0.03125,
         0.001953125, 0.00390625, 0.0001220703125, 6.103515625e-05, 0.0078125],
    rms=0.1875, sigma=0.203125,
    valid_radius=0.75,          # version 2: camera valid_radius (binary32-exact)
    result_flags=0x02,          # version 2: ZCAL_RESULT_CORNERS_BEYOND_VALID
)

HEADER_BYTES = 72


def v1_size(real_bytes):
    # table: reals end at 72+22R, then the CRC (4 bytes)
    return HEADER_BYTES + 22 * real_bytes + 4


def v2_size(real_bytes):
    # table: reals end at 72+23R, then result flags (4) and the CRC (4)
    return HEADER_BYTES + 23 * real_bytes + 4 + 4


def _header(rec, version, real_bytes, size):
    head = struct.pack('<4sHHI', b'ZCAL', version, real_bytes, size)
    ints = struct.pack('<11I', rec['width'], rec['height'], rec['dist'], rec['flags'],
                       rec['init'], rec['stop'], rec['iterations'], rec['points_used'],
                       rec['outliers'], rec['views_used'], rec['views_rejected'])
    tags = struct.pack('<4I', *rec['tag'])
    out = head + ints + tags
    assert len(out) == HEADER_BYTES
    return out


def _reals(values, real_bytes):
    return struct.pack('<%d%s' % (len(values), 'f' if real_bytes == 4 else 'd'), *values)


def _crc(blob):
    return blob + struct.pack('<I', zlib.crc32(blob) & 0xFFFFFFFF)


def encode_v1(rec, real_bytes):
    """Version 1: header, 22 reals, CRC (164 or 252 bytes)."""
    size = v1_size(real_bytes)
    reals = rec['camera'] + rec['std'] + [rec['rms'], rec['sigma']]
    blob = _header(rec, 1, real_bytes, size) + _reals(reals, real_bytes)
    assert len(blob) == size - 4
    return _crc(blob)


def encode_v2(rec, real_bytes):
    """Version 2: header, 23 reals (valid_radius last), u32 result flags, CRC (172 or 264 bytes)."""
    size = v2_size(real_bytes)
    reals = rec['camera'] + rec['std'] + [rec['rms'], rec['sigma'], rec['valid_radius']]
    blob = (_header(rec, 2, real_bytes, size) + _reals(reals, real_bytes)
            + struct.pack('<I', rec['result_flags']))
    assert len(blob) == size - 4
    return _crc(blob)


def c_array(name, data):
    lines = ['static const unsigned char %s[%d] = {' % (name, len(data))]
    for i in range(0, len(data), 12):
        lines.append('    ' + ', '.join('0x%02X' % b for b in data[i:i + 12]) + ',')
    lines.append('};')
    return '\n'.join(lines)


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == 'c':
        print(c_array('golden_v2_f32', encode_v2(GOLDEN, 4)))
        print(c_array('golden_v2_f64', encode_v2(GOLDEN, 8)))
        print(c_array('golden_v1_f32', encode_v1(GOLDEN, 4)))
        print(c_array('golden_v1_f64', encode_v1(GOLDEN, 8)))
    elif len(sys.argv) == 3 and sys.argv[1] == 'seeds':
        d = sys.argv[2]
        os.makedirs(d, exist_ok=True)
        minimal = dict(GOLDEN, dist=0, flags=0, init=2, stop=0, iterations=0,
                       camera=[500.0, 500.0, 320.0, 240.0] + [0.0] * 6,
                       std=[0.0] * 10, rms=0.0, sigma=0.0, tag=[0, 0, 0, 0],
                       valid_radius=0.0, result_flags=0)
        # version 2 only: the new init kinds, every result flag, a valid radius > 1
        radial = dict(GOLDEN, dist=2, init=5, result_flags=0x07, valid_radius=1.25,
                      camera=GOLDEN['camera'][:7] + [0.0] * 3,
                      std=GOLDEN['std'][:7] + [0.0] * 3)
        search = dict(minimal, init=4, result_flags=0x01, valid_radius=10.0)
        seeds = (
            # version 2, as zcal_blob_write writes it
            ('golden_f32', encode_v2(GOLDEN, 4)), ('golden_f64', encode_v2(GOLDEN, 8)),
            ('minimal_f32', encode_v2(minimal, 4)), ('minimal_f64', encode_v2(minimal, 8)),
            ('radial_f32', encode_v2(radial, 4)), ('search_f64', encode_v2(search, 8)),
            ('header_only', encode_v2(GOLDEN, 8)[:16]),
            # version 1, still read
            ('v1_golden_f32', encode_v1(GOLDEN, 4)), ('v1_golden_f64', encode_v1(GOLDEN, 8)),
            ('v1_minimal_f32', encode_v1(minimal, 4)), ('v1_minimal_f64', encode_v1(minimal, 8)),
            ('v1_header_only', encode_v1(GOLDEN, 8)[:16]),
        )
        for name, data in seeds:
            with open(os.path.join(d, name), 'wb') as f:
                f.write(data)
    else:
        sys.exit(__doc__)


if __name__ == '__main__':
    main()
