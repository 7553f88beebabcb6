// The glTF checks of a document's resources: buffers and images, their data: URIs and the
// files their other URIs name, each resolved under the scene folder before anything reads it.
#include <algorithm>

#include "compiler/import/gltf_validate.h"

namespace diorama::gltf {
namespace {

bool starts_with_nocase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    const char c = s[i] >= 'A' && s[i] <= 'Z' ? static_cast<char>(s[i] - 'A' + 'a') : s[i];
    if (c != prefix[i]) return false;
  }
  return true;
}

// The decoded file name of a relative URI, for naming images.
std::string uri_file_name(std::string_view decoded) {
  const std::size_t slash = decoded.find_last_of('/');
  return std::string(slash == std::string_view::npos ? decoded : decoded.substr(slash + 1));
}

// Resolves an external (non-data) URI under the policy, reporting through `r`.
std::optional<ResolvedFile> resolve_uri(Doc& d, const ResourceInput& in, std::string_view uri,
                                        const std::string& place, std::string* decoded_out) {
  const auto decoded = percent_decode(uri);
  if (!decoded) {
    d.r.error(Code::ModelMalformed, place,
              "URI " + in_quotes(uri) + " has a malformed percent-escape or encodes a NUL");
    return std::nullopt;
  }
  if (decoded_out) *decoded_out = *decoded;
  if (d.r.saturated()) {
    d.r.error(Code::ModelMalformed, place, "not checked");  // counted, not listed
    return std::nullopt;
  }
  if (has_uri_scheme(uri) || has_uri_scheme(*decoded)) {
    d.r.error(
        Code::UriScheme, place,
        "URI " + in_quotes(uri) + " has a scheme; only relative paths and data: URIs are read");
    return std::nullopt;
  }
  return resolve_file(in.policy, in.base_dir, *decoded, d.r.at(), d.r.label() + ": " + place,
                      d.r.diags());
}

}  // namespace

void check_buffers(Doc& d, const ResourceInput& in, std::vector<BufferPlan>& plans) {
  const std::size_t n = d.count("buffers");
  plans.assign(n, {});
  d.buffer_lengths.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    Object o(d.r, d.element("buffers", i), item("buffers", i));
    if (!o.valid()) continue;
    BufferPlan& plan = plans[i];
    const auto length = o.uint("byteLength", true, 1);
    const auto uri = o.string("uri", false);
    if (!length) continue;
    d.buffer_lengths[i] = *length;
    // No source can hold more (files, data URIs and GLB chunks are all capped), and the cap
    // keeps every offset into the buffer far from overflowing.
    if (*length > in.policy.max_file_bytes) {
      d.r.error(Code::FileTooLarge, o.at("byteLength"),
                std::to_string(*length) + " bytes exceeds the largest file the compiler reads (" +
                    std::to_string(in.policy.max_file_bytes) + " bytes)");
      continue;
    }
    plan.byte_length = *length;
    const std::string place = o.at("uri");
    if (!uri) {
      if (o.has("uri")) continue;
      if (in.is_glb && i == 0) {
        // Only the first buffer may stand for the GLB's BIN chunk.
        if (!in.glb_bin) {
          d.r.error(Code::ModelRange, o.place(), "has no uri and the GLB file has no BIN chunk");
        } else if (in.glb_bin->size() < *length) {
          d.r.error(Code::ModelRange, o.place(),
                    "byteLength " + std::to_string(*length) + " exceeds the GLB BIN chunk (" +
                        std::to_string(in.glb_bin->size()) + " bytes)");
        } else {
          plan.source = BufferSource::GlbBin;
        }
      }
      continue;  // otherwise a placeholder, whose data some extension or the user supplies
    }
    if (starts_with_nocase(*uri, "data:")) {
      std::string media, why;
      auto bytes = decode_data_uri(*uri, media, why);
      if (!bytes) {
        d.r.error(Code::ModelMalformed, place, "malformed data URI: " + why);
      } else if (media != "application/octet-stream" && media != "application/gltf-buffer") {
        d.r.error(Code::ModelMalformed, place,
                  "data URI media type " + in_quotes(media) +
                      " is not application/octet-stream or application/gltf-buffer");
      } else if (bytes->size() < *length) {
        d.r.error(Code::ModelRange, place,
                  "data URI holds " + std::to_string(bytes->size()) +
                      " bytes, fewer than byteLength " + std::to_string(*length));
      } else {
        bytes->resize(static_cast<std::size_t>(*length));
        plan.source = BufferSource::DataUri;
        plan.data = std::move(*bytes);
      }
      continue;
    }
    auto file = resolve_uri(d, in, *uri, place, nullptr);
    if (!file) continue;
    if (file->size < *length) {
      d.r.error(Code::ModelRange, place,
                "the file holds " + std::to_string(file->size) + " bytes, fewer than byteLength " +
                    std::to_string(*length));
      continue;
    }
    plan.source = BufferSource::File;
    plan.file = std::move(*file);
  }
}

