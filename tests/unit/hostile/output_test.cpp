// Safe output (docs/reliability.md): the temporary file is created exclusively (a planted
// symbolic link is never followed), a non-regular file at the output path is never replaced, and
// a file this process has read is never replaced by its output.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "iface/base/file_io.h"
#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(HostileOutput, PlantedSymlinkAtTheOldTemporaryNameIsNotFollowed) {
  std::string dir = test::tempDir("hostile_symlink");
  test::writeText(dir + "/victim.txt", "precious\n");
  // The name the writer used to open without O_EXCL: OUT.tmp.
  fs::create_symlink(dir + "/victim.txt", dir + "/out.wrl.tmp");
  EXPECT_TRUE(writeFile(dir + "/out.wrl", "new contents\n").ok());
  EXPECT_EQ(test::readText(dir + "/victim.txt"), "precious\n");
  EXPECT_EQ(test::readText(dir + "/out.wrl"), "new contents\n");
  EXPECT_TRUE(fs::is_symlink(dir + "/out.wrl.tmp"));  // left alone
  // No temporary file is left behind: the directory holds the victim, the link and the output.
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 3u);
}

TEST(HostileOutput, NonRegularFilesAreNeverReplaced) {
  std::string dir = test::tempDir("hostile_special");
  std::string fifo = dir + "/pipe";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(writeFile(fifo, "data").error(), HasSubstr("it exists and is not a regular file"));
  struct stat st {};
  ASSERT_EQ(lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));  // still the FIFO (rename() used to replace it)
  // Through a symbolic link to it as well.
  fs::create_symlink(fifo, dir + "/link");
  EXPECT_THAT(writeFile(dir + "/link", "data").error(), HasSubstr("not a regular file"));
  fs::create_directory(dir + "/sub");
  EXPECT_THAT(writeFile(dir + "/sub", "data").error(), HasSubstr("not a regular file"));
  EXPECT_TRUE(fs::is_directory(dir + "/sub"));
}

TEST(HostileOutput, AFileThatWasReadIsNotReplaced) {
  std::string dir = test::tempDir("hostile_same");
  test::writeText(dir + "/in.wrl", "#VRML V2.0 utf8\n");
  ASSERT_TRUE(readFile(dir + "/in.wrl").ok());
  EXPECT_THAT(writeFile(dir + "/in.wrl", "replaced").error(), HasSubstr("it is also an input of this command"));
  EXPECT_EQ(test::readText(dir + "/in.wrl"), "#VRML V2.0 utf8\n");
  // Through a hard link, the same file by another name.
  fs::create_hard_link(dir + "/in.wrl", dir + "/alias.wrl");
  EXPECT_THAT(writeFile(dir + "/alias.wrl", "replaced").error(), HasSubstr("also an input"));
}

TEST(HostileOutput, NewFilesGetTheUsualModeAndReplacedFilesKeepTheirs) {
  std::string dir = test::tempDir("hostile_mode");
  mode_t mask = umask(022);
  EXPECT_TRUE(writeFile(dir + "/new.txt", "x").ok());
  struct stat st {};
  ASSERT_EQ(stat((dir + "/new.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);  // 0666 less the umask 022 (mkstemp alone gives 0600)
  ASSERT_EQ(chmod((dir + "/new.txt").c_str(), 0640), 0);
  EXPECT_TRUE(writeFile(dir + "/new.txt", "y").ok());
  ASSERT_EQ(stat((dir + "/new.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  umask(mask);
}

}  // namespace
}  // namespace iface
