#include "iface/base/file_io.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace iface {
namespace {

TEST(FileIo, GzipRoundTrip) {
  std::string text(100000, 'x');
  for (std::size_t i = 0; i < text.size(); i += 7) text[i] = static_cast<char>('a' + i % 26);
  std::string z = gzipCompress(text);
  EXPECT_TRUE(isGzip(z));
  EXPECT_LT(z.size(), text.size());
  Result<std::string> back = gunzip(z);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(*back, text);
}

TEST(FileIo, GunzipRespectsCap) {
  std::string text(1 << 20, '0');  // 1 MiB of zeros compresses to about 1 KiB
  std::string z = gzipCompress(text);
  Result<std::string> r = gunzip(z, 1000);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("more than 1000 bytes"), std::string::npos);
}

TEST(FileIo, GunzipRejectsCorruptAndTruncated) {
  std::string z = gzipCompress("#VRML V2.0 utf8\nGroup {}\n");
  std::string truncated = z.substr(0, z.size() / 2);
  EXPECT_FALSE(gunzip(truncated).ok());
  std::string corrupt = z;
  corrupt[12] = static_cast<char>(corrupt[12] ^ 0x55);
  corrupt[13] = static_cast<char>(corrupt[13] ^ 0x55);
  EXPECT_FALSE(gunzip(corrupt).ok());
}

TEST(FileIo, ConcatenatedMembers) {
  std::string z = gzipCompress("abc") + gzipCompress("def");
  Result<std::string> r = gunzip(z);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, "abcdef");
}

TEST(FileIo, ReadFileMissingAndCap) {
  EXPECT_FALSE(readFile("/nonexistent/file.wrl").ok());
  std::string dir = test::tempDir("file_io");
  test::writeText(dir + "/a.txt", std::string(5000, 'a'));
  EXPECT_TRUE(readFile(dir + "/a.txt").ok());
  Result<std::string> r = readFile(dir + "/a.txt", 100);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("larger than 100 bytes"), std::string::npos);
  EXPECT_FALSE(readFile(dir).ok());  // a directory
}

TEST(FileIo, ReadMaybeGzipDetectsByContent) {
  std::string dir = test::tempDir("file_io_gz");
  std::string path = dir + "/plain_name.wrl";  // no .gz extension
  test::writeText(path, gzipCompress("hello"));
  Result<std::string> r = readMaybeGzipFile(path);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, "hello");
}

}  // namespace
}  // namespace iface
