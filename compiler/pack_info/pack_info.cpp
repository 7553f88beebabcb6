#include "compiler/pack_info/pack_info.h"

#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <map>
#include <utility>

#include <nlohmann/json.hpp>

#include "compiler/import/mesh_optimize.h"

namespace diorama {
namespace {

std::string section_name(std::uint32_t kind) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((kind >> (8 * i)) & 0xFF);
    s[static_cast<std::size_t>(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

std::string human_bytes(std::uint64_t n) {
  char buf[64];
  if (n < 10 * 1024) {
    std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(n));
  } else if (n < 10ull * 1024 * 1024) {
    std::snprintf(buf, sizeof buf, "%.1f KiB", static_cast<double>(n) / 1024.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(n) / (1024.0 * 1024.0));
  }
  return buf;
}

std::uint64_t stream_bytes(const pack::PackView& v, std::uint32_t first, std::uint32_t count) {
  std::uint64_t n = 0;
  for (std::uint32_t k = first; k < first + count; ++k) n += v.streams[k].size;
  return n;
}

// What storing the mesh again would cost: its streams, its morph targets' and frames' streams,
// and its indices (padding left out).
std::uint64_t mesh_bytes(const pack::PackView& v, const pack::MeshRecord& m) {
  std::uint64_t n = stream_bytes(v, m.first_stream, m.stream_count) + std::uint64_t(m.index_count) * 4;
  for (std::uint32_t k = m.first_morph; k < m.first_morph + m.morph_count; ++k) {
    n += stream_bytes(v, v.morphs[k].first_stream, v.morphs[k].stream_count);
  }
  for (std::uint32_t k = m.first_frame; k < m.first_frame + m.frame_count; ++k) {
    n += stream_bytes(v, v.frames[k].first_stream, v.frames[k].stream_count);
  }
  return n;
}

}  // namespace

PackSummary summarize(const pack::PackView& v) {
  PackSummary s;
  s.bytes = v.header.file_size;
  s.meshes = v.meshes.size();
  s.textures = v.textures.size();
  s.materials = v.materials.size();
  s.entities = v.entities.size();
  s.models = v.models.size();
  s.parts = v.parts.size();
  s.cameras = v.cameras.size();
  s.lights = v.lights.size();
  s.animators = v.animators.size();
  s.keyframes = v.keyframes.size();
  s.streams = v.streams.size();
  s.morph_targets = v.morphs.size();
  s.vertex_frames = v.frames.size();
  s.nodes = v.nodes.size();
  s.skins = v.skins.size();
  s.clips = v.clips.size();
  s.tags = v.tags.size();
  s.vertex_bytes = v.vertex_data.size();
  s.index_bytes = v.index_data.size();
  s.texel_bytes = v.texel_data.size();
  std::vector<std::uint32_t> indices;
  for (const auto& m : v.meshes) {
    s.vertices += m.vertex_count;
    s.triangles += m.index_count / 3;
    // A copy: the blob is bytes, and the verifier checked the range and every index.
    indices.resize(m.index_count);
    if (m.index_count > 0) std::memcpy(indices.data(), v.index_data.data() + m.index_offset, m.index_count * 4ull);
    s.cache_misses += vertex_cache_misses(indices, m.vertex_count);
  }
  for (const auto& m : v.materials) {
    if (m.shading == static_cast<std::uint32_t>(pack::Shading::Unlit)) ++s.unlit_materials;
    if (m.emissive[0] > 0 || m.emissive[1] > 0 || m.emissive[2] > 0) ++s.emissive_materials;
  }
  for (const auto& e : v.entities)
    if (e.model == pack::kNone) ++s.entities_without_model;

  // Each reference beyond the first to the same stored content is what sharing saved.
  std::map<std::uint32_t, std::uint64_t> mesh_refs, texture_refs;
  for (const auto& p : v.parts) ++mesh_refs[p.mesh];
  for (const auto& m : v.materials)
    if (m.diffuse_texture != pack::kNone) ++texture_refs[m.diffuse_texture];
  if (v.scene.environment != pack::kNone) ++texture_refs[v.scene.environment];
  if (v.scene.ibl_specular != pack::kNone) ++texture_refs[v.scene.ibl_specular];
  for (const auto& [mesh, refs] : mesh_refs) {
    if (refs < 2) continue;
    ++s.shared_meshes;
    s.dedup_saved_bytes += (refs - 1) * mesh_bytes(v, v.meshes[mesh]);
  }
  for (const auto& [tex, refs] : texture_refs) {
    if (refs < 2) continue;
    ++s.shared_textures;
    s.dedup_saved_bytes += (refs - 1) * v.textures[tex].data_size;
  }
  return s;
}

namespace {

// " (1 unlit, 2 emissive)": the parts that are not zero, or nothing, so packs without them read
// as before.
std::string nonzero_counts(std::initializer_list<std::pair<std::uint64_t, const char*>> counts) {
  std::string s;
  for (const auto& [n, what] : counts) {
    if (n == 0) continue;
    s += (s.empty() ? " (" : ", ") + std::to_string(n) + " " + what;
  }
  return s.empty() ? s : s + ")";
}

}  // namespace

std::string summary_text(const pack::PackView& v, const PackSummary& s) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "pack '%.*s' version %u.%u, %s\n", static_cast<int>(v.str(v.scene.name).size()),
                v.str(v.scene.name).data(), v.header.version_major, v.header.version_minor,
                human_bytes(s.bytes).c_str());
  out += line;
  std::snprintf(line, sizeof line, "  scene: %.2f s at %.2f fps, %llu cameras, %llu lights\n", v.scene.duration,
                v.scene.frame_rate, static_cast<unsigned long long>(s.cameras),
                static_cast<unsigned long long>(s.lights));
  out += line;
  std::snprintf(line, sizeof line,
                "  content: %llu meshes (%llu vertices, %llu triangles), %llu textures, %llu materials%s\n",
                static_cast<unsigned long long>(s.meshes), static_cast<unsigned long long>(s.vertices),
                static_cast<unsigned long long>(s.triangles), static_cast<unsigned long long>(s.textures),
                static_cast<unsigned long long>(s.materials),
                nonzero_counts({{s.unlit_materials, "unlit"}, {s.emissive_materials, "emissive"}}).c_str());
  out += line;
  std::snprintf(line, sizeof line, "  scene graph: %llu models, %llu parts, %llu entities%s, %llu animators, %llu keyframes\n",
                static_cast<unsigned long long>(s.models), static_cast<unsigned long long>(s.parts),
                static_cast<unsigned long long>(s.entities),
                nonzero_counts({{s.entities_without_model, "without a model"}}).c_str(),
                static_cast<unsigned long long>(s.animators),
                static_cast<unsigned long long>(s.keyframes));
  out += line;
  if (s.nodes + s.skins + s.clips + s.tags + s.morph_targets + s.vertex_frames > 0) {
    // Only for posed packs, so the summary of a rigid scene reads as before.
    std::snprintf(line, sizeof line,
                  "  motion: %llu nodes, %llu skins, %llu clips, %llu tags, %llu morph targets, %llu vertex frames\n",
                  static_cast<unsigned long long>(s.nodes), static_cast<unsigned long long>(s.skins),
                  static_cast<unsigned long long>(s.clips), static_cast<unsigned long long>(s.tags),
                  static_cast<unsigned long long>(s.morph_targets), static_cast<unsigned long long>(s.vertex_frames));
    out += line;
  }
  if (s.triangles > 0) {
    const auto acmr = [](double misses, double triangles) { return triangles > 0 ? misses / triangles : 0.0; };
    std::snprintf(line, sizeof line, "  vertex cache: ACMR %.3f (FIFO of %u vertices)",
                  acmr(double(s.cache_misses), double(s.triangles)), kVertexCacheSize);
    out += line;
    if (s.imported_cache_misses >= 0) {
      std::snprintf(line, sizeof line, ", %.3f as imported",
                    acmr(double(s.imported_cache_misses), double(s.imported_triangles)));
      out += line;
    }
    out += "\n";
  }
  std::snprintf(line, sizeof line, "  dedup: %llu shared meshes, %llu shared textures, %s saved\n",
                static_cast<unsigned long long>(s.shared_meshes), static_cast<unsigned long long>(s.shared_textures),
                human_bytes(s.dedup_saved_bytes).c_str());
  out += line;
  out += "  sections:\n";
  for (const auto& sec : v.sections) {
    std::snprintf(line, sizeof line, "    %s  offset %10llu  %10s  %llu %s\n", section_name(sec.kind).c_str(),
                  static_cast<unsigned long long>(sec.offset), human_bytes(sec.size).c_str(),
                  static_cast<unsigned long long>(sec.count), sec.record_size == 1 ? "bytes" : "records");
    out += line;
  }
  return out;
}

