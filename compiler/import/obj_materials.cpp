// An OBJ file's materials: its mtllib files read under the scene's folder rules, each usemtl
// name mapped to an ImportedMaterial (Kd, Ks, Ns, Ke, illum and map_Kd), and the map images
// decoded. Statements that have no equivalent in our materials are reported once per .mtl
// file (W0306); a missing or escaping mtllib or map_Kd file is the E02xx any path gets.
#include <algorithm>
#include <map>
#include <set>

#include "compiler/import/import.h"
#include "compiler/import/mesh_formats.h"

namespace diorama::mesh_io {
namespace {

struct MapKd {
  std::string file;  // as written, backslashes made slashes
  std::filesystem::path base;  // the .mtl file's folder
  bool clamp = false;
  float scale[2] = {1.0f, 1.0f};
  float offset[2] = {0.0f, 0.0f};
  int line = 0;
};

struct MtlMaterial {
  glm::vec3 kd{0.8f};  // the OBJ reference viewers' default
  std::optional<glm::vec3> ks;
  float ns = 32.0f;
  glm::vec3 ke{0.0f};
  int illum = -1;  // -1: not given
  std::optional<MapKd> map;
  std::string lib;  // the .mtl file that defined it, for messages
};

// Statements that need no warning: an index of refraction or a dissolve of 1 (opaque) means
// nothing for an opaque surface, and the ambient colour Ka, which nearly every exporter writes,
// is what our shadings take from the diffuse colour (they light ambient by ρd).
bool harmless(std::string_view kw, const std::vector<std::string_view>& tok) {
  if (kw == "Ni" || kw == "Ka") return true;
  if (kw == "d" && tok.size() == 2 && (tok[1] == "1" || tok[1] == "1.0" || tok[1] == "1.000000")) return true;
  if (kw == "Tr" && tok.size() == 2 && (tok[1] == "0" || tok[1] == "0.0" || tok[1] == "0.000000")) return true;
  return false;
}

class MtlReader {
 public:
  MtlReader(ImportContext& ctx, const Reporter& r, ImportedModel& model) : ctx_(ctx), r_(r), model_(model) {}

  // Reads one .mtl file; false after an error (already reported).
  bool read(const std::string& lib, const std::filesystem::path& obj_dir) {
    std::string ref = lib;
    std::replace(ref.begin(), ref.end(), '\\', '/');  // Windows exporters write backslashes
    const auto file = resolve_file(ctx_.policy, obj_dir, ref, ctx_.at, r_.file + ": mtllib", ctx_.diags);
    if (!file) return false;
    const auto bytes = read_resolved(ctx_.policy, *file, ctx_.at, ctx_.diags);
    if (!bytes) return false;
    std::string_view text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    const std::string label = r_.file + ": " + ref;
    if (text.find('\0') != std::string_view::npos) {
      return fail(label, 0, "the file contains NUL bytes; a .mtl file is text");
    }
    Numbers nums;
    std::vector<std::string_view> tok;
    std::set<std::string> ignored;
    MtlMaterial* current = nullptr;
    LineReader lines{text};
    std::string_view line;
    while (lines.next(line)) {
      const std::string_view content = trim(line);
      if (content.empty() || content.front() == '#') continue;
      split(content, tok);
      const std::string_view kw = tok[0];
      if (kw == "newmtl") {
        // Blender writes "newmtl " for a material without a name; "usemtl " uses it.
        const std::string name(trim(content.substr(kw.size())));
        // The first definition of a name wins, as in the reference viewers.
        const auto [it, added] = defined_.try_emplace(name);
        current = added ? &it->second : nullptr;
        if (current) current->lib = ref;
        continue;
      }
      if (kw == "Kd" || kw == "Ks" || kw == "Ke" || kw == "Ns" || kw == "illum" || kw == "map_Kd") {
        if (!current) {
          if (defined_.empty()) ignored.insert(std::string(kw) + " before any newmtl");
          continue;
        }
      }
      if (kw == "Kd" || kw == "Ks" || kw == "Ke") {
        glm::vec3 c;
        if (!colour(tok, nums, c)) {
          // "Kd spectral file" and "Kd xyz x y z" are other colour forms we do not read.
          if (tok.size() > 1 && (tok[1] == "spectral" || tok[1] == "xyz")) {
            ignored.insert(std::string(kw) + " " + std::string(tok[1]));
            continue;
          }
          return fail(label, lines.number, std::string(kw) + " needs one or three finite numbers >= 0");
        }
        if (kw == "Kd") current->kd = c;
        if (kw == "Ks") current->ks = c;
        if (kw == "Ke") current->ke = c;
      } else if (kw == "Ns") {
        float ns = 0;
        if (tok.size() != 2 || !nums.real(tok[1], ns) || ns < 0.0f)
          return fail(label, lines.number, "Ns needs one finite number >= 0");
        current->ns = ns;
      } else if (kw == "illum") {
        long long v = 0;
        if (tok.size() != 2 || !Numbers::integer(tok[1], v) || v < 0 || v > 10)
          return fail(label, lines.number, "illum needs a whole number from 0 to 10");
        current->illum = static_cast<int>(v);
        if (v > 2) ignored.insert("illum " + std::to_string(v) + " (read as 2)");
      } else if (kw == "map_Kd") {
        MapKd map;
        map.base = file->path.parent_path();
        map.line = lines.number;
        if (!map_options(tok, nums, map, ignored)) return fail(label, lines.number, "map_Kd needs a file name");
        current->map = std::move(map);
      } else if (!harmless(kw, tok)) {
        ignored.insert(std::string(kw.substr(0, 24)));
      }
    }
    if (!ignored.empty()) {
      std::string list;
      for (const std::string& k : ignored) list += (list.empty() ? "'" : ", '") + k + "'";
      model_.material_warnings.emplace_back("mtl:" + ref,
                                            label + ": statements " + list + " are ignored (no equivalent in our materials)");
    }
    return true;
  }

