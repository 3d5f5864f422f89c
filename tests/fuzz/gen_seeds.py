#!/usr/bin/env python3
"""Write the committed seed corpora of the fuzz targets (tests/fuzz/corpus/).

  gen_seeds.py [DIR]     default DIR: tests/fuzz/corpus next to this script

Deterministic (fixed random seed): re-running gives the same files. The byte
layouts follow the harnesses' decoders (fuzz_homography.c, fuzz_calib.c);
the blob seeds come from gen_blob_vectors.py, the corner seeds are small
corner files in the format of docs/DESIGN.md section 5.
"""
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def write(d, name, data):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), 'wb') as f:
        f.write(data)


def rnd(r, n):
    return bytes(r.randrange(256) for _ in range(n))


def homography(d, r):
    # [mode] [count] then generator bytes; modes 0..3 (see fuzz_homography.c)
    for mode, count in ((2, 20), (2, 48), (2, 4), (1, 12), (1, 30), (0, 6), (3, 9), (2 | 4, 35)):
        write(d, 'mode%d_n%d' % (mode, count), bytes([mode, count]) + rnd(r, 600))
    write(d, 'too_many', bytes([0x80, 251]))
    write(d, 'too_few', bytes([2, 3]) + rnd(r, 40))


def calib(d, r):
    # cfg: max_views, max_points, width(b<240), height, grid byte, ... see fuzz_calib.c
    def seed(grid, nviews, noise, dist, flags, seq):
        b = bytearray()
        b += bytes([4, 45, 36, 36])             # 5 views, 49 points, 640 x 480
        if grid:
            b += bytes([128 + 5, 4])            # 7 x 6 grid
            b += bytes([0x80, 0x20])            # pitch
            b += bytes([0])                     # pitch not special
        else:
            b += bytes([0, 0x80, 0x20])         # explicit points, pitch
        b += bytes([0, 0, r.randrange(256)])    # alignment 0, full workspace, fill byte
        b += bytes([dist, flags, 19, 0, 0, seq])  # dist, flags, 20 iterations, -, robust 0, seq
        b += rnd(r, 16)                         # camera
        b += bytes([nviews])
        for _ in range(nviews):
            kind = 150 if noise else 50
            b += bytes([kind])
            if not grid:
                b += bytes([42])                # 42 points
            b += rnd(r, 24 + 4 * 42 + 8)        # pose, noise, wild-point byte
        return bytes(b)
    write(d, 'grid_5views', seed(True, 5, False, 4, 0, 1))
    write(d, 'grid_5views_noise_k3', seed(True, 5, True, 0, 0, 2))
    write(d, 'points_4views', seed(False, 4, False, 2, 0, 0))
    write(d, 'points_5views_skew', seed(False, 5, True, 4, 1, 1))
    write(d, 'grid_3views_robust', seed(True, 3, True, 2, 0x10, 1))
    write(d, 'grid_2views_fixpp', seed(True, 2, False, 1, 0x06, 1))
    write(d, 'one_view', seed(False, 1, False, 2, 0, 1))
    write(d, 'raw', rnd(r, 900))


def blob(d):
    subprocess.check_call([sys.executable, os.path.join(HERE, 'gen_blob_vectors.py'), 'seeds', d])


def corners(d):
    lines = ['# seed', 'image_size 640 480']
    for v in range(3):
        for y in range(3):
            for x in range(4):
                lines.append('view%d.jpg %d %d %.6f %.6f' % (v, x, y, 100 + 40 * x + 7 * v + 3 * y,
                                                              80 + 35 * y + 5 * v + 2 * x))
    write(d, 'three_views', ('\n'.join(lines) + '\n').encode())
    write(d, 'crlf', b'image_size 8 8\r\na 0 0 1 1\r\na 1 0 2 1\r\n')
    write(d, 'comments_blank', b'# c\n\n  \t\nimage_size 10 10\n# mid\nv 1e3 -2.5 +0.5 9.5\n')
    write(d, 'errors', b'image_size 0 5\nv 1 2 3\n')
    write(d, 'split_view', b'image_size 9 9\na 0 0 1 1\nb 0 0 1 1\na 1 1 2 2\n')


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, 'corpus')
    r = random.Random(20240607)
    homography(os.path.join(root, 'homography'), r)
    calib(os.path.join(root, 'calib'), r)
    blob(os.path.join(root, 'blob'))
    corners(os.path.join(root, 'corners'))


if __name__ == '__main__':
    main()
