#pragma once
/// @file
/// A vector with compile-time capacity and no heap, for cycle records.

#include <array>
#include <cstddef>

namespace locoman {

template <typename T, std::size_t Capacity>
class FixedVector {
 public:
  static constexpr std::size_t kCapacity = Capacity;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == Capacity; }
  static constexpr std::size_t capacity() { return Capacity; }
  void clear() { size_ = 0; }
  /// Shrinks, or grows with value-initialised items; clamps to the capacity.
  void resize(std::size_t n) {
    if (n > Capacity) n = Capacity;
    for (std::size_t i = size_; i < n; ++i) items_[i] = T{};
    size_ = n;
  }

  /// Appends; returns false (and drops the item) when full.
  bool push_back(const T& item) {
    if (size_ == Capacity) return false;
    items_[size_++] = item;
    return true;
  }

  T& operator[](std::size_t i) { return items_[i]; }
  const T& operator[](std::size_t i) const { return items_[i]; }
  T* begin() { return items_.data(); }
  T* end() { return items_.data() + size_; }
  const T* begin() const { return items_.data(); }
  const T* end() const { return items_.data() + size_; }

 private:
  std::array<T, Capacity> items_{};
  std::size_t size_ = 0;
};

}  // namespace locoman
