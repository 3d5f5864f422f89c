/* remap.h - private: the rows one output row of the streaming remap reads
 * (remap.c), shared with the strip computation of umap.c. */
#ifndef ZCAL_REMAP_H
#define ZCAL_REMAP_H

#include "zcal_undistort.h"

/* The source rows the output row at offset t (0..S) of a band reads, the
 * band's node rows being top and bot (nodes_x each): rows first ..
 * first + count - 1, count 0 when it reads none. A pixel reads rows iy and
 * iy + 1 (those inside the image, whatever their weights) when it lies in a
 * cell of four valid nodes and its sample touches the image (ix in -1..w-1,
 * iy in -1..h-1); the same integer positions as the remap's. */
void zcal_remap_rows_read(const zcal_umap *m, const zcal_map_node *top, const zcal_map_node *bot,
                          uint32_t t, uint32_t *first, uint32_t *count);

#endif /* ZCAL_REMAP_H */
