// The checked mesh readers: see compiler/import/mesh_formats.h and compiler/import/import_mesh.cpp.
// Each reader keeps the rules under which OpenMesh's reader (used until issue 10) read the same
// bytes correctly, so that what we accept
// is exactly what it reads correctly. OBJ, OFF and STL are here; PLY is in mesh_format_ply.cpp.
#include "compiler/import/mesh_formats.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

namespace diorama::mesh_io {

glm::vec2 flip_v(float u, float v) { return {u, 1.0f - v}; }

std::string quote(std::string_view s) { return "'" + std::string(s.substr(0, 40)) + (s.size() > 40 ? "...'" : "'"); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

void split(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    const std::size_t b = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
}

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

bool Numbers::real(std::string_view token, float& out) {
  // The grammar a classic-locale istream accepts as a whole token: [+-] digits [. digits]
  // [e|E [+-] digits], with a digit before the exponent. from_chars rounds as its strtof does;
  // where from_chars calls the value out of range, strtof gives +-0 (accepted) for an
  // underflow and infinity (refused) for an overflow, told apart here by the decimal exponent
  // of the first significant digit. Like the istream, leading whitespace is skipped.
  while (!token.empty() && is_space(token.front())) token.remove_prefix(1);
  const std::size_t n = token.size();
  std::size_t i = 0, digits = 0;
  long long lead = 0;  // the power of ten of the first non-zero digit
  bool nonzero = false;
  std::size_t int_digits = 0;
  if (i < n && (token[i] == '+' || token[i] == '-')) ++i;
  for (; i < n && is_digit(token[i]); ++i, ++digits) {
    if (!nonzero && token[i] != '0') nonzero = true;
    if (nonzero) ++int_digits;
  }
  if (nonzero) lead = static_cast<long long>(int_digits) - 1;
  if (i < n && token[i] == '.') {
    long long place = -1;
    for (++i; i < n && is_digit(token[i]); ++i, ++digits, --place) {
      if (!nonzero && token[i] != '0') {
        nonzero = true;
        lead = place;
      }
    }
  }
  if (digits == 0) return false;
  long long exponent = 0;
  if (i < n && (token[i] == 'e' || token[i] == 'E')) {
    ++i;
    const bool negative = i < n && token[i] == '-';
    if (i < n && (token[i] == '+' || token[i] == '-')) ++i;
    std::size_t exponent_digits = 0;
    for (; i < n && is_digit(token[i]); ++i, ++exponent_digits)
      exponent = std::min<long long>(exponent * 10 + (token[i] - '0'), 1'000'000'000);  // saturates
    if (exponent_digits == 0) return false;
    if (negative) exponent = -exponent;
  }
  if (i != n) return false;
  // from_chars takes no '+'; the grammar above leaves a digit or '.' after one.
  const char* begin = token.data() + (token.front() == '+' ? 1 : 0);
  const auto r = std::from_chars(begin, token.data() + n, out);
  if (r.ec == std::errc() && r.ptr == token.data() + n) return true;
  if (r.ec != std::errc::result_out_of_range || lead + exponent >= 0) return false;
  out = token.front() == '-' ? -0.0f : 0.0f;
  return true;
}

bool Numbers::integer(std::string_view token, long long& out) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  const auto r = std::from_chars(token.data(), token.data() + token.size(), out);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

void distinct_corners(const std::uint32_t* begin, const std::uint32_t* end, std::vector<std::uint32_t>& scratch,
                      bool& degenerate, bool& repeats) {
  scratch.assign(begin, end);
  std::sort(scratch.begin(), scratch.end());
  const auto distinct = static_cast<std::size_t>(std::unique(scratch.begin(), scratch.end()) - scratch.begin());
  degenerate = distinct < 3;
  repeats = distinct != scratch.size();
}

// ---------------------------------------------------------------------------------------------
// OBJ

namespace {

// A line as OpenMesh sees it: it trims only " \t\r\n" and skips a line that then starts with
// '#' or any other whitespace (a vertical tab, say, by its own isspace call, mirrored here).
// Returns the line from its keyword on, or nothing for a line it skips.
std::string_view obj_content(std::string_view line) {
  const std::size_t b = line.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos || line[b] == '#' || std::isspace(static_cast<unsigned char>(line[b])) != 0)
    return {};
  return line.substr(b);
}

// The first token of obj_content's result: the line's keyword.
std::string_view obj_keyword(std::string_view content) {
  std::size_t e = 0;
  while (e < content.size() && !is_space(content[e])) ++e;
  return content.substr(0, e);
}

}  // namespace

bool parse_obj(std::string_view text, FileMesh& fm, const Reporter& r) {
  Numbers nums;
  std::vector<std::string_view> tok;
  std::size_t points_lines = 0, colours = 0, face_lines = 0, face_bytes = 0;
  bool materials = false;
  std::set<std::string> unknown;

  // Pass 1, as in OpenMesh: vertex data anywhere in the file may be referenced by any face.
  // Only vertex lines are split into tokens here; of the rest only the keyword is needed.
  LineReader lines{text};
  std::string_view line;
  while (lines.next(line)) {
    const std::string_view content = obj_content(line);
    if (content.empty()) continue;
    const std::string_view kw = obj_keyword(content);
    auto where = [&] { return "line " + std::to_string(lines.number) + ": "; };
    if (kw == "v" || kw == "vn") {
      split(content, tok);
      glm::vec3 p;
      if (tok.size() < 4)
        return r.fail(Code::ModelMalformed, where() + "'" + std::string(tok[0]) + "' needs three numbers");
      for (int i = 0; i < 3; ++i)
        if (!nums.real(tok[1 + i], p[i]))
          return r.fail(Code::ModelMalformed, where() + quote(tok[1 + i]) + " is not a finite number");
      if (kw == "v") {
        fm.positions.push_back(p);
        if (tok.size() >= 7) ++colours;
      } else {
        fm.normals.push_back(p);
      }
    } else if (kw == "vt") {
      split(content, tok);
      float u = 0, v = 0;
      if (tok.size() < 2 || !nums.real(tok[1], u) || (tok.size() > 2 && !nums.real(tok[2], v)))
        return r.fail(Code::ModelMalformed, where() + "a texture coordinate needs one or two finite numbers");
      fm.uvs.push_back(flip_v(u, v));
    } else if (kw == "f") {
      ++face_lines;
      face_bytes += content.size();
    } else if (kw == "mtllib" || kw == "usemtl") {
      materials = true;
    } else if (kw == "l" || kw == "p") {
      ++points_lines;
    } else if (kw != "o" && kw != "g" && kw != "s") {
      unknown.insert(std::string(kw.substr(0, 16)));
    }
  }

  // Pass 2: faces. Their corners may name vertex data from anywhere in the file (pass 1
  // counted it all); negative indices count back from the vertex data seen so far.
  // Every corner takes at least two bytes (" 1"), which bounds what is reserved for them.
  const std::size_t corner_guess = std::min(3 * face_lines, face_bytes / 2);
  fm.corners.reserve(corner_guess);
  fm.face_start.reserve(face_lines + 1);
  const bool keep_uv = !fm.uvs.empty(), keep_normal = !fm.normals.empty();
  if (keep_uv) fm.corner_uv.reserve(corner_guess);
  if (keep_normal) fm.corner_normal.reserve(corner_guess);
  // The face each vertex was last a corner of, for faces too large to search for repeats.
  std::vector<std::uint64_t> in_face;
  std::size_t v_so_far = 0, vt_so_far = 0, vn_so_far = 0;
  std::uint32_t material = kNone;  // the latest usemtl's index into fm.material_names
  lines = LineReader{text};
  while (lines.next(line)) {
    const std::string_view content = obj_content(line);
    if (content.empty()) continue;
    const std::string_view kw = obj_keyword(content);
    if (kw == "v") {
      ++v_so_far;
      continue;
    }
    if (kw == "vt") ++vt_so_far;
    if (kw == "vn") ++vn_so_far;
    if (kw == "mtllib") {
      split(content, tok);
      for (std::size_t t = 1; t < tok.size(); ++t) fm.material_libs.emplace_back(tok[t]);
      continue;
    }
    if (kw == "usemtl") {
      // A material name is the rest of the line: exporters write names with spaces.
      const std::string name(trim(content.substr(kw.size())));
      const auto it = std::find(fm.material_names.begin(), fm.material_names.end(), name);
      material = static_cast<std::uint32_t>(it - fm.material_names.begin());
      if (it == fm.material_names.end()) fm.material_names.push_back(name);
      if (fm.face_material.size() < fm.face_count()) fm.face_material.resize(fm.face_count(), kNone);
      continue;
    }
    if (kw != "f") continue;

    split(content, tok);
    auto where = [&] { return "line " + std::to_string(lines.number) + ": "; };
    ++fm.declared_faces;
    const std::size_t first = fm.corners.size();
    int with_uv = 0, with_normal = 0, count = 0;
    // OpenMesh knows no comments inside a face: it skips words that are not numbers but reads
    // numbers after a '#' as corners. Such a comment is refused rather than guessed at.
    const auto hash = std::find_if(tok.begin() + 1, tok.end(), [](std::string_view t) { return t.front() == '#'; });
    if (std::any_of(hash, tok.end(), [](std::string_view t) {
          return t.find('/') != std::string_view::npos || t.find_first_of("0123456789") != std::string_view::npos;
        }))
      return r.fail(Code::ModelMalformed, where() + "a comment inside a face holds numbers");
    const auto corner_tokens = static_cast<std::size_t>(hash - tok.begin()) - 1;
    // Searching the face's earlier corners for a repeat is quadratic in its size; a large face
    // marks its vertices instead.
    const bool large = corner_tokens > 16;
    if (large && in_face.empty()) in_face.assign(fm.positions.size(), 0);
    for (std::size_t t = 1; t <= corner_tokens; ++t) {
      // v, v/vt, v//vn or v/vt/vn; negative indices count back from the latest element.
      std::string_view part[3];
      std::string_view rest = tok[t];
      int parts = 0;
      for (; parts < 3; ++parts) {
        const std::size_t slash = rest.find('/');
        part[parts] = rest.substr(0, slash);
        if (slash == std::string_view::npos) break;
        rest.remove_prefix(slash + 1);
      }
      if (parts == 3 || part[0].empty() || (parts == 2 && part[2].empty()) || (parts == 1 && part[1].empty()))
        return r.fail(Code::ModelMalformed, where() + "corner " + quote(tok[t]) + " is not v, v/vt, v//vn or v/vt/vn");
      std::uint32_t idx[3] = {kNone, kNone, kNone};
      const std::size_t so_far[3] = {v_so_far, vt_so_far, vn_so_far};
      const std::size_t total[3] = {fm.positions.size(), fm.uvs.size(), fm.normals.size()};
      static constexpr const char* kWhat[3] = {"vertex", "texture coordinate", "normal"};
      for (int k = 0; k < 3; ++k) {
        if (part[k].empty()) continue;
        long long value = 0;
        if (!Numbers::integer(part[k], value))
          return r.fail(Code::ModelMalformed, where() + quote(part[k]) + " is not an index");
        const long long resolved = value < 0 ? static_cast<long long>(so_far[k]) + value + 1 : value;
        if (value == 0 || resolved < 1 || resolved > static_cast<long long>(total[k]))
          return r.fail(Code::ModelRange, where() + kWhat[k] + " index " + std::to_string(value) +
                                              " is out of range (the file has " + std::to_string(total[k]) + ")");
        idx[k] = static_cast<std::uint32_t>(resolved - 1);
      }
      ++count;
      with_uv += idx[1] != kNone;
      with_normal += idx[2] != kNone;
      // OpenMesh keeps the first of repeated corners and drops the rest: mirror it so our
      // corners line up with its face.
      bool seen = false;
      if (large) {
        seen = in_face[idx[0]] == fm.declared_faces;
        in_face[idx[0]] = fm.declared_faces;
      } else {
        for (std::size_t c = first; c < fm.corners.size() && !seen; ++c) seen = fm.corners[c] == idx[0];
      }
      if (seen) continue;
      fm.corners.push_back(idx[0]);
      // Without vt (vn) lines every corner's index is kNone, which is what no list means.
      if (keep_uv) fm.corner_uv.push_back(idx[1]);
      if (keep_normal) fm.corner_normal.push_back(idx[2]);
    }
    if ((with_uv != 0 && with_uv != count) || (with_normal != 0 && with_normal != count))
      return r.fail(Code::ModelMalformed,
                    where() + "some corners of the face have texture coordinates or normals and some do not");
    if (fm.corners.size() - first < 3) {
      fm.corners.resize(first);
      if (keep_uv) fm.corner_uv.resize(first);
      if (keep_normal) fm.corner_normal.resize(first);
      ++fm.degenerate;
      continue;
    }
    fm.end_face();
    if (!fm.material_names.empty()) fm.face_material.push_back(material);
  }
  fm.normal_binding = fm.normals.empty() ? Binding::None : Binding::PerCorner;
  fm.uv_binding = fm.uvs.empty() ? Binding::None : Binding::PerCorner;
  if (materials && fm.material_names.empty() && fm.material_libs.empty())
    r.warn("mtllib and usemtl lines name no file or material; the default material is used");
  if (colours) r.warn("vertex colours are ignored");
  if (points_lines && fm.face_count()) r.warn(std::to_string(points_lines) + " point and line elements are ignored");
  if (!unknown.empty()) {
    std::string list;
    for (const auto& k : unknown) list += (list.empty() ? "'" : ", '") + k + "'";
    r.warn("statements " + list + " are ignored");
  }
  if (fm.face_count() == 0 && (points_lines || !fm.positions.empty()))
    return r.fail(Code::ModelEmpty, "no faces, only " + std::to_string(fm.positions.size()) +
                                        " vertices: points/lines are not supported");
  return true;
}

// ---------------------------------------------------------------------------------------------
// OFF (ASCII; [ST][C][N]OFF): a vertex per line, then a face per line (a count, the indices and
// perhaps a colour).

bool parse_off(std::string_view text, FileMesh& fm, const Reporter& r) {
  Numbers nums;
  std::vector<std::string_view> tok;
  std::vector<std::uint32_t> scratch;
  LineReader lines{text};
  std::string_view line;
  // The next line with content, comments removed.
  auto next = [&](std::string_view& out) {
    while (lines.next(out)) {
      out = trim(out.substr(0, out.find('#')));
      if (!out.empty()) return true;
    }
    return false;
  };
  if (!next(line)) return r.fail(Code::ModelEmpty, "the file is empty");
  split(line, tok);
  std::string_view kw = tok[0];
  const bool st = kw.starts_with("ST");
  if (st) kw.remove_prefix(2);
  const bool colour = kw.starts_with("C");
  if (colour) kw.remove_prefix(1);
  const bool normals = kw.starts_with("N");
  if (normals) kw.remove_prefix(1);
  if (kw.starts_with("4") || kw.starts_with("n"))
    return r.fail(Code::ModelUnsupported, "4-D and n-D OFF vertices (" + std::string(tok[0]) + ") are not supported");
  if (kw != "OFF")
    return r.fail(Code::ModelMalformed,
                  "line " + std::to_string(lines.number) + ": expected an OFF header, found " + quote(tok[0]));
  if (tok.size() > 1 && tok[1] == "BINARY") return r.fail(Code::ModelUnsupported, "binary OFF is not supported");
  std::vector<std::string_view> counts(tok.begin() + 1, tok.end());
  if (counts.empty()) {
    if (!next(line)) return r.fail(Code::ModelMalformed, "the file ends before the vertex and face counts");
    split(line, counts);
  }
  long long nv = 0, nf = 0, ne = 0;
  if (counts.size() < 2 || counts.size() > 3 || !Numbers::integer(counts[0], nv) || !Numbers::integer(counts[1], nf) ||
      (counts.size() == 3 && !Numbers::integer(counts[2], ne)) || nv < 0 || nf < 0)
    return r.fail(Code::ModelMalformed,
                  "line " + std::to_string(lines.number) + ": expected the vertex, face and edge counts");
  const std::size_t need = 3 + (normals ? 3 : 0) + (st ? 2 : 0);
  bool extra = false;
  for (long long i = 0; i < nv; ++i) {
    if (!next(line))
      return r.fail(Code::ModelMalformed, "the header declares " + std::to_string(nv) +
                                              " vertices, the file ends after " + std::to_string(i));
    split(line, tok);
    auto where = [&] { return "line " + std::to_string(lines.number) + ": "; };
    if (tok.size() < need)
      return r.fail(Code::ModelMalformed, where() + "vertex " + std::to_string(i) + " has too few numbers");
    float f[8] = {};
    std::size_t k = 0;
    for (std::size_t t = 0; t < tok.size() && k < need; ++t) {
      if (st && k == need - 2) t = tok.size() - 2;  // the uv ends the line, after any colour
      if (!nums.real(tok[t], f[k++]))
        return r.fail(Code::ModelMalformed, where() + quote(tok[t]) + " is not a finite number");
    }
    extra |= tok.size() > need;
    fm.positions.push_back({f[0], f[1], f[2]});
    if (normals) fm.normals.push_back({f[3], f[4], f[5]});
    if (st) fm.uvs.push_back(flip_v(f[need - 2], f[need - 1]));
  }
  for (long long i = 0; i < nf; ++i) {
    if (!next(line))
      return r.fail(Code::ModelMalformed,
                    "the header declares " + std::to_string(nf) + " faces, the file ends after " + std::to_string(i));
    split(line, tok);
    auto where = [&] { return "line " + std::to_string(lines.number) + ": face " + std::to_string(i) + ": "; };
    long long n = 0;
    if (!Numbers::integer(tok[0], n) || n < 0 || static_cast<std::size_t>(n) + 1 > tok.size())
      return r.fail(Code::ModelMalformed, where() + "expected a corner count and that many indices");
    extra |= tok.size() > static_cast<std::size_t>(n) + 1;
    ++fm.declared_faces;
    const std::size_t first = fm.corners.size();
    for (long long c = 1; c <= n; ++c) {
      long long idx = 0;
      if (!Numbers::integer(tok[static_cast<std::size_t>(c)], idx))
        return r.fail(Code::ModelMalformed, where() + quote(tok[static_cast<std::size_t>(c)]) + " is not an index");
      if (idx < 0 || idx >= nv)
        return r.fail(Code::ModelRange, where() + "vertex index " + std::to_string(idx) + " is out of range (" +
                                            std::to_string(nv) + " vertices)");
      fm.corners.push_back(static_cast<std::uint32_t>(idx));
    }
    bool degenerate = false, repeats = false;
    distinct_corners(fm.corners.data() + first, fm.corners.data() + fm.corners.size(), scratch, degenerate, repeats);
    if (degenerate) {
      fm.corners.resize(first);
      ++fm.degenerate;
      continue;
    }
    if (repeats) return r.fail(Code::ModelDropped, where() + "a vertex repeats in the face (a face must not touch itself)");
    fm.end_face();
  }
  fm.normal_binding = normals ? Binding::PerVertex : Binding::None;
  fm.uv_binding = st ? Binding::PerVertex : Binding::None;
  if (colour || extra) r.warn("colours are ignored");
  if (fm.face_count() == 0 && nv > 0)
    return r.fail(Code::ModelEmpty,
                  "no faces, only " + std::to_string(nv) + " vertices: points/lines are not supported");
  return true;
}

// ---------------------------------------------------------------------------------------------
// STL. A binary file's size is exactly 84 + 50 * its triangle count; anything else starting
// with "solid" is ASCII. OpenMesh merges equal corners into shared vertices.

bool same_corner(const glm::vec3& a, const glm::vec3& b) {
  // OpenMesh's STL reader treats coordinates within FLT_MIN of each other as one vertex.
  return std::fabs(a.x - b.x) <= FLT_MIN && std::fabs(a.y - b.y) <= FLT_MIN && std::fabs(a.z - b.z) <= FLT_MIN;
}

namespace {

// Adds one triangle, or counts it as degenerate (OpenMesh skips those itself).
void add_stl_triangle(FileMesh& fm, const glm::vec3& n, const glm::vec3 (&v)[3]) {
  ++fm.declared_faces;
  if (same_corner(v[0], v[1]) || same_corner(v[1], v[2]) || same_corner(v[0], v[2])) {
    ++fm.degenerate;
    return;
  }
  for (const glm::vec3& p : v) {
    fm.corners.push_back(static_cast<std::uint32_t>(fm.positions.size()));
    fm.positions.push_back(p);
  }
  fm.normals.push_back(n);
  fm.end_face();
}

}  // namespace

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool parse_stl(const std::vector<std::uint8_t>& bytes, std::string_view text, FileMesh& fm, const Reporter& r) {
  fm.normal_binding = Binding::PerFace;
  const std::string_view start = trim(text.substr(0, 512));
  const bool has_nul = !bytes.empty() && std::memchr(bytes.data(), 0, bytes.size()) != nullptr;
  if (bytes.size() >= 84) {
    const std::uint32_t n = le32(bytes.data() + 80);
    const std::uint64_t expected = 84 + 50 * static_cast<std::uint64_t>(n);
    if (expected == bytes.size()) {
      auto f = [&](std::size_t at) { return std::bit_cast<float>(le32(bytes.data() + at)); };
      for (std::uint32_t t = 0; t < n; ++t) {
        const std::size_t at = 84 + 50 * static_cast<std::size_t>(t);
        const glm::vec3 normal(f(at), f(at + 4), f(at + 8));
        glm::vec3 v[3];
        for (int k = 0; k < 3; ++k) v[k] = {f(at + 12 + 12 * k), f(at + 16 + 12 * k), f(at + 20 + 12 * k)};
        if (!finite3(v[0]) || !finite3(v[1]) || !finite3(v[2]))
          return r.fail(Code::ModelMalformed, "triangle " + std::to_string(t) + " has a NaN or infinite coordinate");
        add_stl_triangle(fm, normal, v);
      }
      if (n == 0) return r.fail(Code::ModelEmpty, "the binary STL holds no triangles");
      return true;
    }
    if (has_nul || !start.starts_with("solid"))
      return r.fail(Code::ModelDropped, "the binary STL header declares " + std::to_string(n) + " triangles (" +
                                            std::to_string(expected) + " bytes), but the file has " +
                                            std::to_string(bytes.size()) + " bytes");
  }
  if (!start.starts_with("solid"))
    return r.fail(Code::ModelMalformed, "not an STL file (no 'solid' and too short for binary)");

  // ASCII: solid, then facets of "facet normal n", "outer loop", three "vertex v", "endloop",
  // "endfacet", then endsolid; several solids are merged. OpenMesh recognises a triangle by
  // the substring "outer" anywhere in a line (a solid named "outer..." fools it), so it reads
  // a canonical rewrite.
  Numbers nums;
  std::vector<std::string_view> tok;
  LineReader lines{text};
  std::string_view line;
  enum class State { Outside, InSolid, Facet, Loop, EndLoop, EndFacet } state = State::Outside;
  glm::vec3 normal(0.0f), v[3];
  int nvert = 0;
  auto expect = [&](const char* what) {
    return r.fail(Code::ModelMalformed, "line " + std::to_string(lines.number) + ": expected " + what +
                                            (tok.empty() ? std::string() : ", found " + quote(tok[0])));
  };
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    switch (state) {
      case State::Outside:
        if (!iequals(kw, "solid")) return expect("'solid'");
        state = State::InSolid;
        break;
      case State::InSolid:
        if (iequals(kw, "endsolid")) {
          state = State::Outside;
          break;
        }
        if (!iequals(kw, "facet") || tok.size() != 5 || !iequals(tok[1], "normal"))
          return expect("'facet normal x y z' or 'endsolid'");
        for (int k = 0; k < 3; ++k)
          if (!nums.real(tok[2 + static_cast<std::size_t>(k)], normal[k]))
            normal = glm::vec3(0.0f);  // computed instead
        state = State::Facet;
        break;
      case State::Facet:
        if (!iequals(kw, "outer") || tok.size() != 2 || !iequals(tok[1], "loop")) return expect("'outer loop'");
        state = State::Loop;
        nvert = 0;
        break;
      case State::Loop:
        if (!iequals(kw, "vertex") || tok.size() != 4) return expect("'vertex x y z'");
        for (int k = 0; k < 3; ++k)
          if (!nums.real(tok[1 + static_cast<std::size_t>(k)], v[nvert][k]))
            return r.fail(Code::ModelMalformed, "line " + std::to_string(lines.number) + ": " +
                                                    quote(tok[1 + static_cast<std::size_t>(k)]) +
                                                    " is not a finite number");
        if (++nvert == 3) state = State::EndLoop;
        break;
      case State::EndLoop:
        if (!iequals(kw, "endloop")) return expect("'endloop' (only triangles are allowed)");
        state = State::EndFacet;
        break;
      case State::EndFacet: {
        if (!iequals(kw, "endfacet")) return expect("'endfacet'");
        add_stl_triangle(fm, normal, v);
        state = State::InSolid;
        break;
      }
    }
  }
  if (state != State::Outside && state != State::InSolid)
    return r.fail(Code::ModelMalformed, "the file ends inside a facet");
  if (fm.declared_faces == 0) return r.fail(Code::ModelEmpty, "the STL holds no facets");
  return true;
}

}  // namespace diorama::mesh_io
