#include "compiler/scene/yaml_valijson_adapter.h"

namespace diorama::yaml_valijson {

Kind kind_of(const yaml::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return Kind::Null;
  if (n.IsMap()) return Kind::Map;
  if (n.IsSequence()) return Kind::Sequence;
  const std::string& tag = n.Tag();
  if (tag == "!" || tag == "tag:yaml.org,2002:str") return Kind::String;
  const std::string& s = n.Scalar();
  if (bool_value(s)) return Kind::Bool;
  if (is_integer_text(s)) return Kind::Integer;
  if (number_value(s)) return Kind::Float;
  return Kind::String;
}

bool SceneFrozenValue::equalTo(const valijson::adapters::Adapter& other, bool strict) const {
  return SceneAdapter(node_).equalTo(other, strict);
}

SceneArrayIterator SceneArray::begin() const { return SceneArrayIterator(node_, 0); }
SceneArrayIterator SceneArray::end() const { return SceneArrayIterator(node_, node_.size()); }
SceneObjectIterator SceneObject::begin() const { return SceneObjectIterator(node_.begin()); }
SceneObjectIterator SceneObject::end() const { return SceneObjectIterator(node_.end()); }
SceneObjectIterator SceneObject::find(const std::string& name) const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.Scalar() == name) return SceneObjectIterator(it);
  }
  return end();
}

}  // namespace diorama::yaml_valijson