  // The ImportedMaterial for a usemtl name, or -1 (the default material) for one no file defines.
  int material(const std::string& name) {
    if (const auto it = made_.find(name); it != made_.end()) return it->second;
    int& index = made_[name];
    index = -1;
    const auto it = defined_.find(name);
    if (it == defined_.end()) {
      model_.material_warnings.emplace_back("usemtl:" + name, r_.file + ": usemtl " + quote(name) +
                                                                  " names no material of its mtllib files; the "
                                                                  "default material is used");
      return index;
    }
    const MtlMaterial& m = it->second;
    ImportedMaterial out;
    out.name = name;
    out.base_color = m.kd;
    out.shininess = m.ns;
    out.emissive = m.ke;
    // illum 0 is a constant colour, 1 diffuse only, 2 and above add the highlight; without
    // illum, a Ks that is not black asks for one.
    out.unlit = m.illum == 0;
    if (m.illum >= 2 || (m.illum < 0 && m.ks && *m.ks != glm::vec3(0.0f))) out.specular = m.ks.value_or(glm::vec3(0.0f));
    if (m.illum == 1) out.specular = glm::vec3(0.0f);
    if (m.map) {
      out.texture = image(*m.map, m.lib, name);
      if (out.texture == kFailed) {
        failed_ = true;
        out.texture = -1;
      }
      // -s and -o act on the file's uvs, whose v points up; ours point down (v' = 1 - v).
      const float su = m.map->scale[0], sv = m.map->scale[1];
      out.uv_transform = {su, 0.0f, m.map->offset[0], 0.0f, sv, 1.0f - sv - m.map->offset[1]};
    }
    index = static_cast<int>(model_.materials.size());
    model_.materials.push_back(std::move(out));
    return index;
  }

  bool failed() const { return failed_; }

 private:
  static constexpr int kFailed = -2;

  bool fail(const std::string& label, int line, const std::string& message) {
    ctx_.diags.error(Code::ModelMalformed, ctx_.at,
                     label + ": " + (line > 0 ? "line " + std::to_string(line) + ": " : "") + message);
    return false;
  }

  static bool colour(const std::vector<std::string_view>& tok, Numbers& nums, glm::vec3& out) {
    if (tok.size() != 2 && tok.size() != 4) return false;
    for (std::size_t i = 1; i < tok.size(); ++i) {
      if (!nums.real(tok[i], out[static_cast<int>(i - 1)]) || out[static_cast<int>(i - 1)] < 0.0f) return false;
    }
    if (tok.size() == 2) out = glm::vec3(out.x);
    return true;
  }

