/* Minimal assertions for the host tests: a failed check prints where and counts. */
#ifndef DOMPI_CHECK_H
#define DOMPI_CHECK_H

#include <math.h>
#include <stdio.h>

extern int check_failures;
extern int check_count;

#define CHECK(cond) do { check_count++; if (!(cond)) { check_failures++; \
    fprintf(stderr, "%s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond); } } while (0)
#define CHECK_NEAR(a, b, tol) do { check_count++; double a_ = (a), b_ = (b); \
    if (!(fabs(a_ - b_) <= (tol))) { check_failures++; \
    fprintf(stderr, "%s:%d: %s = %g, expected %g ± %g\n", __FILE__, __LINE__, #a, a_, b_, (double)(tol)); } } while (0)

typedef void (*test_fn)(void);
#define RUN(fn) do { int before_ = check_failures; fn(); \
    printf("%-40s %s\n", #fn, check_failures == before_ ? "ok" : "FAILED"); } while (0)

#endif
