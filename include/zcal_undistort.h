/**
 * @file zcal_undistort.h
 * @brief Using a calibration on images: batch point undistortion, a new
 *        camera matrix for undistorted output, and a fixed-point
 *        undistortion map with a streaming remap for image pipelines.
 *
 * The equivalents of OpenCV's undistortPoints, getOptimalNewCameraMatrix,
 * initUndistortRectifyMap and remap (bilinear), built for a microcontroller:
 * no heap, no frame buffer required. The map is a coarse grid of source
 * coordinates in fixed point, generated one grid row at a time; the remap
 * interpolates it bilinearly and samples an 8-bit image bilinearly in
 * integer arithmetic, reading source rows through a caller-kept table of row
 * pointers (a ring of rows from the sensor, or a whole frame) and writing one
 * output row per call, so RAM holds two grid rows and a strip of source rows.
 * The format, its limits and the memory figures: docs/UNDISTORT.md.
 */
#ifndef ZCAL_UNDISTORT_H
#define ZCAL_UNDISTORT_H

#include "zcal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ========================================================================== */
/* Points                                                                      */
/* ========================================================================== */

/**
 * @brief Undistort n pixel points: to normalised coordinates, or to pixels of a new camera.
 *
 * Each point as zcal_camera_undistort() does it (Newton, the valid-radius
 * rule). A point that cannot be undistorted gets NaN coordinates, its status
 * in point_status, and is counted in *refused; the others are done all the
 * same. in and out may be the same array.
 *
 * @param[in]  cam          calibrated camera (fx, fy non-zero)
 * @param[in]  in           n pixel points
 * @param[in]  n            number of points (0 allowed)
 * @param[in]  new_cam      NULL: out in normalised coordinates (x, y) = (Xc/Zc, Yc/Zc);
 *                          else out in pixels of this pinhole camera (fx fy cx cy skew;
 *                          its distortion must be zero, its valid_radius is not used)
 * @param[out] out          n points
 * @param[out] refused      points that could not be undistorted, or NULL
 * @param[out] point_status n statuses (ZCAL_OK, ZCAL_ERR_BEYOND_VALID_RADIUS,
 *                          ZCAL_ERR_NONFINITE, ZCAL_ERR_SINGULAR,
 *                          ZCAL_ERR_NO_CONVERGENCE), or NULL
 * @return ZCAL_OK (check *refused); ZCAL_ERR_NULL (cam, in or out, even
 *         with n 0); ZCAL_ERR_NONFINITE (a camera value); ZCAL_ERR_ARG (fx or
 *         fy zero, valid_radius negative,
 *         new_cam with distortion or zero focal length). On an error nothing
 *         is written.
 */
ZCAL_NODISCARD zcal_status zcal_undistort_points(const zcal_camera *cam, const zcal_point2 *in,
                                                 uint32_t n, const zcal_camera *new_cam,
                                                 zcal_point2 *out, uint32_t *refused,
                                                 zcal_status *point_status);

/** A rectangle of pixels: columns x..x+width-1, rows y..y+height-1. */
typedef struct zcal_rect {
    uint32_t x;
    uint32_t y;
    uint32_t width;
    uint32_t height;
} zcal_rect;

/**
 * @brief Camera matrix for undistorted output (OpenCV's getOptimalNewCameraMatrix).
 *
 * alpha 0: the new image shows only valid pixels (every output pixel has a
 * source pixel); alpha 1: every source pixel is kept (black borders);
 * between, a linear blend of the two. The source image is sampled on a 9 x 9
 * grid of points along and inside its border, as OpenCV does; points beyond
 * the camera's valid radius are left out, so with a lens that folds inside
 * the image alpha 1 keeps the samples that lie inside the valid radius (the
 * border between them can reach further out: docs/UNDISTORT.md).
 *
 * @param[in]  cam        calibrated camera
 * @param[in]  width      source image width, pixels (1..ZCAL_MAX_IMAGE_SIZE)
 * @param[in]  height     source image height, pixels
 * @param[in]  alpha      0..1
 * @param[in]  new_width  output image width, pixels (0: width); at least 2
 * @param[in]  new_height output image height, pixels (0: height); at least 2
 * @param[out] new_cam    pinhole camera (no skew, no distortion, valid_radius 0)
 * @param[out] valid      rectangle of the output with only valid pixels, or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE (a camera value, alpha,
 *         or a new camera beyond the range of zcal_real); ZCAL_ERR_ARG (sizes,
 *         alpha, fx or fy not positive, valid_radius negative);
 *         ZCAL_ERR_BEYOND_VALID_RADIUS (too few sample points inside the
 *         valid radius to bound the image: a side of the grid without one);
 *         ZCAL_ERR_DISTORTION_NOT_INVERTIBLE (the undistorted border columns
 *         or rows cross: no rectangle inside them); ZCAL_ERR_NO_CONVERGENCE,
 *         ZCAL_ERR_SINGULAR (a sample cannot be undistorted: a lens that folds
 *         inside the image, the camera without a valid radius).
 *         On an error nothing is written.
 */
