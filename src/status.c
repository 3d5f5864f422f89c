/* status.c - names and messages of status codes, stop reasons, init kinds. */
#include "zcal.h"

typedef struct {
    const char *name;
    const char *message;
} status_entry;

/* Indexed by -status. */
static const status_entry status_table[ZCAL_STATUS_COUNT] = {
    {"ZCAL_OK", "success"},
    {"ZCAL_ERR_NULL", "a required pointer is NULL"},
    {"ZCAL_ERR_ARG", "an argument is outside its documented range"},
    {"ZCAL_ERR_WORKSPACE_TOO_SMALL", "the workspace is smaller than ZCAL_WORKSPACE_BYTES()"},
    {"ZCAL_ERR_NONFINITE", "an input value is NaN or infinite"},
    {"ZCAL_ERR_TOO_FEW_POINTS", "fewer than 4 points in a view"},
    {"ZCAL_ERR_DUPLICATE_POINTS", "two points of a view coincide"},
    {"ZCAL_ERR_COLLINEAR", "the board points of a view are collinear"},
    {"ZCAL_ERR_EDGE_ON", "the image points are collinear: the board is seen edge-on"},
    {"ZCAL_ERR_OUTSIDE_IMAGE", "an image point lies outside the image"},
    {"ZCAL_ERR_DEGENERATE_VIEW", "the view does not determine a homography"},
    {"ZCAL_ERR_BEHIND_CAMERA", "a point lies on or behind the camera plane"},
    {"ZCAL_ERR_TOO_MANY_VIEWS", "the session already holds its maximum number of views"},
    {"ZCAL_ERR_TOO_FEW_VIEWS", "too few views for the chosen model"},
    {"ZCAL_ERR_PARALLEL_VIEWS", "the board planes are (nearly) parallel: intrinsics not determined"},
    {"ZCAL_ERR_PURE_TRANSLATION", "the views differ by a translation only: intrinsics not determined"},
    {"ZCAL_ERR_NO_CONVERGENCE", "an iteration reached its bound without converging"},
    {"ZCAL_ERR_SINGULAR", "a linear system was numerically singular"},
    {"ZCAL_ERR_DISTORTION_NOT_INVERTIBLE", "the fitted distortion folds the image (not monotonic in radius)"},
    {"ZCAL_ERR_STATE", "session not initialised, or call out of order"},
    {"ZCAL_ERR_TOO_MANY_OUTLIERS", "robust mode rejected too many points or views to go on"},
    {"ZCAL_ERR_BLOB_SIZE", "stored calibration has the wrong length"},
    {"ZCAL_ERR_BLOB_MAGIC", "stored calibration is not a zcal blob"},
    {"ZCAL_ERR_BLOB_VERSION", "stored calibration has an unknown format version"},
    {"ZCAL_ERR_BLOB_CRC", "stored calibration fails its checksum"},
    {"ZCAL_ERR_BLOB_CONTENT", "stored calibration has invalid fields"},
};

static const status_entry *entry(zcal_status st)
{
    const int v = -(int)st;
    if (v < 0 || v >= ZCAL_STATUS_COUNT) {
        return 0;
    }
    return &status_table[v];
}

const char *zcal_status_str(zcal_status st)
{
    const status_entry *e = entry(st);
    return e != 0 ? e->name : "ZCAL_ERR_UNKNOWN";
}

const char *zcal_status_message(zcal_status st)
{
    const status_entry *e = entry(st);
    return e != 0 ? e->message : "unknown status code";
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
