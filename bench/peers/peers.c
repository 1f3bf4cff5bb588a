/* The registry of peers built into this binary (meson finds cglm and Eigen: -Dpeers=auto). */
#include <string.h>

#include "../bench.h"

void peer_cglm_slerp(const float *const *in, float *const *out, size_t n);
void peer_cglm_rotate(const float *const *in, float *const *out, size_t n);
void peer_eigen_slerp(const float *const *in, float *const *out, size_t n);
void peer_eigen_rotate(const float *const *in, float *const *out, size_t n);
void peer_lie_slerp(const float *const *in, float *const *out, size_t n);

static const bench_peer g_peers[] = {
#ifdef QB_BENCH_HAVE_CGLM
    {"cglm", "slerp", "glm_quat_slerp", peer_cglm_slerp, 0},
    {"cglm", "rotate", "glm_quat_rotatev", peer_cglm_rotate, 0},
#endif
#ifdef QB_BENCH_HAVE_EIGEN
    {"eigen", "slerp", "Quaternionf::slerp", peer_eigen_slerp, 0},
    {"eigen", "rotate", "Quaternionf * Vector3f", peer_eigen_rotate, 0},
#endif
    {"lie", "slerp", "exp(a log(R1 R0^T)) R0, double", peer_lie_slerp, 1},
};

int bench_peers(const bench_peer **out)
{
    *out = g_peers;
    return (int)(sizeof g_peers / sizeof g_peers[0]);
}

const char *bench_peer_names(void)
{
    static char buf[160];
    buf[0] = 0;
    const bench_peer *p;
    int n = bench_peers(&p);
    for (int i = 0; i < n; i++) {
        if (i && !strcmp(p[i].name, p[i - 1].name)) continue;
        if (buf[0]) strncat(buf, ", ", sizeof buf - strlen(buf) - 1);
        strncat(buf, p[i].name, sizeof buf - strlen(buf) - 1);
    }
    return buf;
}
