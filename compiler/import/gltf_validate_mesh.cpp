// The glTF checks of materials and meshes: references, attribute names and the accessor
// formats each attribute semantic admits, counts, alignment and buffer view usage.
#include <algorithm>
#include <map>
#include <set>

#include "compiler/import/gltf_validate.h"

namespace diorama::gltf {
namespace {

struct Format {
  int components;
  int component_type;
  bool normalized;
};

std::string format_list(std::initializer_list<Format> formats) {
  static constexpr std::string_view kTypes[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
  std::string out;
  for (const Format& f : formats) {
    if (!out.empty()) out += ", ";
    out += "{" + std::string(kTypes[f.components]) + ", " +
           std::string(component_name(f.component_type)) + (f.normalized ? " normalized" : "") +
           "}";
  }
  return out;
}

// Reports unless accessor `a` has one of `formats` (vectors and scalars only).
bool expect_format(Doc& d, const std::string& place, std::size_t index, std::string_view semantic,
                   std::initializer_list<Format> formats) {
  const AccessorInfo& a = d.accessors[index];
  if (!a.known_format) {
    d.r.error(Code::ModelMalformed, place,
              "accessors[" + std::to_string(index) + "] has no valid type and componentType");
    return false;
  }
  for (const Format& f : formats) {
    if (a.columns == 1 && a.components == f.components && a.component_type == f.component_type &&
        a.normalized == f.normalized) {
      return true;
    }
  }
  d.r.error(Code::ModelMalformed, place,
            "accessors[" + std::to_string(index) + "] is " + a.format() + "; " +
                std::string(semantic) + " must be one of " + format_list(formats));
  return false;
}

// "TEXCOORD_3" -> {"TEXCOORD", 3}; set numbers are written without leading zeros.
std::optional<std::pair<std::string, std::uint64_t>> split_indexed(std::string_view name) {
  const std::size_t us = name.rfind('_');
  if (us == std::string_view::npos || us + 1 == name.size()) return std::nullopt;
  const std::string_view digits = name.substr(us + 1);
  if (digits.size() > 1 && digits[0] == '0') return std::nullopt;
  if (digits.size() > 9) return std::nullopt;
  std::uint64_t n = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return std::pair{std::string(name.substr(0, us)), n};
}

bool is_indexed_semantic(std::string_view base, bool morph_target) {
  if (morph_target) return base == "TEXCOORD" || base == "COLOR";
  return base == "TEXCOORD" || base == "COLOR" || base == "JOINTS" || base == "WEIGHTS";
}

void check_vertex_format(Doc& d, const std::string& place, std::size_t index,
                         std::string_view name) {
  const auto indexed = split_indexed(name);
  const std::string base = indexed ? indexed->first : std::string(name);
  if (name == "POSITION") {
    if (expect_format(d, place, index, name, {{3, kFloat, false}}) &&
        !d.accessors[index].has_bounds) {
      d.r.error(
          Code::ModelMalformed, place,
          "accessors[" + std::to_string(index) + "] is a POSITION accessor without min and max");
    }
  } else if (name == "NORMAL") {
    expect_format(d, place, index, name, {{3, kFloat, false}});
  } else if (name == "TANGENT") {
    expect_format(d, place, index, name, {{4, kFloat, false}});
  } else if (base == "TEXCOORD") {
    expect_format(d, place, index, name,
                  {{2, kFloat, false}, {2, kUnsignedByte, true}, {2, kUnsignedShort, true}});
  } else if (base == "COLOR") {
    expect_format(d, place, index, name,
                  {{3, kFloat, false},
                   {3, kUnsignedByte, true},
                   {3, kUnsignedShort, true},
                   {4, kFloat, false},
                   {4, kUnsignedByte, true},
                   {4, kUnsignedShort, true}});
  } else if (base == "JOINTS") {
    expect_format(d, place, index, name, {{4, kUnsignedByte, false}, {4, kUnsignedShort, false}});
  } else if (base == "WEIGHTS") {
    expect_format(d, place, index, name,
                  {{4, kFloat, false}, {4, kUnsignedByte, true}, {4, kUnsignedShort, true}});
  } else if (d.accessors[index].component_type == kUnsignedInt) {
    d.r.error(Code::ModelMalformed, place, "vertex attributes cannot be UNSIGNED_INT");
  }
}

// GPUs fetch vertex data in 4-byte units, which glTF requires of every attribute.
void check_vertex_alignment(Doc& d, const std::string& place, std::size_t index) {
  const AccessorInfo& a = d.accessors[index];
  if (!a.usable || !a.buffer_view) return;
  const BufferViewInfo& v = d.views[*a.buffer_view];
  const std::uint64_t stride = v.byte_stride != 0 ? v.byte_stride : a.element_size;
  if ((v.byte_offset + a.byte_offset) % 4 != 0 || (a.count > 1 && stride % 4 != 0)) {
    d.r.error(Code::ModelMalformed, place,
              "accessors[" + std::to_string(index) +
                  "]: vertex attribute data must be aligned to 4-byte boundaries");
  }
}

struct PrimitiveFacts {
  std::map<std::string, std::size_t> attributes;  // valid names -> accessor
  std::size_t targets = 0;
  std::size_t joint_sets = 0;
  std::optional<std::size_t> material;
};

PrimitiveFacts check_primitive(Doc& d, Object& p, std::size_t mesh_index,
                               std::size_t primitive_index,
                               std::vector<std::set<std::size_t>>& view_accessors) {
  PrimitiveFacts facts;
  const std::size_t accessors = d.count("accessors");
  Object attrs(d.r, p.object("attributes", true), p.at("attributes"));
  if (attrs.valid() && p.get("attributes")->empty()) {
    d.r.error(Code::ModelMalformed, attrs.place(), "must name at least one attribute");
  }
  std::map<std::string, std::set<std::uint64_t>> sets;
  std::optional<std::uint64_t> common_count;
  bool counts_differ = false;
  if (attrs.valid()) {
    for (const auto& [name, value] : p.get("attributes")->items()) {
      const std::string place = attrs.at(name);
      const auto indexed = split_indexed(name);
      const bool plain = name == "POSITION" || name == "NORMAL" || name == "TANGENT";
      const bool custom = !name.empty() && name[0] == '_';
      const bool valid_indexed = indexed && is_indexed_semantic(indexed->first, false);
      if (!plain && !custom && !valid_indexed) {
        d.r.error(Code::ModelMalformed, place, "is not a glTF attribute semantic");
        continue;
      }
      if (valid_indexed) sets[indexed->first].insert(indexed->second);
      const auto index = attrs.index(name, accessors, "accessors", true);
      if (!index) continue;
      facts.attributes[name] = *index;
      check_vertex_format(d, place, *index, name);
      check_vertex_alignment(d, place, *index);
      const AccessorInfo& a = d.accessors[*index];
      if (common_count && *common_count != a.count) counts_differ = true;
      common_count = a.count;
      if (a.buffer_view) {
        d.use_view(*a.buffer_view, ViewUse::Vertex, place);
        view_accessors[*a.buffer_view].insert(*index);
      }
    }
  }
  if (counts_differ) {
    d.r.error(Code::ModelMalformed, attrs.place(), "the attribute accessors have different counts");
  }
  for (const auto& [base, numbers] : sets) {
    if (*numbers.rbegin() + 1 != numbers.size()) {
      d.r.error(Code::ModelMalformed, attrs.place(),
                base + " sets must be numbered from 0 without gaps");
    }
  }
  facts.joint_sets = sets["JOINTS"].size();
  if (sets["JOINTS"].size() != sets["WEIGHTS"].size()) {
    d.r.error(Code::ModelMalformed, attrs.place(),
              std::to_string(sets["JOINTS"].size()) + " JOINTS sets but " +
                  std::to_string(sets["WEIGHTS"].size()) + " WEIGHTS sets");
  }

  if (const auto indices = p.index("indices", accessors, "accessors", false)) {
    const std::string place = p.at("indices");
    const AccessorInfo& a = d.accessors[*indices];
    if (expect_format(
            d, place, *indices, "indices",
            {{1, kUnsignedByte, false}, {1, kUnsignedShort, false}, {1, kUnsignedInt, false}})) {
      if (!a.buffer_view) {
        d.viewless_indices[{mesh_index, primitive_index}] = *indices;
      } else {
        if (d.views[*a.buffer_view].byte_stride != 0) {
          d.r.error(Code::ModelMalformed, place,
                    "the bufferView of an indices accessor must not have a byteStride");
        }
        d.use_view(*a.buffer_view, ViewUse::Index, place);
      }
    }
  }
  p.uint("mode", false, 0, 6);
  facts.material = p.index("material", d.count("materials"), "materials", false);

  if (const Json* targets = p.array("targets", false)) {
    facts.targets = targets->size();
    if (targets->size() > pack::kMaxMorphTargets) {
      d.r.error(Code::ModelUnsupported, p.at("targets"),
                std::to_string(targets->size()) + " morph targets; the player supports at most " +
                    std::to_string(pack::kMaxMorphTargets));
    }
    for (std::size_t t = 0; t < targets->size(); ++t) {
      Object target(d.r, &(*targets)[t], item(p.at("targets"), t));
      if (!target.valid()) continue;
      for (const auto& [name, value] : (*targets)[t].items()) {
        const std::string place = target.at(name);
        const auto indexed = split_indexed(name);
        const bool plain = name == "POSITION" || name == "NORMAL" || name == "TANGENT";
        const bool custom = !name.empty() && name[0] == '_';
        if (!plain && !custom && !(indexed && is_indexed_semantic(indexed->first, true))) {
          d.r.error(Code::ModelMalformed, place, "is not a morph target semantic");
          continue;
        }
        const auto index = target.index(name, accessors, "accessors", true);
        if (!index) continue;
        const auto base = facts.attributes.find(name);
        if (base == facts.attributes.end()) {
          d.r.error(Code::ModelMalformed, place,
                    "the primitive has no " + name + " attribute to morph");
        } else if (d.accessors[base->second].count != d.accessors[*index].count) {
          d.r.error(Code::ModelMalformed, place,
                    "accessors[" + std::to_string(*index) + "] count " +
                        std::to_string(d.accessors[*index].count) +
                        " differs from the base count " +
                        std::to_string(d.accessors[base->second].count));
        }
        if (name == "POSITION" && !d.accessors[*index].has_bounds) {
          d.r.error(Code::ModelMalformed, place,
                    "accessors[" + std::to_string(*index) +
                        "] is a POSITION accessor without min and max");
        }
        if (d.accessors[*index].buffer_view) {
          d.use_view(*d.accessors[*index].buffer_view, ViewUse::Vertex, place);
        }
      }
    }
  }
  return facts;
}

}  // namespace

void check_materials(Doc& d) {
  const std::size_t n = d.count("materials");
  d.material_texcoords.assign(n, {});
  for (std::size_t i = 0; i < n; ++i) {
    Object o(d.r, d.element("materials", i), item("materials", i));
    if (!o.valid()) continue;
    auto texture = [&](Object& owner, std::string_view key) {
      Object info(d.r, owner.object(key, false), owner.at(key));
      if (!info.valid()) return;
      info.index("index", d.count("textures"), "textures", true);
      if (const auto set = info.uint("texCoord", false)) {
        d.material_texcoords[i].emplace_back(info.place(), *set);
      } else if (!info.has("texCoord")) {
        d.material_texcoords[i].emplace_back(info.place(), 0);
      }
    };
    auto factor = [&](Object& owner, std::string_view key, std::size_t length) {
      std::optional<std::vector<double>> values;
      if (length == 1) {
        if (const auto v = owner.number(key, false)) values = std::vector<double>{*v};
      } else {
        values = owner.numbers(key, length, false);
      }
      if (!values) return;
      for (double v : *values) {
        if (v < 0.0 || v > 1.0) {
          d.r.error(Code::ModelMalformed, owner.at(key), "values must lie in [0, 1]");
          return;
        }
      }
    };
    Object pbr(d.r, o.object("pbrMetallicRoughness", false), o.at("pbrMetallicRoughness"));
    if (pbr.valid()) {
      factor(pbr, "baseColorFactor", 4);
      factor(pbr, "metallicFactor", 1);
      factor(pbr, "roughnessFactor", 1);
      texture(pbr, "baseColorTexture");
      texture(pbr, "metallicRoughnessTexture");
    }
    texture(o, "normalTexture");
    texture(o, "occlusionTexture");
    texture(o, "emissiveTexture");
    factor(o, "emissiveFactor", 3);
    if (const auto mode = o.string("alphaMode", false)) {
      if (*mode != "OPAQUE" && *mode != "MASK" && *mode != "BLEND") {
        d.r.error(Code::ModelMalformed, o.at("alphaMode"),
                  "'" + *mode + "' is not OPAQUE, MASK or BLEND");
      }
    }
    if (const auto cutoff = o.number("alphaCutoff", false); cutoff && *cutoff < 0.0) {
      d.r.error(Code::ModelMalformed, o.at("alphaCutoff"), "must not be negative");
    }
    o.boolean("doubleSided");
  }
}

void check_meshes(Doc& d) {
  const std::size_t n = d.count("meshes");
  d.mesh_targets.assign(n, 0);
  d.mesh_skinned.assign(n, false);
  std::vector<std::set<std::size_t>> view_accessors(d.views.size());
  for (std::size_t m = 0; m < n; ++m) {
    Object mesh(d.r, d.element("meshes", m), item("meshes", m));
    if (!mesh.valid()) continue;
    const Json* prims = mesh.array("primitives", true);
    std::optional<std::size_t> targets, joint_sets;
    for (std::size_t k = 0; prims && k < prims->size(); ++k) {
      Object p(d.r, &(*prims)[k], item(mesh.at("primitives"), k));
      if (!p.valid()) continue;
      const PrimitiveFacts facts = check_primitive(d, p, m, k, view_accessors);
      if (targets && *targets != facts.targets) {
        d.r.error(Code::ModelMalformed, p.place(),
                  "has " + std::to_string(facts.targets) + " morph targets, other primitives " +
                      std::to_string(*targets));
      }
      targets = facts.targets;
      // A skin poses every primitive of its mesh, so each needs the same joint sets.
      if (joint_sets && *joint_sets != facts.joint_sets) {
        d.r.error(Code::ModelMalformed, p.place(),
                  "has " + std::to_string(facts.joint_sets) + " JOINTS sets, other primitives " +
                      std::to_string(*joint_sets));
      }
      joint_sets = facts.joint_sets;
      if (facts.attributes.count("JOINTS_0") && facts.attributes.count("WEIGHTS_0")) {
        d.mesh_skinned[m] = true;
      }
      if (facts.material) {
        for (const auto& [place, set] : d.material_texcoords[*facts.material]) {
          if (!facts.attributes.count("TEXCOORD_" + std::to_string(set))) {
            d.r.error(Code::ModelMalformed, p.at("material"),
                      place + " reads TEXCOORD_" + std::to_string(set) +
                          ", which the primitive does not have");
          }
        }
      }
    }
    d.mesh_targets[m] = targets.value_or(0);
    if (const auto weights = mesh.array("weights", false)) {
      if (weights->size() != d.mesh_targets[m]) {
        d.r.error(Code::ModelMalformed, mesh.at("weights"),
                  "holds " + std::to_string(weights->size()) + " weights for " +
                      std::to_string(d.mesh_targets[m]) + " morph targets");
      } else {
        mesh.numbers("weights", weights->size(), false);
      }
    }
  }
  // Without a stride a reader cannot tell interleaved attributes from consecutive ones.
  for (std::size_t v = 0; v < view_accessors.size(); ++v) {
    if (view_accessors[v].size() > 1 && d.views[v].byte_stride == 0) {
      d.r.error(Code::ModelMalformed, item("bufferViews", v),
                "is shared by " + std::to_string(view_accessors[v].size()) +
                    " vertex attribute accessors but has no byteStride");
    }
  }
}

}  // namespace diorama::gltf
