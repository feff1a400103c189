#pragma once
// Real data nobody here wrote lives in ../shared/data. A test that needs it skips where it is
// absent, except under CI (CI set), where ../shared is always there: a missing file fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

// In a test body: returns from the test (skipped, or failed under CI) when `path` is missing.
#define ROUTEPREF_REQUIRE_SHARED(path)                                                  \
    do {                                                                                \
        const std::string routepref_path_ = (path);                                     \
        if (!std::filesystem::exists(routepref_path_)) {                                \
            if (std::getenv("CI")) FAIL() << routepref_path_ << " is missing under CI"; \
            GTEST_SKIP() << routepref_path_ << " is absent";                            \
        }                                                                               \
    } while (0)
