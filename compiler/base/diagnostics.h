// Diagnostics are values: every stage appends them to a Diagnostics list and goes on where it
// can, so one run reports every problem; only main() prints them or picks an exit code.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace diorama {

// Why an error stops the compile, which decides the exit code (see `diorama-compile --help`).
enum class Category : std::uint8_t { Input, Io, Internal };

// The stable codes. X(identifier, "code", category, summary). Codes are never renumbered or
// reused; docs/diagnostics.md lists them (a test checks the list is complete).
#define DIORAMA_DIAGNOSTICS(X)                                                                   \
  X(SceneRead, "E0100", Io, "the scene file cannot be read")                                     \
  X(SceneSyntax, "E0101", Input, "the scene file is not valid YAML or JSON")                     \
  X(SceneSchema, "E0102", Input, "a value does not match the scene schema")                      \
  X(SceneLimit, "E0103", Input, "the scene file is too large or nested too deeply")              \
  X(UnknownReference, "E0104", Input, "a name refers to nothing of that kind")                   \
  X(DuplicateName, "E0105", Input, "two things of one kind share a name")                        \
  X(ParentCycle, "E0106", Input, "entity parents form a cycle")                                  \
  X(KeyframeOrder, "E0107", Input, "keyframe times do not strictly increase")                    \
  X(NonFinite, "E0108", Input, "a number is NaN or infinite")                                    \
  X(InvalidValue, "E0109", Input, "a value is out of its meaningful range")                      \
  X(ColorRange, "W0120", Input, "a colour component looks like a 0-255 value")                   \
  X(ZeroScale, "W0121", Input, "a scale component is zero, so the entity vanishes")              \
  X(ParamIgnored, "W0122", Input, "a material parameter has no effect on its shading model")     \
  X(ExpressionSyntax, "E0110", Input, "an expression cannot be parsed")                         \
  X(ExpressionLimit, "E0111", Input, "an expression is too long or nested too deeply")          \
  X(ExpressionConstant, "E0112", Input, "an expression divides by a constant zero or is never finite") \
  X(FileNotFound, "E0200", Input, "a referenced file does not exist")                            \
  X(PathEscape, "E0201", Input, "a path is absolute or leaves the scene's folder")               \
  X(UriScheme, "E0202", Input, "a URI uses a scheme other than data:")                           \
  X(NotRegularFile, "E0203", Input, "a path names a directory, FIFO, device or socket")          \
  X(FileTooLarge, "E0204", Input, "a file is larger than the compiler accepts")                  \
  X(FileRead, "E0205", Io, "a file exists but cannot be read")                                   \
  X(ModelFormat, "E0300", Input, "a model file is of a format the compiler does not import")     \
  X(ModelMalformed, "E0301", Input, "a model file is malformed")                                 \
  X(ModelUnsupported, "E0302", Input, "a model uses a feature the compiler does not support")    \
  X(ModelRange, "E0303", Input, "a model's offset, count or index is out of range")              \
  X(ModelEmpty, "E0304", Input, "a model has no triangles")                                      \
  X(ModelDropped, "E0305", Input, "the importer dropped faces or counts disagree with the file") \
  X(ModelIgnored, "W0306", Input, "a model feature is ignored")                                  \
  X(MissingUvs, "E0307", Input, "a texture is used on a mesh without texture coordinates")       \
  X(AnimationInvalid, "E0308", Input, "a model's animation is invalid (key times, sampler sizes, values)") \
  X(SkinInvalid, "E0309", Input, "a model's skin is invalid (joints, weights, skeleton)")       \
  X(SkinLimit, "E0310", Input, "a skin has more joints than the player supports")               \
  X(WeightsFolded, "W0311", Input, "a vertex has more than 4 joint weights; the 4 largest are kept") \
  X(TangentsNeedUvs, "E0312", Input, "a material needs tangents, but the mesh has neither tangents nor texture coordinates") \
  X(ImageFormat, "E0400", Input, "an image is not PNG, JPEG, BMP, PCX or TGA")                             \
  X(ImageMalformed, "E0401", Input, "an image cannot be decoded")                                \
  X(ImageLimit, "E0402", Input, "an image has too many pixels")                                  \
  X(CubeMapShape, "E0403", Input, "cube map faces are not square or differ in size")             \
  X(ShaderCompile, "E0450", Input, "a custom shader does not compile or link (reported at the shader's line)") \
  X(ShaderText, "E0451", Input, "a custom shader file is not usable GLSL text (NUL, not UTF-8, #version, #line)") \
  X(UniformName, "E0452", Input, "a custom shader's uniform has a name the program cannot give it")        \
  X(OutputWrite, "E0500", Io, "the pack cannot be written")                                      \
  X(Internal, "E0501", Internal, "an internal error (please report it)")                         \
  X(OutputIsInput, "E0502", Input, "the output is a file the compile reads (the scene, a model, an image)") \
  X(DepfileWrite, "E0503", Io, "the depfile (-MD -MF) cannot be written")                      \
  X(ReportWrite, "E0504", Io, "the report (--report) cannot be written")                       \
  X(CacheEntryInvalid, "W0520", Io, "an import cache entry is corrupt, truncated or from another version; it was ignored") \
  X(CacheUnusable, "W0521", Io, "the import cache folder cannot be used; compiling without the cache")    \
  X(PackInvalid, "E0600", Input, "a pack file fails verification")

enum class Code : std::uint16_t {
#define DIORAMA_X(id, str, cat, summary) id,
  DIORAMA_DIAGNOSTICS(DIORAMA_X)
#undef DIORAMA_X
};

struct CodeInfo {
  Code code;
  std::string_view id;       // "E0104"
  Category category;
  std::string_view summary;  // one line, for docs and --help
};

const CodeInfo& info(Code code);
std::vector<CodeInfo> all_codes();

enum class Severity : std::uint8_t { Error, Warning, Note };

// A place in a file; line and column are 1-based, 0 when unknown (then only the path prints).
struct SourceLoc {
  std::string file;
  int line = 0;
  int column = 0;
};

struct Diagnostic {
  Severity severity = Severity::Error;
  Code code = Code::Internal;
  SourceLoc loc;
  std::string message;
};

class Diagnostics {
 public:
  void error(Code code, SourceLoc loc, std::string message);
  void warning(Code code, SourceLoc loc, std::string message);
  // A note explains the diagnostic before it (e.g. where a duplicate was first defined).
  void note(SourceLoc loc, std::string message);
  // Appends every diagnostic of `other`, in its order (how parallel stages merge theirs).
  void append(const Diagnostics& other);

  bool has_errors() const { return error_count_ > 0; }
  std::size_t error_count() const { return error_count_; }
  const std::vector<Diagnostic>& items() const { return items_; }
  bool contains(Code code) const;
  // The category of the most severe error, deciding the exit code: Internal over Io over Input.
  Category worst_category() const;

 private:
  std::vector<Diagnostic> items_;
  std::size_t error_count_ = 0;
};

// "path:line:col: error[E0104]: message" (line and column left out when unknown).
std::string format(const Diagnostic& d);

// A float as messages write it: the shortest text that reads back as the same float, so a
// value written 0.1 in a scene reads "0.1" in a message, not "0.100000001".
std::string format_number(float v);

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);
// The candidate closest to `name` if it is close enough to be a plausible typo, else "".
std::string closest_match(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace diorama
