#!/usr/bin/env python3
"""Write the committed seed corpora of the fuzz targets (tests/fuzz/corpus/).

  gen_seeds.py [DIR]     default DIR: tests/fuzz/corpus next to this script

Deterministic (fixed random seed): re-running gives the same files. The byte
layouts follow the harnesses' decoders (fuzz_homography.c, fuzz_calib.c);
the blob seeds come from gen_blob_vectors.py, the store seeds (flash images
of records) from gen_store_vectors.py, the corner seeds are small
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


class Seq:
    """Bytes in the order fuzz_sequence.c / fuzz_workspace.c decode them."""

    def __init__(self, r):
        self.r = r
        self.b = bytearray()

    def u8(self, *v):
        self.b += bytes(v)
        return self

    def u16(self, frac):                 # fz_range(lo, hi) at lo + frac (hi - lo)
        q = int(round(frac * 65535))
        self.b += bytes([q & 255, q >> 8])
        return self

    def rnd(self, n):
        self.b += bytes(self.r.randrange(256) for _ in range(n))
        return self

    def config(self, views, points, grid=None):
        # max_views, max_points, 640 x 480, grid (cols, rows, pitch 0.5 + 0.2 * 29.5)
        self.u8(views - 1, points - 4, 72, 72)
        if grid:
            self.u8(1, grid[0] - 2, grid[1] - 2).u16(0.2)
        else:
            self.u8(0)
        return self.u8(0, self.r.randrange(8), self.r.randrange(256))  # full workspace, skew, fill

    def scene(self, grid, radial=False, cols=4):
        self.u16(0.5).u8(2 if radial else 0).u16(0.5).u16(0.6).u16(0.4)
        if radial:
            self.u16(0.3).u16(0.5)           # k1 = -0.145, k2 = 0
        if not grid:
            self.u8(cols - 2).u16(0.3)       # board columns, pitch
        return self

    def view(self, noise=False, info=False, kind=0):
        # add_view of a synthetic view: [op] [k] [rng seed]; kind 14 translation, 15 same pose
        self.u8(0x10 if info else 0x00).u8((192 if noise else 0) + kind).rnd(4)
        if kind == 14:
            self.u16(0.8).u16(0.3).u16(0.6)
        if noise:
            self.u16(0.05)
        return self

    def options(self, dist=4, flags=0, iters=19, guess=0):
        self.u8(dist, flags, 0, iters, 0, 0, 2, 0)  # robust: default k, 2 rounds
        if flags & 0x0E:
            self.u8(guess)
        else:
            self.u8(0)
        return self

    def est(self, kind, **opt):          # kind 5 initialize, 7 refine, 9 solve; new options
        return self.u8(0x10 | kind).options(**opt)

    def again(self, kind):               # the same options
        return self.u8(kind)

    def probe(self, nviews):
        for i in range(nviews + 1):
            self.u8(11, i)
        return self.u8(12, 0, 1).u8(12, nviews - 1, 3).u8(13)


def sequence(d, r):
    def seq(views, points, grid=None, radial=False):
        q = Seq(r).u8(0, 0x11, 0x3C, 0x00).config(views, points, grid).scene(grid, radial)
        return q
    q = seq(6, 20)
    for k in range(6):
        q.view(info=(k % 2 == 0))
    q.est(9, dist=4, iters=29).probe(6).again(7).est(7, dist=0).again(5).again(7)
    write(d, 'points_6views_solve_refine', bytes(q.b))
    q = seq(5, 20, grid=(5, 4))
    for k in range(5):
        q.view()
    q.est(5, dist=2, flags=0x08, guess=1).again(7).probe(5).u8(0x27).u8(0x04).again(7)
    write(d, 'grid_5views_guess_refine_mismatch', bytes(q.b))
    q = seq(4, 16, radial=True)
    q.view().view(kind=14).view(kind=15).est(9, dist=2).probe(3).view().view().again(9).probe(4)
    write(d, 'translation_only_then_good', bytes(q.b))
    q = seq(6, 20, grid=(4, 4))
    for k in range(6):
        q.view(noise=True)
    q.est(9, dist=4, flags=0x10).probe(6).est(7, dist=1, flags=0x11).probe(6)
    write(d, 'grid_6views_noise_robust', bytes(q.b))
    q = seq(2, 12)
    q.view().view().view().u8(0x84, 0, 1, 2, 3, 4, 1, 1).est(9, dist=1, flags=0x06, guess=3).probe(2)
    write(d, 'full_session_fixpp_aspect', bytes(q.b))
    q = seq(3, 9, grid=(3, 3))
    q.view().view().view().est(9, dist=2, flags=0x01).u8(0x0E).config(4, 12).scene(None).view().view()
    q.again(5).again(7).probe(2)
    write(d, 'reinit_mid_sequence', bytes(q.b))
    q = seq(3, 12)
    q.view().view().view()
    for v in range(6):
        q.u8(0x0F | (v << 4)).rnd(8)
    q.est(9).probe(3)
    write(d, 'null_pointers', bytes(q.b))
    write(d, 'raw', rnd(r, 600))


def workspace(d, r):
    # config (see fuzz_workspace.c build()): max_views, max_points, size 640 x 480, grid, skew, fill
    def ws(views, points, grid, skew, prep, flags=0, rounds=4):
        q = Seq(r).u8(views - 1, points - 4, 40)
        if grid:
            q.u8(1, grid[0] - 2, grid[1] - 2).u16(0.2)
        else:
            q.u8(0)
        q.u8(skew, r.randrange(256)).scene(grid)
        q.u8(views)
        for _ in range(views):
            q.u8(r.randrange(128)).rnd(4)   # noise-free synthetic views
        q.options(dist=2, flags=flags).u8(prep)  # 0 none, 1 initialize, 2 solve, 3 both
        for k in range(rounds):
            q.u8(2).rnd(12)                 # two writes
            q.u8([2, 1, 0, 0x23][k % 4])    # solve, refine, initialize, add_view
        return bytes(q.b)
    write(d, 'points_4views_solved', ws(4, 12, None, 0, 2))
    write(d, 'grid_3views_initialized_skew3', ws(3, 9, (3, 3), 3, 1))
    write(d, 'points_6views_refined_skew5', ws(6, 20, None, 5, 3, flags=0x10))
    write(d, 'grid_2views_views_only_skew7', ws(2, 16, (4, 4), 7, 0))
    write(d, 'raw', rnd(r, 400))


def blob(d):
    subprocess.check_call([sys.executable, os.path.join(HERE, 'gen_blob_vectors.py'), 'seeds', d])


def store(d):
    subprocess.check_call([sys.executable, os.path.join(HERE, 'gen_store_vectors.py'), 'seeds', d])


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


def pose(d, r):
    # [mode] [count] [options byte] then generator bytes (see fuzz_pose.c):
    # modes 0 raw, 1 planar projection, 2 3-D projection, 3 special camera;
    # 0x20 NULL options, 0x40 raw points through the 3-D call
    for mode, count, opts in ((1, 54, 0), (1, 20, 0), (1, 4, 0), (2, 30, 0), (2, 8, 0),
                              (1, 54, 1), (1, 35, 2), (3, 24, 0), (0, 12, 0), (0x40, 10, 0),
                              (0x21, 48, 0), (1, 40, 12)):
        write(d, 'mode%d_n%d_o%d' % (mode, count, opts), bytes([mode, count, opts]) + rnd(r, 900))
    write(d, 'too_many', bytes([0x81, 252, 0]))
    write(d, 'too_few', bytes([1, 3, 0]) + rnd(r, 60))


def umap(d, r):
    # [mode] then camera, sizes, step, border, alpha, frame bytes (see fuzz_umap.c)
    for mode in (0, 0, 0, 1, 2):
        write(d, 'mode%d_%d' % (mode, len(os.listdir(d)) if os.path.isdir(d) else 0),
              bytes([mode]) + rnd(r, 700))
    write(d, 'small', bytes([0]) + rnd(r, 40) + bytes([20, 40, 0, 20, 30, 0, 20, 40, 0, 20, 30, 0, 10, 3, 0]))


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, 'corpus')
    r = random.Random(20240607)
    homography(os.path.join(root, 'homography'), r)
    calib(os.path.join(root, 'calib'), r)
    blob(os.path.join(root, 'blob'))
    r2 = random.Random(20250101)  # the session targets' own stream: the seeds above stay as they were
    sequence(os.path.join(root, 'sequence'), r2)
    workspace(os.path.join(root, 'workspace'), r2)
    corners(os.path.join(root, 'corners'))
    r3 = random.Random(20261215)  # the use-the-calibration targets' own stream
    pose(os.path.join(root, 'pose'), r3)
    umap(os.path.join(root, 'umap'), r3)
    store(os.path.join(root, 'store'))


if __name__ == '__main__':
    main()
