/* umap.h - private: what the undistortion map (umap.c) shares with the remap
 * (remap.c): its consistency checks, the grid band of an output row, and
 * the bound on node values. */
#ifndef ZCAL_UMAP_H
#define ZCAL_UMAP_H

#include "zcal_math.h"
#include "zcal_undistort.h"

/* Largest |u| and |v| of a node, fixed point: 2 ZCAL_MAP_MAX_SIZE pixels less
 * one unit (2^30 - 1 at the largest ZCAL_MAP_FRAC_BITS, 16). Far-outside
 * values are clamped to it; remap.c's overflow argument starts from it. */
static inline int32_t zcal_map_limit(void)
{
    const uint32_t lim = ((2u * ZCAL_MAP_MAX_SIZE) << ZCAL_MAP_FRAC_BITS) - 1u;
    return (int32_t)lim;
}

/* 1 when the sizes, the step and the node counts of m are what
 * zcal_umap_init() writes (the shape the remap's buffers rely on). */
int zcal_umap_shape_ok(const zcal_umap *m);

/* The shape, and the cameras as zcal_umap_init() accepts them. */
int zcal_umap_ok(const zcal_umap *m);

/* The grid band of output row y: the node rows j and j + 1 between which the
 * row lies, j = min(y / S, nodes_y - 2) (the last row may sit on the last
 * node row: t = y - j S is then S); 0 for a map of one node row. */
static inline uint32_t zcal_umap_band(const zcal_umap *m, uint32_t y)
{
    const uint32_t j = y >> m->step_log2;
    const uint32_t last = m->nodes_y >= 2u ? m->nodes_y - 2u : 0u;
    return j < last ? j : last;
}

/* The lower node row of band j: j + 1, or j itself in a map of one node row. */
static inline uint32_t zcal_umap_band_bottom(const zcal_umap *m, uint32_t j)
{
    return m->nodes_y >= 2u ? j + 1u : j;
}

#endif /* ZCAL_UMAP_H */
