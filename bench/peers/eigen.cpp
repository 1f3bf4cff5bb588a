// Peer: Eigen (Debian's libeigen3-dev), Quaternionf::slerp and Quaternionf * Vector3f.
// Only in qbatch-bench, never in the library.
//
// Conventions: Eigen's Quaternionf(w, x, y, z) constructor takes the scalar FIRST, while its
// storage (coeffs()) is [x, y, z, w], scalar last like qbatch. So qbatch's (x, y, z, w) is
// passed as Quaternionf(w, x, y, z), and results are read back by name (x(), y(), z(), w()),
// never by the constructor's argument order.
#include <Eigen/Geometry>
#include <cstddef>

extern "C" void peer_eigen_slerp(const float *const *in, float *const *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const Eigen::Quaternionf a(in[3][i], in[0][i], in[1][i], in[2][i]); // (w, x, y, z)
        const Eigen::Quaternionf b(in[7][i], in[4][i], in[5][i], in[6][i]);
        const Eigen::Quaternionf r = a.slerp(in[8][i], b); // shortest arc, like qbatch
        out[0][i] = r.x(), out[1][i] = r.y(), out[2][i] = r.z(), out[3][i] = r.w();
    }
}

extern "C" void peer_eigen_rotate(const float *const *in, float *const *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const Eigen::Quaternionf q(in[3][i], in[0][i], in[1][i], in[2][i]); // (w, x, y, z)
        const Eigen::Vector3f p(in[4][i], in[5][i], in[6][i]);
        const Eigen::Vector3f r = q * p; // q p q^-1 (Eigen assumes a unit quaternion)
        out[0][i] = r.x(), out[1][i] = r.y(), out[2][i] = r.z();
    }
}
