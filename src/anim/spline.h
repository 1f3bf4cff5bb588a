/* QB_INTERP_SPLINE's records, built with the clip (src/anim/spline.c). */
#ifndef QBATCH_ANIM_SPLINE_H
#define QBATCH_ANIM_SPLINE_H

#include "../anim_jobs.h"

/* Fills the spline records of the track whose keys are [o, o + last] (rotations, times,
 * translations and scales already in place). */
void qb_spline_build(qb_clip *c, size_t o, size_t last);

#endif /* QBATCH_ANIM_SPLINE_H */
