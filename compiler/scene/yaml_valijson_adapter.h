// Internal to diorama_scene, for scene_schema.cpp: the valijson adapter the scene tree is
// validated through. Not part of any library's interface.
//
// valijson's own yaml-cpp adapter (the scene was once a yaml-cpp tree) types every scalar as a string (so `type: string` accepts a
// mapping, and an enum compared with a mapping aborts). This one types nodes by kind_of():
// quoted (or !!str-tagged) scalars are strings; plain ones are null, a boolean, an integer, a
// decimal number (.inf and .nan included; parse_scene turns those into E0108) or else a
// string, by the rules of yaml_scalar.h that parse_scene reads values with.
//
// Every mapping key in the tree must be a scalar (check_schema's prewalk refuses the others
// before validating): a member's name is its key's Scalar().
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <valijson/internal/adapter.hpp>
#include <valijson/internal/basic_adapter.hpp>
#include <valijson/internal/frozen_value.hpp>
#include "compiler/scene/scene_tree.h"
#include "compiler/scene/yaml_scalar.h"

namespace diorama::yaml_valijson {

enum class Kind { Null, Bool, Integer, Float, String, Map, Sequence };

// What `n` is to the schema; an undefined node is Null.
Kind kind_of(const yaml::Node& n);

class SceneAdapter;
class SceneArrayIterator;
class SceneObjectIterator;
using SceneObjectMember = std::pair<std::string, SceneAdapter>;

// valijson steps array iterators backwards (uniqueItems): an array is iterated by index into
// its node's items.
class SceneArray {
 public:
  using const_iterator = SceneArrayIterator;
  using iterator = SceneArrayIterator;
  SceneArray() = default;
  explicit SceneArray(const yaml::Node& node) : node_(node) {}
  SceneArrayIterator begin() const;
  SceneArrayIterator end() const;
  std::size_t size() const { return node_.size(); }

 private:
  yaml::Node node_;
};

class SceneObject {
 public:
  using const_iterator = SceneObjectIterator;
  using iterator = SceneObjectIterator;
  SceneObject() : node_(yaml::NodeType::Map) {}
  explicit SceneObject(const yaml::Node& node) : node_(node) {}
  SceneObjectIterator begin() const;
  SceneObjectIterator end() const;
  SceneObjectIterator find(const std::string& name) const;
  std::size_t size() const { return node_.size(); }

 private:
  yaml::Node node_;
};

// Frozen values are the schema's own (enum and const values): the schema's tree outlives the
// valijson::Schema that holds them (check_schema), and no tree changes, so a handle is enough.
class SceneFrozenValue : public valijson::adapters::FrozenValue {
 public:
  explicit SceneFrozenValue(const yaml::Node& node) : node_(node) {}
  FrozenValue* clone() const override { return new SceneFrozenValue(node_); }
  bool equalTo(const valijson::adapters::Adapter& other, bool strict) const override;

 private:
  yaml::Node node_;
};

class SceneValue {
 public:
  SceneValue() : node_(yaml::NodeType::Map) {}
  explicit SceneValue(const yaml::Node& node) : node_(node), kind_(kind_of(node)) {}

