// Sampled poses equal an independent evaluation of the glTF file (issue 8, "Checks"): each
// animated or skinned sample in ../shared/assets/gltf is compiled alone with diorama-compile,
// and `diorama-play --dump-pose T --json` at many times T (every key time, between keys, past
// the end, before 0) is compared with world matrices and morph weights computed here straight
// from the .gltf/.glb by the glTF 2.0 specification's rules. The evaluator below is written for
// this test alone (JSON through nlohmann, buffers and accessors read by hand); it shares no code
// with the player or the compiler.
//
// How scene time maps to clip time is the pack's rule, not glTF's (glTF has no playback): a
// model compiled alone plays its first animation in a loop from 0 at speed 1, so clip time is
// 0 before 0 and t mod D after, D being the largest key time of that animation.
//
// Tolerance: 1e-5, relative to the size of the element's column where that is above 1
// (AnimatedMorphCube and quad_skin are scaled by 100, and a float holds 100 only to about
// 1e-5; a column's rounding errors scale with its largest element).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CliRun;
using testing::TempDir;

// ---------------------------------------------------------------------------------------------
// Double-precision 4x4 matrices and quaternions, column-major like glTF.

using Mat = std::array<double, 16>;  // m[c * 4 + r]

Mat identity() {
  Mat m{};
  m[0] = m[5] = m[10] = m[15] = 1.0;
  return m;
}

Mat mul(const Mat& a, const Mat& b) {
  Mat m{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      double s = 0.0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      m[c * 4 + r] = s;
    }
  }
  return m;
}

struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};

Quat normalize(Quat q) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(n > 0)) return {};
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

// glTF 2.0, Appendix C: slerp on the shorter arc.
Quat slerp(Quat a, Quat b, double t) {
  double d = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  if (d < 0) {
    b = {-b.x, -b.y, -b.z, -b.w};
    d = -d;
  }
  if (d > 0.9999999) {
    return normalize({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z), a.w + t * (b.w - a.w)});
  }
  const double angle = std::acos(d), s = std::sin(angle);
  const double ka = std::sin((1 - t) * angle) / s, kb = std::sin(t * angle) / s;
  return normalize({ka * a.x + kb * b.x, ka * a.y + kb * b.y, ka * a.z + kb * b.z, ka * a.w + kb * b.w});
}

// T * R * S.
Mat trs(const std::array<double, 3>& t, Quat q, const std::array<double, 3>& s) {
  q = normalize(q);
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  Mat m = identity();
  m[0] = (1 - 2 * (y * y + z * z)) * s[0];
  m[1] = (2 * (x * y + z * w)) * s[0];
  m[2] = (2 * (x * z - y * w)) * s[0];
  m[4] = (2 * (x * y - z * w)) * s[1];
  m[5] = (1 - 2 * (x * x + z * z)) * s[1];
  m[6] = (2 * (y * z + x * w)) * s[1];
  m[8] = (2 * (x * z + y * w)) * s[2];
  m[9] = (2 * (y * z - x * w)) * s[2];
  m[10] = (1 - 2 * (x * x + y * y)) * s[2];
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  return m;
}

// ---------------------------------------------------------------------------------------------
// The file: JSON, buffers (data: URIs, files beside the .gltf, or a .glb's BIN chunk), accessors.

std::vector<std::uint8_t> base64(const std::string& s) {
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else continue;  // '=' padding
    acc = (acc << 6) | std::uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(std::uint8_t(acc >> bits));
    }
  }
  return out;
}

struct Gltf {
  json doc;
  std::vector<std::vector<std::uint8_t>> buffers;

