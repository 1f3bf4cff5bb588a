/* Palette builders (src/anim/ref_palette.c), shared by every backend. */
#ifndef QBATCH_ANIM_PALETTE_H
#define QBATCH_ANIM_PALETTE_H

#include "anim.h"

void qb_anim_palette_matrices(qb_const_pose_soa m, qb_const_pose_soa b, size_t n, float *out);
/* returns n, or the first joint whose composed scale is not within 1e-3 of 1 (nothing
 * written from it on) */
size_t qb_anim_palette_dual_quats(qb_const_pose_soa m, qb_const_pose_soa b, size_t n, float *out);

#endif
