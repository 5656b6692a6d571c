// Byte buffers for the simulator's state (Simulator::save_state / load_state): raw copies of
// trivially copyable values and of vectors within the capacity their owner reserved at set-up.
// No allocation, no exceptions: a buffer that is too small or a size beyond the capacity makes
// the writer or reader fail, and it stays failed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace dexelmill {

class StateWriter {
 public:
  StateWriter(void* buffer, std::size_t capacity) noexcept
      : p_(static_cast<std::uint8_t*>(buffer)), capacity_(capacity) {}
  template <class T>
  void value(const T& v) noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof(T));
  }
  // The vector's size, then its elements.
  template <class T>
  void vector(const std::vector<T>& v) noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    value(static_cast<std::uint64_t>(v.size()));
    bytes(v.data(), v.size() * sizeof(T));
  }
  bool ok() const noexcept { return ok_; }
  std::size_t size() const noexcept { return n_; }

 private:
  void bytes(const void* src, std::size_t k) noexcept {
    if (!ok_ || k > capacity_ - n_) {
      ok_ = false;
      return;
    }
    if (k > 0) std::memcpy(p_ + n_, src, k);
    n_ += k;
  }
  std::uint8_t* p_;
  std::size_t capacity_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

class StateReader {
 public:
  StateReader(const void* buffer, std::size_t size) noexcept
      : p_(static_cast<const std::uint8_t*>(buffer)), size_(size) {}
  template <class T>
  void value(T& v) noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof(T));
  }
  // Into a vector whose capacity was reserved at set-up: a size beyond it fails (no allocation).
  template <class T>
  void vector(std::vector<T>& v) noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    std::uint64_t n = 0;
    value(n);
    if (!ok_ || n > v.capacity() || n * sizeof(T) > size_ - n_) {
      ok_ = false;
      return;
    }
    v.resize(static_cast<std::size_t>(n));  // within the capacity
    bytes(v.data(), v.size() * sizeof(T));
  }
  bool ok() const noexcept { return ok_; }
  std::size_t size() const noexcept { return n_; }

 private:
  void bytes(void* dst, std::size_t k) noexcept {
    if (!ok_ || k > size_ - n_) {
      ok_ = false;
      return;
    }
    if (k > 0) std::memcpy(dst, p_ + n_, k);
    n_ += k;
  }
  const std::uint8_t* p_;
  std::size_t size_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

}  // namespace dexelmill
