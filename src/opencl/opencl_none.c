/* Built without OpenCL (-Dopencl=disabled, or no OpenCL headers and loader found). */
#include "opencl.h"

int qb_opencl_available(void) { return 0; }

qb_status qb_opencl_create(qb_context *ctx, const qb_options *opts)
{
    (void)opts;
    return qb_fail(ctx, QB_ERR_UNSUPPORTED,
                   "this qbatch was built without OpenCL; install ocl-icd-opencl-dev and "
                   "opencl-headers (and pocl-opencl-icd for a CPU device) and rebuild");
}

void qb_opencl_destroy(qb_context *ctx) { (void)ctx; }

qb_status qb_opencl_run(qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    (void)op, (void)s, (void)n;
    return qb_fail(ctx, QB_ERR_UNSUPPORTED, "this qbatch was built without OpenCL");
}

qb_status qb_opencl_skin(qb_context *ctx, int dqs, const qb_skin_job *j, size_t n)
{
    (void)dqs, (void)j, (void)n;
    return qb_fail(ctx, QB_ERR_UNSUPPORTED, "this qbatch was built without OpenCL");
}

qb_status qb_opencl_l2m(qb_context *ctx, const qb_l2m_job *jb, size_t N)
{
    (void)jb, (void)N;
    return qb_fail(ctx, QB_ERR_UNSUPPORTED, "this qbatch was built without OpenCL");
}

qb_status qb_opencl_sample(qb_context *ctx, const qb_sample_job *j, size_t n, size_t n2, size_t ostride)
{
    (void)j, (void)n, (void)n2, (void)ostride;
    return qb_fail(ctx, QB_ERR_UNSUPPORTED, "this qbatch was built without OpenCL");
}

int qb_opencl_device_count(void) { return 0; }

qb_status qb_opencl_device_info(int index, qb_opencl_device_desc *out)
{
    (void)out;
    return qb_fail(NULL, QB_ERR_UNSUPPORTED, "qb_opencl_device_info(%d): built without OpenCL", index);
}

qb_status qb_context_opencl_stats(const qb_context *ctx, qb_opencl_stats *out)
{
    (void)ctx, (void)out;
    return QB_ERR_UNSUPPORTED;
}
