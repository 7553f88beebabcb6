// --dump-pose (dump_pose.h): a Poser's ScenePose written out.
#include "player/dump_pose.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include <glm/glm.hpp>

#include "player/pose.h"

namespace diorama::play {
namespace {

using pack::kNone;

// A float as %.9g: enough digits that reading it back gives the same float. JSON has no NaN
// or infinity; a pose never holds one, but if it did, JSON gets null rather than bad syntax.
void number(std::string& out, float v, bool json) {
  if (!std::isfinite(v)) {
    out += json ? "null" : (std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"));
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", double(v));
  out += buf;
}

// The shortest decimal that reads back as v ("0.35", not "0.34999999999999998").
void number(std::string& out, double v) {
  char buf[40];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc() ? end : buf);
}

// Length of the valid UTF-8 sequence at s[i], or 0.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  std::size_t n = 0;
  std::uint32_t cp = 0;
  if (c < 0x80) return 1;
  if ((c & 0xE0) == 0xC0) n = 2, cp = c & 0x1F;
  else if ((c & 0xF0) == 0xE0) n = 3, cp = c & 0x0F;
  else if ((c & 0xF8) == 0xF0) n = 4, cp = c & 0x07;
  else return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  // Overlong forms, surrogates and values past U+10FFFF are not UTF-8.
  static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

void quoted(std::string& out, std::string_view s) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    const std::size_t n = utf8_length(s, i);
    if (n == 0) {
      out += "\\ufffd";
      ++i;
      continue;
    }
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out.append(s.substr(i, n));
    }
    i += n;
  }
  out += '"';
}

void matrix(std::string& out, const glm::mat4& m, bool json) {
  if (json) out += '[';
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (c + r > 0) out += json ? "," : (r == 0 ? " | " : " ");
      number(out, m[c][r], json);
    }
  }
  if (json) out += ']';
}

void index_or_none(std::string& out, std::uint32_t i, bool json) {
  if (i == kNone) out += json ? "null" : "-";
  else out += std::to_string(i);
}

// What one entity shows: its parts' nodes, skins and tags.
struct EntityView {
  const pack::PackView& pack;
  const Poser& poser;
  const ScenePose& pose;
  std::uint32_t e;
};

// Skins the entity's parts use, in part order, each once, with their ScenePose ranges.
std::vector<std::pair<std::uint32_t, std::uint32_t>> skins_of(const EntityView& v) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> skins;  // skin, first joint slot
  const EntitySlots& slots = v.poser.entity(v.e);
  for (std::uint32_t k = 0; k < slots.part_count; ++k) {
    const PartSlot& slot = v.poser.parts()[slots.first_part + k];
    if (slot.joints == kNone) continue;
    const std::uint32_t skin = v.pack.parts[slot.part].skin;
    bool known = false;
    for (const auto& s : skins) known = known || s.first == skin;
    if (!known) skins.emplace_back(skin, slot.joints);
  }
  return skins;
}

