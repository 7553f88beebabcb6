// glTF 2.0 import: the GLB container, limits on the JSON, and the hand-over to tinygltf.
//
// tinygltf 2.7 trusts the documents it parses (it indexes arrays with their numbers and
// reads buffers at their offsets) and opens files by joining the base folder with whatever a
// URI says, after decoding it its own way ('+' becomes a space). So the order here is:
//   1. frame the file (GLB header and chunks checked here), cap the JSON's nesting;
//   2. parse the JSON and run every check of gltf_validate*.cpp on it, resolving each buffer
//      and image URI under the scene folder (resolve_file) before anything is read;
//   3. hand tinygltf a copy in which every buffer and image URI is replaced by an opaque
//      token that only our file-system callbacks understand, so it can reach no file that
//      step 2 did not resolve, and the GLB BIN chunk arrives through the same callbacks;
//   4. build the model from what tinygltf produced (gltf_extract.cpp), checking the data.
#include <tiny_gltf.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>

#include "compiler/import/gltf_validate.h"
#include "compiler/import/import.h"

namespace diorama {
namespace {

using gltf::Json;
using gltf::Reporter;

constexpr std::uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
// tinygltf joins this with a URI; no real folder is ever named, so no real file is reachable.
constexpr std::string_view kTokenBase = "@diorama";

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}

struct Container {
  std::span<const std::uint8_t> json;
  std::optional<std::span<const std::uint8_t>> bin;
  bool glb = false;
};

// GLB: a 12-byte header (magic, version 2, total length), a JSON chunk, then optionally one
// BIN chunk; chunk lengths are multiples of 4 and every chunk lies inside the file.
std::optional<Container> split_glb(std::span<const std::uint8_t> bytes, Reporter& r) {
  const std::uint64_t size = bytes.size();
  if (size < 12) {
    r.error(Code::ModelMalformed, "GLB header",
            "needs 12 bytes, the file has " + std::to_string(size));
    return std::nullopt;
  }
  const std::uint32_t version = le32(bytes.data() + 4);
  const std::uint32_t length = le32(bytes.data() + 8);
  if (version != 2) {
    r.error(version == 1 ? Code::ModelUnsupported : Code::ModelMalformed, "GLB header",
            "version " + std::to_string(version) + " is not 2 (glTF 2.0)");
    return std::nullopt;
  }
  if (length != size) {
    r.error(Code::ModelMalformed, "GLB header",
            "declares " + std::to_string(length) + " bytes, the file has " + std::to_string(size));
    return std::nullopt;
  }
  Container c;
  c.glb = true;
  std::uint64_t offset = 12;
  for (int index = 0; offset < size; ++index) {
    const std::string place = "GLB chunk " + std::to_string(index);
    if (size - offset < 8) {
      r.error(Code::ModelMalformed, place,
              "the chunk header is cut off at byte " + std::to_string(size));
      return std::nullopt;
    }
    const std::uint64_t chunk_length = le32(bytes.data() + offset);
    const std::uint32_t type = le32(bytes.data() + offset + 4);
    offset += 8;
    if (chunk_length > size - offset) {
      r.error(Code::ModelMalformed, place,
              "length " + std::to_string(chunk_length) + " exceeds the " +
                  std::to_string(size - offset) + " bytes left in the file");
      return std::nullopt;
    }
    if (chunk_length % 4 != 0) {
      r.error(Code::ModelMalformed, place,
              "length " + std::to_string(chunk_length) + " is not a multiple of 4");
      return std::nullopt;
    }
    const auto data =
        bytes.subspan(static_cast<std::size_t>(offset), static_cast<std::size_t>(chunk_length));
    offset += chunk_length;
    if (index == 0) {
      if (type != kChunkJson) {
        r.error(Code::ModelMalformed, place, "the first chunk must be JSON");
        return std::nullopt;
      }
      if (chunk_length == 0) {
        r.error(Code::ModelMalformed, place, "the JSON chunk is empty");
        return std::nullopt;
      }
      c.json = data;
    } else if (type == kChunkBin) {
      if (index != 1) {
        r.error(Code::ModelMalformed, place, "a BIN chunk must directly follow the JSON chunk");
        return std::nullopt;
      }
      c.bin = data;
    } else if (type == kChunkJson) {
      r.error(Code::ModelMalformed, place, "a second JSON chunk");
      return std::nullopt;
    } else {
      r.warning(place, "unknown chunk type " + std::to_string(type) + " is ignored");
    }
  }
  if (c.json.empty()) {
    r.error(Code::ModelMalformed, "GLB", "has no JSON chunk");
    return std::nullopt;
  }
  return c;
}

// The offset of the first bracket nesting deeper than `max_depth` (outside strings), if any.
// Checked before parsing, so no parser or destructor recursion can run away.
std::optional<std::size_t> too_deep(std::string_view text, std::size_t max_depth) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

// tinygltf wants integers written as integers, which the glTF schema does not (5126.0).
// Extensions and extras are dropped on the way: nothing imported uses them, and tinygltf
// would parse them all (lights included) and could refuse a file over one.
void prepare_for_tinygltf(Json& j) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (std::abs(v) <= 9007199254740992.0 && std::floor(v) == v) j = static_cast<std::int64_t>(v);
  } else if (j.is_object()) {
    j.erase("extensions");
    j.erase("extras");
    for (Json& e : j) prepare_for_tinygltf(e);
  } else if (j.is_array()) {
    for (Json& e : j) prepare_for_tinygltf(e);
  }
}

