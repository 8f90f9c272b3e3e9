// Every malformed PLY gives its own clear error, never a crash.
#include <gtest/gtest.h>

#include "mesh/test_meshes.h"
#include "ultron/ply.h"

namespace ultron {
namespace {

const char* kHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

Status read_text(const std::string& text, MeshLimits limits = {}) {
  std::vector<uint8_t> b = test::bytes_of(text);
  auto f = read_ply(b.data(), b.size(), "bad.ply", limits);
  return f.status();
}

void expect_error(const std::string& text, ErrorCode code, const std::string& fragment, MeshLimits limits = {}) {
  Status s = read_text(text, limits);
  ASSERT_FALSE(s.ok()) << "accepted: " << text.substr(0, 80);
  EXPECT_EQ(s.code(), code) << s.message();
  EXPECT_NE(s.message().find(fragment), std::string::npos) << s.message();
  EXPECT_EQ(s.message().rfind("bad.ply", 0), 0u) << "message must name the file: " << s.message();
}

TEST(PlyErrors, Valid) { EXPECT_TRUE(read_text(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").ok()); }

TEST(PlyErrors, NotAPly) { expect_error("solid cube\n", ErrorCode::kCorrupt, "magic"); }

TEST(PlyErrors, TruncatedHeader) {
  expect_error("ply\nformat ascii 1.0\nelement vertex 3\n", ErrorCode::kTruncated, "header");
}

TEST(PlyErrors, HeaderLiesAboutVertexCount) {
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n", ErrorCode::kTruncated, "vertex data");
}

// One vertex too many in the header: the face lines would be read as
// vertices, and the mesh would be another one, unless a record is its line.
TEST(PlyErrors, HeaderCountsTooManyVerticesInAscii) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  expect_error(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n", ErrorCode::kCorrupt,
               "vertex 3: its values do not end with its line");
}

TEST(PlyErrors, MoreValuesThanPropertiesOnALine) {
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0 5 5\n0 1 0\n3 0 1 2\n", ErrorCode::kCorrupt,
               "vertex 1: its values do not end with its line");
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 7\n", ErrorCode::kCorrupt,
               "face 0: its values do not end with its line");
}

// Fewer values than properties: the record runs into the next line, which
// then does not end where the record does.
TEST(PlyErrors, FewerValuesThanPropertiesOnALine) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float w\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_error(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", ErrorCode::kCorrupt, "vertex 0: its values do not end with its line");
}

// Lines may end in CRLF, trailing blanks are no values, and a record may wrap.
TEST(PlyErrors, AsciiLineEndsThatAreFine) {
  EXPECT_TRUE(read_text(std::string(kHeader) + "0 0 0 \r\n1 0 0\t\r\n0 1\n0\n3 0 1 2").ok());
}

TEST(PlyErrors, HeaderLiesAboutFaceCountInBinary) {
  std::vector<uint8_t> b = write_ply(test::cube());
  b.resize(b.size() - 5);
  auto f = read_ply(b.data(), b.size(), "bad.ply");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), ErrorCode::kTruncated);
  EXPECT_NE(f.status().message().find("face data"), std::string::npos) << f.status().message();
}

TEST(PlyErrors, IndexOutOfRange) {
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", ErrorCode::kCorrupt, "index 3 out of range");
}

TEST(PlyErrors, NegativeIndex) {
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", ErrorCode::kCorrupt, "index -1 out of range");
}

// An ascii integer must fit its declared type: 2^63 - 1 as an int index read
// as the double 2^63, whose conversion back to int64 is undefined.
TEST(PlyErrors, AsciiIntegerOutsideItsType) {
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 9223372036854775807\n", ErrorCode::kCorrupt,
               "number 9223372036854775807 in face data does not fit its type");
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n256 0 1 2\n", ErrorCode::kCorrupt, "number 256 in face data");
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 4294967296\n", ErrorCode::kCorrupt, "does not fit");
}

TEST(PlyErrors, NanCoordinate) {
  expect_error(std::string(kHeader) + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", ErrorCode::kCorrupt, "vertex 1 has a non-finite");
}

// Colours are bytes in a Mesh: a float nan would have become 0 without a word.
TEST(PlyErrors, NanColour) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float red\nproperty float green\nproperty float blue\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  expect_error(header + "0 0 0 1 1 1\n1 0 0 1 nan 1\n0 1 0 1 1 1\n3 0 1 2\n", ErrorCode::kCorrupt,
               "vertex 1 has a non-finite colour");
}

TEST(PlyErrors, InfCoordinate) {
  expect_error(std::string(kHeader) + "0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", ErrorCode::kCorrupt, "non-finite");
  expect_error(std::string(kHeader) + "0 0 0\n1 1e99 0\n0 1 0\n3 0 1 2\n", ErrorCode::kCorrupt, "non-finite");
}

TEST(PlyErrors, NegativeCount) {
  expect_error("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", ErrorCode::kCorrupt, "negative count");
}

TEST(PlyErrors, HugeCountIsRefusedBeforeAllocation) {
  expect_error("ply\nformat binary_little_endian 1.0\nelement vertex 99999999999999\nproperty float x\nend_header\n",
               ErrorCode::kLimitExceeded, "vertex count");
  expect_error("ply\nformat ascii 1.0\nelement vertex 18446744073709551616\nend_header\n", ErrorCode::kCorrupt,
               "bad count");
  MeshLimits small;
  small.max_vertices = 2;
  expect_error(kHeader, ErrorCode::kLimitExceeded, "exceeds the limit 2", small);
}

TEST(PlyErrors, HugeListLength) {
  std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  b += std::string(12, '\0');
  b += std::string("\xff\xff\xff\x7f", 4);
  expect_error(b, ErrorCode::kCorrupt, "corners");
}

TEST(PlyErrors, EmptyMesh) {
  expect_error("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
               "element face 0\nproperty list uchar int vertex_indices\nend_header\n",
               ErrorCode::kCorrupt, "no vertices");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
               "end_header\n0 0 0\n",
               ErrorCode::kCorrupt, "no triangles");
}

TEST(PlyErrors, MissingCoordinates) {
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
               ErrorCode::kCorrupt, "lacks x, y or z");
}

TEST(PlyErrors, BadNumber) {
  expect_error(std::string(kHeader) + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", ErrorCode::kCorrupt, "bad number 'zero'");
}

TEST(PlyErrors, UnknownFormatAndKeyword) {
  expect_error("ply\nformat binary_middle_endian 1.0\nend_header\n", ErrorCode::kUnsupported, "unknown PLY format");
  expect_error("ply\nformat ascii 1.0\nbogus line\nend_header\n", ErrorCode::kCorrupt, "unknown PLY header keyword");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", ErrorCode::kCorrupt,
               "unknown property type");
}

TEST(PlyErrors, TrailingBytes) {
  expect_error(std::string(kHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\nextra\n", ErrorCode::kTrailingBytes, "after the end");
}

TEST(PlyErrors, EveryTruncationOfABinaryFileFailsCleanly) {
  std::vector<uint8_t> b = write_ply(test::cube_with_attributes());
  for (size_t n = 0; n < b.size(); ++n) {
    auto f = read_ply(b.data(), n, "cut.ply");
    ASSERT_FALSE(f.ok()) << "accepted a file cut at byte " << n;
    EXPECT_EQ(f.status().code(), ErrorCode::kTruncated) << n << ": " << f.status().message();
  }
}

}  // namespace
}  // namespace ultron