void write_entity(std::string& out, const EntityView& v, bool json) {
  const pack::EntityRecord& rec = v.pack.entities[v.e];
  const glm::mat4& world = v.pose.world[v.e];
  const EntitySlots& slots = v.poser.entity(v.e);
  const pack::ModelRecord* model = rec.model < v.pack.models.size() ? &v.pack.models[rec.model] : nullptr;
  const std::uint32_t first_node = model ? model->first_node : 0;
  const auto node_name = [&](std::uint32_t node) { return v.pack.str(v.pack.nodes[node].name); };

  if (json) {
    out += "{\"index\":" + std::to_string(v.e) + ",\"name\":";
    quoted(out, v.pack.str(rec.name));
    out += ",\"world\":";
    matrix(out, world, true);
  } else {
    out += "entity " + std::to_string(v.e) + " ";
    quoted(out, v.pack.str(rec.name));
    out += " world ";
    matrix(out, world, false);
    out += "\n";
  }

  // Vertex frames: the first vertex-animated part's, which all of them follow.
  for (std::uint32_t k = 0; k < slots.part_count; ++k) {
    const PartSlot& slot = v.poser.parts()[slots.first_part + k];
    if (slot.frames == kNone) continue;
    const FrameBlend& f = v.pose.frames[slot.frames];
    if (json) {
      out += ",\"frame\":{\"a\":" + std::to_string(f.a) + ",\"b\":" + std::to_string(f.b) + ",\"fraction\":";
      number(out, f.fraction, true);
      out += '}';
    } else {
      out += "  frame a " + std::to_string(f.a) + " b " + std::to_string(f.b) + " fraction ";
      number(out, f.fraction, false);
      out += "\n";
    }
    break;
  }

  // Nodes.
  if (slots.node_count > 0) {
    if (json) out += ",\"nodes\":[";
    for (std::uint32_t i = 0; i < slots.node_count; ++i) {
      const pack::NodeRecord& node = v.pack.nodes[first_node + i];
      const std::uint32_t parent = node.parent >= first_node && node.parent < first_node + i ? node.parent - first_node
                                                                                             : kNone;
      const glm::mat4 m = world * v.pose.nodes[slots.first_node + i];
      const NodeWeights& nw = v.poser.node_weights()[slots.first_node + i];
      if (json) {
        if (i > 0) out += ',';
        out += "{\"index\":" + std::to_string(i) + ",\"name\":";
        quoted(out, node_name(first_node + i));
        out += ",\"parent\":";
        index_or_none(out, parent, true);
        out += ",\"world\":";
        matrix(out, m, true);
        if (nw.count > 0) {
          out += ",\"weights\":[";
          for (std::uint32_t w = 0; w < nw.count; ++w) {
            if (w > 0) out += ',';
            number(out, v.pose.node_weights[nw.first + w], true);
          }
          out += ']';
        }
        out += '}';
      } else {
        out += "  node " + std::to_string(i) + " ";
        quoted(out, node_name(first_node + i));
        out += " parent ";
        index_or_none(out, parent, false);
        out += " world ";
        matrix(out, m, false);
        if (nw.count > 0) {
          out += " weights";
          for (std::uint32_t w = 0; w < nw.count; ++w) {
            out += ' ';
            number(out, v.pose.node_weights[nw.first + w], false);
          }
        }
        out += "\n";
      }
    }
    if (json) out += ']';
  }

  // Joints: the world matrix of each joint's node, skin by skin.
  const auto skins = skins_of(v);
  if (!skins.empty()) {
    if (json) out += ",\"joints\":[";
    bool first = true;
    for (const auto& [skin_index, joint_slot] : skins) {
      (void)joint_slot;
      const pack::SkinRecord& skin = v.pack.skins[skin_index];
      for (std::uint32_t j = 0; j < skin.joint_count; ++j) {
        const std::uint32_t node = v.pack.joints[skin.first_joint + j].node;
        const bool posed = node >= first_node && node - first_node < slots.node_count;
        const glm::mat4 m = posed ? world * v.pose.nodes[slots.first_node + (node - first_node)] : world;
        const std::uint32_t skin_in_model = skin_index - model->first_skin;
        if (json) {
          if (!first) out += ',';
          out += "{\"skin\":" + std::to_string(skin_in_model) + ",\"index\":" + std::to_string(j) + ",\"node\":";
          index_or_none(out, posed ? node - first_node : kNone, true);
          out += ",\"name\":";
          quoted(out, posed ? node_name(node) : std::string_view());
          out += ",\"world\":";
          matrix(out, m, true);
          out += '}';
        } else {
          out += "  joint " + std::to_string(j) + " skin " + std::to_string(skin_in_model) + " node ";
          index_or_none(out, posed ? node - first_node : kNone, false);
          out += " ";
          quoted(out, posed ? node_name(node) : std::string_view());
          out += " world ";
          matrix(out, m, false);
          out += "\n";
        }
        first = false;
      }
    }
    if (json) out += ']';
  }

  // Tags.
  if (model && model->tag_count > 0) {
    if (json) out += ",\"tags\":[";
    for (std::uint32_t k = 0; k < model->tag_count; ++k) {
      const std::uint32_t tag = model->first_tag + k;
      const glm::mat4 m = world * v.poser.tag_matrix(v.pose, v.e, tag);
      if (json) {
        if (k > 0) out += ',';
        out += "{\"index\":" + std::to_string(k) + ",\"name\":";
        quoted(out, v.pack.str(v.pack.tags[tag].name));
        out += ",\"world\":";
        matrix(out, m, true);
        out += '}';
      } else {
        out += "  tag " + std::to_string(k) + " ";
        quoted(out, v.pack.str(v.pack.tags[tag].name));
        out += " world ";
        matrix(out, m, false);
        out += "\n";
      }
    }
    if (json) out += ']';
  }
  if (json) out += '}';
}

}  // namespace

std::string format_pose(const pack::PackView& pack, double t, bool json) {
  const Poser poser(pack);
  ScenePose pose = poser.make_pose();
  poser.pose(t, pose);
  std::string out;
  if (json) {
    out += "{\"time\":";
    number(out, t);
    out += ",\"entities\":[";
  } else {
    out += "time ";
    number(out, t);
    out += "\n";
  }
  for (std::uint32_t e = 0; e < pack.entities.size(); ++e) {
    if (json && e > 0) out += ',';
    write_entity(out, EntityView{pack, poser, pose, e}, json);
  }
  if (json) out += "]}\n";
  return out;
}

}  // namespace diorama::play
