// The glTF checks shared by every area (reporting, typed property access) and those of the
// document's framing and data: asset, extensions, buffers, buffer views, accessors, images,
// samplers and textures.
#include "compiler/import/gltf_validate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

namespace diorama::gltf {
namespace {

std::string type_name(const Json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

// Why index `n` into `count` elements named `target` is out of range.
std::string refers_past(std::string_view target, std::uint64_t n, std::size_t count) {
  const auto shown = std::min<std::uint64_t>(n, std::numeric_limits<std::size_t>::max());
  return "refers to " + item(target, static_cast<std::size_t>(shown)) +
         (count == 0 ? ", but there are none" : ", but there are only " + std::to_string(count));
}

// The top-level arrays glTF 2.0 defines.
constexpr std::array<std::string_view, 13> kArrays = {
    "accessors", "animations", "buffers",  "bufferViews", "cameras", "images",  "materials",
    "meshes",    "nodes",      "samplers", "scenes",      "skins",   "textures"};

// "2.0" -> {2, 0}; nullopt unless it matches ^[0-9]+\.[0-9]+$.
std::optional<std::pair<std::uint64_t, std::uint64_t>> parse_version(std::string_view v) {
  const std::size_t dot = v.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == v.size()) return std::nullopt;
  auto digits = [](std::string_view s) -> std::optional<std::uint64_t> {
    if (s.size() > 9) return std::nullopt;
    std::uint64_t n = 0;
    for (char c : s) {
      if (c < '0' || c > '9') return std::nullopt;
      n = n * 10 + static_cast<std::uint64_t>(c - '0');
    }
    return n;
  };
  auto major = digits(v.substr(0, dot));
  auto minor = digits(v.substr(dot + 1));
  if (!major || !minor) return std::nullopt;
  return std::pair{*major, *minor};
}

}  // namespace

int component_size(int component_type) {
  switch (component_type) {
    case kByte:
    case kUnsignedByte: return 1;
    case kShort:
    case kUnsignedShort: return 2;
    case kUnsignedInt:
    case kFloat: return 4;
    default: return 0;
  }
}

std::string_view component_name(int component_type) {
  switch (component_type) {
    case kByte: return "BYTE";
    case kUnsignedByte: return "UNSIGNED_BYTE";
    case kShort: return "SHORT";
    case kUnsignedShort: return "UNSIGNED_SHORT";
    case kUnsignedInt: return "UNSIGNED_INT";
    case kFloat: return "FLOAT";
    default: return "";
  }
}

std::string AccessorInfo::format() const {
  std::string f = "{" + type + ", " + std::string(component_name(component_type));
  if (normalized) f += " normalized";
  return f + "}";
}

void Reporter::error(Code code, std::string_view place, std::string_view message) {
  if (saturated()) {
    if (suppressed_++ == 0) {
      diags_.error(code, at_, label_ + ": further errors in this file are not listed");
    }
    return;
  }
  std::string text = label_ + ": ";
  if (!place.empty()) text += std::string(place) + ": ";
  text += message;
  diags_.error(code, at_, std::move(text));
}

void Reporter::warning(std::string_view place, std::string_view message) {
  warning(Code::ModelIgnored, place, message);
}

void Reporter::warning(Code code, std::string_view place, std::string_view message) {
  if (warnings_++ >= kMaxListed) return;
  std::string text = label_ + ": ";
  if (!place.empty()) text += std::string(place) + ": ";
  text += message;
  diags_.warning(code, at_, std::move(text));
}

void Reporter::warning_once(std::string_view key, std::string_view place,
                            std::string_view message) {
  if (std::find(warned_.begin(), warned_.end(), key) != warned_.end()) return;
  warned_.emplace_back(key);
  warning(place, message);
}

std::string item(std::string_view array_place, std::size_t i) {
  return std::string(array_place) + "[" + std::to_string(i) + "]";
}

std::string member(std::string_view place, std::string_view name) {
  if (place.empty()) return std::string(name);
  return std::string(place) + "." + std::string(name);
}

std::string in_quotes(std::string_view s) {
  std::string out = "'";
  out += s;
  out += "'";
  return out;
}

std::optional<std::uint64_t> as_uint(const Json& j) {
  if (j.is_number_unsigned()) return j.get<std::uint64_t>();
  if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    if (v < 0) return std::nullopt;
    return static_cast<std::uint64_t>(v);
  }
  if (j.is_number_float()) {
    const double v = j.get<double>();
    // Exactly representable integers only; 2^53 bounds every glTF count and offset.
    if (!(v >= 0.0 && v <= 9007199254740992.0) || std::floor(v) != v) return std::nullopt;
    return static_cast<std::uint64_t>(v);
  }
  return std::nullopt;
}

