// The check counter of the host unit tests (test_corners, test_viewcheck):
// expect() counts a check and prints the ones that fail.
#ifndef ZCAL_TESTS_HOST_EXPECT_HPP
#define ZCAL_TESTS_HOST_EXPECT_HPP

#include <cstdio>
#include <string>

namespace {

int failures = 0, checks = 0;

void expect(bool cond, const std::string &what) {
    ++checks;
    if (!cond) {
        ++failures;
        std::printf("FAIL: %s\n", what.c_str());
    }
}

}  // namespace

#endif
