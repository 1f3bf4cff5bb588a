/*
 * Record offsets, the scalar half of the vector layers' v_rec_offsets (skinning palettes,
 * clip keys): strided index streams, and the elements a layer's vector loop leaves over.
 * Included by each vec_<isa>.h (not by the OpenCL kernels).
 */
#ifndef QBATCH_SIMD_RECORDS_H
#define QBATCH_SIMD_RECORDS_H

#include <stddef.h>
#include <stdint.h>

/* index i of a uint16 (skinning streams) or, with idx32, uint32 (clip keys) index array */
static inline unsigned qb_rec_index(const void *idx, int idx32, size_t i)
{
    return idx32 ? ((const uint32_t *)idx)[i] : ((const uint16_t *)idx)[i];
}

/* off[i] = rstride min(idx[i], maxj) for i in [i0, i1): packed indices, element by element */
static inline void qb_rec_map_scalar(const void *idx, int idx32, unsigned maxj, size_t rstride, size_t i0,
                                     size_t i1, uint32_t *off)
{
    for (size_t i = i0; i < i1; i++) {
        unsigned jx = qb_rec_index(idx, idx32, i);
        off[i] = (uint32_t)((jx > maxj ? maxj : jx) * rstride);
    }
}

/* off[l K + k] = rstride min(idx[l istride + k], maxj), l < n, k < K: any index stride */
static inline void qb_rec_offsets_scalar(const void *idx, size_t istride, int idx32, unsigned maxj, int K,
                                         size_t rstride, size_t n, uint32_t *off)
{
    for (size_t l = 0; l < n; l++)
        for (int k = 0; k < K; k++) {
            unsigned jx = qb_rec_index(idx, idx32, l * istride + (size_t)k);
            off[l * (size_t)K + (size_t)k] = (uint32_t)((jx > maxj ? maxj : jx) * rstride);
        }
}

#endif /* QBATCH_SIMD_RECORDS_H */
