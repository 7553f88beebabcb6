// A value or the error that prevented it: the one shape in which the three programs return a
// single failure without exceptions (the atomic write, the file reader, the player, the diff
// tool). Each names its own error type (play::PlayError, diff::DiffError, ReadFileFailure, or
// a sentence). The compiler's stages add to a Diagnostics list instead, since one compile
// reports every problem it finds.
#pragma once

#include <utility>
#include <variant>

namespace diorama {

template <class T, class E>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}
  Result(E error) : v_(std::in_place_index<1>, std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  // Only on success (ok()); std::get throws std::bad_variant_access otherwise.
  T& value() { return std::get<0>(v_); }
  const T& value() const { return std::get<0>(v_); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // Only on failure (!ok()).
  const E& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, E> v_;
};

// The value of a Result that has nothing to return but success.
struct Ok {};

}  // namespace diorama