  static Gltf load(const fs::path& path) {
    Gltf g;
    const std::vector<std::uint8_t> bytes = testing::read_bytes(path);
    std::vector<std::uint8_t> bin;
    if (path.extension() == ".glb") {
      const auto u32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        std::memcpy(&v, bytes.data() + at, 4);
        return v;
      };
      const std::uint32_t json_length = u32(12);
      g.doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_length);
      const std::size_t bin_at = 20 + json_length;
      if (bin_at + 8 <= bytes.size()) {
        const std::uint32_t bin_length = u32(bin_at);
        bin.assign(bytes.begin() + bin_at + 8, bytes.begin() + bin_at + 8 + bin_length);
      }
    } else {
      g.doc = json::parse(bytes.begin(), bytes.end());
    }
    for (const json& b : g.doc.value("buffers", json::array())) {
      if (!b.contains("uri")) {
        g.buffers.push_back(bin);
        continue;
      }
      const std::string uri = b["uri"];
      if (uri.starts_with("data:")) {
        g.buffers.push_back(base64(uri.substr(uri.find(',') + 1)));
      } else {
        g.buffers.push_back(testing::read_bytes(path.parent_path() / uri));
      }
    }
    return g;
  }

  // An accessor's elements as doubles, `components` per element; normalised integers as glTF
  // defines them (3.11: max(c / 127, -1) and so on).
  std::vector<double> read(int accessor) const {
    const json& a = doc["accessors"][accessor];
    static const std::map<std::string, int> kComponents = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3},
                                                           {"VEC4", 4},   {"MAT4", 16}};
    const int n = kComponents.at(a["type"].get<std::string>());
    const int type = a["componentType"];
    const std::size_t count = a["count"];
    const bool normalized = a.value("normalized", false);
    const int size = type == 5126 || type == 5125 ? 4 : (type == 5122 || type == 5123 ? 2 : 1);
    std::vector<double> out(count * n, 0.0);
    if (!a.contains("bufferView")) return out;
    const json& view = doc["bufferViews"][a["bufferView"].get<int>()];
    const std::vector<std::uint8_t>& buffer = buffers.at(view["buffer"].get<int>());
    const std::size_t offset = view.value("byteOffset", 0) + a.value("byteOffset", 0);
    const std::size_t stride = view.value("byteStride", 0) != 0 ? std::size_t(view["byteStride"]) : std::size_t(size * n);
    for (std::size_t i = 0; i < count; ++i) {
      for (int k = 0; k < n; ++k) {
        const std::uint8_t* p = buffer.data() + offset + i * stride + std::size_t(k) * size;
        double v = 0.0;
        switch (type) {
          case 5126: { float f; std::memcpy(&f, p, 4); v = f; break; }
          case 5120: { std::int8_t c; std::memcpy(&c, p, 1); v = normalized ? std::max(c / 127.0, -1.0) : c; break; }
          case 5121: v = normalized ? *p / 255.0 : *p; break;
          case 5122: { std::int16_t c; std::memcpy(&c, p, 2); v = normalized ? std::max(c / 32767.0, -1.0) : c; break; }
          case 5123: { std::uint16_t c; std::memcpy(&c, p, 2); v = normalized ? c / 65535.0 : c; break; }
          case 5125: { std::uint32_t c; std::memcpy(&c, p, 4); v = c; break; }
        }
        out[i * n + k] = v;
      }
    }
    return out;
  }
};

// ---------------------------------------------------------------------------------------------
// The evaluator: the first animation at clip time c, then every node's global transform.

struct NodeState {
  std::optional<Mat> matrix;  // a node given by `matrix` (never animated, as glTF requires)
  std::array<double, 3> t{0, 0, 0};
  Quat r;
  std::array<double, 3> s{1, 1, 1};
  std::vector<double> weights;
};

struct Evaluated {
  std::vector<Mat> world;                   // per glTF node
  std::vector<std::vector<double>> weights;  // per glTF node
};