  valijson::adapters::FrozenValue* freeze() const { return new SceneFrozenValue(node_); }
  // The getters report, by their result, whether the value is of the kind asked for.
  std::optional<SceneArray> getArrayOptional() const {
    return kind_ == Kind::Sequence ? std::make_optional(SceneArray(node_)) : std::nullopt;
  }
  bool getArraySize(std::size_t& out) const { return kind_ == Kind::Sequence && (out = node_.size(), true); }
  bool getBool(bool& out) const {
    const std::optional<bool> v = kind_ == Kind::Bool ? bool_value(node_.Scalar()) : std::nullopt;
    return v && (out = *v, true);
  }
  bool getDouble(double& out) const {
    const std::optional<double> v = isNumber() ? number_value(node_.Scalar()) : std::nullopt;
    return v && (out = *v, true);
  }
  bool getInteger(int64_t& out) const {
    if (kind_ != Kind::Integer) return false;
    std::string_view s = node_.Scalar();
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && end == s.data() + s.size();
  }
  std::optional<SceneObject> getObjectOptional() const {
    return kind_ == Kind::Map ? std::make_optional(SceneObject(node_)) : std::nullopt;
  }
  bool getObjectSize(std::size_t& out) const { return kind_ == Kind::Map && (out = node_.size(), true); }
  bool getString(std::string& out) const { return kind_ == Kind::String && (out = node_.Scalar(), true); }
  static bool hasStrictTypes() { return true; }
  bool isArray() const { return kind_ == Kind::Sequence; }
  bool isBool() const { return kind_ == Kind::Bool; }
  bool isDouble() const { return kind_ == Kind::Float; }
  bool isInteger() const { return kind_ == Kind::Integer; }
  bool isNull() const { return kind_ == Kind::Null; }
  bool isNumber() const { return kind_ == Kind::Integer || kind_ == Kind::Float; }
  bool isObject() const { return kind_ == Kind::Map; }
  bool isString() const { return kind_ == Kind::String; }

 private:
  yaml::Node node_;
  Kind kind_ = Kind::Map;
};

class SceneAdapter : public valijson::adapters::BasicAdapter<SceneAdapter, SceneArray, SceneObjectMember,
                                                                SceneObject, SceneValue> {
 public:
  SceneAdapter() = default;
  explicit SceneAdapter(const yaml::Node& node) : BasicAdapter(SceneValue(node)) {}
};

class SceneArrayIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = SceneAdapter;
  using difference_type = std::ptrdiff_t;
  using pointer = SceneAdapter*;
  using reference = SceneAdapter&;
  SceneArrayIterator(yaml::Node node, std::size_t index) : node_(node), index_(index) {}
  SceneAdapter operator*() const { return SceneAdapter(node_[index_]); }
  valijson::adapters::DerefProxy<SceneAdapter> operator->() const {
    return valijson::adapters::DerefProxy<SceneAdapter>(**this);
  }
  bool operator==(const SceneArrayIterator& o) const { return index_ == o.index_; }
  bool operator!=(const SceneArrayIterator& o) const { return index_ != o.index_; }
  SceneArrayIterator& operator++() { return ++index_, *this; }
  SceneArrayIterator operator++(int) { return {node_, index_++}; }
  SceneArrayIterator& operator--() { return --index_, *this; }
  void advance(std::ptrdiff_t n) { index_ = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(index_) + n); }

 private:
  yaml::Node node_;
  std::size_t index_;
};

class SceneObjectIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = SceneObjectMember;
  using difference_type = std::ptrdiff_t;
  using pointer = SceneObjectMember*;
  using reference = SceneObjectMember&;
  explicit SceneObjectIterator(yaml::Node::const_iterator it) : it_(it) {}
  // Keys are checked to be scalars before validation, so Scalar() is the whole key.
  SceneObjectMember operator*() const {
    return {it_->first.Scalar(), SceneAdapter(it_->second)};
  }
  valijson::adapters::DerefProxy<SceneObjectMember> operator->() const {
    return valijson::adapters::DerefProxy<SceneObjectMember>(**this);
  }
  bool operator==(const SceneObjectIterator& o) const { return it_ == o.it_; }
  bool operator!=(const SceneObjectIterator& o) const { return !(it_ == o.it_); }
  SceneObjectIterator& operator++() { return ++it_, *this; }
  SceneObjectIterator operator++(int) { return SceneObjectIterator(it_++); }

 private:
  yaml::Node::const_iterator it_;
};

}  // namespace diorama::yaml_valijson

template <>
struct valijson::adapters::AdapterTraits<diorama::yaml_valijson::SceneAdapter> {
  using DocumentType = diorama::yaml::Node;
  static std::string adapterName() { return "DioramaSceneAdapter"; }
};
