#pragma once
// Tests that need something outside the build (a program on PATH, a data file). A missing
// dependency must never pass as if the test had run:
// * in CI (environment variable CI set and non-empty; .ci/run sets it) the test FAILS, naming
//   what is missing and how to get it;
// * elsewhere it WARNs "NOT RUN: ..." and the caller returns (Catch2 v2 has no SKIP).
// Use: if (!densa::test::require_dependency(present, "ccx (CalculiX)", "apt-get install ...")) return;
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

namespace densa::test {

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && *ci != '\0';
}

// True when `present`; otherwise fails the test in CI, or reports it as not run and returns
// false so that the caller can return.
inline bool require_dependency(bool present, const std::string& what, const std::string& how_to_get) {
  if (present) return true;
  if (in_ci()) FAIL("missing in CI: " << what << "; install it with: " << how_to_get);
  WARN("NOT RUN, this test did not run: missing " << what << "; install it with: " << how_to_get
                                                   << " (with CI set this is a failure)");
  return false;
}

}  // namespace densa::test
