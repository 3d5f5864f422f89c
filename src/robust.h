/* robust.h - private: outlier rejection of a session (robust.c). */
#ifndef ZCAL_ROBUST_H
#define ZCAL_ROBUST_H

#include "refine.h"

/* One round of outlier rejection at the current state (robust.c): marks
 * points beyond opt->robust_k robust sigmas, rejects views that lost most
 * of their points; *changed counts points and views whose state changed. */
zcal_status zcal_robust_round(zcal_calib *s, const zcal_options *opt, const zcal_camera *cam,
                              uint32_t *changed);

#endif /* ZCAL_ROBUST_H */