class Reference {
 public:
  explicit Reference(const fs::path& file) : g_(Gltf::load(file)) {
    const json& nodes = g_.doc["nodes"];
    parent_.assign(nodes.size(), -1);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      for (const json& c : nodes[i].value("children", json::array())) parent_[c.get<int>()] = int(i);
    }
    if (g_.doc.contains("animations") && !g_.doc["animations"].empty()) {
      for (const json& s : g_.doc["animations"][0]["samplers"]) {
        const std::vector<double> times = g_.read(s["input"]);
        for (double t : times) {
          keys_.insert(t);
          duration_ = std::max(duration_, t);
        }
      }
    }
  }

  double duration() const { return duration_; }
  const std::set<double>& key_times() const { return keys_; }
  const json& doc() const { return g_.doc; }
  int parent(int node) const { return parent_[node]; }

  // The clip time at scene time t: the pack's playback of a model compiled alone (loop from 0).
  double clip_time(double t) const {
    if (!(duration_ > 0) || t < 0) return 0.0;
    const double c = t - duration_ * std::floor(t / duration_);
    return c >= 0 && c < duration_ ? c : 0.0;
  }

  Evaluated at(double t) const {
    const json& nodes = g_.doc["nodes"];
    std::vector<NodeState> state(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const json& n = nodes[i];
      NodeState& s = state[i];
      if (n.contains("matrix")) {
        Mat m;
        for (int k = 0; k < 16; ++k) m[k] = n["matrix"][k];
        s.matrix = m;
      }
      if (n.contains("translation")) for (int k = 0; k < 3; ++k) s.t[k] = n["translation"][k];
      if (n.contains("scale")) for (int k = 0; k < 3; ++k) s.s[k] = n["scale"][k];
      if (n.contains("rotation")) s.r = {n["rotation"][0], n["rotation"][1], n["rotation"][2], n["rotation"][3]};
      if (n.contains("weights")) {
        s.weights = n["weights"].get<std::vector<double>>();
      } else if (n.contains("mesh")) {
        const json& mesh = g_.doc["meshes"][n["mesh"].get<int>()];
        const std::size_t targets = mesh["primitives"][0].value("targets", json::array()).size();
        s.weights.assign(targets, 0.0);
        if (mesh.contains("weights")) s.weights = mesh["weights"].get<std::vector<double>>();
      }
    }
    if (duration_ > 0 || !keys_.empty()) apply_animation(clip_time(t), state);
    Evaluated out;
    out.world.resize(nodes.size());
    std::vector<bool> done(nodes.size(), false);
    // Parents first, whatever order the file lists them in (the file is acyclic: checked by
    // the compiler, and by the RecursiveNodes test below).
    std::function<void(int)> solve = [&](int i) {
      if (done[i]) return;
      const NodeState& s = state[i];
      const Mat local = s.matrix ? *s.matrix : trs(s.t, s.r, s.s);
      if (parent_[i] >= 0) {
        solve(parent_[i]);
        out.world[i] = mul(out.world[parent_[i]], local);
      } else {
        out.world[i] = local;
      }
      done[i] = true;
    };
    for (std::size_t i = 0; i < nodes.size(); ++i) solve(int(i));
    for (const NodeState& s : state) out.weights.push_back(s.weights);
    return out;
  }

 private:
  void apply_animation(double c, std::vector<NodeState>& state) const {
    const json& animation = g_.doc["animations"][0];
    for (const json& channel : animation["channels"]) {
      const json& target = channel["target"];
      if (!target.contains("node")) continue;
      const int node = target["node"];
      const std::string path = target["path"];
      const json& sampler = animation["samplers"][channel["sampler"].get<int>()];
      const std::string interpolation = sampler.value("interpolation", "LINEAR");
      const std::vector<double> times = g_.read(sampler["input"]);
      std::vector<double> values = g_.read(sampler["output"]);
      const bool cubic = interpolation == "CUBICSPLINE";
      const std::size_t n = values.size() / times.size() / (cubic ? 3 : 1);
      // The specification's rotation keys are unit quaternions and its slerp assumes them;
      // simple_skin writes 0.707 for sqrt(1/2), so keys are normalised before they are blended
      // (a cubic spline's values and tangents are blended as stored, then normalised).
      if (path == "rotation" && !cubic) {
        for (std::size_t i = 0; i + 3 < values.size(); i += 4) {
          const Quat q = normalize({values[i], values[i + 1], values[i + 2], values[i + 3]});
          values[i] = q.x, values[i + 1] = q.y, values[i + 2] = q.z, values[i + 3] = q.w;
        }
      }
      // Component k of key i: its value, or (cubic) its in-tangent (part 0) / out-tangent (2).
      const auto v = [&](std::size_t i, std::size_t k, int part = 1) {
        return cubic ? values[(i * 3 + part) * n + k] : values[i * n + k];
      };
      std::vector<double> out(n);
      if (times.size() == 1 || c <= times.front()) {
        for (std::size_t k = 0; k < n; ++k) out[k] = v(0, k);
      } else if (c >= times.back()) {
        for (std::size_t k = 0; k < n; ++k) out[k] = v(times.size() - 1, k);
      } else {
        std::size_t i = 0;
        while (!(c >= times[i] && c < times[i + 1])) ++i;
        const double td = times[i + 1] - times[i], s = (c - times[i]) / td;
        for (std::size_t k = 0; k < n; ++k) {
          if (interpolation == "STEP") {
            out[k] = v(i, k);
          } else if (cubic) {
            const double s2 = s * s, s3 = s2 * s;
            out[k] = (2 * s3 - 3 * s2 + 1) * v(i, k) + td * (s3 - 2 * s2 + s) * v(i, k, 2) +
                     (-2 * s3 + 3 * s2) * v(i + 1, k) + td * (s3 - s2) * v(i + 1, k, 0);
          } else {
            out[k] = (1 - s) * v(i, k) + s * v(i + 1, k);
          }
        }
        if (path == "rotation" && interpolation == "LINEAR") {
          const Quat q = slerp({v(i, 0), v(i, 1), v(i, 2), v(i, 3)}, {v(i + 1, 0), v(i + 1, 1), v(i + 1, 2), v(i + 1, 3)}, s);
          out = {q.x, q.y, q.z, q.w};
        }
      }
      NodeState& st = state[node];
      if (path == "translation") st.t = {out[0], out[1], out[2]};
      else if (path == "scale") st.s = {out[0], out[1], out[2]};
      else if (path == "rotation") st.r = normalize({out[0], out[1], out[2], out[3]});
      else if (path == "weights") st.weights = out;
    }
  }

  Gltf g_;
  std::vector<int> parent_;
  std::set<double> keys_;
  double duration_ = 0.0;
};

