// Helpers shared by the MD2 and MD3 importers (see quake_common.h).
#include "compiler/import/quake_common.h"

#include <algorithm>
#include <bit>
#include <map>
#include <new>

#include "common/extension.h"

namespace diorama::quake {

bool Reporter::fail(Code code, std::string_view message) const {
  diags.error(code, at, file + ": " + std::string(message));
  return false;
}

bool Reporter::fail_at(Code code, std::uint64_t offset, std::string_view field, std::string_view message) const {
  diags.error(code, at, file + ": byte " + std::to_string(offset) + " (" + std::string(field) + "): " + std::string(message));
  return false;
}

void Reporter::warn(std::string_view message) const { diags.warning(Code::ModelIgnored, at, file + ": " + std::string(message)); }

float Bytes::f32(std::uint64_t at) const { return std::bit_cast<float>(u32(at)); }

bool check_count(const Reporter& r, const Bytes& bytes, std::uint64_t at, std::string_view field, std::int64_t min,
                 std::int64_t max, std::int64_t& out) {
  out = bytes.s32(at);
  if (out < min || out > max)
    return r.fail_at(Code::ModelRange, at, field,
                     std::to_string(out) + " is out of range; it must be " + std::to_string(min) + " to " + std::to_string(max));
  return true;
}

bool check_section(const Reporter& r, std::uint64_t field_at, std::string_view field, std::uint64_t base,
                   std::int64_t offset, std::int64_t count, std::uint64_t size, std::uint64_t header,
                   std::uint64_t end, std::string_view what) {
  if (count == 0) return true;
  if (offset < 0) return r.fail_at(Code::ModelRange, field_at, field, "the offset " + std::to_string(offset) + " is negative");
  const std::uint64_t start = base + std::uint64_t(offset);
  if (std::uint64_t(offset) < header)
    return r.fail_at(Code::ModelRange, field_at, field,
                     "the offset " + std::to_string(offset) + " points into the " + std::to_string(header) + "-byte header");
  const std::uint64_t stop = start + std::uint64_t(count) * size;  // below 2^63: each factor is below 2^32
  if (start > end || stop > end)
    return r.fail_at(Code::ModelRange, field_at, field,
                     std::to_string(count) + " " + std::string(what) + " of " + std::to_string(size) + " bytes from byte " +
                         std::to_string(start) + " end at byte " + std::to_string(stop) + ", past the end at " + std::to_string(end));
  return true;
}

bool fixed_name(const Reporter& r, const Bytes& bytes, std::uint64_t at, std::size_t length, std::string_view field,
                std::string& out) {
  const auto first = bytes.b.begin() + static_cast<std::ptrdiff_t>(at);
  const auto last = first + static_cast<std::ptrdiff_t>(length);
  const auto nul = std::find(first, last, std::uint8_t(0));
  if (nul == last)
    return r.fail_at(Code::ModelMalformed, at, field, "the " + std::to_string(length) + "-byte name has no terminating NUL");
  out.assign(first, nul);
  return true;
}

ImportedClip vertex_clip(std::string name, std::uint32_t first, std::uint32_t count, float fps, int loop_to, bool reversed) {
  ImportedClip clip;
  clip.name = std::move(name);
  clip.frame_rate = fps;
  ImportedChannel channel;
  channel.node = -1;
  channel.path = pack::ChannelPath::VertexFrame;
  ImportedSampler& s = channel.sampler;
  s.interpolation = pack::Interpolation::Linear;
  s.components = 1;
  const std::uint32_t keys = count + (loop_to >= 0 ? 1 : 0);
  s.times.reserve(keys);
  s.values.reserve(keys);
  for (std::uint32_t k = 0; k < count; ++k) {
    s.times.push_back(static_cast<float>(double(k) / double(fps)));
    s.values.push_back(static_cast<float>(reversed ? first + count - 1 - k : first + k));
  }
  if (loop_to >= 0) {
    s.times.push_back(static_cast<float>(double(count) / double(fps)));
    s.values.push_back(static_cast<float>(loop_to));
  }
  clip.channels.push_back(std::move(channel));
  return clip;
}

std::vector<ImportedClip> clips_from_frame_names(const std::vector<std::string>& names, float fps) {
  const auto base = [](const std::string& name) {
    std::string b = name;
    while (!b.empty() && b.back() >= '0' && b.back() <= '9') b.pop_back();
    while (!b.empty() && (b.back() == '_' || b.back() == '-' || b.back() == ' ' || b.back() == '.')) b.pop_back();
    return b.empty() ? std::string("frames") : b;
  };
  std::vector<ImportedClip> clips;
  std::map<std::string, int> seen;
  std::size_t i = 0;
  while (i < names.size()) {
    const std::string b = base(names[i]);
    std::size_t j = i + 1;
    while (j < names.size() && base(names[j]) == b) ++j;
    std::string name = b;
    if (const int n = ++seen[b]; n > 1) name += "_" + std::to_string(n);
    // A suffixed name could collide with a frame name of its own ("pain_2"): keep counting.
    while (std::any_of(clips.begin(), clips.end(), [&](const ImportedClip& c) { return c.name == name; }))
      name = b + "_" + std::to_string(++seen[b]);
    const auto first = static_cast<std::uint32_t>(i), count = static_cast<std::uint32_t>(j - i);
    clips.push_back(vertex_clip(std::move(name), first, count, fps, static_cast<int>(first)));
    i = j;
  }
  return clips;
}

int load_skin(ImportedModel& model, ImportContext& ctx, const Reporter& r, const std::filesystem::path& model_dir,
              std::string_view skin_name, std::string_view what) {
  std::string ref(skin_name);
  std::replace(ref.begin(), ref.end(), '\\', '/');
  // Quake paths are relative to the game's base folder, which is not ours: the path as
  // written relative to the model, then its file name next to the model. Quake 3 also swaps
  // a missing .tga for a .jpg, and exporters write one extension for another.
  std::vector<std::string> candidates;
  const auto add = [&](const std::string& c) {
    if (!c.empty() && std::find(candidates.begin(), candidates.end(), c) == candidates.end()) candidates.push_back(c);
  };
  const std::filesystem::path as_path(ref);
  for (const std::string& base : {ref, as_path.filename().string()}) {
    add(base);
    const std::string ext = lowercase_extension(base);
    const std::string stem = base.substr(0, base.size() - ext.size());
    for (const char* alt : {".tga", ".jpg", ".png", ".pcx", ".bmp"}) add(stem + alt);
  }
  // Each candidate relative to the model's folder, then to the scene's (which is the game's
  // base folder when a scene sits at the top of an unpacked Quake tree).
  std::vector<std::pair<std::string, std::filesystem::path>> tries;
  for (const std::string& c : candidates) {
    tries.emplace_back(c, model_dir);
    if (c.find('/') != std::string::npos && model_dir != ctx.policy.root) tries.emplace_back(c, ctx.policy.root);
  }
  for (const auto& [c, base] : tries) {
    Diagnostics quiet;  // a candidate that is not there (or not allowed) is simply not the skin
    const auto file = resolve_file(ctx.policy, base, c, ctx.at, what, quiet);
    if (!file) continue;
    const std::string label = r.file + ": " + std::string(what) + " (" + c + ")";
    for (std::size_t i = 0; i < model.images.size(); ++i)
      if (model.images[i].name == c) return static_cast<int>(i);
    const auto bytes = read_resolved(ctx.policy, *file, ctx.at, ctx.diags);
    if (!bytes) return -2;
    auto image = decode_image(*bytes, ctx.image_limits, ctx.at, label, ctx.diags);
    if (!image) return -2;
    ImportedImage img;
    img.name = c;
    img.image = std::move(*image);
    model.images.push_back(std::move(img));
    return static_cast<int>(model.images.size() - 1);
  }
  model.material_warnings.emplace_back(
      "skin:" + ref, r.file + ": " + std::string(what) + " '" + ref +
                         "' was not found, neither relative to the model or the scene nor as '" + as_path.filename().string() +
                         "' next to it (also tried with .tga .jpg .png .pcx .bmp); it is drawn without its texture");
  return -1;
}

int skin_material(ImportedModel& model, int image, std::string name) {
  for (std::size_t i = 0; i < model.materials.size(); ++i)
    if (model.materials[i].texture == image && model.materials[i].name == name) return static_cast<int>(i);
  ImportedMaterial m;
  m.name = std::move(name);
  m.texture = image;
  // Quake skins are lit by the engine's light grid with no highlight; a white diffuse keeps
  // the texture's colours as painted.
  m.specular = glm::vec3(0.0f);
  model.materials.push_back(std::move(m));
  return static_cast<int>(model.materials.size() - 1);
}

std::optional<ImportedModel> import_file(const ResolvedFile& file, ImportContext& ctx, QuakeBytesImporter import_bytes) {
  const Reporter r{ctx.diags, ctx.at, file.path.filename().string()};
  try {
    const auto bytes = read_resolved(ctx.policy, file, ctx.at, ctx.diags);
    if (!bytes) return std::nullopt;
    std::optional<ImportedModel> model = import_bytes(*bytes, r, ctx, file.path.parent_path());
    if (model) report_material_warnings(*model, ctx);
    return model;
  } catch (const std::bad_alloc&) {
    r.fail(Code::ModelMalformed, "not enough memory to import the file");
  }
  return std::nullopt;
}

}  // namespace diorama::quake
