// A fresh directory under $TMPDIR (or /tmp), removed with everything in it on destruction.
#ifndef UAVCR_TESTS_SUPPORT_TEMP_DIR_H_
#define UAVCR_TESTS_SUPPORT_TEMP_DIR_H_

#include <filesystem>
#include <string>

namespace uavcr::test_support {

class ScopedTempDir {
 public:
  // Aborts the test binary (std::runtime_error) when no directory can be made.
  explicit ScopedTempDir(const std::string& prefix = "uavcr-test");
  ~ScopedTempDir();
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_TEMP_DIR_H_