std::string buffer_token(std::size_t i) { return "diorama-buffer-" + std::to_string(i); }
std::string image_token(std::size_t i) { return "diorama-image-" + std::to_string(i); }

// The copy of the document tinygltf parses: URIs replaced by tokens, placeholder buffers
// given one byte (never read: validation refused every read of them), accessors of a type
// glTF does not define (which validation allowed only unused) given a harmless one, and
// animations, skins and cameras left out: the import reads those from the validated JSON
// itself, since tinygltf 2.7 is stricter about them than glTF (it requires
// animation.channels[].target.node, for one).
Json tinygltf_document(const Json& root, const gltf::Validated& v) {
  Json doc = root;
  for (const char* key :
       {"animations", "skins", "cameras", "extensionsUsed", "extensionsRequired"}) {
    doc.erase(key);
  }
  prepare_for_tinygltf(doc);
  if (auto it = doc.find("nodes"); it != doc.end()) {
    for (Json& n : *it) {
      for (const char* key : {"camera", "skin", "weights"}) n.erase(key);
    }
  }
  for (const auto& [where, accessor] : v.viewless_indices) {
    doc["meshes"][where.first]["primitives"][where.second].erase("indices");
  }
  if (auto it = doc.find("buffers"); it != doc.end()) {
    for (std::size_t i = 0; i < it->size(); ++i) {
      Json& b = (*it)[i];
      b["uri"] = buffer_token(i);
      if (v.buffers[i].source == gltf::BufferSource::Placeholder) b["byteLength"] = 1;
    }
  }
  if (auto it = doc.find("images"); it != doc.end()) {
    for (std::size_t i = 0; i < it->size(); ++i) {
      if ((*it)[i].contains("uri")) (*it)[i]["uri"] = image_token(i);
    }
  }
  if (auto it = doc.find("accessors"); it != doc.end()) {
    for (std::size_t i = 0; i < it->size(); ++i) {
      if (!v.accessors[i].known_format) {
        (*it)[i]["type"] = "SCALAR";
        (*it)[i]["componentType"] = gltf::kUnsignedByte;
      }
    }
  }
  return doc;
}

// What tinygltf's callbacks reach through their user_data pointer.
struct LoadState {
  ImportContext& ctx;
  Reporter& r;
  const gltf::Validated& v;
  std::optional<std::span<const std::uint8_t>> bin;
  std::vector<std::optional<Image>> images;

  std::uint64_t decoded_pixels = 0;

  // The buffer or image a token path names.
  std::optional<std::pair<bool, std::size_t>> lookup(const std::string& path) const {
    const std::string base = std::string(kTokenBase) + "/";
    if (path.compare(0, base.size(), base) != 0) return std::nullopt;
    const std::string token = path.substr(base.size());
    for (const bool is_buffer : {true, false}) {
      const std::string prefix = is_buffer ? "diorama-buffer-" : "diorama-image-";
      if (token.compare(0, prefix.size(), prefix) != 0) continue;
      std::size_t i = 0;
      const char* first = token.data() + prefix.size();
      const char* last = token.data() + token.size();
      const auto [end, ec] = std::from_chars(first, last, i);
      const std::size_t count = is_buffer ? v.buffers.size() : v.images.size();
      // Exactly the token this file made: all digits, and in range.
      if (ec != std::errc() || end != last || first == last || i >= count ||
          token != (is_buffer ? buffer_token(i) : image_token(i))) {
        return std::nullopt;
      }
      return std::pair{is_buffer, i};
    }
    return std::nullopt;
  }

