/* Point rotation and the Hamilton product (src/simd/rotate.c, src/simd/quat_mul.c). */

/* p' = q p q̄ = p + w t + v x t with t = 2 v x p (q = (v, w) unit) */
QB_INLINE void rotate_body(const vf *in, vf *out)
{
    vf x = in[0], y = in[1], z = in[2], w = in[3];
    vf px = in[4], py = in[5], pz = in[6];
    vf tx = v_fms(y, pz, v_mul(z, py)), ty = v_fms(z, px, v_mul(x, pz));
    vf tz = v_fms(x, py, v_mul(y, px));
    tx = v_add(tx, tx), ty = v_add(ty, ty), tz = v_add(tz, tz);
    out[0] = v_add(v_fma(w, tx, px), v_fms(y, tz, v_mul(z, ty)));
    out[1] = v_add(v_fma(w, ty, py), v_fms(z, tx, v_mul(x, tz)));
    out[2] = v_add(v_fma(w, tz, pz), v_fms(x, ty, v_mul(y, tx)));
}

/* (v0, w0)(v1, w1) = (w0 v1 + w1 v0 + v0 x v1, w0 w1 - v0 . v1) */
QB_INLINE void quat_mul_body(const vf *in, vf *out)
{
    vf ax = in[0], ay = in[1], az = in[2], aw = in[3];
    vf bx = in[4], by = in[5], bz = in[6], bw = in[7];
    out[0] = v_fma(aw, bx, v_fma(bw, ax, v_fms(ay, bz, v_mul(az, by))));
    out[1] = v_fma(aw, by, v_fma(bw, ay, v_fms(az, bx, v_mul(ax, bz))));
    out[2] = v_fma(aw, bz, v_fma(bw, az, v_fms(ax, by, v_mul(ay, bx))));
    out[3] = v_fnma(ax, bx, v_fnma(ay, by, v_fnma(az, bz, v_mul(aw, bw))));
}

QB_SOA_KERNEL(qb_rotate, 7, 3, rotate_body)
QB_AOS_QP_KERNEL(qb_rotate_aos, rotate_body)
QB_SOA_KERNEL(qb_quat_mul, 8, 4, quat_mul_body)
