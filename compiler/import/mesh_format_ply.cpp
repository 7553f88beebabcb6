// The checked PLY reader: see compiler/import/mesh_formats.h and compiler/import/import_mesh.cpp.
// Like the other readers (mesh_formats.cpp) it keeps the rules under which OpenMesh's reader
// (used until issue 10) read the same bytes correctly.
#include <bit>
#include <cfloat>
#include <cmath>
#include <utility>

#include "compiler/import/mesh_formats.h"

namespace diorama::mesh_io {

// ---------------------------------------------------------------------------------------------
// PLY (ASCII and binary, either byte order): the header, then each element's records in turn.
// Properties that are not needed are skipped by their size (or token, in ASCII).

namespace {

enum class PlyType : std::uint8_t { I8, U8, I16, U16, I32, U32, F32, F64, Bad };

PlyType ply_type(std::string_view s) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::I8},   {"int8", PlyType::I8},     {"uchar", PlyType::U8},   {"uint8", PlyType::U8},
      {"short", PlyType::I16}, {"int16", PlyType::I16},   {"ushort", PlyType::U16}, {"uint16", PlyType::U16},
      {"int", PlyType::I32},   {"int32", PlyType::I32},   {"uint", PlyType::U32},   {"uint32", PlyType::U32},
      {"float", PlyType::F32}, {"float32", PlyType::F32}, {"double", PlyType::F64}, {"float64", PlyType::F64}};
  for (const auto& [name, type] : kNames)
    if (s == name) return type;
  return PlyType::Bad;
}
constexpr std::size_t kPlySize[] = {1, 1, 2, 2, 4, 4, 4, 8};
constexpr const char* kPlyName[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
bool is_float(PlyType t) { return t == PlyType::F32 || t == PlyType::F64; }

struct PlyProp {
  std::string name;
  PlyType type = PlyType::Bad;
  bool list = false;
  PlyType count_type = PlyType::Bad;
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProp> props;
};

// One value after another from the data, in the file's encoding.
class PlyData {
 public:
  PlyData(std::string_view data, bool ascii, bool big) : data_(data), ascii_(ascii), big_(big) {}
  // false at the end of the data or for text that is not a number of its kind.
  bool real(PlyType t, double& out) {
    if (ascii_) {
      float f;
      if (!token() || !nums_.real(tok_, f)) return false;
      out = f;  // OpenMesh reads ASCII coordinates as float whatever their declared type
      return true;
    }
    if (!is_float(t)) {
      long long i;
      if (!integer(t, i)) return false;
      out = static_cast<double>(i);
      return true;
    }
    std::uint64_t bits;
    if (!raw(kPlySize[static_cast<int>(t)], bits)) return false;
    out = t == PlyType::F32 ? double(std::bit_cast<float>(static_cast<std::uint32_t>(bits)))
                            : std::bit_cast<double>(bits);
    return true;
  }
  bool integer(PlyType t, long long& out) {
    if (ascii_) return token() && Numbers::integer(tok_, out);
    std::uint64_t bits;
    const std::size_t n = kPlySize[static_cast<int>(t)];
    if (is_float(t) || !raw(n, bits)) return false;
    const bool is_signed = t == PlyType::I8 || t == PlyType::I16 || t == PlyType::I32;
    const std::uint64_t sign = 1ull << (8 * n - 1);
    out = is_signed && (bits & sign) ? static_cast<long long>(bits) - static_cast<long long>(sign << 1)
                                     : static_cast<long long>(bits);
    return true;
  }
  bool skip(PlyType t) {
    std::uint64_t bits;
    return ascii_ ? token() : raw(kPlySize[static_cast<int>(t)], bits);
  }

 private:
  bool token() {
    while (pos_ < data_.size() && is_space(data_[pos_])) ++pos_;
    const std::size_t b = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_])) ++pos_;
    tok_ = data_.substr(b, pos_ - b);
    return !tok_.empty();
  }
  bool raw(std::size_t n, std::uint64_t& out) {
    if (data_.size() - pos_ < n) return false;
    out = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(data_[pos_ + (big_ ? i : n - 1 - i)]));
      out = (out << 8) | byte;
    }
    pos_ += n;
    return true;
  }
  std::string_view data_;
  std::string_view tok_;
  std::size_t pos_ = 0;
  bool ascii_, big_;
  Numbers nums_;
};

}  // namespace

