/* scene4.h - a small fixed scene for the contract tests: 4 views of a 5 x 4
 * board (pitch 20), a 640 x 480 camera with k1 only, poses well spread for
 * Zhang. Built on synth.c's reference projection. */
#ifndef ZCAL_TEST_SCENE4_H
#define ZCAL_TEST_SCENE4_H

#include "zcal.h"

#define ZS_COLS 5u
#define ZS_ROWS 4u
#define ZS_NP (ZS_COLS * ZS_ROWS) /* 20 points per view */
#define ZS_NV 4u                  /* views */
#define ZS_PITCH 20.0
#define ZS_W 640u
#define ZS_H 480u

/* fx 600, fy 590, cx 322, cy 238, k1 -0.12, everything else 0. */
void zs_camera(zcal_camera *c);
/* Pose of view v: the board centre 300 + 30 v board units in front. */
void zs_pose(unsigned v, zcal_pose *p);
/* Board points and noise-free pixels of view v (ZS_NP each). */
void zs_view(unsigned v, zcal_point2 *board, zcal_point2 *image);
/* The homography of view v without distortion, H[8] = 1: K [r1 r2 t]. */
void zs_homography(unsigned v, zcal_real H[9]);

#endif
