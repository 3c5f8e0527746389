#pragma once
// Test support: where the shared real data is, and skipping when it is absent.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace planegrip::testing {

inline std::string DataDir() {
  if (const char* dir = std::getenv("PLANEGRIP_DATA_DIR")) return dir;
  return PLANEGRIP_TEST_DATA_DIR;
}

inline std::string DataFile(const std::string& relative) { return DataDir() + "/" + relative; }

}  // namespace planegrip::testing

// Skips the test, with the reason, when the shared data file is not there.
#define PLANEGRIP_REQUIRE_DATA(relative)                                                    \
  do {                                                                                      \
    if (!std::filesystem::exists(::planegrip::testing::DataFile(relative))) {               \
      GTEST_SKIP() << "shared data not found: " << ::planegrip::testing::DataFile(relative) \
                   << " (set PLANEGRIP_DATA_DIR)";                                          \
    }                                                                                       \
  } while (0)
