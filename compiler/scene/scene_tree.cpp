#include "compiler/scene/scene_tree.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <unordered_map>
#include <utility>

#include <libfyaml.h>

namespace diorama::yaml {
namespace {

const std::string& no_tag() {
  static const std::string kNoTag = "?";
  return kNoTag;
}

const std::vector<Item>& no_items() {
  static const std::vector<Item> kNone;
  return kNone;
}

const NodeData& empty_map() {
  static const NodeData kEmptyMap{NodeType::Map, {}, "?", {}, {}};
  return kEmptyMap;
}

}  // namespace

Node::Node(NodeType type) : data_(type == NodeType::Map ? &empty_map() : nullptr) {}

const std::string& Node::Tag() const { return data_ ? data_->tag : no_tag(); }
yaml::Mark Node::Mark() const { return data_ ? data_->mark : yaml::Mark{}; }
Node::const_iterator Node::begin() const { return data_ ? data_->items.begin() : no_items().begin(); }
Node::const_iterator Node::end() const { return data_ ? data_->items.end() : no_items().end(); }
Node Node::operator[](std::size_t i) const {
  return IsSequence() && i < data_->items.size() ? static_cast<const Node&>(data_->items[i]) : Node();
}

Node Node::operator[](std::string_view key) const {
  if (!IsMap()) return Node();
  for (const Item& item : data_->items) {
    if (item.first.IsScalar() && item.first.Scalar() == key) return item.second;
  }
  return Node();
}

namespace {

// Byte offset to 0-based line and byte column, lines ending at '\n' (as place_in_scalar and
// every other place in the scene stages counts them).
class LineTable {
 public:
  explicit LineTable(std::string_view text) {
    starts_.push_back(0);
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '\n') starts_.push_back(i + 1);
    }
  }
  Mark at(std::size_t pos) const {
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), pos);
    const auto line = static_cast<std::size_t>(it - starts_.begin()) - 1;
    return {clamp(pos), clamp(line), clamp(pos - starts_[line])};
  }

 private:
  static int clamp(std::size_t v) { return static_cast<int>(std::min<std::size_t>(v, std::numeric_limits<int>::max())); }
  std::vector<std::size_t> starts_;
};

std::size_t saturating_add(std::size_t a, std::size_t b) {
  return a > std::numeric_limits<std::size_t>::max() - b ? std::numeric_limits<std::size_t>::max() : a + b;
}

std::string token_text(fy_token* token) {
  std::size_t length = 0;
  const char* text = token ? fy_token_get_text(token, &length) : nullptr;
  return text ? std::string(text, length) : std::string();
}

// The first place a node's text takes: its anchor or tag if it has one (whichever comes
// first), else its main token. An anchor token starts past its '&'; the node starts at it.
std::optional<std::size_t> start_of(std::string_view text, fy_token* anchor, fy_token* tag, fy_token* main) {
  std::optional<std::size_t> at;
  for (fy_token* t : {anchor, tag, main}) {
    const fy_mark* m = t ? fy_token_start_mark(t) : nullptr;
    if (!m) continue;
    std::size_t pos = m->input_pos;
    if (t == anchor && pos > 0 && pos <= text.size() && text[pos - 1] == '&') --pos;
    if (!at || pos < *at) at = pos;
  }
  return at;
}

// Where the token after an empty value starts, given where the next event starts: a block
// sequence's next "-" comes before the event of the item it introduces.
std::size_t next_token(std::string_view text, std::size_t event_start, std::size_t floor) {
  std::size_t i = std::min(event_start, text.size());
  while (i > floor && (text[i - 1] == ' ' || text[i - 1] == '\t')) --i;
  if (i > floor && text[i - 1] == '-' && i < event_start) {
    std::size_t j = i - 1;
    while (j > 0 && (text[j - 1] == ' ' || text[j - 1] == '\t')) --j;
    if (j == 0 || text[j - 1] == '\n') return i - 1;
  }
  return event_start;
}

// Frees one event (a plain struct: a std::function per event cost an allocation each).
struct EventFree {
  fy_parser* parser;
  void operator()(fy_event* e) const { fy_parser_event_free(parser, e); }
};

