/* The operation table: stream shapes, input kinds, names and bytes moved, per operation. */
#include "ops.h"

#define S1 1, 1, 1, 1, 1, 1, 1, 1, 1 /* all SoA streams */
#define Q(p) p ".x", p ".y", p ".z", p ".w"
#define V(p) p ".x", p ".y", p ".z"
#define A3 "angles", "angles", "angles"
#define FROM_EULER {"quat_from_euler", 3, 4, {S1}, {S1}, 1, {QB_IN_VEC3}, 0, 28, \
                    {A3}, {"out", "out", "out", "out"}, {"angles"}}
#define TO_EULER {"quat_to_euler", 4, 3, {S1}, {S1}, 1, {QB_IN_QUAT}, 0, 28, \
                  {"q", "q", "q", "q"}, {A3}, {"q"}}
#define M(p) p ".m00", p ".m01", p ".m02", p ".m10", p ".m11", p ".m12", p ".m20", p ".m21", p ".m22"

const qb_op_desc qb_op_descs[QB_OP_COUNT] = {
    [QB_OP_SLERP] = {"slerp", 9, 4, {S1}, {S1}, 3, {QB_IN_QUAT, QB_IN_QUAT, QB_IN_SCALAR}, 1, 52,
                     {Q("q0"), Q("q1"), "t"}, {Q("out")}, {"q0", "q1", "t"}},
    [QB_OP_NLERP] = {"nlerp", 9, 4, {S1}, {S1}, 3, {QB_IN_QUAT, QB_IN_QUAT, QB_IN_SCALAR}, 0, 52,
                     {Q("q0"), Q("q1"), "t"}, {Q("out")}, {"q0", "q1", "t"}},
    [QB_OP_ROTATE] = {"rotate", 7, 3, {S1}, {S1}, 2, {QB_IN_QUAT, QB_IN_VEC3}, 0, 40,
                      {Q("q"), V("p")}, {V("out")}, {"q", "p"}},
    [QB_OP_QUAT_MUL] = {"quat_mul", 8, 4, {S1}, {S1}, 2, {QB_IN_QUAT, QB_IN_QUAT}, 0, 48,
                        {Q("a"), Q("b")}, {Q("out")}, {"a", "b"}},
    [QB_OP_QUAT_TO_MAT3] = {"quat_to_mat3", 4, 9, {S1}, {S1}, 1, {QB_IN_QUAT}, 0, 52,
                            {Q("q")}, {M("out")}, {"q"}},
    [QB_OP_MAT3_TO_QUAT] = {"mat3_to_quat", 9, 4, {S1}, {S1}, 1, {QB_IN_MAT3}, 0, 52,
                            {M("m")}, {Q("out")}, {"m"}},
    [QB_OP_AXIS_ANGLE_TO_QUAT] = {"axis_angle_to_quat", 4, 4, {S1}, {S1}, 2,
                                  {QB_IN_AXIS, QB_IN_SCALAR}, 0, 32,
                                  {V("axis"), "angle"}, {Q("out")}, {"axis", "angle"}},
    [QB_OP_QUAT_NORMALIZE] = {"quat_normalize", 4, 4, {S1}, {S1}, 1, {QB_IN_QUAT_ANY}, 0, 32,
                              {Q("q")}, {Q("out")}, {"q"}},
    [QB_OP_SLERP_AOS] = {"slerp_aos", 3, 1, {4, 4, 1}, {4}, 3,
                         {QB_IN_QUAT, QB_IN_QUAT, QB_IN_SCALAR}, 1, 52,
                         {"q0", "q1", "t"}, {"out"}, {"q0", "q1", "t"}},
    [QB_OP_NLERP_AOS] = {"nlerp_aos", 3, 1, {4, 4, 1}, {4}, 3,
                         {QB_IN_QUAT, QB_IN_QUAT, QB_IN_SCALAR}, 0, 52,
                         {"q0", "q1", "t"}, {"out"}, {"q0", "q1", "t"}},
    [QB_OP_ROTATE_AOS] = {"rotate_aos", 2, 1, {4, 3}, {3}, 2, {QB_IN_QUAT, QB_IN_VEC3}, 0, 40,
                          {"q", "p"}, {"out"}, {"q", "p"}},
    [QB_OP_QUAT_CONJUGATE] = {"quat_conjugate", 4, 4, {S1}, {S1}, 1, {QB_IN_QUAT_ANY}, 0, 32,
                              {Q("q")}, {Q("out")}, {"q"}},
    [QB_OP_QUAT_LOG] = {"quat_log", 4, 3, {S1}, {S1}, 1, {QB_IN_QUAT}, 0, 28,
                        {Q("q")}, {V("rotvec")}, {"q"}},
    [QB_OP_QUAT_EXP] = {"quat_exp", 3, 4, {S1}, {S1}, 1, {QB_IN_VEC3}, 0, 28,
                        {V("rotvec")}, {Q("out")}, {"rotvec"}},
    [QB_OP_QUAT_INTERP_LIE] = {"quat_interp_lie", 9, 4, {S1}, {S1}, 3,
                               {QB_IN_QUAT, QB_IN_QUAT, QB_IN_SCALAR}, 0, 52,
                               {Q("q0"), Q("q1"), "t"}, {Q("out")}, {"q0", "q1", "t"}},
    /* the Euler ops' streams are permuted by the sequence (src/euler_seq.c), so their names
     * here name whole arrays, not components */
    [QB_OP_FROM_EULER] = FROM_EULER, FROM_EULER, FROM_EULER, FROM_EULER,
    [QB_OP_TO_EULER] = TO_EULER, TO_EULER, TO_EULER, TO_EULER, TO_EULER, TO_EULER, TO_EULER, TO_EULER,
};
