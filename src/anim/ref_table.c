/* The scalar backend's animation table: the reference kernels of src/anim/ref_*.c. */
#include "anim.h"

void qb_anim_ref_sample(const qb_sample_job *j, size_t n);
void qb_anim_ref_l2m(const qb_l2m_job *j, size_t i0, size_t i1);
void qb_anim_ref_skin_lbs(const qb_skin_job *j, size_t v0, size_t v1);
void qb_anim_ref_skin_dqs(const qb_skin_job *j, size_t v0, size_t v1);

const qb_anim_table qb_anim_table_scalar = {qb_anim_ref_sample, qb_anim_ref_l2m,
                                            qb_anim_ref_skin_lbs, qb_anim_ref_skin_dqs};
