#include "dexelmill/analysis/output.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dexelmill::analysis {

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  const auto slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path_.substr(0, slash);
  const std::string name = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  if (name.empty()) throw WriteError(fmt::format("cannot write {}: not a file name", path_));
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw WriteError(fmt::format("cannot write {}: a directory of that name is in the way", path_));
  }
  temporary_ = fmt::format("{}/.{}.{}.tmp", dir, name, static_cast<long>(::getpid()));
  file_ = std::fopen(temporary_.c_str(), "wb");
  if (file_ == nullptr) fail("cannot create", errno);
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::remove(temporary_.c_str());
  }
}

void OutputFile::fail(const char* what, int error) {
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  std::remove(temporary_.c_str());
  throw WriteError(fmt::format("{} {}: {}", what, path_, std::strerror(error)));
}

void OutputFile::write(std::string_view text) {
  if (file_ == nullptr) throw WriteError(fmt::format("cannot write {}: already closed", path_));
  if (!text.empty() && std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    fail("cannot write", errno);
  }
}

void OutputFile::commit() {
  if (file_ == nullptr) throw WriteError(fmt::format("cannot write {}: already closed", path_));
  if (std::fflush(file_) != 0) fail("cannot write", errno);
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) {
    const int e = errno;
    std::remove(temporary_.c_str());
    throw WriteError(fmt::format("cannot write {}: {}", path_, std::strerror(e)));
  }
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(temporary_.c_str());
    throw WriteError(fmt::format("cannot write {}: {}", path_, std::strerror(e)));
  }
}

void write_file(const std::string& path, std::string_view content) {
  OutputFile f(path);
  f.write(content);
  f.commit();
}

void make_directories(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw WriteError(fmt::format("cannot create the directory {}: {}", dir, ec.message()));
  if (!std::filesystem::is_directory(dir, ec)) {
    throw WriteError(fmt::format("cannot use {} as a directory: a file of that name is in the way", dir));
  }
}

OutputDir::OutputDir(std::string dir) : dir_(dir.empty() ? std::string(".") : std::move(dir)) {
  make_directories(dir_);
  const std::string lock = dir_ + "/.dexelmill.lock";
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw WriteError(fmt::format("cannot write to the output directory {}: {}", dir_, std::strerror(errno)));
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    char holder[32] = {};
    const ssize_t n = ::pread(lock_fd_, holder, sizeof holder - 1, 0);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw WriteError(fmt::format(
        "the output directory {} is in use by another dexelmill (pid {}): wait for it or choose "
        "another --out", dir_, n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "?"));
  }
  const std::string pid = std::to_string(static_cast<long>(::getpid()));
  if (::ftruncate(lock_fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(lock_fd_, pid.data(), pid.size(), 0);
  }
}

OutputDir::~OutputDir() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

}  // namespace dexelmill::analysis