std::string summary_json(const pack::PackView& v, const PackSummary& s) {
  nlohmann::ordered_json j;
  j["name"] = std::string(v.str(v.scene.name));
  j["version"] = std::to_string(v.header.version_major) + "." + std::to_string(v.header.version_minor);
  j["bytes"] = s.bytes;
  j["duration"] = v.scene.duration;
  j["frame_rate"] = v.scene.frame_rate;
  j["meshes"] = s.meshes;
  j["textures"] = s.textures;
  j["materials"] = s.materials;
  j["entities"] = s.entities;
  j["models"] = s.models;
  j["parts"] = s.parts;
  j["cameras"] = s.cameras;
  j["lights"] = s.lights;
  j["animators"] = s.animators;
  j["keyframes"] = s.keyframes;
  j["vertices"] = s.vertices;
  j["triangles"] = s.triangles;
  j["unlit_materials"] = s.unlit_materials;
  j["emissive_materials"] = s.emissive_materials;
  j["entities_without_model"] = s.entities_without_model;
  j["streams"] = s.streams;
  j["morph_targets"] = s.morph_targets;
  j["vertex_frames"] = s.vertex_frames;
  j["nodes"] = s.nodes;
  j["skins"] = s.skins;
  j["clips"] = s.clips;
  j["tags"] = s.tags;
  {
    nlohmann::ordered_json cache;
    cache["cache_size"] = kVertexCacheSize;
    cache["acmr"] = s.triangles > 0 ? double(s.cache_misses) / double(s.triangles) : 0.0;
    // null: the order the importers gave is not in the pack (see PackSummary).
    cache["imported_acmr"] = nullptr;
    if (s.imported_cache_misses >= 0) {
      cache["imported_acmr"] =
          s.imported_triangles > 0 ? double(s.imported_cache_misses) / double(s.imported_triangles) : 0.0;
    }
    j["vertex_cache"] = cache;
  }
  j["dedup"] = {{"shared_meshes", s.shared_meshes},
                {"shared_textures", s.shared_textures},
                {"saved_bytes", s.dedup_saved_bytes}};
  nlohmann::ordered_json sections = nlohmann::ordered_json::array();
  for (const auto& sec : v.sections) {
    sections.push_back({{"kind", section_name(sec.kind)},
                        {"offset", sec.offset},
                        {"size", sec.size},
                        {"count", sec.count}});
  }
  j["sections"] = sections;
  return j.dump(2) + "\n";
}

}  // namespace diorama
