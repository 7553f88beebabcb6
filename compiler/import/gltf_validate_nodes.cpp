// The glTF checks of the node graph and what hangs off it: nodes, scenes, skins, cameras and
// animations. What these checks let through, gltf_extract.cpp and gltf_motion.cpp may index
// with; the data-level checks (key times, weights, joint indices) are theirs.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "compiler/import/gltf_validate.h"

namespace diorama::gltf {
namespace {

// True when a column-major 4x4 matrix is translation * rotation * scale: an affine last row
// and mutually orthogonal basis columns (no shear, no projection).
bool decomposable(const std::vector<double>& m) {
  constexpr double kEps = 1e-5;
  if (std::abs(m[3]) > kEps || std::abs(m[7]) > kEps || std::abs(m[11]) > kEps ||
      std::abs(m[15] - 1.0) > kEps) {
    return false;
  }
  const double* c[3] = {&m[0], &m[4], &m[8]};
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const double dot = c[i][0] * c[j][0] + c[i][1] * c[j][1] + c[i][2] * c[j][2];
      const double li = std::sqrt(c[i][0] * c[i][0] + c[i][1] * c[i][1] + c[i][2] * c[i][2]);
      const double lj = std::sqrt(c[j][0] * c[j][0] + c[j][1] * c[j][1] + c[j][2] * c[j][2]);
      if (li == 0.0 || lj == 0.0) continue;  // a zero scale is a (degenerate) TRS
      if (std::abs(dot) > 1e-3 * li * lj) return false;
    }
  }
  return true;
}

// The topmost ancestor of every node, in linear time; only for a forest (node_graph_ok).
std::vector<std::size_t> roots_of_all(const Doc& d) {
  const std::size_t n = d.node_parent.size();
  constexpr std::size_t kUnknown = static_cast<std::size_t>(-1);
  std::vector<std::size_t> root(n, kUnknown);
  std::vector<std::size_t> chain;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t node = i;
    while (root[node] == kUnknown && d.node_parent[node]) {
      chain.push_back(node);
      node = *d.node_parent[node];
    }
    const std::size_t top = root[node] == kUnknown ? node : root[node];
    root[node] = top;
    for (std::size_t c : chain) root[c] = top;
    chain.clear();
  }
  return root;
}

// Entry and exit times of a depth-first walk of the forest, so that "a is an ancestor of b"
// is two comparisons however deep the hierarchy.
struct Walk {
  std::vector<std::size_t> in, out;
  bool ancestor_or_self(std::size_t a, std::size_t b) const {
    return in[a] <= in[b] && out[b] <= out[a];
  }
};

Walk walk_forest(const Doc& d, const std::vector<std::vector<std::size_t>>& children) {
  const std::size_t n = children.size();
  Walk w{std::vector<std::size_t>(n, 0), std::vector<std::size_t>(n, 0)};
  std::size_t clock = 0;
  for (std::size_t start = 0; start < n; ++start) {
    if (d.node_parent[start]) continue;
    std::vector<std::pair<std::size_t, std::size_t>> stack = {{start, 0}};
    w.in[start] = clock++;
    while (!stack.empty()) {
      auto& [node, next] = stack.back();
      if (next == children[node].size()) {
        w.out[node] = clock++;
        stack.pop_back();
        continue;
      }
      const std::size_t child = children[node][next++];
      w.in[child] = clock++;
      stack.emplace_back(child, 0);
    }
  }
  return w;
}