  // map_Kd [options] file: -s and -o become the uv transform, -clamp the wrap mode; other
  // options are skipped with their arguments and named in the warning.
  static bool map_options(const std::vector<std::string_view>& tok, Numbers& nums, MapKd& map,
                          std::set<std::string>& ignored) {
    static const std::map<std::string_view, int> kArgs = {
        {"-blendu", 1}, {"-blendv", 1}, {"-bm", 1},   {"-boost", 1}, {"-cc", 1},
        {"-imfchan", 1}, {"-mm", 2},    {"-texres", 1}, {"-type", 1}};
    std::size_t i = 1;
    while (i < tok.size() && tok[i].size() > 1 && tok[i][0] == '-') {
      const std::string_view opt = tok[i++];
      if (opt == "-s" || opt == "-o" || opt == "-t") {
        float v[3] = {opt == "-s" ? 1.0f : 0.0f, opt == "-s" ? 1.0f : 0.0f, 0.0f};
        int n = 0;
        // One to three numbers; the file name cannot be a number here, so stop at the first word.
        while (n < 3 && i + 1 < tok.size() && nums.real(tok[i], v[n])) ++i, ++n;
        if (n == 0) return false;
        if (opt == "-s") std::copy(v, v + 2, map.scale);
        if (opt == "-o") std::copy(v, v + 2, map.offset);
        if (opt == "-t") ignored.insert("map_Kd -t");
      } else if (opt == "-clamp") {
        if (i + 1 >= tok.size()) return false;
        map.clamp = tok[i++] == "on";
      } else if (const auto it = kArgs.find(opt); it != kArgs.end()) {
        ignored.insert("map_Kd " + std::string(opt));
        i += static_cast<std::size_t>(it->second);
      } else {
        break;  // not an option: a file name that starts with '-'
      }
    }
    if (i >= tok.size()) return false;
    // The rest of the line is the file name (names may hold spaces).
    const char* begin = tok[i].data();
    const char* end = tok.back().data() + tok.back().size();
    map.file.assign(begin, end);
    std::replace(map.file.begin(), map.file.end(), '\\', '/');
    return true;
  }

  int image(const MapKd& map, const std::string& lib, const std::string& material) {
    const std::string what = r_.file + ": " + lib + ": map_Kd of material " + quote(material);
    const auto file = resolve_file(ctx_.policy, map.base, map.file, ctx_.at, what, ctx_.diags);
    if (!file) return kFailed;
    const auto key = std::make_pair(file->path.string(), map.clamp);
    if (const auto it = images_.find(key); it != images_.end()) return it->second;
    const auto bytes = read_resolved(ctx_.policy, *file, ctx_.at, ctx_.diags);
    if (!bytes) return kFailed;
    auto decoded = decode_image(*bytes, ctx_.image_limits, ctx_.at, what + " (" + map.file + ")", ctx_.diags);
    if (!decoded) return kFailed;
    ImportedImage img;
    img.name = map.file;
    img.image = std::move(*decoded);
    if (map.clamp) img.wrap_s = img.wrap_t = pack::Wrap::ClampToEdge;
    const int index = static_cast<int>(model_.images.size());
    model_.images.push_back(std::move(img));
    images_.emplace(key, index);
    return index;
  }

  ImportContext& ctx_;
  const Reporter& r_;
  ImportedModel& model_;
  std::map<std::string, MtlMaterial> defined_;
  std::map<std::string, int> made_;
  std::map<std::pair<std::string, bool>, int> images_;
  bool failed_ = false;
};

}  // namespace

bool load_obj_materials(const FileMesh& fm, const std::filesystem::path& obj_dir, ImportContext& ctx,
                        const Reporter& r, ImportedModel& model, std::vector<int>& material_of_name) {
  MtlReader reader(ctx, r, model);
  bool ok = true;
  for (const std::string& lib : fm.material_libs) ok = reader.read(lib, obj_dir) && ok;
  if (!ok) return false;
  material_of_name.clear();
  for (const std::string& name : fm.material_names) material_of_name.push_back(reader.material(name));
  return !reader.failed();
}

}  // namespace diorama::mesh_io
