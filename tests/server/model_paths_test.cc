// Admin paths stay under the model root.
#include "server/model_paths.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/temp_dir.h"

namespace uavcr::server {
namespace {

namespace fs = std::filesystem;

class ModelPathsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.path() / "models";
    fs::create_directories(root_ / "dgn" / "1");
    fs::create_directories(dir_.path() / "outside" / "dgn" / "1");
    fs::create_directories(dir_.path() / "models-evil" / "x");
  }
  test_support::ScopedTempDir dir_;
  fs::path root_;
};

TEST_F(ModelPathsTest, ResolvesAVersionDirectoryUnderTheRoot) {
  const auto p = ResolveUnderRoot(root_, "dgn/1");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(*p, fs::canonical(root_ / "dgn" / "1"));
  EXPECT_TRUE(ResolveUnderRoot(root_, "./dgn/1/").ok());
}

TEST_F(ModelPathsTest, RefusesAbsolutePathsAndDotDot) {
  EXPECT_EQ(ResolveUnderRoot(root_, (root_ / "dgn/1").string()).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ResolveUnderRoot(root_, "/etc").status().code(), absl::StatusCode::kInvalidArgument);
  const auto up = ResolveUnderRoot(root_, "../outside/dgn/1");
  EXPECT_EQ(up.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(up.status().message().find(".."), absl::string_view::npos);
  EXPECT_EQ(ResolveUnderRoot(root_, "dgn/../dgn/1").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ResolveUnderRoot(root_, "").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(ModelPathsTest, RefusesSymlinksThatLeaveTheRoot) {
  fs::create_directory_symlink(dir_.path() / "outside", root_ / "escape");
  fs::create_directory_symlink(dir_.path() / "models-evil", root_ / "prefix-trick");
  const auto p = ResolveUnderRoot(root_, "escape/dgn/1");
  EXPECT_EQ(p.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(p.status().message().find("outside the model root"), absl::string_view::npos);
  EXPECT_EQ(ResolveUnderRoot(root_, "prefix-trick/x").status().code(),
            absl::StatusCode::kPermissionDenied);
  // A symlink that stays inside is fine.
  fs::create_directory_symlink(root_ / "dgn", root_ / "alias");
  EXPECT_TRUE(ResolveUnderRoot(root_, "alias/1").ok());
}

TEST_F(ModelPathsTest, MissingDirectoriesAreNotFound) {
  EXPECT_EQ(ResolveUnderRoot(root_, "dgn/2").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace uavcr::server
