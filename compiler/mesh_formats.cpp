// The pre-pass of the OpenMesh importer: see compiler/mesh_formats.h and compiler/import_mesh.cpp.
// Each reader mirrors how OpenMesh's reader will see the same bytes, so that what we accept
// is exactly what it reads correctly.
#include "compiler/mesh_formats.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <locale>
#include <set>
#include <sstream>

namespace diorama::mesh_io {
namespace {

glm::vec2 flip_v(float u, float v) { return {u, 1.0f - v}; }

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

}  // namespace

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

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

std::string quote(std::string_view s) { return "'" + std::string(s.substr(0, 40)) + (s.size() > 40 ? "...'" : "'"); }

struct LineReader {
  std::string_view text;
  std::size_t pos = 0;
  int number = 0;
  bool next(std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    line = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    return true;
  }
};

// Numbers are parsed the way OpenMesh parses them (a classic-locale istream), but only whole
// tokens are accepted: "3.1+e2" is refused here where OpenMesh would read 3.1 and go on.
// The istream also refuses NaN, infinities and overflow.
class Numbers {
 public:
  Numbers() { s_.imbue(std::locale::classic()); }
  bool real(std::string_view token, float& out) {
    s_.clear();
    s_.str(std::string(token));
    s_ >> out;
    return !s_.fail() && s_.eof();
  }
  static bool integer(std::string_view token, long long& out) {
    if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
    const auto r = std::from_chars(token.data(), token.data() + token.size(), out);
    return r.ec == std::errc() && r.ptr == token.data() + token.size();
  }

