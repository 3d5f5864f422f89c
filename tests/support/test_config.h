/* test_config.h - knobs of the unit tests, #ifndef-defaulted so that the
 * Cortex-M builds (tests/target) can shrink them with -D... for small RAM
 * and slow emulation. ZCAL_TEST_SMALL selects the reduced set at once. */
#ifndef ZCAL_TEST_CONFIG_H
#define ZCAL_TEST_CONFIG_H

#ifdef ZCAL_TEST_SMALL
#ifndef ZCAL_TEST_CAMERAS
#define ZCAL_TEST_CAMERAS 6
#endif
#ifndef ZCAL_TEST_MAX_VIEWS
#define ZCAL_TEST_MAX_VIEWS 8
#endif
#ifndef ZCAL_TEST_NOISE_TRIALS
#define ZCAL_TEST_NOISE_TRIALS 3
#endif
#ifndef ZCAL_TEST_BIG_POINTS
#define ZCAL_TEST_BIG_POINTS 1000
#endif
#ifndef ZCAL_TEST_H_TRIALS
#define ZCAL_TEST_H_TRIALS 6
#endif
#endif

/* Random cameras for the noise-free recovery test (acceptance: >= 100). */
#ifndef ZCAL_TEST_CAMERAS
#define ZCAL_TEST_CAMERAS 100
#endif
/* Largest number of views any test puts in one session. */
#ifndef ZCAL_TEST_MAX_VIEWS
#define ZCAL_TEST_MAX_VIEWS 20
#endif
/* Repetitions of noisy trials per configuration. */
#ifndef ZCAL_TEST_NOISE_TRIALS
#define ZCAL_TEST_NOISE_TRIALS 20
#endif
/* Points of the many-points homography test. */
#ifndef ZCAL_TEST_BIG_POINTS
#define ZCAL_TEST_BIG_POINTS 20000
#endif
/* Repetitions of the homography accuracy loops. */
#ifndef ZCAL_TEST_H_TRIALS
#define ZCAL_TEST_H_TRIALS 40
#endif
/* Board of the synthetic tests: 9 x 6 inner corners, like OpenCV's sample. */
#ifndef ZCAL_TEST_COLS
#define ZCAL_TEST_COLS 9
#endif
#ifndef ZCAL_TEST_ROWS
#define ZCAL_TEST_ROWS 6
#endif
#define ZCAL_TEST_POINTS (ZCAL_TEST_COLS * ZCAL_TEST_ROWS)

#endif
