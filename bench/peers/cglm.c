/* Peer: cglm (Debian's libcglm-dev). cglm versors are stored [x, y, z, w] since v0.3.6, the
 * same scalar-last order as qbatch, so components map one to one. Each element is gathered
 * from qbatch's SoA arrays into a versor, passed to cglm, and scattered back: that is the cost
 * a user of cglm's per-element API pays on SoA data. */
#include <cglm/cglm.h>

#include "../bench.h"

void peer_cglm_slerp(const float *const *in, float *const *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        CGLM_ALIGN(16) versor a = {in[0][i], in[1][i], in[2][i], in[3][i]};
        CGLM_ALIGN(16) versor b = {in[4][i], in[5][i], in[6][i], in[7][i]};
        CGLM_ALIGN(16) versor r;
        glm_quat_slerp(a, b, in[8][i], r);
        out[0][i] = r[0], out[1][i] = r[1], out[2][i] = r[2], out[3][i] = r[3];
    }
}

void peer_cglm_rotate(const float *const *in, float *const *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        CGLM_ALIGN(16) versor q = {in[0][i], in[1][i], in[2][i], in[3][i]};
        CGLM_ALIGN(8) vec3 p = {in[4][i], in[5][i], in[6][i]};
        CGLM_ALIGN(8) vec3 r;
        glm_quat_rotatev(q, p, r);
        out[0][i] = r[0], out[1][i] = r[1], out[2][i] = r[2];
    }
}
