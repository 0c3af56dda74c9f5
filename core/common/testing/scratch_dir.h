#pragma once
// A fresh folder for one test's files, removed with everything in it when the test is done.
// mkdtemp gives every instance its own folder, so tests run in parallel cannot collide.
#include <gtest/gtest.h>
#include <stdlib.h>  // mkdtemp (POSIX)

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace sonarfleet::testing_support {

class ScratchDir {
 public:
  // Creates <::testing::TempDir()>/<prefix>XXXXXX. On failure it records a test failure and
  // path() is empty.
  explicit ScratchDir(const std::string& prefix) {
    std::string pattern = ::testing::TempDir();
    if (!pattern.empty() && pattern.back() != '/') pattern += '/';
    pattern += prefix + "XXXXXX";
    std::string made = pattern;  // mkdtemp fills in the Xs, even when it then fails
    if (::mkdtemp(made.data()) == nullptr) {
      ADD_FAILURE() << "mkdtemp failed for " << pattern;
      return;
    }
    path_ = made;
  }
  ~ScratchDir() {
    std::error_code ec;  // a destructor must not throw; a leftover temp folder is harmless
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::string& path() const { return path_; }

  // The full path of `name` (which may hold subfolders) inside the folder.
  std::string Path(const std::string& name) const { return (std::filesystem::path(path_) / name).string(); }

  // Writes `bytes` exactly (binary mode) to Path(name) and returns that path; records a test
  // failure if the file cannot be written.
  std::string Write(const std::string& name, const std::string& bytes) const {
    const std::string p = Path(name);
    if (path_.empty()) {
      ADD_FAILURE() << "no scratch folder to write " << name << " into";
      return p;
    }
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) ADD_FAILURE() << "cannot write " << p;
    return p;
  }

 private:
  std::string path_;
};

}  // namespace sonarfleet::testing_support
