// Structure-of-arrays views and owning, aligned buffers.
//
// gimbal's batch calls take spans of the caller's memory. A rotation matrix batch is 9 planes,
// one per entry, row-major: planes[3*row + col][i] is entry (row, col) of the i-th matrix.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <new>
#include <span>
#include <stdexcept>
#include <utility>

namespace gimbal {

// The element types of every batch call.
template <class T>
concept real = std::same_as<T, float> || std::same_as<T, double>;

template <class T>
using matrix_planes = std::array<std::span<T>, 9>;

// Index of entry (row, col) in matrix_planes and in the row-major std::array<T, 9> matrices.
constexpr std::size_t entry(std::size_t row, std::size_t col) noexcept { return 3 * row + col; }

// `Planes` planes of `size()` elements each, every plane 64-byte aligned (so the kernels can use
// aligned and streaming stores) and padded to a whole number of cache lines. Movable, not copyable.
// Elements are not initialised.
template <class T, std::size_t Planes>
class soa_buffer {
 public:
  static constexpr std::size_t alignment = 64;

  soa_buffer() = default;
  explicit soa_buffer(std::size_t n) {
    if (n == 0) return;
    // The largest n whose padded planes still fit in a size_t of bytes (with room for padding).
    constexpr std::size_t max_elements = (static_cast<std::size_t>(-1) / Planes - 2 * page) / sizeof(T);
    if (n > max_elements) throw std::length_error("gimbal::soa_buffer: size too large");
    stride_ = padded(n);
    data_ = static_cast<T*>(::operator new(stride_ * Planes * sizeof(T), std::align_val_t{alignment}));
    size_ = n;
  }
  soa_buffer(soa_buffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)),
        size_(std::exchange(other.size_, 0)),
        stride_(std::exchange(other.stride_, 0)) {}
  soa_buffer& operator=(soa_buffer&& other) noexcept {
    if (this != &other) {
      release();
      data_ = std::exchange(other.data_, nullptr);
      size_ = std::exchange(other.size_, 0);
      stride_ = std::exchange(other.stride_, 0);
    }
    return *this;
  }
  soa_buffer(const soa_buffer&) = delete;
  soa_buffer& operator=(const soa_buffer&) = delete;
  ~soa_buffer() { release(); }

  std::size_t size() const noexcept { return size_; }
  static constexpr std::size_t plane_count() noexcept { return Planes; }

  std::span<T> operator[](std::size_t plane) noexcept { return {data_ ? data_ + plane * stride_ : data_, size_}; }
  std::span<const T> operator[](std::size_t plane) const noexcept {
    return {data_ ? data_ + plane * stride_ : data_, size_};
  }

  // All planes as spans, e.g. to pass a soa_buffer<float, 9> as matrix_planes<float>.
  std::array<std::span<T>, Planes> planes() noexcept { return make<T>(*this); }
  std::array<std::span<const T>, Planes> planes() const noexcept { return make<const T>(*this); }

 private:
  static constexpr std::size_t page = 4096;
  // Planes are a whole number of cache lines apart, and no two of them a multiple of 4 KiB apart:
  // those would alias in the L1 cache and in the store buffer's 4K-aliasing check. The smallest
  // such stride from the rounded-up size: at most a few lines more.
  static constexpr std::size_t padded(std::size_t n) noexcept {
    std::size_t bytes = (n * sizeof(T) + alignment - 1) / alignment * alignment;
    for (;;) {
      bool aliases = false;
      for (std::size_t j = 1; j < Planes; ++j) aliases = aliases || (j * bytes) % page == 0;
      if (!aliases) return bytes / sizeof(T);
      bytes += alignment;
    }
  }
  template <class U, class Self>
  static std::array<std::span<U>, Planes> make(Self& self) noexcept {
    std::array<std::span<U>, Planes> out;
    for (std::size_t p = 0; p < Planes; ++p) out[p] = self[p];
    return out;
  }
  void release() noexcept {
    if (data_) ::operator delete(data_, std::align_val_t{alignment});
    data_ = nullptr;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t stride_ = 0;
};

// Nine planes: a batch of rotation matrices (see matrix_planes).
template <class T>
using matrix_buffer = soa_buffer<T, 9>;
// Three planes: a batch of angle triples (a, b, c) or of points (x, y, z).
template <class T>
using vec3_buffer = soa_buffer<T, 3>;

}  // namespace gimbal
