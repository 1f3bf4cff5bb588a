/*
 * Reference local-to-model: model[j] = model[parent] local[j], in double from the float
 * inputs (the parent's model transform is read back as the float already written, as every
 * backend does), rounded once per output:
 *   q = qp ql (Hamilton), t = tp + sp R(qp) tl, s = sp sl.
 */
#include "quat_double.h"
#include "ref.h"

void qb_ref_anim_l2m(const qb_l2m_job *jb, size_t i0, size_t i1)
{
    for (size_t j = 0; j < jb->joints; j++) {
        int p = jb->parents[j];
        for (size_t i = i0; i < i1; i++) {
            size_t e = j * jb->stride + i;
            double l[4], lt[3], ls = jb->ls ? jb->ls[e] : 1.0;
            for (int k = 0; k < 4; k++) l[k] = jb->lr[k][e];
            for (int k = 0; k < 3; k++) lt[k] = jb->lt[k][e];
            if (p < 0) {
                for (int k = 0; k < 4; k++) jb->mr[k][e] = (float)l[k];
                for (int k = 0; k < 3; k++) jb->mt[k][e] = (float)lt[k];
                if (jb->ms) jb->ms[e] = (float)ls;
                continue;
            }
            size_t pe = (size_t)p * jb->stride + i;
            double q[4], pt[3], ps = jb->ms ? jb->ms[pe] : 1.0, r[3];
            for (int k = 0; k < 4; k++) q[k] = jb->mr[k][pe];
            for (int k = 0; k < 3; k++) pt[k] = jb->mt[k][pe];
            double m[4];
            qb_dquat_mul(q, l, m);
            qb_dquat_rot(q, lt, r);
            for (int k = 0; k < 4; k++) jb->mr[k][e] = (float)m[k];
            for (int k = 0; k < 3; k++) jb->mt[k][e] = (float)(pt[k] + ps * r[k]);
            if (jb->ms) jb->ms[e] = (float)(ps * ls);
        }
    }
}
