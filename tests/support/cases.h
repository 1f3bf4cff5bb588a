/*
 * Per-backend cmocka groups: a table of test cases, each run once on every backend of
 * qbt_backends() under the name "case/backend" (e.g. "skin/avx2"), with the backend as its
 * state. Backends this machine lacks are the case's to skip (qbt_case_backend()).
 */
#ifndef QBATCH_QBT_CASES_H
#define QBATCH_QBT_CASES_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "qbatch/qbatch.h"

typedef struct {
    const char *name;
    CMUnitTestFunction fn;
    int opencl; /* run on QB_BACKEND_OPENCL too, not only on the CPU backends */
} qbt_case;

/*
 * Runs the cmocka group `group`: every case on each CPU backend, in table then enum order;
 * then the cases marked opencl on QB_BACKEND_OPENCL, in table order; then the `plain` cases
 * as given (their own names and states). argv[1], when present, is a cmocka test-name filter
 * (e.g. "*opencl"). Returns cmocka's result (the number of failed cases).
 */
int qbt_run_cases(const char *group, const qbt_case *cases, size_t n, const struct CMUnitTest *plain,
                  size_t n_plain, int argc, char **argv);

/* The backend of a case's state; skips the case where that backend cannot run here. */
qb_backend qbt_case_backend(void **state);

#endif /* QBATCH_QBT_CASES_H */
