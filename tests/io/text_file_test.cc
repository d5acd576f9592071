#include "io/text_file.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/temp_dir.h"

namespace uavcr::io {
namespace {

TEST(TextFileTest, WriteTextFilesCreatesTheDirectoryAndEveryFile) {
  test_support::ScopedTempDir dir("uavcr-text-file");
  const std::string out = (dir.path() / "a" / "b").string();
  ASSERT_TRUE(WriteTextFiles(out, {{"one.txt", "1\n"}, {"two.txt", "two"}}).ok());
  EXPECT_EQ(ReadTextFile(out + "/one.txt").value_or(""), "1\n");
  EXPECT_EQ(ReadTextFile(out + "/two.txt").value_or(""), "two");
}

TEST(TextFileTest, WriteTextFilesNamesTheDirectoryItCannotCreate) {
  test_support::ScopedTempDir dir("uavcr-text-file");
  const std::string file = (dir.path() / "plain").string();
  ASSERT_TRUE(WriteTextFile(file, "x").ok());
  const absl::Status s = WriteTextFiles(file + "/sub", {{"one.txt", "1"}});
  EXPECT_EQ(s.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(s.message().find("cannot create " + file + "/sub"), std::string::npos) << s;
}

}  // namespace
}  // namespace uavcr::io
