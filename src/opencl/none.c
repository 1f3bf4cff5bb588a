/* Built without OpenCL (-Dopencl=disabled, or no OpenCL headers and loader found): the
 * OPENCL backend's executor refuses to start, and the public OpenCL queries say why. */
#include "../context.h"

static int none_available(void) { return 0; }

static qb_status none_create(qb_context *ctx, const qb_options *opts)
{
    (void)opts;
    return qb_fail(ctx, QB_ERR_UNSUPPORTED,
                   "this qbatch was built without OpenCL; install ocl-icd-opencl-dev and "
                   "opencl-headers (and pocl-opencl-icd for a CPU device) and rebuild");
}

const qb_exec qb_exec_opencl = {.create = none_create, .available = none_available};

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
