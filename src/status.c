/* status.c - names and messages of status codes, stop reasons, init kinds.
 *
 * The strings live in one constant character array with 16-bit offsets
 * (not an array of pointers), so the table is pure .rodata even in
 * position-independent builds: no relocations, nothing in .data. */
#include "zcal.h"

/* "NAME\0message\0" for status 0, -1, -2, ... */
static const char status_text[] =
    "ZCAL_OK\0" "success\0"
    "ZCAL_ERR_NULL\0" "a required pointer is NULL\0"
    "ZCAL_ERR_ARG\0" "an argument is outside its documented range\0"
    "ZCAL_ERR_WORKSPACE_TOO_SMALL\0" "the workspace is smaller than ZCAL_WORKSPACE_BYTES()\0"
    "ZCAL_ERR_NONFINITE\0" "an input value is NaN or infinite\0"
    "ZCAL_ERR_TOO_FEW_POINTS\0" "fewer than 4 points in a view\0"
    "ZCAL_ERR_DUPLICATE_POINTS\0" "two points of a view coincide\0"
    "ZCAL_ERR_COLLINEAR\0" "the board points of a view are collinear\0"
    "ZCAL_ERR_EDGE_ON\0" "the image points are collinear: the board is seen edge-on\0"
    "ZCAL_ERR_OUTSIDE_IMAGE\0" "an image point lies outside the image\0"
    "ZCAL_ERR_DEGENERATE_VIEW\0" "the view does not determine a homography\0"
    "ZCAL_ERR_BEHIND_CAMERA\0" "a point lies on or behind the camera plane\0"
    "ZCAL_ERR_TOO_MANY_VIEWS\0" "the session already holds its maximum number of views\0"
    "ZCAL_ERR_TOO_FEW_VIEWS\0" "too few views for the chosen model\0"
    "ZCAL_ERR_PARALLEL_VIEWS\0" "the board planes are (nearly) parallel: intrinsics not determined\0"
    "ZCAL_ERR_PURE_TRANSLATION\0" "the views differ by a translation only: intrinsics not determined\0"
    "ZCAL_ERR_NO_CONVERGENCE\0" "an iteration reached its bound without converging\0"
    "ZCAL_ERR_SINGULAR\0" "a linear system was numerically singular\0"
    "ZCAL_ERR_DISTORTION_NOT_INVERTIBLE\0" "the fitted distortion folds the image (not monotonic in radius)\0"
    "ZCAL_ERR_STATE\0" "session not initialised, or call out of order\0"
    "ZCAL_ERR_TOO_MANY_OUTLIERS\0" "robust mode rejected too many points or views to go on\0"
    "ZCAL_ERR_BLOB_SIZE\0" "stored calibration has the wrong length\0"
    "ZCAL_ERR_BLOB_MAGIC\0" "stored calibration is not a zcal blob\0"
    "ZCAL_ERR_BLOB_VERSION\0" "stored calibration has an unknown format version\0"
    "ZCAL_ERR_BLOB_CRC\0" "stored calibration fails its checksum\0"
    "ZCAL_ERR_BLOB_CONTENT\0" "stored calibration has invalid fields\0";

/* Offset of each status's name in status_text, indexed by -status; its
 * message follows the name's terminating zero. */
static const unsigned short status_name_at[ZCAL_STATUS_COUNT] = {
    0, 16, 57, 114, 196, 249, 303, 359, 419, 494, 555, 621, 687, 765, 823, 913, 1005, 1079, 1138, 1237, 1298, 1380, 1439, 1497, 1568, 1624};

typedef char zcal_check_status_text[(sizeof status_text == 1685) ? 1 : -1];

static int status_index(zcal_status st)
{
    const int v = -(int)st;
    return (v < 0 || v >= ZCAL_STATUS_COUNT) ? -1 : v;
}

const char *zcal_status_str(zcal_status st)
{
    const int i = status_index(st);
    return i >= 0 ? &status_text[status_name_at[i]] : "ZCAL_ERR_UNKNOWN";
}

const char *zcal_status_message(zcal_status st)
{
    const int i = status_index(st);
    const char *p;
    unsigned k;
    if (i < 0) {
        return "unknown status code";
    }
    p = &status_text[status_name_at[i]];
    for (k = 0; k < 64u && p[k] != '\0'; ++k) { /* names are shorter than 64 */
    }
    return p + k + 1;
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
    default: return "unknown";
    }
}
