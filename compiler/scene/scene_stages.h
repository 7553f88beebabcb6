// The front of the compiler: load, then validate (schema, then structure, then meaning).
// Each stage appends diagnostics and returns nothing (nullopt / false) when it cannot
// hand a usable result to the next.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "compiler/base/diagnostics.h"
#include "compiler/scene/scene.h"
#include "compiler/scene/scene_tree.h"

namespace diorama {

struct SceneLimits {
  // 100,000 entities with a transform and two animators each are about 25 MB of YAML.
  std::uint64_t max_file_bytes = 64ull << 20;
  std::size_t max_depth = 64;  // nesting of mappings and sequences
  // Values reached through YAML aliases (each alias counts its anchor's whole subtree), the
  // "billion laughs" bound; values written out in the file do not count.
  std::size_t max_alias_values = std::size_t{1} << 20;
};

// A parsed scene file: the YAML tree with the marks of every node. A .json file is first
// checked as strict JSON (RFC 8259), then read by the YAML parser for the marks.
struct SceneSource {
  std::filesystem::path path;  // as given; diagnostics print it this way
  std::shared_ptr<const yaml::Tree> tree;  // owns every node; root is its root
  yaml::Node root;
  // The text the YAML parser read (a JSON file as rewritten for it, same lines and columns), so a
  // place inside a scalar (an expression's bad character) can be found past quotes, escapes
  // and folded lines. May be empty (a tree built in memory): then a quoted scalar's text is
  // taken to start one column after its mark.
  std::string text;
};

// compiler/scene/scene_load.cpp: where a node of `file` is, for diagnostics: the node's 0-based
// mark (scene_tree.h) made 1-based, or line 0 (the whole file) for a node with no mark. Every
// stage that reports at a node uses this, so one node is always reported at one place.
SourceLoc mark_loc(const std::filesystem::path& file, const yaml::Mark& mark);

// compiler/scene/scene_load.cpp: reads the file (regular file, size cap), rejects too-deep nesting
// before parsing, parses YAML, or strict JSON for a .json file (no comments, trailing commas,
// single quotes, bare keys or duplicate keys). E0100, E0101, E0103, E0200 (no such file).
std::optional<SceneSource> load_scene(const std::filesystem::path& file, const SceneLimits& limits,
                                      Diagnostics& diags);

// compiler/scene/scene_schema.cpp: checks the tree against schemas/scene.schema.json (embedded at
// build time); every violation is reported at the offending node: an E0102 for shape, an E0109
// for a number outside the schema's bounds or a string of the wrong length. Returns true when
// the tree has the schema's shape (range errors alone leave it usable for parse_scene).
bool check_schema(const SceneSource& source, Diagnostics& diags);

// compiler/scene/scene_parse.cpp: turns a schema-valid tree into a SceneDesc, filling defaults.
// E0108 for non-finite numbers; E0109 for single values out of range (fov, near, zero-length
// axes), reported here because only the tree still knows each value's line and column.
std::optional<SceneDesc> parse_scene(const SceneSource& source, Diagnostics& diags);

// compiler/scene/scene_check.cpp: what a schema cannot say. Names resolve (E0104 with "did you
// mean"), names are unique per kind (E0105), no parent cycles (E0106), keyframe times
// increase (E0107), values that involve each other make sense (E0109: near < far, one
// default camera, look_at away from position, ...), and every referenced file resolves under the scene folder (E02xx).
void check_scene(const SceneDesc& scene, Diagnostics& diags);

// All of the above in order, stopping after the first stage that fails.
std::optional<SceneDesc> load_and_validate(const std::filesystem::path& file, const SceneLimits& limits,
                                           Diagnostics& diags);

// compiler/scene/model_scene.cpp: a scene showing one model file: one entity, a camera that frames
// the model's bounds once they are known (CameraDesc::frame_bounds), a default light and a
// neutral sky. For `diorama-compile duck.glb -o duck.pack`. The entity plays the model's first
// clip in a loop, and the scene lasts that clip's length, when the model has clips
// (SceneDesc::play_first_clip, acted on by the bake stage once they are known).
SceneDesc scene_for_model(const std::filesystem::path& model_file);

}  // namespace diorama