bool report_loops(Doc& d, const std::vector<std::vector<std::size_t>>& children) {
  const std::size_t n = children.size();
  d.node_in_loop.assign(n, false);
  enum : std::uint8_t { White, Grey, Black };
  std::vector<std::uint8_t> colour(n, White);
  std::size_t reported = 0;
  for (std::size_t start = 0; start < n; ++start) {
    if (colour[start] != White) continue;
    // Iterative, so a long chain of nodes cannot exhaust the stack.
    std::vector<std::pair<std::size_t, std::size_t>> stack = {{start, 0}};
    colour[start] = Grey;
    while (!stack.empty()) {
      auto& [node, next] = stack.back();
      if (next == children[node].size()) {
        colour[node] = Black;
        stack.pop_back();
        continue;
      }
      const std::size_t child = children[node][next++];
      if (colour[child] == White) {
        colour[child] = Grey;
        stack.emplace_back(child, 0);
      } else if (colour[child] == Grey) {
        std::string path;
        bool on = false;
        for (const auto& frame : stack) {
          if (frame.first == child) on = true;
          if (on) {
            path += std::to_string(frame.first) + " -> ";
            d.node_in_loop[frame.first] = true;
          }
        }
        if (reported++ < 8) {
          d.r.error(Code::ModelMalformed, item("nodes", child),
                    "is part of a node loop: " + path + std::to_string(child));
        }
      }
    }
  }
  return reported > 0;
}

}  // namespace

void check_nodes_and_scenes(Doc& d) {
  const std::size_t n = d.count("nodes");
  const std::size_t before = d.r.errors();
  d.node_mesh.assign(n, std::nullopt);
  d.node_parent.assign(n, std::nullopt);
  d.node_has_matrix.assign(n, false);
  d.node_skin.assign(n, std::nullopt);
  std::vector<std::vector<std::size_t>> children(n);
  for (std::size_t i = 0; i < n; ++i) {
    Object o(d.r, d.element("nodes", i), item("nodes", i));
    if (!o.valid()) continue;
    if (auto kids = o.indices("children", n, "nodes", false)) {
      for (std::size_t k = 0; k < kids->size(); ++k) {
        const std::size_t c = (*kids)[k];
        if (d.node_parent[c]) {
          d.r.error(Code::ModelMalformed, item(o.at("children"), k),
                    "nodes[" + std::to_string(c) + "] already has the parent nodes[" +
                        std::to_string(*d.node_parent[c]) + "]; a node has at most one parent");
        } else if (c != i) {
          d.node_parent[c] = i;
        }
      }
      children[i] = std::move(*kids);
    }
    o.index("camera", d.count("cameras"), "cameras", false);
    d.node_mesh[i] = o.index("mesh", d.count("meshes"), "meshes", false);
    d.node_skin[i] = o.index("skin", d.count("skins"), "skins", false);
    if (o.has("skin") && !o.has("mesh")) {
      d.r.error(Code::ModelMalformed, o.at("skin"), "is given without a mesh");
    }
    if (d.node_skin[i] && d.node_mesh[i] && !d.mesh_skinned[*d.node_mesh[i]]) {
      d.r.error(
          Code::ModelMalformed, o.at("skin"),
          "meshes[" + std::to_string(*d.node_mesh[i]) + "] has no JOINTS_0 and WEIGHTS_0 to skin");
    }
    if (const Json* w = o.array("weights", false)) {
      if (!o.has("mesh")) {
        d.r.error(Code::ModelMalformed, o.at("weights"), "is given without a mesh");
      } else if (d.node_mesh[i] && w->size() != d.mesh_targets[*d.node_mesh[i]]) {
        d.r.error(Code::ModelMalformed, o.at("weights"),
                  "holds " + std::to_string(w->size()) + " weights for " +
                      std::to_string(d.mesh_targets[*d.node_mesh[i]]) + " morph targets");
      } else {
        o.numbers("weights", w->size(), false);  // the import reads them as numbers
      }
    }
    const auto matrix = o.numbers("matrix", 16, false);
    const auto translation = o.numbers("translation", 3, false);
    const auto rotation = o.numbers("rotation", 4, false);
    const auto scale = o.numbers("scale", 3, false);
    if (o.has("matrix")) {
      d.node_has_matrix[i] = true;
      if (o.has("translation") || o.has("rotation") || o.has("scale")) {
        d.r.error(Code::ModelMalformed, o.place(),
                  "has both a matrix and translation/rotation/scale");
      }
      if (matrix && !decomposable(*matrix)) {
        d.r.error(Code::ModelMalformed, o.at("matrix"),
                  "is not decomposable into translation, rotation and scale");
      }
    }
    if (rotation) {
      const auto& q = *rotation;
      const double length = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (std::abs(length - 1.0) > 1e-3) {
        d.r.error(Code::ModelMalformed, o.at("rotation"),
                  "is not a unit quaternion (length " + std::to_string(length) + ")");
      }
    }
  }
  const bool loops = report_loops(d, children);
  d.node_graph_ok = !loops && d.r.errors() == before;
  if (d.node_graph_ok) d.children = std::move(children);

  const std::size_t scenes = d.count("scenes");
  d.scene_roots.assign(scenes, {});
  for (std::size_t s = 0; s < scenes; ++s) {
    Object o(d.r, d.element("scenes", s), item("scenes", s));
    if (!o.valid()) continue;
    auto roots = o.indices("nodes", n, "nodes", false);
    if (!roots) continue;
    for (std::size_t k = 0; k < roots->size(); ++k) {
      const std::size_t node = (*roots)[k];
      if (d.node_parent[node]) {
        d.r.error(Code::ModelMalformed, item(o.at("nodes"), k),
                  "nodes[" + std::to_string(node) + "] is not a root node (its parent is nodes[" +
                      std::to_string(*d.node_parent[node]) + "])");
      }
    }
    d.scene_roots[s] = std::move(*roots);
  }
}

