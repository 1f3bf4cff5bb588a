/* The scalar backend's animation table: the reference kernels of src/ref/. */
#include "ref.h"

const qb_anim_table qb_anim_table_scalar = {qb_ref_anim_sample, qb_ref_anim_l2m, qb_ref_anim_skin_lbs,
                                            qb_ref_anim_skin_dqs, qb_ref_anim_blend, qb_ref_anim_l2m_affine,
                                            qb_ref_anim_blend_take};