Object::Object(Reporter& r, const Json* j, std::string place)
    : r_(r), j_(j), place_(std::move(place)) {
  if (j_ && !j_->is_object()) {
    r_.error(Code::ModelMalformed, place_, "must be a JSON object, not " + type_name(*j_));
    j_ = nullptr;
  }
}

const Json* Object::get(std::string_view key) const {
  if (!j_) return nullptr;
  const auto it = j_->find(key);
  return it == j_->end() ? nullptr : &*it;
}

const Json* Object::present(std::string_view key, bool required) {
  const Json* v = get(key);
  if (!v && required && j_) {
    r_.error(Code::ModelMalformed, place_, "lacks the required " + in_quotes(key));
  }
  return v;
}

std::optional<std::uint64_t> Object::uint(std::string_view key, bool required, std::uint64_t min,
                                          std::uint64_t max) {
  const Json* v = present(key, required);
  if (!v) return std::nullopt;
  const auto n = as_uint(*v);
  if (!n) {
    r_.error(Code::ModelMalformed, at(key),
             "must be a non-negative integer, not " + (v->is_number() ? v->dump() : type_name(*v)));
    return std::nullopt;
  }
  if (*n < min || *n > max) {
    r_.error(Code::ModelRange, at(key),
             std::to_string(*n) + " is out of range [" + std::to_string(min) + ", " +
                 std::to_string(max) + "]");
    return std::nullopt;
  }
  return n;
}

std::optional<std::size_t> Object::index(std::string_view key, std::size_t count,
                                         std::string_view target, bool required) {
  const auto n = uint(key, required);
  if (!n) return std::nullopt;
  if (*n >= count) {
    r_.error(Code::ModelRange, at(key), refers_past(target, *n, count));
    return std::nullopt;
  }
  return static_cast<std::size_t>(*n);
}

std::optional<double> Object::number(std::string_view key, bool required) {
  const Json* v = present(key, required);
  if (!v) return std::nullopt;
  if (!v->is_number()) {
    r_.error(Code::ModelMalformed, at(key), "must be a number, not " + type_name(*v));
    return std::nullopt;
  }
  const double d = v->get<double>();
  if (!std::isfinite(d)) {
    r_.error(Code::ModelMalformed, at(key), "is not finite");
    return std::nullopt;
  }
  return d;
}

std::optional<std::string> Object::string(std::string_view key, bool required) {
  const Json* v = present(key, required);
  if (!v) return std::nullopt;
  if (!v->is_string()) {
    r_.error(Code::ModelMalformed, at(key), "must be a string, not " + type_name(*v));
    return std::nullopt;
  }
  return v->get<std::string>();
}

std::optional<bool> Object::boolean(std::string_view key) {
  const Json* v = get(key);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) {
    r_.error(Code::ModelMalformed, at(key), "must be a boolean, not " + type_name(*v));
    return std::nullopt;
  }
  return v->get<bool>();
}

const Json* Object::array(std::string_view key, bool required, bool non_empty) {
  const Json* v = present(key, required);
  if (!v) return nullptr;
  if (!v->is_array()) {
    r_.error(Code::ModelMalformed, at(key), "must be an array, not " + type_name(*v));
    return nullptr;
  }
  if (non_empty && v->empty()) {
    r_.error(Code::ModelMalformed, at(key), "must not be empty (leave it out instead)");
    return nullptr;
  }
  return v;
}

const Json* Object::object(std::string_view key, bool required) {
  const Json* v = present(key, required);
  if (!v) return nullptr;
  if (!v->is_object()) {
    r_.error(Code::ModelMalformed, at(key), "must be an object, not " + type_name(*v));
    return nullptr;
  }
  return v;
}

