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
#ifndef ZCAL_TEST_QUICK_NOISE_LEVELS
#define ZCAL_TEST_QUICK_NOISE_LEVELS 1
#endif
#ifndef ZCAL_TEST_QUICK_LENSES
#define ZCAL_TEST_QUICK_LENSES 50
#endif
#ifndef ZCAL_TEST_QUICK_SCENES
#define ZCAL_TEST_QUICK_SCENES 1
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
/* Under ZCAL_TEST_QUICK (emulation, valgrind: zt_quick()) the slowest loops
 * run these counts instead; the plain and ASan runs take the full ones. Each
 * is at most its full count. */
/* cameras of the noise-free recovery */
#ifndef ZCAL_TEST_QUICK_CAMERAS
#define ZCAL_TEST_QUICK_CAMERAS (ZCAL_TEST_CAMERAS < 10 ? ZCAL_TEST_CAMERAS : 10)
#endif
/* trials per case of the noise test (its statistics need 10 and 20) */
#ifndef ZCAL_TEST_QUICK_NOISE_TRIALS
#define ZCAL_TEST_QUICK_NOISE_TRIALS 1
#endif
/* noise levels of the noise test, of 3 */
#ifndef ZCAL_TEST_QUICK_NOISE_LEVELS
#define ZCAL_TEST_QUICK_NOISE_LEVELS 3
#endif
/* points of the many-points homography (rows of 200 points) */
#ifndef ZCAL_TEST_QUICK_BIG_POINTS
#define ZCAL_TEST_QUICK_BIG_POINTS (ZCAL_TEST_BIG_POINTS < 2500 ? ZCAL_TEST_BIG_POINTS : 2500)
#endif
/* lenses of the brute-force valid-radius test, of 1500 */
#ifndef ZCAL_TEST_QUICK_LENSES
#define ZCAL_TEST_QUICK_LENSES 150
#endif
/* scenes of the documented-domain test, of 10 */
#ifndef ZCAL_TEST_QUICK_SCENES
#define ZCAL_TEST_QUICK_SCENES 2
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