// ---------------------------------------------------------------------------------------------
// Matching the dump's nodes to the file's: by name under the matched parent, the k-th dumped
// child of a name being the k-th file child of that name (unnamed nodes match by order).

std::map<int, int> match_nodes(const json& dumped, const Reference& ref) {
  const json& nodes = ref.doc()["nodes"];
  std::vector<int> roots;
  const json& scenes = ref.doc()["scenes"];
  const int scene = ref.doc().value("scene", 0);
  for (const json& r : scenes[scene]["nodes"]) roots.push_back(r);
  std::map<int, int> match;  // dump index -> glTF node
  std::map<int, std::map<std::string, int>> used;  // dumped parent (-1 root) -> name -> count
  for (const json& d : dumped) {
    const int index = d["index"];
    const int parent = d["parent"].is_null() ? -1 : d["parent"].get<int>();
    const std::string name = d["name"];
    std::vector<int> candidates;
    if (parent < 0) {
      candidates = roots;
    } else if (match.count(parent)) {
      for (const json& c : nodes[match[parent]].value("children", json::array())) candidates.push_back(c);
    }
    int seen = used[parent][name]++;
    for (const int c : candidates) {
      if (nodes[c].value("name", "") != name) continue;
      if (seen-- == 0) {
        match[index] = c;
        break;
      }
    }
  }
  return match;
}

::testing::AssertionResult same_matrix(const json& dumped, const Mat& expected) {
  if (!dumped.is_array() || dumped.size() != 16) return ::testing::AssertionFailure() << "not 16 numbers: " << dumped;
  for (int k = 0; k < 16; ++k) {
    const double got = dumped[k].is_number() ? dumped[k].get<double>() : NAN;
    double column = 1.0;
    for (int r = 0; r < 4; ++r) column = std::max(column, std::abs(expected[k / 4 * 4 + r]));
    const double tolerance = 1e-5 * column;
    if (!(std::abs(got - expected[k]) <= tolerance)) {
      std::string all;
      for (int j = 0; j < 16; ++j) all += " " + std::to_string(expected[j]);
      return ::testing::AssertionFailure() << "element " << k << " (column " << k / 4 << ", row " << k % 4 << ") is "
                                           << got << ", expected " << expected[k] << "; expected matrix:" << all
                                           << "; dumped: " << dumped;
    }
  }
  return ::testing::AssertionSuccess();
}

std::string decimal(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", t);
  return buf;
}

// ---------------------------------------------------------------------------------------------

struct Sample {
  const char* name;  // the test's name
  const char* file;  // under ../shared/assets/gltf
  bool animated;     // has an animation to sample
  bool skinned;
};

void PrintTo(const Sample& s, std::ostream* os) { *os << s.name; }

class GltfReference : public ::testing::TestWithParam<Sample> {};