std::optional<std::vector<double>> Object::numbers(std::string_view key, std::size_t length,
                                                   bool required) {
  const Json* a = array(key, required);
  if (!a) return std::nullopt;
  if (a->size() != length) {
    r_.error(Code::ModelMalformed, at(key),
             "must hold " + std::to_string(length) + " numbers, not " + std::to_string(a->size()));
    return std::nullopt;
  }
  std::vector<double> out;
  out.reserve(length);
  for (std::size_t i = 0; i < a->size(); ++i) {
    const Json& e = (*a)[i];
    if (!e.is_number() || !std::isfinite(e.get<double>())) {
      r_.error(Code::ModelMalformed, item(at(key), i),
               e.is_number() ? "is not finite" : "must be a number, not " + type_name(e));
      return std::nullopt;
    }
    out.push_back(e.get<double>());
  }
  return out;
}

std::optional<std::vector<std::size_t>> Object::indices(std::string_view key, std::size_t count,
                                                        std::string_view target, bool required) {
  const Json* a = array(key, required);
  if (!a) return std::nullopt;
  std::vector<std::size_t> out;
  bool ok = true;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string place = item(at(key), i);
    const auto n = as_uint((*a)[i]);
    if (!n) {
      r_.error(Code::ModelMalformed, place, "must be an index (a non-negative integer)");
      ok = false;
    } else if (*n >= count) {
      r_.error(Code::ModelRange, place, refers_past(target, *n, count));
      ok = false;
    } else {
      out.push_back(static_cast<std::size_t>(*n));
    }
  }
  if (!ok) return std::nullopt;
  // Sorted, not pairwise: the lists can be long.
  std::vector<std::size_t> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  if (const auto dup = std::adjacent_find(sorted.begin(), sorted.end()); dup != sorted.end()) {
    r_.error(Code::ModelMalformed, at(key), "lists " + item(target, *dup) + " twice");
    return std::nullopt;
  }
  return out;
}

void Object::require_missing(std::string_view key, std::string_view because) {
  if (has(key)) r_.error(Code::ModelMalformed, at(key), because);
}

std::size_t Doc::count(std::string_view array) const {
  const auto it = counts.find(array);
  return it == counts.end() ? 0 : it->second;
}

const Json* Doc::element(std::string_view array, std::size_t i) const {
  if (i >= count(array)) return nullptr;
  return &root.find(array)->at(i);
}

void Doc::use_view(std::size_t view, ViewUse use, std::string_view place) {
  if (view >= view_use.size()) return;
  static constexpr std::array<std::string_view, 5> kNames = {"none", "vertex data", "index data",
                                                             "image data", "other data"};
  ViewUse& u = view_use[view];
  if (u != ViewUse::None && u != use) {
    r.error(Code::ModelMalformed, place,
            "uses bufferViews[" + std::to_string(view) + "] for " +
                std::string(kNames[static_cast<std::size_t>(use)]) + ", but it holds " +
                std::string(kNames[static_cast<std::size_t>(u)]));
    return;
  }
  u = use;
}

