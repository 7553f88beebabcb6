# The import stage: every model format into the plain arrays of import.h.
add_library(diorama_import STATIC
  import.cpp import_gltf.cpp gltf_validate.cpp gltf_validate_mesh.cpp gltf_validate_nodes.cpp
  gltf_resources.cpp gltf_extract.cpp gltf_motion.cpp model_transform.cpp import_mesh.cpp mesh_formats.cpp mesh_format_ply.cpp obj_materials.cpp primitives.cpp mesh_util.cpp mesh_topology.cpp tangents.cpp
  import_md2.cpp import_md3.cpp quake_common.cpp md3_animation_cfg.cpp mesh_optimize.cpp)
target_link_libraries(diorama_import
  PUBLIC diorama_base diorama_image glm::glm
  PRIVATE diorama_warnings TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::OPENMESH
          meshoptimizer::meshoptimizer)
# OpenMesh's PropertyT<T>::push_back() default-constructs VectorT without initialising it,
# which GCC 12 reports as -Wmaybe-uninitialized once it is inlined into our code at -O2 and
# above. It is OpenMesh's code (the value is overwritten right after), so the warning is
# silenced for the one file that instantiates OpenMesh's mesh, and nowhere else.
set_source_files_properties(mesh_topology.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