void check_skins(Doc& d) {
  const std::size_t n = d.count("skins");
  std::vector<std::optional<std::size_t>> skin_root(n);
  const std::vector<std::size_t> roots =
      d.node_graph_ok ? roots_of_all(d) : std::vector<std::size_t>{};
  const Walk walk = d.node_graph_ok ? walk_forest(d, d.children) : Walk{};
  for (std::size_t i = 0; i < n; ++i) {
    Object o(d.r, d.element("skins", i), item("skins", i));
    if (!o.valid()) continue;
    o.string("name", false);
    // A joint naming a node that does not exist is a broken skin (E0309), not only a range.
    bool joints_exist = true;
    if (const Json* j = o.get("joints"); j && j->is_array()) {
      for (std::size_t k = 0; k < j->size(); ++k) {
        if (const auto node = as_uint((*j)[k]); node && *node >= d.count("nodes")) {
          d.r.error(Code::SkinInvalid, item(o.at("joints"), k),
                    "refers to nodes[" + std::to_string(*node) + "], but the file has " +
                        std::to_string(d.count("nodes")) + " nodes");
          joints_exist = false;
        }
      }
    }
    auto list = joints_exist ? o.indices("joints", d.count("nodes"), "nodes", true)
                             : std::optional<std::vector<std::size_t>>{};
    const auto skeleton = o.index("skeleton", d.count("nodes"), "nodes", false);
    // Never clipped: a skin missing joints would pose its mesh wrongly without a word.
    if (list && list->size() > pack::kMaxSkinJoints) {
      d.r.error(Code::SkinLimit, o.place(),
                "has " + std::to_string(list->size()) + " joints; the player supports at most " +
                    std::to_string(pack::kMaxSkinJoints));
    }
    // A loop was reported as such (E0301); a skin posed by it is itself unusable.
    if (list && !d.node_in_loop.empty()) {
      for (std::size_t k = 0; k < list->size(); ++k) {
        if (d.node_in_loop[(*list)[k]]) {
          d.r.error(Code::SkinInvalid, item(o.at("joints"), k),
                    "nodes[" + std::to_string((*list)[k]) +
                        "] is part of a node loop, so the joint hierarchy has a cycle");
          break;
        }
      }
    }
    if (skeleton && !d.node_in_loop.empty() && d.node_in_loop[*skeleton]) {
      d.r.error(Code::SkinInvalid, o.at("skeleton"),
                "nodes[" + std::to_string(*skeleton) + "] is part of a node loop");
    }
    if (const auto ibm = o.index("inverseBindMatrices", d.count("accessors"), "accessors", false)) {
      const AccessorInfo& a = d.accessors[*ibm];
      const std::string place = o.at("inverseBindMatrices");
      if (!a.known_format || a.columns != 4 || a.component_type != kFloat || a.normalized) {
        d.r.error(
            Code::ModelMalformed, place,
            "accessors[" + std::to_string(*ibm) + "] is " + a.format() + ", not {MAT4, FLOAT}");
      } else if (list && a.count < list->size()) {
        d.r.error(Code::ModelMalformed, place,
                  "accessors[" + std::to_string(*ibm) + "] holds " + std::to_string(a.count) +
                      " matrices for " + std::to_string(list->size()) + " joints");
      }
      if (a.buffer_view) {
        if (d.views[*a.buffer_view].byte_stride != 0) {
          d.r.error(Code::ModelMalformed, place,
                    "the bufferView of inverse bind matrices must not have a byteStride");
        }
        d.use_view(*a.buffer_view, ViewUse::Other, place);
      }
    }
    // The hierarchy checks need a forest; a broken graph was reported already.
    if (!list || !d.node_graph_ok) continue;
    skin_root[i] = roots[list->front()];
    for (std::size_t joint : *list) {
      if (roots[joint] != *skin_root[i]) {
        d.r.error(Code::ModelMalformed, o.at("joints"), "the joints do not have a common root");
        skin_root[i].reset();
        break;
      }
    }
    if (skeleton) {
      for (std::size_t joint : *list) {
        if (!walk.ancestor_or_self(*skeleton, joint)) {
          d.r.error(Code::ModelMalformed, o.at("skeleton"),
                    "nodes[" + std::to_string(*skeleton) + "] is not an ancestor of joint nodes[" +
                        std::to_string(joint) + "]");
          break;
        }
      }
    }
  }
  if (!d.node_graph_ok) return;
  // A skinned mesh is posed by its joints, which must then be in every scene that shows it.
  // The joints of a skin share one root, so this asks: does each scene holding a skinned
  // node also hold the root of its skin's joints?
  std::map<std::size_t, std::set<std::size_t>> needs;  // node root -> skin joint roots
  for (std::size_t node = 0; node < d.node_skin.size(); ++node) {
    if (d.node_skin[node] && skin_root[*d.node_skin[node]]) {
      needs[roots[node]].insert(*skin_root[*d.node_skin[node]]);
    }
  }
  // Scenes x skins can be made large on purpose; past this many lookups the check stops.
  std::size_t budget = std::size_t{1} << 20;
  for (std::size_t s = 0; s < d.scene_roots.size() && !needs.empty(); ++s) {
    const std::set<std::size_t> in_scene(d.scene_roots[s].begin(), d.scene_roots[s].end());
    for (std::size_t r : d.scene_roots[s]) {
      const auto it = needs.find(r);
      if (it == needs.end()) continue;
      for (std::size_t joint_root : it->second) {
        if (budget-- == 0) {
          d.r.warning("scenes", "too many skinned nodes and scenes to check every pairing");
          return;
        }
        if (!in_scene.count(joint_root)) {
          d.r.error(Code::ModelMalformed, item("scenes", s),
                    "shows a mesh skinned by joints under nodes[" + std::to_string(joint_root) +
                        "], which the scene does not contain");
        }
      }
    }
  }
}

