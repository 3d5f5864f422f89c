/* status.c - names and messages of status codes, stop reasons, init kinds.
 *
 * The strings live in constant character arrays with 16-bit offsets (not
 * arrays of pointers), so the tables are pure .rodata even in
 * position-independent builds: no relocations, nothing in .data. The
 * messages (about 1.7 KB) can be left out with ZCAL_STATUS_MESSAGES 0. */
#include "zcal.h"

/* Names, "NAME\0" for status 0, -1, -2, ... */
static const char status_names[] =
    "ZCAL_OK\0"
    "ZCAL_ERR_NULL\0"
    "ZCAL_ERR_ARG\0"
    "ZCAL_ERR_WORKSPACE_TOO_SMALL\0"
    "ZCAL_ERR_NONFINITE\0"
    "ZCAL_ERR_TOO_FEW_POINTS\0"
    "ZCAL_ERR_DUPLICATE_POINTS\0"
    "ZCAL_ERR_COLLINEAR\0"
    "ZCAL_ERR_EDGE_ON\0"
    "ZCAL_ERR_OUTSIDE_IMAGE\0"
    "ZCAL_ERR_DEGENERATE_VIEW\0"
    "ZCAL_ERR_BEHIND_CAMERA\0"
    "ZCAL_ERR_TOO_MANY_VIEWS\0"
    "ZCAL_ERR_TOO_FEW_VIEWS\0"
    "ZCAL_ERR_PARALLEL_VIEWS\0"
    "ZCAL_ERR_PURE_TRANSLATION\0"
    "ZCAL_ERR_NO_CONVERGENCE\0"
    "ZCAL_ERR_SINGULAR\0"
    "ZCAL_ERR_DISTORTION_NOT_INVERTIBLE\0"
    "ZCAL_ERR_STATE\0"
    "ZCAL_ERR_TOO_MANY_OUTLIERS\0"
    "ZCAL_ERR_BLOB_SIZE\0"
    "ZCAL_ERR_BLOB_MAGIC\0"
    "ZCAL_ERR_BLOB_VERSION\0"
    "ZCAL_ERR_BLOB_CRC\0"
    "ZCAL_ERR_BLOB_CONTENT\0"
    "ZCAL_ERR_BEYOND_VALID_RADIUS\0"
    "ZCAL_ERR_CORRUPT\0"
    "ZCAL_ERR_OPTIONS_MISMATCH\0"
    "ZCAL_ERR_NOT_BUILT\0"
    "ZCAL_ERR_FLASH_GEOMETRY\0"
    "ZCAL_ERR_FLASH_IO\0"
    "ZCAL_ERR_FLASH_VERIFY\0"
    "ZCAL_ERR_STORE_EMPTY\0"
    "ZCAL_ERR_STORE_CORRUPT\0";

static const unsigned short status_name_at[ZCAL_STATUS_COUNT] = {
    0, 8, 22, 35, 64, 83, 107, 133, 152, 169, 192, 217, 240, 264, 287, 311, 337, 361, 379, 414, 429, 456, 475, 495, 517, 535, 557, 586, 603, 629, 648, 672, 690, 712, 733};

typedef char zcal_check_status_names[(sizeof status_names == 757) ? 1 : -1];

#if ZCAL_STATUS_MESSAGES
static const char status_messages[] =
    "success\0"
    "a required pointer is NULL\0"
    "an argument is outside its documented range\0"
    "the workspace is smaller than ZCAL_WORKSPACE_BYTES()\0"
    "an input value is NaN or infinite\0"
    "fewer than 4 points in a view\0"
    "two points of a view coincide\0"
    "the board points of a view are collinear\0"
    "the image points are collinear: the board is seen edge-on\0"
    "an image point lies outside the image\0"
    "the view does not determine a homography\0"
    "a point lies on or behind the camera plane\0"
    "the session already holds its maximum number of views\0"
    "too few views for the chosen model\0"
    "the board planes are (nearly) parallel: intrinsics not determined\0"
    "the views differ by a translation only: intrinsics not determined\0"
    "an iteration reached its bound without converging\0"
    "a linear system was numerically singular\0"
    "the fitted distortion folds the image (not monotonic in radius)\0"
    "session not initialised, or call out of order\0"
    "robust mode rejected too many points or views to go on\0"
    "stored calibration has the wrong length\0"
    "stored calibration is not a zcal blob\0"
    "stored calibration has an unknown format version\0"
    "stored calibration fails its checksum\0"
    "stored calibration has invalid fields\0"
    "a point lies beyond the lens model's valid radius (where it folds)\0"
    "the session or its workspace was changed from outside zcal\0"
    "refine was given a guess (USE_GUESS) the estimate did not start from\0"
    "this build of zcal has the stage the call needs compiled out\0"
    "the flash descriptor's geometry is invalid (unit, erase block, slots)\0"
    "a flash callback reported a failure\0"
    "the flash did not read back as erased or programmed (worn or stuck bits)\0"
    "no calibration stored: both slots are empty\0"
    "no slot holds a valid calibration record\0";

static const unsigned short status_message_at[ZCAL_STATUS_COUNT] = {
    0, 8, 35, 79, 132, 166, 196, 226, 267, 325, 363, 404, 447, 501, 536, 602, 668, 718, 759, 823, 869, 924, 964, 1002, 1051, 1089, 1127, 1194, 1253, 1322, 1383, 1453, 1489, 1562, 1606};

typedef char zcal_check_status_messages[(sizeof status_messages == 1648) ? 1 : -1];
#endif

/* Index of a status in the tables (0 for ZCAL_OK, 1 for -1, ...); -1 when unknown. */
static int status_index(zcal_status st)
{
    const int v = (int)st;
    /* range first: negating INT_MIN would overflow */
    return (v > 0 || v <= -ZCAL_STATUS_COUNT) ? -1 : -v;
}

const char *zcal_status_str(zcal_status st)
{
    const int i = status_index(st);
    return i >= 0 ? &status_names[status_name_at[i]] : "ZCAL_ERR_UNKNOWN";
}

const char *zcal_status_message(zcal_status st)
{
    const int i = status_index(st);
    if (i < 0) {
        return "unknown status code";
    }
#if ZCAL_STATUS_MESSAGES
    return &status_messages[status_message_at[i]];
#else
    return &status_names[status_name_at[i]];
#endif
}

const char *zcal_stop_str(zcal_stop_reason r)
{
    switch (r) {
    case ZCAL_STOP_NONE: return "none";
    case ZCAL_STOP_SMALL_COST: return "small_cost";
    case ZCAL_STOP_GTOL: return "gtol";
    case ZCAL_STOP_FTOL: return "ftol";
    case ZCAL_STOP_XTOL: return "xtol";
    case ZCAL_STOP_NO_PROGRESS: return "no_progress";
    case ZCAL_STOP_MAX_ITER: return "max_iter";
    default: return "unknown";
    }
}

const char *zcal_init_str(zcal_init_kind k)
{
    switch (k) {
    case ZCAL_INIT_NONE: return "none";
    case ZCAL_INIT_ZHANG: return "zhang";
    case ZCAL_INIT_FALLBACK: return "fallback";
    case ZCAL_INIT_GUESS: return "guess";
    case ZCAL_INIT_SEARCH: return "search";
    case ZCAL_INIT_RADIAL: return "radial";
    default: return "unknown";
    }
}
