#pragma once
// Checked reads of JSON that sarbench wrote and a user may have edited (reports, journals): a missing or
// mistyped field is an InputError naming the file and the field's path ("r.json: runs[3].metrics: expected
// an object"), never nlohmann's type_error or the undefined behaviour of a const operator[] on a missing key.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "sarbench/core/error.hpp"

namespace sarbench::eval::detail {

class Field {
 public:
  Field(const nlohmann::json& j, std::string file, std::string path = "")
      : j_(&j), file_(std::move(file)), path_(std::move(path)) {}

  const nlohmann::json& json() const { return *j_; }
  const std::string& path() const { return path_; }

  bool has(const char* key) const { return j_->is_object() && j_->contains(key); }
  /// A required member (this must be an object).
  Field operator[](const char* key) const {
    object();
    const auto it = j_->find(key);
    if (it == j_->end()) Field(*j_, file_, join(key)).fail("missing");
    return Field(*it, file_, join(key));
  }
  /// The elements of an array.
  std::vector<Field> elements() const {
    array();
    std::vector<Field> out;
    out.reserve(j_->size());
    for (std::size_t i = 0; i < j_->size(); ++i)
      out.emplace_back((*j_)[i], file_, path_ + "[" + std::to_string(i) + "]");
    return out;
  }

  const Field& object() const {
    if (!j_->is_object()) fail("expected an object");
    return *this;
  }
  const Field& array() const {
    if (!j_->is_array()) fail("expected an array");
    return *this;
  }
  const Field& string() const {
    if (!j_->is_string()) fail("expected a string");
    return *this;
  }
  const Field& boolean() const {
    if (!j_->is_boolean()) fail("expected true or false");
    return *this;
  }
  const Field& number() const {
    if (!j_->is_number()) fail("expected a number");
    return *this;
  }
  /// A non-negative integer.
  const Field& count() const {
    if (!j_->is_number_unsigned() && !(j_->is_number_integer() && j_->get<std::int64_t>() >= 0))
      fail("expected a non-negative integer");
    return *this;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, (path_.empty() ? std::string("(root)") : path_) + ": " + what);
  }

 private:
  std::string join(const char* key) const { return path_.empty() ? std::string(key) : path_ + "." + key; }

  const nlohmann::json* j_;
  std::string file_, path_;
};

}  // namespace sarbench::eval::detail
