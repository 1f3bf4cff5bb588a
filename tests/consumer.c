/* A program of another build (tests/consumer_test.sh: CMake's find_package, pkg-config): one
 * slerp through the installed library, checked against the closed form. */
#include <qbatch/qbatch.h>
#include <math.h>
#include <stdio.h>

int main(void)
{
    /* identity to 90 degrees about z, halfway: 45 degrees about z */
    const float x0 = 0, y0 = 0, z0 = 0, w0 = 1, x1 = 0, y1 = 0, z1 = 0.70710678f, w1 = 0.70710678f;
    const float t = 0.5f;
    float x, y, z, w;
    qb_const_quat_soa q0 = {&x0, &y0, &z0, &w0}, q1 = {&x1, &y1, &z1, &w1};
    qb_quat_soa out = {&x, &y, &z, &w};
    qb_context *ctx;
    if (qb_context_create(NULL, &ctx) != QB_OK || qb_slerp(ctx, q0, q1, &t, out, 1) != QB_OK) {
        fprintf(stderr, "consumer: %s\n", qb_last_error_global());
        return 1;
    }
    qb_context_destroy(ctx);
    double ez = fabs(z - sin(M_PI / 8)), ew = fabs(w - cos(M_PI / 8));
    printf("qbatch %s: slerp = (%g, %g, %g, %g)\n", qb_version_string(), x, y, z, w);
    return x == 0 && y == 0 && ez < 1e-6 && ew < 1e-6 ? 0 : 1;
}