TEST_P(GltfReference, DumpPoseMatchesTheSpecification) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Sample sample = GetParam();
  const fs::path file = testing::shared_assets() / "gltf" / sample.file;
  ASSERT_TRUE(fs::exists(file)) << file;
  TempDir tmp;
  const fs::path pack = tmp / "model.pack";
  const CliRun compiled = testing::run_program(DIORAMA_COMPILE_EXE, testing::q(file) + " -q -o " + testing::q(pack), tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err;

  const Reference ref(file);
  if (sample.animated) {
    ASSERT_GT(ref.duration(), 0.0) << "the sample has no animation to sample";
  }
  // Every key, the midpoints between keys, a third of the way, before 0, the end and past it.
  std::vector<double> times = {-1.0, -0.25, 0.0};
  // Every key of a short clip; of a long one (AnimatedMorphCube has 127) 24 spread over it,
  // the first and the last among them, so a run costs seconds rather than a minute.
  const std::vector<double> all_keys(ref.key_times().begin(), ref.key_times().end());
  std::vector<double> keys;
  constexpr std::size_t kMaxKeys = 24;
  for (std::size_t i = 0; i < all_keys.size(); ++i) {
    if (all_keys.size() <= kMaxKeys || i % ((all_keys.size() + kMaxKeys - 1) / kMaxKeys) == 0 || i + 1 == all_keys.size()) {
      keys.push_back(all_keys[i]);
    }
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    times.push_back(keys[i]);
    if (i + 1 < keys.size()) {
      times.push_back((keys[i] + keys[i + 1]) / 2);
      times.push_back(keys[i] + (keys[i + 1] - keys[i]) / 3);
    }
  }
  const double d = ref.duration();
  for (const double extra : {d, d + 0.3 * std::max(d, 0.1), 2 * d + d / 7, 10.3}) times.push_back(extra);

  std::size_t node_checks = 0, joint_checks = 0, weight_checks = 0;
  for (const double t : times) {
    SCOPED_TRACE("t = " + decimal(t));
    const CliRun r = testing::run_program(DIORAMA_PLAY_EXE, testing::q(pack) + " --dump-pose " + decimal(t) + " --json", tmp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json dump = json::parse(r.out);
    ASSERT_EQ(dump["entities"].size(), 1u) << "a model compiled alone is one entity";
    const json& entity = dump["entities"][0];
    EXPECT_TRUE(same_matrix(entity["world"], identity()));
    ASSERT_TRUE(entity.contains("nodes")) << "the model kept no nodes: " << r.out.substr(0, 400);
    const Evaluated expected = ref.at(t);
    const std::map<int, int> match = match_nodes(entity["nodes"], ref);
    for (const json& node : entity["nodes"]) {
      const int index = node["index"];
      ASSERT_TRUE(match.count(index)) << "dumped node " << node["name"] << " (" << index << ") has no counterpart in the file";
      const int g = match.at(index);
      EXPECT_TRUE(same_matrix(node["world"], expected.world[g])) << "node " << g << " " << node["name"];
      ++node_checks;
      const std::vector<double>& weights = expected.weights[g];
      if (node.contains("weights") || !weights.empty()) {
        ASSERT_TRUE(node.contains("weights")) << "node " << g << " has morph weights in the file";
        ASSERT_EQ(node["weights"].size(), weights.size()) << "node " << g;
        for (std::size_t k = 0; k < weights.size(); ++k) {
          EXPECT_NEAR(node["weights"][k].get<double>(), weights[k], 1e-5) << "node " << g << " weight " << k;
          ++weight_checks;
        }
      }
    }
    // Joints, skin by skin, in the order the file lists them.
    if (sample.skinned) {
      ASSERT_TRUE(entity.contains("joints"));
      for (const json& joint : entity["joints"]) {
        const int skin = joint["skin"], j = joint["index"];
        const int g = ref.doc()["skins"][skin]["joints"][j];
        EXPECT_TRUE(same_matrix(joint["world"], expected.world[g])) << "skin " << skin << " joint " << j;
        ++joint_checks;
      }
      EXPECT_EQ(entity["joints"].size(), ref.doc()["skins"][0]["joints"].size());
    }
  }
  // The comparison must have compared something.
  EXPECT_GT(node_checks, 0u);
  if (sample.skinned) {
    EXPECT_GT(joint_checks, 0u);
  }
  if (!sample.skinned && sample.animated) {
    EXPECT_GT(weight_checks, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Samples, GltfReference,
                         ::testing::Values(Sample{"simple_skin", "simple_skin/simple_skin.gltf", true, true},
                                           Sample{"quad_skin_glb", "simple_skin/quad_skin.glb", false, true},
                                           Sample{"AnimatedMorphCube", "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf", true, false},
                                           Sample{"SimpleMorph", "SimpleMorph/glTF/SimpleMorph.gltf", true, false}),
                         [](const ::testing::TestParamInfo<Sample>& p) { return std::string(p.param.name); });

// RecursiveNodes makes node 0 its own grandparent: there is no pose to compare, and the
// compiler must refuse it, writing nothing, rather than hand the player a cycle.
TEST(GltfReference, RecursiveNodesIsRefusedAndNothingIsWritten) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  TempDir tmp;
  const fs::path pack = tmp / "model.pack";
  const fs::path file = testing::shared_assets() / "gltf" / "RecursiveNodes" / "RecursiveNodes.gltf";
  const CliRun r = testing::run_program(DIORAMA_COMPILE_EXE, testing::q(file) + " -o " + testing::q(pack), tmp);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("error["), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(pack));
}

}  // namespace
}  // namespace diorama