void check_asset(Doc& d) {
  Object root(d.r, &d.root, "");
  Object asset(d.r, root.object("asset", true), "asset");
  if (asset.valid()) {
    const auto version = asset.string("version", true);
    if (version) {
      const auto v = parse_version(*version);
      if (!v) {
        d.r.error(Code::ModelMalformed, "asset.version",
                  in_quotes(*version) + " is not of the form major.minor");
      } else if (v->first != 2) {
        d.r.error(Code::ModelUnsupported, "asset.version",
                  "glTF " + *version + " is not supported; only glTF 2.x is read");
      } else if (v->second != 0) {
        d.r.warning("asset.version", "glTF " + *version + " is read as glTF 2.0");
      }
      if (const auto min = asset.string("minVersion", false)) {
        const auto m = parse_version(*min);
        if (!m) {
          d.r.error(Code::ModelMalformed, "asset.minVersion",
                    in_quotes(*min) + " is not of the form major.minor");
        } else if (v && *m > *v) {
          d.r.error(Code::ModelMalformed, "asset.minVersion",
                    *min + " is greater than asset.version " + *version);
        } else if (*m > std::pair<std::uint64_t, std::uint64_t>{2, 0}) {
          d.r.error(Code::ModelUnsupported, "asset.minVersion",
                    "the file requires glTF " + *min + "; this importer reads glTF 2.0");
        }
      }
    }
  }

  // The extensions the importer reads (gltf_extract.cpp's materials); every other is ignored.
  const std::set<std::string> kReadExtensions = {"KHR_materials_unlit", "KHR_texture_transform"};
  std::set<std::string> used;
  if (const Json* u = root.array("extensionsUsed", false)) {
    for (std::size_t i = 0; i < u->size(); ++i) {
      const Json& e = (*u)[i];
      if (!e.is_string()) {
        d.r.error(Code::ModelMalformed, item("extensionsUsed", i), "must be a string");
      } else if (!used.insert(e.get<std::string>()).second) {
        d.r.error(Code::ModelMalformed, item("extensionsUsed", i),
                  "repeats " + in_quotes(e.get<std::string>()));
      }
    }
  }
  std::set<std::string> required;
  if (const Json* q = root.array("extensionsRequired", false)) {
    for (std::size_t i = 0; i < q->size(); ++i) {
      const Json& e = (*q)[i];
      const std::string place = item("extensionsRequired", i);
      if (!e.is_string()) {
        d.r.error(Code::ModelMalformed, place, "must be a string");
        continue;
      }
      const std::string name = e.get<std::string>();
      required.insert(name);
      if (!used.count(name)) {
        d.r.error(Code::ModelMalformed, place,
                  in_quotes(name) + " is required but not in extensionsUsed");
      }
      // Only the material extensions the importer reads can be honoured when required.
      if (!kReadExtensions.count(name)) {
        d.r.error(Code::ModelUnsupported, place,
                  "requires extension " + in_quotes(name) + ", which this importer does not support");
      }
    }
  }
  std::string ignored;
  std::size_t listed = 0;
  for (const std::string& name : used) {
    if (required.count(name) || kReadExtensions.count(name)) continue;
    if (listed++ < 8) ignored += (ignored.empty() ? "" : ", ") + in_quotes(name);
  }
  if (listed > 8) ignored += " and " + std::to_string(listed - 8) + " more";
  if (listed > 0) {
    d.r.warning("extensionsUsed", std::string(listed == 1 ? "extension " : "extensions ") +
                                      ignored + (listed == 1 ? " is" : " are") + " ignored");
  }

  for (std::string_view name : kArrays) {
    d.counts[std::string(name)] = 0;
    if (const Json* a = root.array(name, false)) d.counts[std::string(name)] = a->size();
  }
  root.index("scene", d.count("scenes"), "scenes", false);
}

void check_buffer_views(Doc& d) {
  const std::size_t n = d.count("bufferViews");
  d.views.assign(n, {});
  d.view_use.assign(n, ViewUse::None);
  d.view_vertex_accessors.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t before = d.r.errors();
    Object o(d.r, d.element("bufferViews", i), item("bufferViews", i));
    if (!o.valid()) continue;
    BufferViewInfo& v = d.views[i];
    const auto buffer = o.index("buffer", d.count("buffers"), "buffers", true);
    const auto length = o.uint("byteLength", true, 1);
    const auto offset = o.uint("byteOffset", false).value_or(0);
    const auto stride = o.uint("byteStride", false, 4, 252);
    if (stride && *stride % 4 != 0) {
      d.r.error(Code::ModelMalformed, o.at("byteStride"),
                std::to_string(*stride) + " is not a multiple of 4");
    }
    if (const auto target = o.uint("target", false)) {
      if (*target == kArrayBuffer) {
        d.view_use[i] = ViewUse::Vertex;
      } else if (*target == kElementArrayBuffer) {
        d.view_use[i] = ViewUse::Index;
      } else {
        d.r.warning(o.at("target"), std::to_string(*target) + " is not a buffer target; ignored");
      }
      v.target = static_cast<int>(std::min<std::uint64_t>(*target, 1u << 30));
    }
    if (!buffer || !length) continue;
    // Both terms are at most 2^53, so the sum cannot wrap.
    if (offset + *length > d.buffer_lengths[*buffer]) {
      d.r.error(Code::ModelRange, o.place(),
                "byteOffset " + std::to_string(offset) + " + byteLength " +
                    std::to_string(*length) + " exceeds buffers[" + std::to_string(*buffer) +
                    "] (" + std::to_string(d.buffer_lengths[*buffer]) + " bytes)");
    }
    if (stride && *stride > *length) {
      d.r.error(Code::ModelMalformed, o.at("byteStride"),
                std::to_string(*stride) + " exceeds byteLength " + std::to_string(*length));
    }
    v.buffer = *buffer;
    v.byte_offset = offset;
    v.byte_length = *length;
    v.byte_stride = stride.value_or(0);
    v.usable = d.r.errors() == before;
  }
}