bool parse_ply(std::string_view text, FileMesh& fm, const Reporter& r) {
  LineReader lines{text};
  std::string_view line;
  std::vector<std::string_view> tok;
  std::vector<PlyElement> elements;
  std::string format;
  bool ended = false;
  while (!ended && lines.next(line)) {
    split(line, tok);
    const std::string where = "header line " + std::to_string(lines.number) + ": ";
    if (lines.number == 1) {
      if (tok.size() != 1 || tok[0] != "ply") return r.fail(Code::ModelMalformed, "the file does not start with 'ply'");
      continue;
    }
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") {
      ended = true;
    } else if (tok[0] == "format") {
      float version = 0;
      if (tok.size() != 3 || !Numbers().real(tok[2], version) ||
          (tok[1] != "ascii" && tok[1] != "binary_little_endian" && tok[1] != "binary_big_endian"))
        return r.fail(Code::ModelMalformed,
                      where + "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      format = std::string(tok[1]);
    } else if (tok[0] == "element") {
      long long count = 0;
      if (tok.size() != 3 || !Numbers::integer(tok[2], count) || count < 0 || count > 0xFFFFFFFFll)
        return r.fail(Code::ModelMalformed, where + "expected 'element NAME COUNT'");
      elements.push_back({std::string(tok[1]), static_cast<std::uint64_t>(count), {}});
    } else if (tok[0] == "property") {
      if (elements.empty()) return r.fail(Code::ModelMalformed, where + "a property before any element");
      PlyProp p;
      if (tok.size() == 5 && tok[1] == "list") {
        p = {std::string(tok[4]), ply_type(tok[3]), true, ply_type(tok[2])};
        if (p.count_type == PlyType::Bad || is_float(p.count_type))
          return r.fail(Code::ModelMalformed, where + "list count type " + quote(tok[2]) + " is not an integer type");
      } else if (tok.size() == 3) {
        p = {std::string(tok[2]), ply_type(tok[1]), false, PlyType::Bad};
      } else {
        return r.fail(Code::ModelMalformed, where + "expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      }
      if (p.type == PlyType::Bad)
        return r.fail(Code::ModelMalformed, where + "unknown property type in " + quote(line));
      elements.back().props.push_back(p);
    } else {
      return r.fail(Code::ModelMalformed, where + "unknown header keyword " + quote(tok[0]));
    }
  }
  if (!ended) return r.fail(Code::ModelMalformed, "the header has no end_header line");
  if (format.empty()) return r.fail(Code::ModelMalformed, "the header has no format line");
  const bool ascii = format == "ascii";
  const std::string_view body = text.substr(lines.pos > text.size() ? text.size() : lines.pos);

  // Which elements OpenMesh reads: everything up to the face element (it stops there).
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  std::size_t used = 0;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex" || e.name == "face") {
      const PlyElement*& slot = e.name == "vertex" ? vertex : face;
      if (slot) return r.fail(Code::ModelUnsupported, "more than one '" + e.name + "' element");
      slot = &e;
    }
    if (face) break;
    ++used;
  }
  if (face) ++used;
  if (!vertex) return r.fail(Code::ModelMalformed, "no 'vertex' element");
  if (face && face < vertex)
    return r.fail(Code::ModelUnsupported, "the 'face' element comes before the 'vertex' element");
  for (std::size_t i = used; i < elements.size(); ++i) r.warn("element '" + elements[i].name + "' is ignored");

  int xyz[3] = {-1, -1, -1}, nrm[3] = {-1, -1, -1}, tex[2] = {-1, -1}, indices = -1;
  bool colours = false;
  std::uint64_t min_bytes = 0;
  for (std::size_t ei = 0; ei < used; ++ei) {
    const PlyElement& e = elements[ei];
    std::uint64_t record = 0;
    for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
      const PlyProp& p = e.props[pi];
      const int idx = static_cast<int>(pi);
      record += ascii ? 2 : kPlySize[static_cast<int>(p.list ? p.count_type : p.type)];
      if (&e == face && p.list && (p.name == "vertex_indices" || p.name == "vertex_index") && indices < 0) {
        // OpenMesh forgets face properties declared before the indices and then misreads them.
        if (idx != 0)
          return r.fail(Code::ModelUnsupported,
                        "face property '" + e.props[0].name + "' before vertex_indices is not supported");
        indices = idx;
        if (is_float(p.type)) return r.fail(Code::ModelMalformed, "face vertex indices have a floating-point type");
        // OpenMesh reads list counts of these types only; ASCII data does not depend on them.
        if (!ascii && p.count_type != PlyType::U8 && p.count_type != PlyType::U16 && p.count_type != PlyType::I32)
          return r.fail(Code::ModelUnsupported, "binary list count type '" + std::string(kPlyName[int(p.count_type)]) +
                                                    "' is not supported (use uchar, ushort or int)");
        continue;
      }
      if (p.list)
        return r.fail(Code::ModelUnsupported,
                      "list property '" + p.name + "' on element '" + e.name + "' is not supported");
      if (p.name.starts_with("red") || p.name.starts_with("green") || p.name.starts_with("blue") ||
          p.name.starts_with("diffuse_") || p.name == "alpha")
        colours = true;
      if (&e != vertex) continue;
      static constexpr std::string_view kXyz[3] = {"x", "y", "z"}, kN[3] = {"nx", "ny", "nz"};
      for (int k = 0; k < 3; ++k) {
        if (p.name == kXyz[k]) xyz[k] = idx;
        if (p.name == kN[k]) nrm[k] = idx;
      }
      if (p.name == "u" || p.name == "s" || p.name == "texture_u") tex[0] = idx;
      if (p.name == "v" || p.name == "t" || p.name == "texture_v") tex[1] = idx;
    }
    // Refuse counts the data cannot hold before anything is sized by them.
    if (record != 0 && e.count > (body.size() + record) / record)
      return r.fail(Code::ModelMalformed, "the header declares " + std::to_string(e.count) + " '" + e.name +
                                              "' elements, more than the file's " + std::to_string(body.size()) +
                                              " bytes of data can hold");
    min_bytes += e.count * record;
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) return r.fail(Code::ModelMalformed, "the vertex element lacks x, y or z");
  if (face && indices < 0) return r.fail(Code::ModelUnsupported, "the face element has no vertex_indices list");
  if (!ascii) {
    for (int k : xyz)
      if (!is_float(vertex->props[static_cast<std::size_t>(k)].type))
        return r.fail(Code::ModelUnsupported, "binary integer vertex coordinates are not supported");
  }
  if (min_bytes > body.size() + 2)
    return r.fail(Code::ModelMalformed,
                  "the header declares more data than the file's " + std::to_string(body.size()) + " bytes hold");

  const bool with_normals = nrm[0] >= 0 && nrm[1] >= 0 && nrm[2] >= 0;
  const bool with_uvs = tex[0] >= 0 && tex[1] >= 0;
  PlyData data(body, ascii, format == "binary_big_endian");
  std::vector<std::uint32_t> scratch;
  const std::uint64_t nv = vertex->count;
  // What each vertex property is to us: 0-2 position, 3-5 normal, 6-7 uv, -1 nothing.
  std::vector<int> role(vertex->props.size(), -1);
  for (int k = 0; k < 3; ++k) {
    role[static_cast<std::size_t>(xyz[k])] = k;
    if (with_normals) role[static_cast<std::size_t>(nrm[k])] = 3 + k;
    if (k < 2 && with_uvs) role[static_cast<std::size_t>(tex[k])] = 6 + k;
  }
  for (std::size_t ei = 0; ei < used; ++ei) {
    const PlyElement& e = elements[ei];
    for (std::uint64_t i = 0; i < e.count; ++i) {
      auto where = [&] { return "'" + e.name + "' " + std::to_string(i) + ": "; };
      float value[8] = {};
      for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProp& p = e.props[pi];
        const int idx = static_cast<int>(pi);
        if (&e == face && idx == indices) {
          long long n = 0;
          if (!data.integer(p.count_type, n) || n < 0)
            return r.fail(Code::ModelMalformed, where() + "the corner count is missing or not a count");
          ++fm.declared_faces;
          const std::size_t first = fm.corners.size();
          for (long long c = 0; c < n; ++c) {
            long long vi = 0;
            if (!data.integer(p.type, vi))
              return r.fail(Code::ModelMalformed, where() + "the file ends inside the face");
            if (vi < 0 || static_cast<std::uint64_t>(vi) >= nv)
              return r.fail(Code::ModelRange, where() + "vertex index " + std::to_string(vi) + " is out of range (" +
                                                  std::to_string(nv) + " vertices)");
            fm.corners.push_back(static_cast<std::uint32_t>(vi));
          }
          bool degenerate = false, repeats = false;
          distinct_corners(fm.corners.data() + first, fm.corners.data() + fm.corners.size(), scratch, degenerate,
                           repeats);
          if (degenerate) {
            fm.corners.resize(first);
            ++fm.degenerate;
          } else if (repeats) {
            return r.fail(Code::ModelDropped, where() + "a vertex repeats in the face (a face must not touch itself)");
          } else {
            fm.end_face();
          }
          continue;
        }
        const int what = &e == vertex ? role[pi] : -1;
        if (what < 0) {
          if (!data.skip(p.type))
            return r.fail(Code::ModelMalformed, where() + "the data ends early or is not a number");
          continue;
        }
        double v = 0;
        // Checked as a double: converting one outside float's range would be undefined.
        if (!data.real(p.type, v) || !std::isfinite(v) || std::fabs(v) > double(FLT_MAX))
          return r.fail(Code::ModelMalformed, where() + "property '" + p.name + "' is missing or not a finite number");
        value[what] = static_cast<float>(v);
      }
      if (&e != vertex) continue;
      fm.positions.push_back({value[0], value[1], value[2]});
      if (with_normals) fm.normals.push_back({value[3], value[4], value[5]});
      if (with_uvs) fm.uvs.push_back(flip_v(value[6], value[7]));
    }
  }
  fm.normal_binding = with_normals ? Binding::PerVertex : Binding::None;
  fm.uv_binding = with_uvs ? Binding::PerVertex : Binding::None;
  if (colours) r.warn("colours are ignored");
  if (fm.face_count() == 0 && nv > 0)
    return r.fail(Code::ModelEmpty,
                  "no faces, only " + std::to_string(nv) + " vertices: points/lines are not supported");
  return true;
}

}  // namespace diorama::mesh_io
