// Internal to diorama_scene: the scene file's YAML tree as the load stage hands it to the
// schema and parse stages. Not part of any library's interface.
//
// It is built once from libfyaml's events (build_tree) and then only read. A node is a
// handle (one pointer) into a Tree that owns every node's data; copying a node copies the
// handle, and nothing can change the tree through one. An alias is the anchored node itself
// (the same data), so a "billion laughs" file costs what its text does; load_scene bounds
// what walking the aliases expanded would cost.
//
// Every node keeps its mark: where its text starts (0-based line and column, the column in
// bytes from the line's start, and the byte offset), at its first property (anchor or tag)
// when it has one, at a quoted scalar's quote and a block scalar's indicator; an empty value
// (null) is marked where the next token starts. These are the places yaml-cpp gave, which
// every diagnostic the scene stages print is placed by.
//
// Tag(): "?" for an untagged plain scalar or collection, "!" for an untagged quoted or block
// scalar (it is a string whatever its text), else the resolved tag ("tag:yaml.org,2002:str").
#pragma once

#include <cstddef>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace diorama::yaml {

// All 0-based; -1 where there is no place (a node built in memory).
struct Mark {
  int pos = -1;  // bytes from the start of the text
  int line = -1;
  int column = -1;  // bytes from the start of the line
};

enum class NodeType { Undefined, Null, Scalar, Sequence, Map };

struct NodeData;
struct Item;

class Node {
 public:
  using const_iterator = std::vector<Item>::const_iterator;

  // Undefined: "no such node" (a missing member).
  Node() = default;
  explicit Node(const NodeData* data) : data_(data) {}
  // Undefined, or an empty mapping (valijson's default-constructed object); other types have
  // no meaning without a tree.
  explicit Node(NodeType type);

  NodeType Type() const;  // inline below, with the other accessors the stages call per node
  bool IsDefined() const { return data_ != nullptr; }
  bool IsNull() const { return Type() == NodeType::Null; }
  bool IsScalar() const { return Type() == NodeType::Scalar; }
  bool IsSequence() const { return Type() == NodeType::Sequence; }
  bool IsMap() const { return Type() == NodeType::Map; }
  // A scalar's decoded text; empty for every other node.
  const std::string& Scalar() const;
  const std::string& Tag() const;
  yaml::Mark Mark() const;
  // Items of a sequence or pairs of a mapping; 0 for everything else.
  std::size_t size() const;
  // A sequence's items (*it is the item) or a mapping's pairs (it->first, it->second), in
  // file order; empty for everything else.
  const_iterator begin() const;
  const_iterator end() const;
  // Item `i` of a sequence; undefined when out of range or not a sequence.
  Node operator[](std::size_t i) const;
  // The value of a mapping's first key whose scalar text is `key` (linear in the mapping's
  // size); undefined when there is none or this is not a mapping.
  Node operator[](std::string_view key) const;
  // The same node (an alias is its anchor's node).
  bool is(const Node& other) const { return data_ == other.data_; }
  void reset(const Node& other) { data_ = other.data_; }

 private:
  const NodeData* data_ = nullptr;
};

// A sequence item is the Node itself; a mapping pair is first (the key) and second.
struct Item : Node {
  Node first;
  Node second;
};

struct NodeData {
  NodeType type = NodeType::Null;
  std::string text;  // a scalar's value
  std::string tag = "?";
  Mark mark;
  std::vector<Item> items;
};

// The accessors every stage calls for every node, inline: a 100,000-entity scene has millions.
inline NodeType Node::Type() const { return data_ ? data_->type : NodeType::Undefined; }
inline std::size_t Node::size() const { return data_ ? data_->items.size() : 0; }
inline const std::string& Node::Scalar() const {
  static const std::string kEmpty;
  return data_ && data_->type == NodeType::Scalar ? data_->text : kEmpty;
}

// Owns every node. Node handles into it stay valid as long as it lives.
class Tree {
 public:
  Tree() = default;
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;

  NodeData& add(NodeType type) { return nodes_.emplace_back(NodeData{type, {}, "?", {}, {}}); }
  Node root;

 private:
  std::deque<NodeData> nodes_;  // a deque: adding never moves a node
};

// Why build_tree produced no tree: the reason, and where (a mark, when libfyaml gave one).
struct BuildFailure {
  enum class Kind { Syntax, Documents, Empty, Cycle, TooManyAliasValues } kind = Kind::Syntax;
  Mark at;
};

// Parses `text` (one YAML 1.2 document) with libfyaml into a tree. Aliases add, for each,
// their anchor's whole size to a count that may not pass `max_alias_values`; an alias to a
// collection still open is a cycle. Fails on any syntax error, on a stream of no or several
// documents, on a cycle and on too many alias values; the caller explains those (libfyaml's
// own messages are not kept). `text` must outlive the call only.
std::optional<std::shared_ptr<const Tree>> build_tree(std::string_view text, std::size_t max_alias_values,
                                                      BuildFailure& failure);

// A compact, deterministic rendering of a node and everything under it (tests compare trees
// with it): flow style, scalars in double quotes with their tag when it is not "?".
std::string dump(const Node& node);

}  // namespace diorama::yaml
