#!/usr/bin/env python3
"""Independent encoder of the zcal blob layout (include/zcal_blob.h).

Written from the documented table, not from src/blob.c, so that the golden
vectors in tests/test_blob.c check the C code against the documentation.

  gen_blob_vectors.py c          print the golden C arrays for tests/test_blob.c
  gen_blob_vectors.py seeds DIR  write the blob fuzzer's seed corpus into DIR
"""
import os
import struct
import sys
import zlib

# The golden record: every value is exactly representable in binary32, so the
# same bytes must come out of a float build and a double build.
GOLDEN = dict(
    width=640, height=480, dist=5, flags=0x01, init=1, stop=3, iterations=17,
    points_used=1080, outliers=3, views_used=20, views_rejected=1,
    tag=[0xDEADBEEF, 20240607, 7, 0x01020304],
    camera=[812.5, 811.25, 319.75, 241.125, 0.5,
            -0.28125, 0.0859375, 0.0009765625, -0.00048828125, 0.015625],
    std=[0.75, 0.625, 0.5, 0.4375, 0.03125,
         0.001953125, 0.00390625, 0.0001220703125, 6.103515625e-05, 0.0078125],
    rms=0.1875, sigma=0.203125,
)


def encode(rec, real_bytes):
    size = 72 + 22 * real_bytes + 4
    head = struct.pack('<4sHHI', b'ZCAL', 1, real_bytes, size)
    ints = struct.pack('<11I', rec['width'], rec['height'], rec['dist'], rec['flags'],
                       rec['init'], rec['stop'], rec['iterations'], rec['points_used'],
                       rec['outliers'], rec['views_used'], rec['views_rejected'])
    tags = struct.pack('<4I', *rec['tag'])
    reals = rec['camera'] + rec['std'] + [rec['rms'], rec['sigma']]
    body = struct.pack('<22' + ('f' if real_bytes == 4 else 'd'), *reals)
    blob = head + ints + tags + body
    assert len(blob) == size - 4
    return blob + struct.pack('<I', zlib.crc32(blob) & 0xFFFFFFFF)


def c_array(name, data):
    lines = ['static const unsigned char %s[%d] = {' % (name, len(data))]
    for i in range(0, len(data), 12):
        lines.append('    ' + ', '.join('0x%02X' % b for b in data[i:i + 12]) + ',')
    lines.append('};')
    return '\n'.join(lines)


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == 'c':
        print(c_array('golden_f32', encode(GOLDEN, 4)))
        print(c_array('golden_f64', encode(GOLDEN, 8)))
    elif len(sys.argv) == 3 and sys.argv[1] == 'seeds':
        d = sys.argv[2]
        os.makedirs(d, exist_ok=True)
        minimal = dict(GOLDEN, dist=0, flags=0, init=2, stop=0, iterations=0,
                       camera=[500.0, 500.0, 320.0, 240.0] + [0.0] * 6,
                       std=[0.0] * 10, rms=0.0, sigma=0.0, tag=[0, 0, 0, 0])
        for name, data in (('golden_f32', encode(GOLDEN, 4)), ('golden_f64', encode(GOLDEN, 8)),
                           ('minimal_f32', encode(minimal, 4)), ('minimal_f64', encode(minimal, 8)),
                           ('header_only', encode(GOLDEN, 8)[:16])):
            with open(os.path.join(d, name), 'wb') as f:
                f.write(data)
    else:
        sys.exit(__doc__)


if __name__ == '__main__':
    main()
