# --info: a verified pack's summary, as text or JSON.
add_library(diorama_pack_info STATIC pack_info.cpp)
target_link_libraries(diorama_pack_info
  PUBLIC diorama_base diorama_pack
  PRIVATE diorama_warnings nlohmann_json::nlohmann_json)