void check_images(Doc& d, const ResourceInput& in, std::vector<ImagePlan>& plans) {
  const std::size_t n = d.count("images");
  plans.assign(n, {});
  for (std::size_t i = 0; i < n; ++i) {
    Object o(d.r, d.element("images", i), item("images", i));
    if (!o.valid()) continue;
    ImagePlan& plan = plans[i];
    const auto uri = o.string("uri", false);
    const auto view = o.index("bufferView", d.count("bufferViews"), "bufferViews", false);
    const auto mime = o.string("mimeType", false);
    const auto name = o.string("name", false);
    plan.mime_type = mime.value_or("");
    plan.name = name && !name->empty() ? *name : "image " + std::to_string(i);
    if (o.has("uri") == o.has("bufferView")) {
      d.r.error(Code::ModelMalformed, o.place(), "must have exactly one of 'uri' and 'bufferView'");
      continue;
    }
    if (mime && *mime != "image/png" && *mime != "image/jpeg") {
      d.r.warning(o.at("mimeType"), in_quotes(*mime) + " is not image/png or image/jpeg");
    }
    if (o.has("bufferView")) {
      if (!mime) d.r.error(Code::ModelMalformed, o.place(), "has a bufferView but no mimeType");
      if (!view || !d.views[*view].usable) continue;
      if (d.views[*view].byte_stride != 0) {
        d.r.error(Code::ModelMalformed, o.at("bufferView"),
                  "a bufferView holding an image must not have a byteStride");
        continue;
      }
      d.use_view(*view, ViewUse::Image, o.at("bufferView"));
      plan.source = ImageSource::BufferView;
      plan.buffer_view = *view;
      continue;
    }
    if (!uri) continue;
    const std::string place = o.at("uri");
    if (starts_with_nocase(*uri, "data:")) {
      std::string media, why;
      auto bytes = decode_data_uri(*uri, media, why);
      if (!bytes) {
        d.r.error(Code::ModelMalformed, place, "malformed data URI: " + why);
      } else if (media != "image/png" && media != "image/jpeg") {
        d.r.error(Code::ModelMalformed, place,
                  "data URI media type " + in_quotes(media) + " is not image/png or image/jpeg");
      } else if (bytes->empty()) {
        d.r.error(Code::ModelMalformed, place, "data URI holds no bytes");
      } else {
        if (plan.mime_type.empty()) plan.mime_type = media;
        plan.source = ImageSource::DataUri;
        plan.data = std::move(*bytes);
      }
      continue;
    }
    std::string decoded;
    auto file = resolve_uri(d, in, *uri, place, &decoded);
    if (!file) continue;
    if (file->size == 0) {
      d.r.error(Code::ModelMalformed, place, "the image file is empty");
      continue;
    }
    if (!name || name->empty()) plan.name = uri_file_name(decoded);
    plan.source = ImageSource::File;
    plan.file = std::move(*file);
  }
}

std::optional<std::vector<std::uint8_t>> decode_data_uri(std::string_view uri,
                                                         std::string& media_type,
                                                         std::string& why) {
  const std::size_t comma = uri.find(',');
  if (comma == std::string_view::npos) {
    why = "no ',' before the data";
    return std::nullopt;
  }
  const std::string_view header = uri.substr(5, comma - 5);
  const std::string_view payload = uri.substr(comma + 1);
  std::vector<std::string_view> params;
  for (std::size_t start = 0;;) {
    const std::size_t semi = header.find(';', start);
    params.push_back(header.substr(start, semi == std::string_view::npos ? semi : semi - start));
    if (semi == std::string_view::npos) break;
    start = semi + 1;
  }
  media_type = std::string(params[0]);
  // Media types compare case-insensitively (RFC 2045).
  for (char& c : media_type) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  bool base64 = false;
  for (std::size_t k = 1; k < params.size(); ++k) {
    if (k + 1 == params.size() && params[k] == "base64") {
      base64 = true;
    } else if (params[k].find('=') == std::string_view::npos) {
      why = "parameter '" + std::string(params[k]) + "' is not attribute=value";
      return std::nullopt;
    }
  }
  if (!base64) {
    // Percent-encoded bytes; unlike paths, these may encode NUL.
    std::size_t bad_escape = 0;
    auto out = percent_decode_bytes(payload, &bad_escape);
    if (!out) why = "malformed percent-escape at offset " + std::to_string(bad_escape);
    return out;
  }
  if (payload.size() % 4 != 0) {
    why = "base64 data length " + std::to_string(payload.size()) + " is not a multiple of 4";
    return std::nullopt;
  }
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<std::uint8_t> out;
  out.reserve(payload.size() / 4 * 3);
  for (std::size_t i = 0; i < payload.size(); i += 4) {
    const bool last = i + 4 == payload.size();
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = payload[i + static_cast<std::size_t>(k)];
      if (c == '=' && last && k >= 2) {
        v[k] = 0;
        ++pad;
        continue;
      }
      v[k] = pad > 0 ? -1 : value(c);
      if (v[k] < 0) {
        why =
            "invalid base64 character at offset " + std::to_string(i + static_cast<std::size_t>(k));
        return std::nullopt;
      }
    }
    const std::uint32_t bits =
        static_cast<std::uint32_t>(v[0] << 18 | v[1] << 12 | v[2] << 6 | v[3]);
    out.push_back(static_cast<std::uint8_t>(bits >> 16));
    if (pad < 2) out.push_back(static_cast<std::uint8_t>(bits >> 8));
    if (pad < 1) out.push_back(static_cast<std::uint8_t>(bits));
  }
  return out;
}

}  // namespace diorama::gltf
