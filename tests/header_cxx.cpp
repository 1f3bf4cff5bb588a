// The public header compiles as C++ (extern "C"), and the API links from C++.
#include <qbatch/qbatch.h>

#include <cstdio>

int main()
{
    qb_context *ctx = nullptr;
    if (qb_context_create(nullptr, &ctx) != QB_OK) return 1;
    float x[1] = {0}, y[1] = {0}, z[1] = {0}, w[1] = {1}, t[1] = {0.5f}, o[4][1];
    qb_status st = qb_slerp(ctx, qb_const_quat_soa{x, y, z, w}, qb_const_quat_soa{x, y, z, w}, t,
                            qb_quat_soa{o[0], o[1], o[2], o[3]}, 1);
    std::printf("%s %s %g\n", qb_backend_name(qb_context_backend(ctx)), qb_status_string(st), o[3][0]);
    qb_context_destroy(ctx);
    return st == QB_OK && o[3][0] == 1.0f ? 0 : 1;
}
