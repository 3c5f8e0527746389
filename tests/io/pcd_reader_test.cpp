#include "planegrip/io/pcd_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "planegrip/core/error.hpp"
#include "support/errors.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace planegrip::io {
namespace {

std::string Header(const std::string& data, int width = 3, int height = 2,
                   const std::string& fields = "x y z rgb", const std::string& size = "4 4 4 4",
                   const std::string& type = "F F F U") {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT 1 1 1 1\nWIDTH " + std::to_string(width) + "\nHEIGHT " +
         std::to_string(height) + "\nVIEWPOINT 0.5 0 0 1 0 0 0\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + data + "\n";
}

// Point i = (i, 2i, 3i) except point 4, which is NaN.
float Coordinate(int i, int axis) { return i == 4 ? NAN : static_cast<float>((axis + 1) * i); }

void ExpectCloud(const sensor::OrganizedCloud& dut) {
  ASSERT_EQ(dut.width, 3);
  ASSERT_EQ(dut.height, 2);
  EXPECT_FLOAT_EQ(dut.viewpoint_m.x(), 0.5f);
  for (int i = 0; i < 6; ++i) {
    if (i == 4) {
      EXPECT_FALSE(dut.IsValid(i));
      continue;
    }
    EXPECT_FLOAT_EQ(dut.x[i], Coordinate(i, 0));
    EXPECT_FLOAT_EQ(dut.y[i], Coordinate(i, 1));
    EXPECT_FLOAT_EQ(dut.z[i], Coordinate(i, 2));
  }
}

std::string BinaryRecords() {
  std::string out;
  for (int i = 0; i < 6; ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      const float v = Coordinate(i, axis);
      out.append(reinterpret_cast<const char*>(&v), 4);
    }
    out.append("\x01\x02\x03\x04", 4);
  }
  return out;
}

// LZF with literal runs only (valid LZF: control bytes 0..31 copy that many plus one).
std::string LzfLiterals(const std::string& raw) {
  std::string out;
  for (size_t i = 0; i < raw.size(); i += 32) {
    const size_t n = std::min<size_t>(32, raw.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out.append(raw, i, n);
  }
  return out;
}

TEST(ReadOrganizedPcd, ReadsAscii) {
  testing::TempDir dir;
  std::string body;
  for (int i = 0; i < 6; ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      body += i == 4 ? "nan " : std::to_string(Coordinate(i, axis)) + " ";
    }
    body += "4278190080\n";
  }
  ExpectCloud(ReadOrganizedPcd(dir.Write("a.pcd", Header("ascii") + body)));
}

// A point is valid only when all three of its coordinates are finite: a NaN or an infinity
// in x or y makes it invalid as one in z does.
TEST(ReadOrganizedPcd, APointWithAnyNonFiniteCoordinateIsInvalid) {
  testing::TempDir dir;
  const std::string path =
      dir.Write("odd.pcd", Header("ascii", 3, 2) +
                               "1 1 1 0\nnan 1 1 0\n1 inf 1 0\n1 1 -inf 0\n1 nan nan 0\n2 2 2 0\n");
  const sensor::OrganizedCloud dut = ReadOrganizedPcd(path);
  ASSERT_EQ(dut.width * dut.height, 6);
  const bool expected[6] = {true, false, false, false, false, true};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(dut.IsValid(i), expected[i]) << "point " << i;
    if (!expected[i]) {
      EXPECT_TRUE(std::isnan(dut.x[i]) && std::isnan(dut.y[i]) && std::isnan(dut.z[i])) << i;
    }
  }
}

TEST(ReadOrganizedPcd, ReadsBinary) {
  testing::TempDir dir;
  ExpectCloud(ReadOrganizedPcd(dir.Write("b.pcd", Header("binary") + BinaryRecords())));
}

TEST(ReadOrganizedPcd, ReadsBinaryCompressedFieldByField) {
  testing::TempDir dir;
  std::string raw;  // field-major: all x, all y, all z, all rgb
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < 6; ++i) {
      const float v = Coordinate(i, axis);
      raw.append(reinterpret_cast<const char*>(&v), 4);
    }
  }
  raw.append(24, '\x7f');
  const std::string compressed = LzfLiterals(raw);
  const uint32_t sizes[2] = {static_cast<uint32_t>(compressed.size()),
                             static_cast<uint32_t>(raw.size())};
  const std::string data = std::string(reinterpret_cast<const char*>(sizes), 8) + compressed;
  ExpectCloud(ReadOrganizedPcd(dir.Write("c.pcd", Header("binary_compressed") + data)));
}

TEST(LzfDecompress, ExpandsBackReferencesIncludingOverlappingOnes) {
  // "abc" then a back reference of length 7 at distance 3: "abcabcabca".
  const uint8_t in[] = {2, 'a', 'b', 'c', (5 << 5) | 0, 2};
  uint8_t out[10];
  ASSERT_TRUE(LzfDecompress(in, sizeof(in), out, sizeof(out)));
  EXPECT_EQ(std::string(reinterpret_cast<char*>(out), 10), "abcabcabca");
  EXPECT_FALSE(LzfDecompress(in, sizeof(in), out, 9));  // too long for the output
  const uint8_t bad[] = {(1 << 5), 9};                  // reference before the start
  EXPECT_FALSE(LzfDecompress(bad, sizeof(bad), out, 3));
}

TEST(ReadOrganizedPcd, RejectsBadHeadersWithTheFieldNamed) {
  testing::TempDir dir;
  const auto message = [&](const std::string& content) {
    return testing::InputErrorOf([&] { ReadOrganizedPcd(dir.Write("bad.pcd", content)); });
  };
  EXPECT_NE(message("garbage\n").find("not a PCD"), std::string::npos);
  EXPECT_NE(message(Header("binary", 6, 1)).find("unorganized"), std::string::npos);
  EXPECT_NE(message(Header("binary", 100000, 2)).find("WIDTH"), std::string::npos);
  EXPECT_NE(message(Header("zip")).find("DATA"), std::string::npos);
  EXPECT_NE(message(Header("binary", 3, 2, "a b c d")).find("'x'"), std::string::npos);
  EXPECT_NE(message(Header("binary", 3, 2, "x y z rgb", "4 4 4 4", "F F U U"))
                .find("field z must be a single F 4 or F 8 value"),
            std::string::npos);
  EXPECT_NE(message(Header("binary") + "short").find("truncated"), std::string::npos);
  EXPECT_NE(message(Header("ascii") + "1 2 3 4\n1 2").find("truncated"), std::string::npos);
  EXPECT_NE(message(Header("ascii") + "1 2 x 4\n").find("not a number"), std::string::npos);
}

TEST(ReadOrganizedPcd, ReadsTheRealBinaryCompressedKinectFrame) {
  PLANEGRIP_REQUIRE_DATA("kinect-box/box_142255.814212.pcd");
  const sensor::OrganizedCloud dut =
      ReadOrganizedPcd(testing::DataFile("kinect-box/box_142255.814212.pcd"));
  ASSERT_EQ(dut.width, 640);
  ASSERT_EQ(dut.height, 480);
  size_t valid = 0;
  for (size_t i = 0; i < dut.size(); ++i) {
    if (!dut.IsValid(i)) continue;
    ++valid;
    ASSERT_GT(dut.z[i], 0.5f);
    ASSERT_LT(dut.z[i], 2.0f);
  }
  EXPECT_GT(valid, dut.size() / 2);
}

}  // namespace
}  // namespace planegrip::io