ZCAL_NODISCARD zcal_status zcal_undistort_new_camera(const zcal_camera *cam, uint32_t width,
                                                     uint32_t height, zcal_real alpha,
                                                     uint32_t new_width, uint32_t new_height,
                                                     zcal_camera *new_cam, zcal_rect *valid);

/* ========================================================================== */
/* Undistortion map                                                            */
/* ========================================================================== */

/** A map node: the source pixel (u, v) an output pixel reads, signed fixed
 *  point with ZCAL_MAP_FRAC_BITS fractional bits; u = ZCAL_MAP_INVALID marks
 *  an output pixel whose ray lies beyond the camera's valid radius. */
typedef struct zcal_map_node {
    int32_t u;
    int32_t v;
} zcal_map_node;

/** u of a node without a source pixel. */
#define ZCAL_MAP_INVALID INT32_MIN

/** Grid steps the map offers: 2^ZCAL_MAP_STEP_LOG2_MIN .. 2^ZCAL_MAP_STEP_LOG2_MAX pixels. */
#define ZCAL_MAP_STEP_LOG2_MIN 2u
#define ZCAL_MAP_STEP_LOG2_MAX 6u

/** Largest source or output width and height the map handles, pixels. */
#define ZCAL_MAP_MAX_SIZE 8192u

/** Nodes per grid row (or column) for an output size and a step of
 *  2^step_log2: nodes at 0, S, 2S, ... up to the first at or beyond size - 1. */
#define ZCAL_MAP_NODES(size, step_log2) (((((uint32_t)(size)) + (1u << (step_log2)) - 2u) >> (step_log2)) + 1u)

/** The map of one source camera onto one output camera (complete struct: the
 *  caller places it; filled by zcal_umap_init()). */
typedef struct zcal_umap {
    zcal_camera cam;        /**< source camera (distorted) */
    zcal_camera new_cam;    /**< output camera (pinhole) */
    uint32_t src_width;     /**< source image, pixels */
    uint32_t src_height;
    uint32_t dst_width;     /**< output image, pixels */
    uint32_t dst_height;
    uint32_t step_log2;     /**< grid step 2^step_log2 output pixels */
    uint32_t nodes_x;       /**< ZCAL_MAP_NODES(dst_width, step_log2) */
    uint32_t nodes_y;       /**< ZCAL_MAP_NODES(dst_height, step_log2) */
} zcal_umap;

/**
 * @brief Set up the map from an output pinhole camera to a calibrated source camera.
 * @param[out] m          the map
 * @param[in]  cam        source camera (as calibrated)
 * @param[in]  new_cam    output camera: pinhole, no distortion (zcal_undistort_new_camera())
 * @param[in]  src_width  source image size, pixels, 2..ZCAL_MAP_MAX_SIZE
 * @param[in]  src_height
 * @param[in]  dst_width  output image size, pixels, 1..ZCAL_MAP_MAX_SIZE
 * @param[in]  dst_height
 * @param[in]  step_log2  ZCAL_MAP_STEP_LOG2_MIN..ZCAL_MAP_STEP_LOG2_MAX (4: every 16 pixels)
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE; ZCAL_ERR_ARG.
 */