 private:
  std::istringstream s_;
};

// Whether corners [begin, end) of `corners` name fewer than three distinct vertices, and
// whether any vertex repeats.
void distinct_corners(const std::uint32_t* begin, const std::uint32_t* end, bool& degenerate, bool& repeats) {
  std::vector<std::uint32_t> v(begin, end);
  std::sort(v.begin(), v.end());
  const auto distinct = static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
  degenerate = distinct < 3;
  repeats = distinct != v.size();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// OBJ

namespace {

// A line's tokens as OpenMesh sees them: it trims only " \t\r\n" and skips a line that then
// starts with '#' or any other whitespace (a vertical tab, say).
void obj_tokens(std::string_view line, std::vector<std::string_view>& tok) {
  const std::size_t b = line.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos || line[b] == '#' || is_space(line[b])) {
    tok.clear();
    return;
  }
  split(line.substr(b), tok);
}

}  // namespace

bool parse_obj(std::string_view text, FileMesh& fm, const Reporter& r) {
  Numbers nums;
  std::vector<std::string_view> tok;
  std::size_t points_lines = 0, colours = 0;
  bool materials = false;
  std::set<std::string> unknown;

  // Pass 1, as in OpenMesh: vertex data anywhere in the file may be referenced by any face.
  LineReader lines{text};
  std::string_view line;
  while (lines.next(line)) {
    obj_tokens(line, tok);
    if (tok.empty()) continue;
    auto where = [&] { return "line " + std::to_string(lines.number) + ": "; };
    if (tok[0] == "v" || tok[0] == "vn") {
      glm::vec3 p;
      if (tok.size() < 4)
        return r.fail(Code::ModelMalformed, where() + "'" + std::string(tok[0]) + "' needs three numbers");
      for (int i = 0; i < 3; ++i)
        if (!nums.real(tok[1 + i], p[i]))
          return r.fail(Code::ModelMalformed, where() + quote(tok[1 + i]) + " is not a finite number");
      if (tok[0] == "v") {
        fm.positions.push_back(p);
        if (tok.size() >= 7) ++colours;
      } else {
        fm.normals.push_back(p);
      }
    } else if (tok[0] == "vt") {
      float u = 0, v = 0;
      if (tok.size() < 2 || !nums.real(tok[1], u) || (tok.size() > 2 && !nums.real(tok[2], v)))
        return r.fail(Code::ModelMalformed, where() + "a texture coordinate needs one or two finite numbers");
      fm.uvs.push_back(flip_v(u, v));
    }
  }

  // Pass 2: faces, and the stream for OpenMesh. It needs only positions and faces; vt and vn
  // lines are commented out for it (its reader fails on a one-number vt), and so are mtllib
  // and usemtl, which would make it open files by itself, outside the scene's folder.
  std::size_t v_so_far = 0, vt_so_far = 0, vn_so_far = 0;
  fm.om_input.reserve(text.size() + 1024);
  lines = LineReader{text};
  while (lines.next(line)) {
    obj_tokens(line, tok);
    const std::string_view kw = tok.empty() ? std::string_view() : tok[0];
    const bool neutral = kw == "vt" || kw == "vn" || kw == "mtllib" || kw == "usemtl";
    if (neutral) fm.om_input += '#';
    fm.om_input.append(line.data(), line.size());
    fm.om_input += '\n';
    if (kw.empty()) continue;
    auto where = [&] { return "line " + std::to_string(lines.number) + ": "; };
    if (kw == "v")
      ++v_so_far;
    else if (kw == "vt")
      ++vt_so_far;
    else if (kw == "vn")
      ++vn_so_far;
    else if (kw == "mtllib" || kw == "usemtl")
      materials = true;
    else if (kw == "l" || kw == "p")
      ++points_lines;
    else if (kw == "o" || kw == "g" || kw == "s")
      continue;
    else if (kw != "f")
      unknown.insert(std::string(kw.substr(0, 16)));
    if (kw != "f") continue;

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
    for (std::size_t t = 1; t < tok.size() && tok[t].front() != '#'; ++t) {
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
      for (std::size_t c = first; c < fm.corners.size() && !seen; ++c) seen = fm.corners[c] == idx[0];
      if (seen) continue;
      fm.corners.push_back(idx[0]);
      fm.corner_uv.push_back(idx[1]);
      fm.corner_normal.push_back(idx[2]);
    }
    if ((with_uv != 0 && with_uv != count) || (with_normal != 0 && with_normal != count))
      return r.fail(Code::ModelMalformed,
                    where() + "some corners of the face have texture coordinates or normals and some do not");
    if (fm.corners.size() - first < 3) {
      fm.corners.resize(first);
      fm.corner_uv.resize(first);
      fm.corner_normal.resize(first);
      ++fm.degenerate;
      continue;
    }
    fm.end_face();
  }
  fm.normal_binding = fm.normals.empty() ? Binding::None : Binding::PerCorner;
  fm.uv_binding = fm.uvs.empty() ? Binding::None : Binding::PerCorner;
  if (materials) r.warn("materials (mtllib/usemtl) are not imported; the default material is used");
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
// OFF (ASCII; [ST][C][N]OFF). OpenMesh's OFF reader cannot be told the header's options from
// a stream (it keeps them from the last file it was asked about) and reads faces token by
// token, so face colours shift every later face. It gets a canonical plain OFF of positions
// and faces instead.

bool parse_off(std::string_view text, FileMesh& fm, const Reporter& r) {
  Numbers nums;
  std::vector<std::string_view> tok;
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
  fm.om_input = "OFF\n" + std::to_string(nv) + " ";
  const std::size_t faces_pos = fm.om_input.size();
  fm.om_input += "          0\n";  // the face count is patched in below
  char buf[64];
  for (const glm::vec3& p : fm.positions) {
    const int n = std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g\n", double(p.x), double(p.y), double(p.z));
    fm.om_input.append(buf, static_cast<std::size_t>(n));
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
    distinct_corners(fm.corners.data() + first, fm.corners.data() + fm.corners.size(), degenerate, repeats);
    if (degenerate) {
      fm.corners.resize(first);
      ++fm.degenerate;
      continue;
    }
    if (repeats) return r.fail(Code::ModelDropped, where() + "a vertex repeats in the face, which OpenMesh drops");
    fm.om_input += std::to_string(n);
    for (std::size_t c = first; c < fm.corners.size(); ++c) fm.om_input += " " + std::to_string(fm.corners[c]);
    fm.om_input += '\n';
    fm.end_face();
  }
  const std::string nf_text = std::to_string(fm.face_count());
  fm.om_input.replace(faces_pos, nf_text.size(), nf_text);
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
      fm.om_input.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
      fm.om_binary = true;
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
  char buf[160];
  auto expect = [&](const char* what) {
    return r.fail(Code::ModelMalformed, "line " + std::to_string(lines.number) + ": expected " + what +
                                            (tok.empty() ? std::string() : ", found " + quote(tok[0])));
  };
  fm.om_input = "solid\n";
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
        const std::uint64_t before = fm.face_count();
        add_stl_triangle(fm, normal, v);
        if (fm.face_count() != before) {
          fm.om_input += "facet normal 0 0 0\nouter loop\n";
          for (const glm::vec3& p : v) {
            const int n =
                std::snprintf(buf, sizeof buf, "vertex %.9g %.9g %.9g\n", double(p.x), double(p.y), double(p.z));
            fm.om_input.append(buf, static_cast<std::size_t>(n));
          }
          fm.om_input += "endloop\nendfacet\n";
        }
        state = State::InSolid;
        break;
      }
    }
  }
  if (state != State::Outside && state != State::InSolid)
    return r.fail(Code::ModelMalformed, "the file ends inside a facet");
  fm.om_input += "endsolid\n";
  if (fm.declared_faces == 0) return r.fail(Code::ModelEmpty, "the STL holds no facets");
  return true;
}