  bool read(const std::string& path, std::vector<unsigned char>& out, std::string& err) {
    const auto what = lookup(path);
    if (!what) {
      err = "not a resolved resource";
      return false;
    }
    const auto [is_buffer, i] = *what;
    if (is_buffer) {
      const gltf::BufferPlan& plan = v.buffers[i];
      const auto length = static_cast<std::size_t>(plan.byte_length);
      switch (plan.source) {
        case gltf::BufferSource::Placeholder: out.assign(1, 0); return true;
        case gltf::BufferSource::GlbBin:
          out.assign(bin->begin(), bin->begin() + static_cast<std::ptrdiff_t>(length));
          return true;
        case gltf::BufferSource::DataUri:
          out.assign(plan.data.begin(), plan.data.end());
          return true;
        case gltf::BufferSource::File: break;
      }
      auto bytes = read_resolved(ctx.policy, plan.file, ctx.at, ctx.diags);
      if (!bytes) return false;
      if (bytes->size() < length) {
        r.error(Code::ModelRange, gltf::item("buffers", i),
                "the file shrank to " + std::to_string(bytes->size()) + " bytes while being read");
        return false;
      }
      bytes->resize(length);
      out = std::move(*bytes);
      return true;
    }
    const gltf::ImagePlan& plan = v.images[i];
    if (plan.source == gltf::ImageSource::DataUri) {
      out.assign(plan.data.begin(), plan.data.end());
      return true;
    }
    auto bytes = read_resolved(ctx.policy, plan.file, ctx.at, ctx.diags);
    if (!bytes) return false;
    if (bytes->empty()) {
      r.error(Code::ModelMalformed, gltf::item("images", i),
              "the file became empty while being read");
      return false;
    }
    out = std::move(*bytes);
    return true;
  }

  void decode(int index, std::span<const std::uint8_t> bytes) {
    if (index < 0 || static_cast<std::size_t>(index) >= images.size()) return;
    const auto i = static_cast<std::size_t>(index);
    const gltf::ImagePlan& plan = v.images[i];
    const std::string place = gltf::item("images", i);
    const ImageFormat format = sniff_image(bytes);
    if (format == ImageFormat::Unknown) {
      // Often the file's own alternative to a PNG or JPEG (KHR_texture_basisu, WebP): an
      // error only if an imported material needs it (gltf_extract.cpp).
      r.warning(place, plan.name + " is neither PNG nor JPEG; it is not decoded");
      return;
    }
    const std::string_view actual = format == ImageFormat::Png ? "image/png" : "image/jpeg";
    if (!plan.mime_type.empty() && plan.mime_type != actual &&
        (plan.mime_type == "image/png" || plan.mime_type == "image/jpeg")) {
      r.error(Code::ModelMalformed, place,
              "is declared " + plan.mime_type + " but holds " + std::string(actual) + " data");
      return;
    }
    if (r.saturated()) return;
    images[i] = decode_image(bytes, ctx.image_limits, ctx.at,
                             r.label() + ": " + place + " (" + plan.name + ")", ctx.diags);
    if (!images[i]) return;
    // Each image is capped by the limits; so is their sum, or many small files that
    // decompress to large images could still exhaust memory.
    decoded_pixels += std::uint64_t{images[i]->width} * images[i]->height;
    if (decoded_pixels > gltf::total_pixel_budget(ctx.image_limits)) {
      images[i].reset();
      r.error(Code::ImageLimit, place,
              "the file's images together exceed " +
                  std::to_string(gltf::total_pixel_budget(ctx.image_limits)) + " pixels");
    }
  }
};

// Reporting can itself run out of memory; inside tinygltf's noexcept frames that must not escape.
void report_quietly(Reporter& r, Code code, std::string_view message) noexcept {
  try {
    r.error(code, "", message);
  } catch (...) {
  }
}

bool fs_file_exists(const std::string& path, void* user) {
  try {
    return static_cast<LoadState*>(user)->lookup(path).has_value();
  } catch (...) {
    return false;
  }
}

std::string fs_expand_path(const std::string& path, void*) { return path; }

bool fs_read_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                  void* user) {
  // tinygltf declares some callers noexcept: nothing may escape.
  auto& state = *static_cast<LoadState*>(user);
  try {
    std::string why;
    const bool ok = state.read(path, *out, why);
    if (!ok && err) *err = why;
    return ok;
  } catch (const std::bad_alloc&) {
    report_quietly(state.r, Code::FileTooLarge, "ran out of memory reading its resources");
  } catch (...) {
    report_quietly(state.r, Code::Internal, "reading a resource failed unexpectedly");
  }
  return false;
}

bool fs_write_file(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;  // the importer never writes
}

bool load_image(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                const unsigned char* bytes, int size, void* user) {
  auto& state = *static_cast<LoadState*>(user);
  try {
    if (bytes && size > 0) {
      state.decode(index, {bytes, static_cast<std::size_t>(size)});
      const auto i = static_cast<std::size_t>(index);
      if (index >= 0 && i < state.images.size() && state.images[i]) {
        image->width = static_cast<int>(state.images[i]->width);
        image->height = static_cast<int>(state.images[i]->height);
      }
    }
  } catch (const std::bad_alloc&) {
    report_quietly(state.r, Code::FileTooLarge, "ran out of memory decoding an image");
  } catch (...) {
    report_quietly(state.r, Code::Internal, "decoding an image failed unexpectedly");
  }
  // Failures are already reported; going on lets every image be checked in one run.
  return true;
}