ZCAL_NODISCARD zcal_status zcal_umap_init(zcal_umap *m, const zcal_camera *cam,
                                          const zcal_camera *new_cam, uint32_t src_width,
                                          uint32_t src_height, uint32_t dst_width,
                                          uint32_t dst_height, uint32_t step_log2);

/**
 * @brief One grid row of the map: nodes (i 2^step, j 2^step), i = 0..nodes_x-1.
 * @param[in]  m        map from zcal_umap_init()
 * @param[in]  j        grid row, 0..nodes_y-1
 * @param[out] row      nodes_x nodes
 * @param[out] invalid  nodes of the row beyond the valid radius, or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_ARG (j out of range);
 *         ZCAL_ERR_CORRUPT (m does not hold what zcal_umap_init() wrote).
 */
ZCAL_NODISCARD zcal_status zcal_umap_row(const zcal_umap *m, uint32_t j, zcal_map_node *row,
                                         uint32_t *invalid);

/**
 * @brief Source rows the streaming remap of this map needs at once.
 *
 * Walks the whole map (each grid row generated once, into scratch) and
 * returns the size of the ring of source rows that zcal_remap_row() needs when
 * rows arrive in order: for every output row, from the lowest source row it
 * reads to the highest any output row up to it has read, plus the row below
 * for the bilinear sample.
 * @param[in]  m        map
 * @param[out] scratch  2 nodes_x nodes of scratch
 * @param[out] rows     ring size, source rows
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_CORRUPT.
 */
ZCAL_NODISCARD zcal_status zcal_umap_strip_rows(const zcal_umap *m, zcal_map_node *scratch,
                                                uint32_t *rows);

/* ========================================================================== */
/* Streaming remap                                                             */
/* ========================================================================== */

/** Remap state (complete struct: the caller places it). */
typedef struct zcal_remap {
    const zcal_umap *map;
    zcal_map_node *nodes;   /**< caller's 2 nodes_x nodes: the grid rows above and below */
    uint32_t y;             /**< next output row */
    uint32_t band;          /**< grid row held in nodes[0 .. nodes_x) */
    uint32_t first;         /**< source rows the next output row reads: first .. */
    uint32_t count;         /**< .. first + count - 1 (count 0: none, all border) */
    uint8_t border;         /**< grey level of output pixels without a source pixel */
} zcal_remap;

/**
 * @brief Start remapping a frame.
 * @param[out] r          state
 * @param[in]  m          map (kept by pointer: must outlive the frame)
 * @param[in]  nodes      2 m->nodes_x nodes of caller memory
 * @param[in]  nodes_len  length of nodes, in nodes
 * @param[in]  border     grey level of pixels without a source (OpenCV: 0)
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_WORKSPACE_TOO_SMALL; ZCAL_ERR_CORRUPT.
 */
ZCAL_NODISCARD zcal_status zcal_remap_init(zcal_remap *r, const zcal_umap *m,
                                           zcal_map_node *nodes, size_t nodes_len,
                                           uint8_t border);

/**
 * @brief The source rows the next output row reads (r->first, r->count), for
 *        the caller to have them ready in its table.
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_STATE (the frame is done).
 */
ZCAL_NODISCARD zcal_status zcal_remap_span(const zcal_remap *r, uint32_t *first,
                                           uint32_t *count);

/**
 * @brief Write the next output row.
 *
 * Bilinear sampling as OpenCV's remap (INTER_LINEAR, BORDER_CONSTANT): the
 * source position rounded to 1/32 pixel, weights in integers, the result
 * rounded; pixels outside the source image read the border value.
 * @param[in,out] r      state
 * @param[in]  rows      rows[i] points at source row first + i (src_width bytes)
 * @param[in]  first     first source row in the table
 * @param[in]  count     rows in the table (must cover zcal_remap_span())
 * @param[out] out       dst_width bytes
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_ARG (the table misses a row the
 *         output row reads); ZCAL_ERR_STATE (frame done); ZCAL_ERR_CORRUPT.
 */
ZCAL_NODISCARD zcal_status zcal_remap_row(zcal_remap *r, const uint8_t *const *rows,
                                          uint32_t first, uint32_t count, uint8_t *out);

#ifdef __cplusplus
}
#endif

#endif /* ZCAL_UNDISTORT_H */