// ---------------------------------------------------------------------------------------------
// PLY (ASCII and binary, either byte order). OpenMesh gets a canonical header (its header
// parser loops forever without end_header, reads past a property declared before any element,
// and seeks to the binary data by assuming exact whitespace) and the file's own data. Every
// property it does not need is renamed so it skips it by size instead of decoding it (its
// decoders misread double colours, for one).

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
  std::string header = "ply\nformat " + format + " 1.0\n";
  PlyData data(body, ascii, format == "binary_big_endian");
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
    header += "element " + (&e == vertex || &e == face ? e.name : "skip" + std::to_string(ei)) + " " +
              std::to_string(e.count) + "\n";
    for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
      const PlyProp& p = e.props[pi];
      const int idx = static_cast<int>(pi);
      if (&e == face && idx == indices) {
        header += ascii ? std::string("property list int int vertex_indices\n")
                        : "property list " + std::string(kPlyName[int(p.count_type)]) + " " + kPlyName[int(p.type)] +
                              " vertex_indices\n";
      } else {
        const bool coordinate = &e == vertex && (idx == xyz[0] || idx == xyz[1] || idx == xyz[2]);
        header += "property " + std::string(kPlyName[int(p.type)]) + " " +
                  (coordinate ? p.name : "p" + std::to_string(pi)) + "\n";
      }
    }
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
          distinct_corners(fm.corners.data() + first, fm.corners.data() + fm.corners.size(), degenerate, repeats);
          if (degenerate) {
            fm.corners.resize(first);
            ++fm.degenerate;
          } else if (repeats) {
            return r.fail(Code::ModelDropped, where() + "a vertex repeats in the face, which OpenMesh drops");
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
  header += "end_header\n";
  fm.om_input = header;
  fm.om_input.append(body.data(), body.size());
  fm.normal_binding = with_normals ? Binding::PerVertex : Binding::None;
  fm.uv_binding = with_uvs ? Binding::PerVertex : Binding::None;
  if (colours) r.warn("colours are ignored");
  if (fm.face_count() == 0 && nv > 0)
    return r.fail(Code::ModelEmpty,
                  "no faces, only " + std::to_string(nv) + " vertices: points/lines are not supported");
  return true;
}

}  // namespace diorama::mesh_io