namespace {

struct TypeShape {
  std::string_view name;
  int components;
  int columns;
};
constexpr std::array<TypeShape, 7> kTypes = {{{"SCALAR", 1, 1},
                                              {"VEC2", 2, 1},
                                              {"VEC3", 3, 1},
                                              {"VEC4", 4, 1},
                                              {"MAT2", 4, 2},
                                              {"MAT3", 9, 3},
                                              {"MAT4", 16, 4}}};

// tinygltf keeps these offsets in ints.
constexpr std::uint64_t kMaxInt = std::numeric_limits<std::int32_t>::max();

// Checks that `count` elements of `element` bytes at `offset` in `view` fit; sparse data is
// tightly packed, so stride == element there.
bool fits_view(Doc& d, const std::string& place, std::uint64_t offset, std::uint64_t count,
               std::uint64_t stride, std::uint64_t element, std::size_t view) {
  const BufferViewInfo& v = d.views[view];
  // count < 2^31, stride <= 2^53 / 2^31 cannot hold in general, so guard the product.
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() / 4;
  bool overflow = count > 0 && stride > 0 && (count - 1) > limit / stride;
  const std::uint64_t span = overflow ? 0 : offset + stride * (count - 1) + element;
  if (overflow || span > v.byte_length) {
    std::string what = "byteOffset " + std::to_string(offset) + " + ";
    if (stride == element) {
      what += std::to_string(count) + " x " + std::to_string(element) + " bytes";
    } else {
      what += std::to_string(count - 1) + " x stride " + std::to_string(stride) + " + " +
              std::to_string(element) + " bytes";
    }
    d.r.error(Code::ModelRange, place,
              what + " exceeds bufferView " + std::to_string(view) + " (" +
                  std::to_string(v.byte_length) + " bytes)");
    return false;
  }
  return true;
}

void check_sparse(Doc& d, Object& o, AccessorInfo& a) {
  Object sparse(d.r, o.object("sparse", false), o.at("sparse"));
  if (!sparse.valid()) return;
  a.sparse = true;
  const auto count = sparse.uint("count", true, 1);
  if (count && *count > a.count) {
    d.r.error(Code::ModelRange, sparse.at("count"),
              std::to_string(*count) + " replaced elements exceed the accessor's count " +
                  std::to_string(a.count));
  }
  Object idx(d.r, sparse.object("indices", true), sparse.at("indices"));
  Object val(d.r, sparse.object("values", true), sparse.at("values"));
  const std::size_t views = d.count("bufferViews");
  if (idx.valid()) {
    const auto view = idx.index("bufferView", views, "bufferViews", true);
    const auto offset = idx.uint("byteOffset", false, 0, kMaxInt).value_or(0);
    const auto type = idx.uint("componentType", true);
    if (type && *type != kUnsignedByte && *type != kUnsignedShort && *type != kUnsignedInt) {
      d.r.error(Code::ModelMalformed, idx.at("componentType"),
                std::to_string(*type) + " is not UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    } else if (type && view && count && d.views[*view].usable) {
      const int size = component_size(static_cast<int>(*type));
      if (d.views[*view].byte_stride != 0) {
        d.r.error(Code::ModelMalformed, idx.at("bufferView"),
                  "sparse indices' bufferView must not have a byteStride");
      }
      if ((d.views[*view].byte_offset + offset) % static_cast<std::uint64_t>(size) != 0) {
        d.r.error(Code::ModelMalformed, idx.at("byteOffset"),
                  "is not aligned to the component size " + std::to_string(size));
      }
      fits_view(d, idx.place(), offset, *count, size, size, *view);
      d.use_view(*view, ViewUse::Other, idx.at("bufferView"));
    }
  }
  if (val.valid()) {
    const auto view = val.index("bufferView", views, "bufferViews", true);
    const auto offset = val.uint("byteOffset", false, 0, kMaxInt).value_or(0);
    if (view && count && a.known_format && d.views[*view].usable) {
      if (d.views[*view].byte_stride != 0) {
        d.r.error(Code::ModelMalformed, val.at("bufferView"),
                  "sparse values' bufferView must not have a byteStride");
      }
      const int size = component_size(a.component_type);
      if ((d.views[*view].byte_offset + offset) % static_cast<std::uint64_t>(size) != 0) {
        d.r.error(Code::ModelMalformed, val.at("byteOffset"),
                  "is not aligned to the component size " + std::to_string(size));
      }
      fits_view(d, val.place(), offset, *count, a.element_size, a.element_size, *view);
      d.use_view(*view, ViewUse::Other, val.at("bufferView"));
    }
  }
}

}  // namespace

void check_accessors(Doc& d) {
  const std::size_t n = d.count("accessors");
  d.accessors.assign(n, {});
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t before = d.r.errors();
    Object o(d.r, d.element("accessors", i), item("accessors", i));
    if (!o.valid()) continue;
    AccessorInfo& a = d.accessors[i];
    const auto ctype = o.uint("componentType", true);
    const auto type = o.string("type", true);
    // tinygltf keeps counts and sparse counts in ints; nothing real comes close.
    const auto count = o.uint("count", true, 1, std::numeric_limits<std::int32_t>::max());
    a.normalized = o.boolean("normalized").value_or(false);
    a.buffer_view = o.index("bufferView", d.count("bufferViews"), "bufferViews", false);
    a.byte_offset = o.uint("byteOffset", false).value_or(0);
    if (o.has("byteOffset") && !o.has("bufferView")) {
      d.r.error(Code::ModelMalformed, o.at("byteOffset"), "is given without a bufferView");
    }
    bool known_type = false;
    if (ctype) {
      a.component_type = static_cast<int>(std::min<std::uint64_t>(*ctype, 1u << 30));
      if (component_size(a.component_type) == 0) {
        d.r.warning(
            o.at("componentType"),
            std::to_string(*ctype) + " is not a glTF component type; the accessor is unusable");
      }
    }
    if (type) {
      a.type = *type;
      for (const TypeShape& t : kTypes) {
        if (t.name == *type) {
          a.components = t.components;
          a.columns = t.columns;
          known_type = true;
        }
      }
      if (!known_type) {
        d.r.warning(o.at("type"),
                    in_quotes(*type) + " is not a glTF accessor type; the accessor is unusable");
      }
    }
    if (count) a.count = *count;
    a.known_format = known_type && component_size(a.component_type) != 0 && count.has_value();
    if (a.normalized && (a.component_type == kFloat || a.component_type == kUnsignedInt)) {
      d.r.error(Code::ModelMalformed, o.at("normalized"),
                "only BYTE, UNSIGNED_BYTE, SHORT and UNSIGNED_SHORT accessors can be normalized");
    }
    if (a.known_format) {
      const int size = component_size(a.component_type);
      const int rows = a.components / a.columns;
      // Matrix columns start on 4-byte boundaries, so small matrices carry padding.
      const int column_bytes = a.columns > 1 ? (rows * size + 3) / 4 * 4 : rows * size;
      a.element_size = static_cast<std::uint64_t>(column_bytes * a.columns);
      const auto min = o.numbers("min", static_cast<std::size_t>(a.components), false);
      const auto max = o.numbers("max", static_cast<std::size_t>(a.components), false);
      a.has_bounds = min && max;
    }
    if (a.known_format && a.buffer_view && d.views[*a.buffer_view].usable) {
      const BufferViewInfo& v = d.views[*a.buffer_view];
      const auto size = static_cast<std::uint64_t>(component_size(a.component_type));
      if (a.byte_offset % size != 0) {
        d.r.error(Code::ModelMalformed, o.at("byteOffset"),
                  std::to_string(a.byte_offset) + " is not a multiple of the component size " +
                      std::to_string(size));
      } else if ((v.byte_offset + a.byte_offset) % size != 0) {
        d.r.error(Code::ModelMalformed, o.place(),
                  "bufferView offset " + std::to_string(v.byte_offset) + " + byteOffset " +
                      std::to_string(a.byte_offset) + " is not a multiple of the component size " +
                      std::to_string(size));
      }
      if (a.columns > 1 && a.byte_offset % 4 != 0) {
        d.r.error(Code::ModelMalformed, o.at("byteOffset"),
                  "matrix accessors must start on a 4-byte boundary");
      }
      if (v.byte_stride != 0 && v.byte_stride < a.element_size) {
        d.r.error(Code::ModelMalformed, o.place(),
                  "bufferView " + std::to_string(*a.buffer_view) + " byteStride " +
                      std::to_string(v.byte_stride) + " is less than the element size " +
                      std::to_string(a.element_size));
      } else {
        const std::uint64_t stride = v.byte_stride != 0 ? v.byte_stride : a.element_size;
        fits_view(d, o.place(), a.byte_offset, a.count, stride, a.element_size, *a.buffer_view);
      }
    }
    check_sparse(d, o, a);
    const bool view_ok = !a.buffer_view || d.views[*a.buffer_view].usable;
    a.usable = a.known_format && view_ok && d.r.errors() == before;
  }
}