bool null_text(std::string_view s) { return s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL"; }

class Builder {
 public:
  Builder(std::string_view text, std::size_t max_alias_values)
      : text_(text), lines_(text), max_alias_values_(max_alias_values), tree_(std::make_shared<Tree>()) {}

  std::optional<std::shared_ptr<const Tree>> run(BuildFailure& failure) {
    fy_diag_cfg dcfg;
    fy_diag_cfg_default(&dcfg);
    dcfg.fp = nullptr;
    dcfg.output_fn = [](fy_diag*, void*, const char*, std::size_t) {};  // reasons are the caller's to word
    dcfg.level = FYET_ERROR;
    std::unique_ptr<fy_diag, void (*)(fy_diag*)> diag(fy_diag_create(&dcfg), fy_diag_destroy);
    fy_parse_cfg cfg{};
    cfg.flags = static_cast<fy_parse_cfg_flags>(FYPCF_QUIET | FYPCF_DEFAULT_VERSION_1_2 | FYPCF_DISABLE_BUFFERING);
    cfg.diag = diag.get();
    std::unique_ptr<fy_parser, void (*)(fy_parser*)> parser(fy_parser_create(&cfg), fy_parser_destroy);
    if (!parser || !diag || fy_parser_set_string(parser.get(), text_.data(), text_.size()) != 0) {
      return fail(failure, BuildFailure::Kind::Syntax, {});
    }
    int documents = 0;
    for (;;) {
      fy_event* raw = fy_parser_parse(parser.get());
      if (!raw) break;
      const std::unique_ptr<fy_event, EventFree> event(raw, EventFree{parser.get()});
      const fy_mark* start = fy_event_start_mark(raw);
      if (start && pending_null_) {
        pending_null_->mark = lines_.at(next_token(text_, start->input_pos, last_end_));
        pending_null_ = nullptr;
      }
      switch (raw->type) {
        case FYET_DOCUMENT_START:
          if (++documents > 1) return fail(failure, BuildFailure::Kind::Documents, start);
          anchors_.clear();
          break;
        case FYET_SCALAR: {
          const fy_event_scalar_data& s = raw->scalar;
          std::string value = token_text(s.value);
          const fy_scalar_style style = s.value ? fy_token_scalar_style(s.value) : FYSS_PLAIN;
          const bool plain = style == FYSS_PLAIN || style == FYSS_ANY;
          const bool tagged = s.tag != nullptr;
          NodeData& d = tree_->add(plain && !tagged && null_text(value) ? NodeType::Null : NodeType::Scalar);
          if (tagged) d.tag = token_text(s.tag);
          else if (!plain) d.tag = "!";
          const bool empty = value.empty();
          if (d.type == NodeType::Scalar) d.text = std::move(value);
          if (s.value == nullptr || (empty && plain && !tagged && !s.anchor)) {
            pending_null_ = &d;  // marked where the next token starts, as yaml-cpp does
          } else {
            std::optional<std::size_t> at = start_of(text_, s.anchor, s.tag, s.value);
            if (at && !s.anchor && !s.tag) at = adjust_scalar_start(*at, style);
            if (at) d.mark = lines_.at(*at);
          }
          if (!add(d, 1, s.anchor)) return overflow(failure, start);
          break;
        }
        case FYET_SEQUENCE_START:
        case FYET_MAPPING_START: {
          const bool seq = raw->type == FYET_SEQUENCE_START;
          fy_token* anchor = seq ? raw->sequence_start.anchor : raw->mapping_start.anchor;
          fy_token* tag = seq ? raw->sequence_start.tag : raw->mapping_start.tag;
          NodeData& d = tree_->add(seq ? NodeType::Sequence : NodeType::Map);
          if (tag) d.tag = token_text(tag);
          const std::optional<std::size_t> at =
              start_of(text_, anchor, tag, seq ? raw->sequence_start.sequence_start : raw->mapping_start.mapping_start);
          if (at) d.mark = lines_.at(*at);
          else if (start) d.mark = lines_.at(start->input_pos);
          open_.push_back({&d, anchor ? token_text(anchor) : std::string(), 1, Node()});
          break;
        }
        case FYET_SEQUENCE_END:
        case FYET_MAPPING_END: {
          if (open_.empty()) return fail(failure, BuildFailure::Kind::Syntax, start);
          Open o = std::move(open_.back());
          open_.pop_back();
          if (!o.anchor.empty()) anchors_[o.anchor] = {o.data, o.values};
          if (!attach(*o.data, o.values)) return overflow(failure, start);
          break;
        }
        case FYET_ALIAS: {
          const std::string name = token_text(raw->alias.anchor);
          if (std::any_of(open_.begin(), open_.end(), [&](const Open& o) { return o.anchor == name; })) {
            return fail(failure, BuildFailure::Kind::Cycle, start);
          }
          const auto it = anchors_.find(name);
          if (it == anchors_.end()) return fail(failure, BuildFailure::Kind::Syntax, start);
          alias_values_ = saturating_add(alias_values_, it->second.values);
          if (alias_values_ > max_alias_values_) return fail(failure, BuildFailure::Kind::TooManyAliasValues, start);
          if (!attach(*it->second.data, it->second.values)) return overflow(failure, start);
          break;
        }
        default: break;
      }
      if (const fy_mark* end = fy_event_end_mark(raw)) last_end_ = std::max(last_end_, end->input_pos);
    }
    if (fy_parser_get_stream_error(parser.get()) || !open_.empty()) return fail(failure, BuildFailure::Kind::Syntax, {});
    if (documents == 0 || !tree_->root.IsDefined()) return fail(failure, BuildFailure::Kind::Empty, {});
    if (pending_null_) pending_null_->mark = lines_.at(text_.size());
    return std::shared_ptr<const Tree>(std::move(tree_));
  }

 private:
  struct Open {
    NodeData* data;
    std::string anchor;
    std::size_t values;  // the collection itself and everything in it, aliases expanded
    Node key;            // a mapping's key waiting for its value
  };
  struct Anchored {
    const NodeData* data;
    std::size_t values;
  };

  std::optional<std::shared_ptr<const Tree>> fail(BuildFailure& failure, BuildFailure::Kind kind, const fy_mark* at) {
    failure.kind = kind;
    failure.at = at ? lines_.at(at->input_pos) : Mark{};
    return std::nullopt;
  }
  // A second root: the stream held more than one node at the top, which libfyaml refuses
  // before this could happen; kept so that no input leaves the tree half-joined.
  std::optional<std::shared_ptr<const Tree>> overflow(BuildFailure& failure, const fy_mark* at) {
    return fail(failure, BuildFailure::Kind::Syntax, at);
  }

  // A quoted scalar's token starts past its quote, a block scalar's at its first line; the
  // node is where the quote or the indicator is.
  std::size_t adjust_scalar_start(std::size_t at, fy_scalar_style style) const {
    if ((style == FYSS_SINGLE_QUOTED || style == FYSS_DOUBLE_QUOTED) && at > 0 && at <= text_.size() &&
        (text_[at - 1] == '"' || text_[at - 1] == '\'')) {
      return at - 1;
    }
    if (style == FYSS_LITERAL || style == FYSS_FOLDED) {
      for (std::size_t i = std::min(at, text_.size()); i > last_end_; --i) {
        if (text_[i - 1] == '|' || text_[i - 1] == '>') {
          // The indicator is the first of them after the previous token.
          std::size_t first = i - 1;
          for (std::size_t j = last_end_; j < i - 1; ++j) {
            if (text_[j] == '|' || text_[j] == '>') {
              first = j;
              break;
            }
          }
          return first;
        }
      }
    }
    return at;
  }

  bool add(NodeData& d, std::size_t values, fy_token* anchor) {
    if (anchor) anchors_[token_text(anchor)] = {&d, values};
    return attach(d, values);
  }

  // Puts a finished node (or an alias's anchored node) into the collection open around it.
  bool attach(const NodeData& d, std::size_t values) {
    const Node node(&d);
    if (open_.empty()) {
      if (tree_->root.IsDefined()) return false;
      tree_->root = node;
      return true;
    }
    Open& o = open_.back();
    o.values = saturating_add(o.values, values);
    if (o.data->type == NodeType::Sequence) {
      Item item;
      item.reset(node);
      o.data->items.push_back(item);
    } else if (!o.key.IsDefined()) {
      o.key = node;
    } else {
      Item item;
      item.first = o.key;
      item.second = node;
      o.data->items.push_back(item);
      o.key = Node();
    }
    return true;
  }

  std::string_view text_;
  LineTable lines_;
  std::size_t max_alias_values_;
  std::shared_ptr<Tree> tree_;
  std::vector<Open> open_;
  std::unordered_map<std::string, Anchored> anchors_;  // per document
  std::size_t alias_values_ = 0;
  NodeData* pending_null_ = nullptr;
  std::size_t last_end_ = 0;  // where the last event's text ended: a block indicator or an empty value follows
};

void dump_to(const Node& n, std::string& out) {
  switch (n.Type()) {
    case NodeType::Undefined: out += "<undefined>"; return;
    case NodeType::Null: out += "~"; return;
    case NodeType::Scalar:
      if (n.Tag() != "?") out += n.Tag() + " ";
      out += '"';
      for (const char c : n.Scalar()) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
      }
      out += '"';
      return;
    case NodeType::Sequence:
      out += '[';
      for (auto it = n.begin(); it != n.end(); ++it) {
        if (it != n.begin()) out += ", ";
        dump_to(*it, out);
      }
      out += ']';
      return;
    case NodeType::Map:
      out += '{';
      for (auto it = n.begin(); it != n.end(); ++it) {
        if (it != n.begin()) out += ", ";
        dump_to(it->first, out);
        out += ": ";
        dump_to(it->second, out);
      }
      out += '}';
      return;
  }
}

}  // namespace

std::optional<std::shared_ptr<const Tree>> build_tree(std::string_view text, std::size_t max_alias_values,
                                                      BuildFailure& failure) {
  return Builder(text, max_alias_values).run(failure);
}

std::string dump(const Node& node) {
  std::string out;
  dump_to(node, out);
  return out;
}

}  // namespace diorama::yaml