void check_cameras(Doc& d) {
  for (std::size_t i = 0; i < d.count("cameras"); ++i) {
    Object o(d.r, d.element("cameras", i), item("cameras", i));
    if (!o.valid()) continue;
    o.string("name", false);
    const auto type = o.string("type", true);
    if (!type) continue;
    if (*type != "perspective" && *type != "orthographic") {
      d.r.error(Code::ModelMalformed, o.at("type"),
                "'" + *type + "' is not perspective or orthographic");
      continue;
    }
    const std::string other = *type == "perspective" ? "orthographic" : "perspective";
    o.require_missing(other, "is given for a " + *type + " camera");
    Object c(d.r, o.object(*type, true), o.at(*type));
    if (!c.valid()) continue;
    auto positive = [&](std::string_view key, bool required, bool zero_ok) {
      const auto v = c.number(key, required);
      if (v && (*v < 0.0 || (*v == 0.0 && !zero_ok))) {
        d.r.error(Code::ModelMalformed, c.at(key),
                  zero_ok ? "must not be negative" : "must be positive");
        return std::optional<double>{};
      }
      return v;
    };
    std::optional<double> znear, zfar;
    if (*type == "perspective") {
      positive("yfov", true, false);
      positive("aspectRatio", false, false);
      znear = positive("znear", true, false);
      zfar = positive("zfar", false, false);
    } else {
      for (std::string_view key : {"xmag", "ymag"}) {
        if (const auto v = c.number(key, true); v && *v == 0.0) {
          d.r.error(Code::ModelMalformed, c.at(key), "must not be zero");
        }
      }
      znear = positive("znear", true, true);
      zfar = positive("zfar", true, false);
    }
    if (znear && zfar && *zfar <= *znear) {
      d.r.error(Code::ModelMalformed, c.place(), "zfar must be greater than znear");
    }
  }
}

