// Output files and directories of the offline tools. A file is written under a temporary name in
// its directory and renamed into place once it is complete, so a reader never sees a half-written
// file and a failed write never leaves one that looks complete. Every failure (a full disk, a
// directory in the way, no permission) throws WriteError naming the path and the reason.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dexelmill::analysis {

class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One output file. write() may be called many times; commit() flushes, closes and renames it into
// place. Destroyed without commit() (an exception on the way), it removes the temporary file and
// leaves whatever was at the path before.
class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  void write(std::string_view text);
  void commit();
  const std::string& path() const noexcept { return path_; }

 private:
  [[noreturn]] void fail(const char* what, int error);
  std::string path_;
  std::string temporary_;
  std::FILE* file_ = nullptr;
};

// Creates a directory and its parents where missing; WriteError with the reason otherwise.
void make_directories(const std::string& dir);

// Writes a whole file at once (see OutputFile).
void write_file(const std::string& path, std::string_view content);

// An output directory that one process writes at a time: created when missing, and locked (an
// advisory lock on DIR/.dexelmill.lock) for as long as the object lives. A second process that
// asks for the same directory gets a WriteError naming the one that holds it, instead of mixing
// its files with the other's.
class OutputDir {
 public:
  explicit OutputDir(std::string dir);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  const std::string& dir() const noexcept { return dir_; }
  std::string operator/(std::string_view name) const { return dir_ + "/" + std::string(name); }

 private:
  std::string dir_;
  int lock_fd_ = -1;
};

}  // namespace dexelmill::analysis

namespace dexelmill::analysis {

// The output fields (dexelmill/output_fields.hpp) as docs/outputs.md's Markdown table: name, unit,
// type, where each appears (Python, timeseries.csv, FMU, HAL), meaning.
std::string outputs_markdown();
// The HAL component's output pins that carry a field, as dexelmill.comp declares them:
// pin out TYPE NAME "MEANING (UNIT)"; one per line, in the tables' order.
std::string hal_pin_declarations();

}  // namespace dexelmill::analysis
