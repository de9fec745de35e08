// src/rt/ring_buffer.hpp — single-producer single-consumer queue of fixed
// capacity, storage allocated once at construction: push and pop are
// wait-free, noexcept and never allocate (the periodic thread pushes, the
// log writer pops). push returns false when full (the caller counts it).
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>

namespace dcservo::rt {

template <typename T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity) : capacity_(capacity + 1), slots_(std::make_unique<T[]>(capacity + 1)) {}

  bool push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = (head + 1) % capacity_;
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[head] = value;
    head_.store(next, std::memory_order_release);
    return true;
  }
  bool pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail];
    tail_.store((tail + 1) % capacity_, std::memory_order_release);
    return true;
  }

 private:
  std::size_t capacity_;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace dcservo::rt
