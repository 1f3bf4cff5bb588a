/* Per-backend cmocka groups, built at run time from qbt_backends() (cases.h). */
#include "cases.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qbt.h"

int qbt_run_cases(const char *group, const qbt_case *cases, size_t n, const struct CMUnitTest *plain,
                  size_t n_plain, int argc, char **argv)
{
    qb_backend be[QB_BACKEND_COUNT];
    int nb = qbt_backends(be, 0);
    size_t cap = n * (size_t)nb + n_plain, count = 0;
    struct CMUnitTest *tests = calloc(cap ? cap : 1, sizeof *tests);
    char **names = calloc(cap ? cap : 1, sizeof *names);
    if (!tests || !names) {
        fprintf(stderr, "%s: out of memory\n", group);
        return 1;
    }
    /* the CPU backends first, case by case; then OpenCL */
    for (int pass = 0; pass < 2; pass++)
        for (size_t c = 0; c < n; c++)
            for (int k = 0; k < nb; k++) {
                int cpu = be[k] != QB_BACKEND_OPENCL;
                if (!(pass == 0 ? cpu : !cpu && cases[c].opencl)) continue;
                const char *bn = qb_backend_name(be[k]);
                size_t len = strlen(cases[c].name) + 1 + strlen(bn) + 1;
                names[count] = malloc(len);
                if (!names[count]) {
                    fprintf(stderr, "%s: out of memory\n", group);
                    return 1;
                }
                snprintf(names[count], len, "%s/%s", cases[c].name, bn);
                tests[count] = (struct CMUnitTest){names[count], cases[c].fn, NULL, NULL, (void *)(intptr_t)be[k]};
                count++;
            }
    for (size_t i = 0; i < n_plain; i++) tests[count++] = plain[i];
    if (argc > 1) cmocka_set_test_filter(argv[1]);
    int r = _cmocka_run_group_tests(group, tests, count, NULL, NULL);
    for (size_t i = 0; i < cap; i++) free(names[i]);
    free(names), free(tests);
    return r;
}

qb_backend qbt_case_backend(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    return b;
}
