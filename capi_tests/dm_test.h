/* A tiny test harness for the deltamush C tests: CHECK counts passes and failures and each
 * program ends with dm_test_summary(), which prints "N passed, M failed" and returns the
 * exit code. */
#ifndef DM_TEST_H
#define DM_TEST_H

#include <stdio.h>

static int dm_test_passed = 0;
static int dm_test_failed = 0;

#define CHECK(cond)                                                              \
    do {                                                                         \
        if (cond) {                                                              \
            dm_test_passed++;                                                    \
        } else {                                                                 \
            dm_test_failed++;                                                    \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                        \
    } while (0)

/* Checks that `call` returns `expected`, printing both names and the last error if not. */
#define CHECK_STATUS(call, expected)                                             \
    do {                                                                         \
        dm_status dm_got_ = (call);                                              \
        if (dm_got_ == (expected)) {                                             \
            dm_test_passed++;                                                    \
        } else {                                                                 \
            char dm_msg_[512];                                                   \
            dm_last_error_message(dm_msg_, sizeof dm_msg_);                      \
            dm_test_failed++;                                                    \
            fprintf(stderr, "%s:%d: %s returned %s, expected %s (%s)\n", __FILE__, \
                    __LINE__, #call, dm_status_name(dm_got_),                    \
                    dm_status_name(expected), dm_msg_);                          \
        }                                                                        \
    } while (0)

static int dm_test_summary(void) {
    printf("%d passed, %d failed\n", dm_test_passed, dm_test_failed);
    return dm_test_failed == 0 ? 0 : 1;
}

#endif