std::optional<ImportedModel> import_impl(const ResolvedFile& file, ImportContext& ctx,
                                         Reporter& r) {
  auto bytes = read_resolved(ctx.policy, file, ctx.at, ctx.diags);
  if (!bytes) return std::nullopt;
  const std::span<const std::uint8_t> all(*bytes);

  Container c;
  if (all.size() >= 4 && le32(all.data()) == kGlbMagic) {
    auto split = split_glb(all, r);
    if (!split) return std::nullopt;
    c = *split;
  } else if (file.path.extension() == ".glb" || file.path.extension() == ".GLB") {
    r.error(Code::ModelMalformed, "", "is not a GLB file (no 'glTF' magic)");
    return std::nullopt;
  } else {
    c.json = all;
  }
  std::string_view text(reinterpret_cast<const char*>(c.json.data()), c.json.size());
  // The JSON chunk is padded to 4 bytes with spaces, by some exporters with NULs.
  while (c.glb && !text.empty() && text.back() == '\0') text.remove_suffix(1);
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") {
    r.error(Code::ModelMalformed, "", "the JSON starts with a byte order mark, which glTF forbids");
    return std::nullopt;
  }
  if (const auto at = too_deep(text, ctx.max_json_depth)) {
    r.error(Code::ModelMalformed, "",
            "the JSON nests deeper than " + std::to_string(ctx.max_json_depth) +
                " levels (at byte " + std::to_string(*at) + ")");
    return std::nullopt;
  }
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    r.error(Code::ModelMalformed, "", std::string("invalid JSON: ") + e.what());
    return std::nullopt;
  } catch (const Json::out_of_range& e) {
    r.error(Code::ModelMalformed, "", std::string("invalid JSON: ") + e.what());
    return std::nullopt;
  }
  if (!root.is_object()) {
    r.error(Code::ModelMalformed, "", "the top level of a glTF file must be a JSON object");
    return std::nullopt;
  }

  const gltf::ResourceInput in{ctx.policy, file.path.parent_path(), c.glb, c.bin};
  const auto validated = gltf::validate_document(root, in, r);
  if (!validated) return std::nullopt;

  const std::string document = tinygltf_document(root, *validated).dump();
  if (document.size() > std::numeric_limits<unsigned int>::max()) {
    r.error(Code::FileTooLarge, "", "the JSON is too large");
    return std::nullopt;
  }
  LoadState state{ctx, r, *validated, c.bin, {}};
  state.images.resize(validated->images.size());
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&fs_file_exists, &fs_expand_path, &fs_read_file, &fs_write_file, &state});
  loader.SetImageLoader(&load_image, &state);
  tinygltf::Model model;
  std::string err, warn;
  const std::size_t before = r.errors();
  const bool ok = loader.LoadASCIIFromString(&model, &err, &warn, document.data(),
                                             static_cast<unsigned int>(document.size()),
                                             std::string(kTokenBase));
  if (r.errors() != before) return std::nullopt;
  if (!ok) {
    err.erase(std::find(err.begin(), err.end(), '\n'), err.end());
    r.error(Code::ModelMalformed, "", "tinygltf refused it: " + err);
    return std::nullopt;
  }
  // tinygltf holds its own copy of every buffer now, and extraction reads only that copy: the
  // file's bytes (a .glb's whole BIN chunk) need not stay beside it. `all`, `c` and `text`
  // view them and are not used past here.
  std::vector<std::uint8_t>().swap(*bytes);
  return gltf::extract_model(model, root, *validated, state.images,
                             gltf::total_pixel_budget(ctx.image_limits), r);
}

}  // namespace

std::optional<ImportedModel> import_gltf(const ResolvedFile& file, ImportContext& ctx) {
  Reporter r(file.path.filename().string(), ctx.at, ctx.diags);
  try {
    std::optional<ImportedModel> model = import_impl(file, ctx, r);
    if (model) report_material_warnings(*model, ctx);
    return model;
  } catch (const std::bad_alloc&) {
    r.error(Code::FileTooLarge, "", "ran out of memory importing it");
  } catch (const nlohmann::json::exception& e) {
    r.error(Code::ModelMalformed, "", std::string("malformed JSON: ") + e.what());
  } catch (const std::exception& e) {
    r.error(Code::ModelMalformed, "", std::string("the glTF parser failed: ") + e.what());
  } catch (...) {
    r.error(Code::Internal, "", "the glTF importer failed unexpectedly");
  }
  return std::nullopt;
}

}  // namespace diorama
