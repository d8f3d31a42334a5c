#pragma once
// A list of at most N values stored in place: the solvers' results (at most
// four IK branches) without a heap allocation on the success path.

#include <array>
#include <cstddef>
#include <stdexcept>
#include <utility>

namespace armstack::kinematics {

template <class T, std::size_t N>
class FixedList {
 public:
  using value_type = T;
  using iterator = T*;
  using const_iterator = const T*;

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return N; }

  // Throws std::length_error when full (a programming error: the solvers
  // never return more than N).
  void push_back(T value) {
    if (size_ == N) throw std::length_error("FixedList: full");
    items_[size_++] = std::move(value);
  }
  void clear() noexcept { size_ = 0; }

  T& operator[](std::size_t i) noexcept { return items_[i]; }
  const T& operator[](std::size_t i) const noexcept { return items_[i]; }
  T& front() noexcept { return items_[0]; }
  const T& front() const noexcept { return items_[0]; }
  T& back() noexcept { return items_[size_ - 1]; }
  const T& back() const noexcept { return items_[size_ - 1]; }
  iterator begin() noexcept { return items_.data(); }
  iterator end() noexcept { return items_.data() + size_; }
  const_iterator begin() const noexcept { return items_.data(); }
  const_iterator end() const noexcept { return items_.data() + size_; }

 private:
  std::array<T, N> items_{};
  std::size_t size_ = 0;
};

}  // namespace armstack::kinematics
