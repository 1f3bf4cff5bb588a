/* The asset layer on assimp (placeholder while it is written). */
#include "qbatch/qbatch_asset.h"

#include "../error.h"

qb_status qb_asset_load(qb_context *ctx, const char *path, unsigned flags, qb_asset **out)
{
    (void)flags;
    if (out) *out = NULL;
    return qb_fail(ctx, QB_ERR_UNSUPPORTED,
                   "%s: this qbatch was built without assimp; install libassimp-dev and rebuild "
                   "(meson -Dassets=enabled)", path ? path : "(null)");
}

void qb_asset_destroy(qb_asset *asset) { (void)asset; }
