#include "compiler/compile.h"

#include <algorithm>

#include "common/extension.h"
#include "compiler/import/tangents.h"
#include "pack/pack_reader.h"
#include "pack/pack_writer.h"

namespace diorama {

bool is_scene_file(const std::filesystem::path& path) {
  const std::string ext = lowercase_extension(path);
  return ext == ".yaml" || ext == ".yml" || ext == ".json";
}

std::optional<std::vector<std::uint8_t>> compile(const CompileOptions& options, Diagnostics& diags) {
  // Every file read is recorded, so that the output can be refused before it replaces one:
  // `-o scene.yaml` or `-o texture.png` would otherwise destroy what the author wrote.
  InputFiles inputs;
  {
    std::error_code ec;
    const std::filesystem::path scene_file = std::filesystem::weakly_canonical(options.input, ec);
    inputs.record(ec ? options.input : scene_file);
  }
  // Known before any work is done; the files the scene names are known only after baking.
  if (!check_output_is_not_input(options.output, inputs, diags)) return std::nullopt;

  // load → validate
  std::optional<SceneDesc> scene;
  if (!is_scene_file(options.input)) {
    scene = scene_for_model(options.input);
    check_scene(*scene, diags);  // the model file must exist and be readable like any other
    if (diags.has_errors()) return std::nullopt;
  } else {
    scene = load_and_validate(options.input, options.scene_limits, diags);
    if (!scene || diags.has_errors()) return std::nullopt;
  }

  scene->framing = options.framing;

  // import: every model, reporting every failure before giving up.
  PathPolicy policy = policy_for_scene(scene->file);
  policy.max_file_bytes = options.max_file_bytes;
  policy.inputs = &inputs;
  std::vector<ImportedModel> models;
  models.reserve(scene->models.size());
  for (const ModelDesc& m : scene->models) {
    ImportContext ctx{policy, options.image_limits, options.max_json_depth, m.primitive ? m.loc : m.file_loc, diags};
    auto imported = import_model(m, *scene, ctx);
    models.push_back(imported ? std::move(*imported) : ImportedModel{});
  }
  if (diags.has_errors()) return std::nullopt;
  if (!generate_needed_tangents(*scene, models, diags)) return std::nullopt;

  // bake → write
  auto contents = bake(*scene, models, policy, options.image_limits, diags);
  if (!contents) return std::nullopt;
  std::vector<std::uint8_t> bytes = pack::write_pack(*contents);

  // The compiler's own output goes through the same verifier the player uses: a pack that
  // would be refused at load time is a compiler bug and must not be written.
  const pack::ReadResult check = pack::read_pack(bytes);
  if (const auto* failure = std::get_if<pack::ReadFailure>(&check)) {
    diags.error(Code::Internal, {options.output.string(), 0, 0},
                "the baked pack fails verification (" + std::string(pack::read_error_name(failure->code)) + " at byte " +
                    std::to_string(failure->offset) + ": " + failure->message + ")");
    return std::nullopt;
  }
  if (!check_output_is_not_input(options.output, inputs, diags)) return std::nullopt;
  if (options.warnings_are_errors &&
      std::any_of(diags.items().begin(), diags.items().end(),
                  [](const Diagnostic& d) { return d.severity == Severity::Warning; })) {
    return std::nullopt;  // main says why; nothing is written
  }
  if (!write_file_atomically(options.output, bytes, diags)) return std::nullopt;
  return bytes;
}

}  // namespace diorama