// Structural problems of an animation are E0308 (AnimationInvalid), located at the sampler or
// channel; references to missing accessors stay E0303 like every other reference.
void check_animations(Doc& d) {
  const std::size_t accessors = d.count("accessors");
  constexpr Code kBad = Code::AnimationInvalid;
  for (std::size_t i = 0; i < d.count("animations"); ++i) {
    Object o(d.r, d.element("animations", i), item("animations", i));
    if (!o.valid()) continue;
    o.string("name", false);
    const Json* samplers = o.array("samplers", true);
    const Json* channels = o.array("channels", true);
    const std::size_t sampler_count = samplers ? samplers->size() : 0;
    struct SamplerFacts {
      std::optional<std::size_t> input, output;
      bool cubic = false;
    };
    std::vector<SamplerFacts> facts(sampler_count);
    for (std::size_t s = 0; s < sampler_count; ++s) {
      Object sm(d.r, &(*samplers)[s], item(o.at("samplers"), s));
      if (!sm.valid()) continue;
      const auto interpolation = sm.string("interpolation", false).value_or("LINEAR");
      if (interpolation != "LINEAR" && interpolation != "STEP" && interpolation != "CUBICSPLINE") {
        d.r.error(kBad, sm.at("interpolation"),
                  "'" + interpolation + "' is not LINEAR, STEP or CUBICSPLINE");
      }
      facts[s].cubic = interpolation == "CUBICSPLINE";
      facts[s].input = sm.index("input", accessors, "accessors", true);
      facts[s].output = sm.index("output", accessors, "accessors", true);
      for (std::string_view key : {"input", "output"}) {
        const auto a = key == "input" ? facts[s].input : facts[s].output;
        if (!a) continue;
        const auto view = d.accessors[*a].buffer_view;
        if (view && d.views[*view].byte_stride != 0) {
          d.r.error(Code::ModelMalformed, sm.at(key),
                    "the bufferView of an animation accessor must not have a byteStride");
        }
        if (view) d.use_view(*view, ViewUse::Other, sm.at(key));
      }
      if (facts[s].input) {
        const AccessorInfo& in = d.accessors[*facts[s].input];
        if (!in.known_format || in.type != "SCALAR" || in.component_type != kFloat ||
            in.normalized) {
          d.r.error(kBad, sm.at("input"),
                    "accessors[" + std::to_string(*facts[s].input) + "] is " + in.format() +
                        ", not {SCALAR, FLOAT}");
          facts[s].input.reset();
        } else if (!in.has_bounds) {
          d.r.error(kBad, sm.at("input"),
                    "accessors[" + std::to_string(*facts[s].input) + "] has no min and max");
        } else if (facts[s].cubic && in.count < 2) {
          d.r.error(kBad, sm.at("input"),
                    "CUBICSPLINE interpolation needs at least 2 keyframes");
        }
      }
    }
    std::set<std::pair<std::size_t, std::string>> targets;
    for (std::size_t c = 0; channels && c < channels->size(); ++c) {
      Object ch(d.r, &(*channels)[c], item(o.at("channels"), c));
      if (!ch.valid()) continue;
      std::optional<std::size_t> sampler;
      if (const auto n = ch.uint("sampler", true)) {
        if (*n >= sampler_count) {
          d.r.error(kBad, ch.at("sampler"),
                    std::to_string(*n) + " is not one of the animation's " +
                        std::to_string(sampler_count) + " samplers");
        } else {
          sampler = static_cast<std::size_t>(*n);
        }
      }
      Object target(d.r, ch.object("target", true), ch.at("target"));
      if (!target.valid()) continue;
      std::optional<std::size_t> node;
      if (const auto n = target.uint("node", false)) {
        if (*n >= d.count("nodes")) {
          d.r.error(kBad, target.at("node"),
                    std::to_string(*n) + " is not a node: the file has " +
                        std::to_string(d.count("nodes")) + " nodes");
        } else {
          node = static_cast<std::size_t>(*n);
        }
      }
      const auto path = target.string("path", true);
      if (!path) continue;
      const bool trs = *path == "translation" || *path == "rotation" || *path == "scale";
      if (!trs && *path != "weights") {
        d.r.warning(target.at("path"), "'" + *path + "' is not an animation path; ignored");
        continue;
      }
      if (!node) continue;
      if (!targets.emplace(*node, *path).second) {
        d.r.error(kBad, target.place(),
                  "another channel already animates " + *path + " of nodes[" +
                      std::to_string(*node) + "]");
      }
      if (trs && d.node_has_matrix[*node]) {
        d.r.error(kBad, target.place(),
                  "nodes[" + std::to_string(*node) + "] has a matrix, so its " + *path +
                      " cannot be animated");
      }
      std::size_t morphs = 1;
      if (*path == "weights") {
        morphs = d.node_mesh[*node] ? d.mesh_targets[*d.node_mesh[*node]] : 0;
        if (morphs == 0) {
          d.r.error(kBad, target.place(),
                    "nodes[" + std::to_string(*node) + "] has no morph targets to weight");
          continue;
        }
      }
      if (!sampler || !facts[*sampler].input || !facts[*sampler].output) continue;
      const AccessorInfo& in = d.accessors[*facts[*sampler].input];
      const AccessorInfo& out = d.accessors[*facts[*sampler].output];
      const std::string place = item(o.at("samplers"), *sampler);
      if (!out.known_format) {
        d.r.error(kBad, member(place, "output"),
                  "accessors[" + std::to_string(*facts[*sampler].output) +
                      "] has no valid type and componentType");
        continue;
      }
      const bool float_or_norm = out.component_type == kFloat
                                     ? !out.normalized
                                     : out.normalized && out.component_type != kUnsignedInt;
      bool ok = out.columns == 1;
      if (*path == "translation" || *path == "scale") {
        ok = ok && out.type == "VEC3" && out.component_type == kFloat && !out.normalized;
      } else if (*path == "rotation") {
        ok = ok && out.type == "VEC4" && float_or_norm;
      } else {
        ok = ok && out.type == "SCALAR" && float_or_norm;
      }
      if (!ok) {
        d.r.error(kBad, place,
                  "output accessors[" + std::to_string(*facts[*sampler].output) + "] is " +
                      out.format() + ", which cannot animate " + *path + " (used by " +
                      ch.place() + ")");
        continue;
      }
      const std::uint64_t expected = in.count * (facts[*sampler].cubic ? 3u : 1u) * morphs;
      if (out.count != expected) {
        d.r.error(kBad, place,
                  "output accessors[" + std::to_string(*facts[*sampler].output) + "] holds " +
                      std::to_string(out.count) + " elements for " + std::to_string(in.count) +
                      " input keys; " + std::to_string(expected) + " expected");
      }
    }
  }
}

}  // namespace diorama::gltf