void check_textures_and_samplers(Doc& d) {
  for (std::size_t i = 0; i < d.count("samplers"); ++i) {
    Object o(d.r, d.element("samplers", i), item("samplers", i));
    auto check_enum = [&](std::string_view key, std::initializer_list<std::uint64_t> allowed) {
      const auto v = o.uint(key, false);
      if (v && std::find(allowed.begin(), allowed.end(), *v) == allowed.end()) {
        d.r.error(Code::ModelMalformed, o.at(key),
                  std::to_string(*v) + " is not a valid " + std::string(key));
      }
    };
    check_enum("magFilter", {9728, 9729});
    check_enum("minFilter", {9728, 9729, 9984, 9985, 9986, 9987});
    check_enum("wrapS", {33071, 33648, 10497});
    check_enum("wrapT", {33071, 33648, 10497});
  }
  for (std::size_t i = 0; i < d.count("textures"); ++i) {
    Object o(d.r, d.element("textures", i), item("textures", i));
    o.index("sampler", d.count("samplers"), "samplers", false);
    o.index("source", d.count("images"), "images", false);
  }
}

std::optional<Validated> validate_document(const Json& root, const ResourceInput& in, Reporter& r) {
  Doc d(root, r);
  const std::size_t before = r.errors();
  check_asset(d);
  Validated out;
  check_buffers(d, in, out.buffers);
  check_buffer_views(d);
  check_accessors(d);
  check_images(d, in, out.images);
  for (std::size_t i = 0; i < out.images.size(); ++i) {
    // tinygltf hands the image loader a pointer into the buffer: it must have real data.
    if (out.images[i].source != ImageSource::BufferView) continue;
    const BufferViewInfo& v = d.views[out.images[i].buffer_view];
    if (out.buffers[v.buffer].source == BufferSource::Placeholder) {
      r.error(
          Code::ModelRange, item("images", i),
          "its bufferView lies in buffers[" + std::to_string(v.buffer) + "], which has no data");
    }
  }
  check_textures_and_samplers(d);
  check_materials(d);
  check_meshes(d);
  check_nodes_and_scenes(d);
  check_skins(d);
  check_cameras(d);
  check_animations(d);
  if (r.errors() != before) return std::nullopt;
  out.viewless_indices = std::move(d.viewless_indices);
  out.accessors = std::move(d.accessors);
  out.views = std::move(d.views);
  return out;
}

}  // namespace diorama::gltf
