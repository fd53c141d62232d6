/* The unit tests' one assertion. CHECK(cond, fmt, ...) reports file, line,
 * the failed condition and an optional printf-style message, counts the
 * failure and goes on, so that one run lists every failure; a test's main
 * returns `failures != 0`. For test programs only (one translation unit
 * each: the counter is static). */
#ifndef WSS_TEST_CHECK_H
#define WSS_TEST_CHECK_H

#include <stdio.h>

static int failures;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s", __FILE__, __LINE__, #cond);                 \
            fprintf(stderr, ": " __VA_ARGS__);                                                     \
            fputc('\n', stderr);                                                                   \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

#endif
