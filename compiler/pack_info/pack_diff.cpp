#include "compiler/pack_info/pack_diff.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <map>
#include <set>
#include <span>
#include <string_view>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include <nlohmann/json.hpp>
#include <xxhash.h>

#include "shading/catalogue.h"

namespace diorama {
namespace {

using pack::kNone;
using pack::PackView;

// ---------------------------------------------------------------------------------------------
// Values as JSON text

std::string json_string(std::string_view s) {
  // Names are the author's bytes; invalid UTF-8 is shown replaced rather than refused.
  return nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string format_number(float f) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);  // shortest text that reads back as f
  return std::string(buf, r.ptr);
}

template <class T> std::string format_value(const T& v) {
  if constexpr (pack::IsStdArray<T>::value) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_value(v[i]);
    return s + "]";
  } else if constexpr (std::is_same_v<T, float>) {
    return format_number(v);
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return v == kNone ? "null" : std::to_string(v);  // kNone: no reference
  } else {
    static_assert(std::is_integral_v<T>);
    return std::to_string(v);
  }
}

std::string enum_text(std::uint32_t v, std::initializer_list<const char*> names) {
  if (v < names.size()) return json_string(*(names.begin() + v));
  return std::to_string(v);
}

std::string shading_text(std::uint32_t v) {
  if (v < pack::kShadingCount) return json_string(shading::model(static_cast<pack::Shading>(v)).name);
  return std::to_string(v);
}

// ---------------------------------------------------------------------------------------------
// Content hashes

std::string hex64(XXH64_hash_t h) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

class Hasher {
 public:
  Hasher() : state_(XXH3_createState()) { XXH3_64bits_reset(state_); }
  ~Hasher() { XXH3_freeState(state_); }
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;
  void bytes(std::span<const std::uint8_t> b) { XXH3_64bits_update(state_, b.data(), b.size()); }
  // Little-endian whatever the host, so the printed hashes are the same on every machine.
  void u32(std::uint32_t v) {
    const std::uint8_t b[4] = {std::uint8_t(v), std::uint8_t(v >> 8), std::uint8_t(v >> 16), std::uint8_t(v >> 24)};
    XXH3_64bits_update(state_, b, 4);
  }
  void f32(float f) { u32(std::bit_cast<std::uint32_t>(f)); }
  void text(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    XXH3_64bits_update(state_, s.data(), s.size());
  }
  std::string hex() const { return "xxh3:" + hex64(XXH3_64bits_digest(state_)); }

 private:
  XXH3_state_t* state_;
};

std::span<const std::uint8_t> slice(std::span<const std::uint8_t> blob, std::uint64_t offset, std::uint64_t size) {
  return blob.subspan(static_cast<std::size_t>(offset), static_cast<std::size_t>(size));
}

void hash_streams(Hasher& h, const PackView& v, std::uint32_t first, std::uint32_t count) {
  h.u32(count);
  for (std::uint32_t k = first; k < first + count; ++k) {
    const pack::StreamRecord& s = v.streams[k];
    h.u32(s.semantic);
    h.u32(s.set);
    h.u32(s.format);
    h.u32(s.components);
    h.bytes(slice(v.vertex_data, s.offset, s.size));
  }
}

// What a mesh stores, without where it is stored: its streams, indices, morph targets and frames.
std::string mesh_hash(const PackView& v, const pack::MeshRecord& m) {
  Hasher h;
  h.u32(m.vertex_count);
  hash_streams(h, v, m.first_stream, m.stream_count);
  h.u32(m.index_count);
  h.bytes(slice(v.index_data, m.index_offset, std::uint64_t(m.index_count) * 4));
  h.u32(m.morph_count);
  for (std::uint32_t k = m.first_morph; k < m.first_morph + m.morph_count; ++k) {
    h.text(v.str(v.morphs[k].name));
    h.f32(v.morphs[k].default_weight);
    hash_streams(h, v, v.morphs[k].first_stream, v.morphs[k].stream_count);
  }
  h.u32(m.frame_count);
  for (std::uint32_t k = m.first_frame; k < m.first_frame + m.frame_count; ++k) {
    h.text(v.str(v.frames[k].name));
    hash_streams(h, v, v.frames[k].first_stream, v.frames[k].stream_count);
  }
  return h.hex();
}

std::string texel_hash(const PackView& v, const pack::TextureRecord& t) {
  Hasher h;
  h.bytes(slice(v.texel_data, t.data_offset, t.data_size));
  return h.hex();
}

std::string floats_hash(const PackView& v, std::uint64_t first, std::uint64_t count) {
  Hasher h;
  for (std::uint64_t k = first; k < first + count && k < v.anim_data.size(); ++k) h.f32(v.anim_data[k]);
  return h.hex();
}

// ---------------------------------------------------------------------------------------------
// Flattening: a record as (path, value) entries, its sub-records (an entity's animators, a
// material's parameter block) nested under paths of their own.

struct Entry {
  std::string path;
  std::string value;  // JSON text
  // The marker entry of the sub-record this entry belongs to ("" at the top): when the other
  // record has no such sub-record, the marker alone reports it added or removed.
  std::string owner;
};
using Entries = std::vector<Entry>;

// How one pack's records are named where other records refer to them.
struct Labels {
  std::vector<std::string> cameras, textures, materials, meshes, models, entities, shaders;
};

// A key of every record of one list: its name when every name in it is unique, else "#i".
template <class R>
bool names_unique(const PackView& v, std::span<const R> recs) {
  std::unordered_set<std::string_view> seen;
  for (const R& r : recs)
    if (!seen.insert(v.str(r.name)).second) return false;
  return true;
}
template <class R>
std::vector<std::string> keys_of(const PackView& v, std::span<const R> recs, bool by_name) {
  std::vector<std::string> keys;
  keys.reserve(recs.size());
  for (std::size_t i = 0; i < recs.size(); ++i)
    keys.push_back(by_name ? std::string(v.str(recs[i].name)) : "#" + std::to_string(i));
  return keys;
}

// Content keys, with "/2", "/3" after repeats so every key is unique.
std::vector<std::string> unique_keys(std::vector<std::string> keys) {
  std::unordered_map<std::string, int> seen;
  for (auto& k : keys) {
    const int n = ++seen[k];
    if (n > 1) k += "/" + std::to_string(n);
  }
  return keys;
}

std::string label(const std::vector<std::string>& labels, std::uint32_t index) {
  if (index == kNone || index >= labels.size()) return format_value(index);
  return json_string(labels[index]);
}

class Flattener {
 public:
  Flattener(const PackView& v, const Labels& labels) : v_(v), l_(labels) {}

  // Walks the record's fields: padding is left out, a StringRef becomes its text (or its hash,
  // for long text such as a shader's source), and `hook` may replace any field's entry
  // (returning true) with its own entries or none.
  template <class R, class Hook>
  void fields(R r, const std::string& prefix, const std::string& owner, Entries& out, Hook&& hook) const {
    std::uint32_t string_offset = 0;
    pack::visit_fields(r, [&](auto& field, const char* name_c) {
      const std::string_view name = name_c;
      if (name.starts_with("pad") || name == "reserved") return;
      if (hook(name, out)) return;
      using T = std::remove_cvref_t<decltype(field)>;
      if constexpr (std::is_same_v<T, std::uint32_t>) {
        if (name.ends_with(".offset")) {
          string_offset = field;
          return;
        }
        if (name.ends_with(".length")) {
          const std::string_view base = name.substr(0, name.size() - 7);
          out.push_back({prefix + std::string(base), string_text(pack::StringRef{string_offset, field}), owner});
          return;
        }
      }
      out.push_back({prefix + std::string(name), format_value(field), owner});
    });
  }

  // Sub-records [first, first + count) of `all` under `prefix`, each keyed by its name when
  // `named` and the names are unique, else by its place in the list.
  template <class R, class One>
  void sublist(std::span<const R> all, std::uint32_t first, std::uint32_t count, const std::string& prefix,
               const std::string& owner, bool named, Entries& out, One&& one) const {
    // A verified range lies inside its section; an empty one may name any first record.
    const auto recs = count == 0 ? std::span<const R>() : all.subspan(first, count);
    bool by_name = false;
    if constexpr (requires(const R& r) { r.name; }) by_name = named && names_unique(v_, recs);
    out.push_back({prefix, std::to_string(count), owner});
    for (std::uint32_t i = 0; i < count; ++i) {
      std::string path = prefix;
      if constexpr (requires(const R& r) { r.name; }) {
        if (by_name) path += "." + std::string(v_.str(recs[i].name));
      }
      if (!by_name) path += "[" + std::to_string(i) + "]";
      const std::size_t marker = out.size();
      out.push_back({path, "{}", owner});
      one(recs[i], path + ".", path, out);
      // The marker reads as what the sub-record is, where it says so.
      for (const char* what : {".kind", ".name", ".semantic", ".type"}) {
        const auto it = std::find_if(out.begin() + std::ptrdiff_t(marker) + 1, out.end(),
                                     [&](const Entry& e) { return e.path == path + what; });
        if (it != out.end()) {
          out[marker].value = it->value;
          break;
        }
      }
    }
  }

  std::string string_text(pack::StringRef r) const {
    const std::string_view s = v_.str(r);
    if (s.size() <= 64 && s.find('\n') == std::string_view::npos) return json_string(s);
    Hasher h;
    h.bytes({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
    return json_string(h.hex() + ", " + std::to_string(s.size()) + " bytes");
  }

  std::string node_label(std::uint32_t model_first_node, std::uint32_t node) const {
    if (node == kNone || node >= v_.nodes.size()) return format_value(node);
    const std::string_view name = v_.str(v_.nodes[node].name);
    return json_string(name.empty() ? "#" + std::to_string(node - model_first_node) : std::string(name));
  }

  Entries scene() const {
    Entries out;
    fields(v_.scene, "", "", out, [&](std::string_view f, Entries& o) {
      if (f == "default_camera") return o.push_back({"default_camera", label(l_.cameras, v_.scene.default_camera), ""}), true;
      if (f == "environment") return o.push_back({"environment", label(l_.textures, v_.scene.environment), ""}), true;
      if (f == "ibl_specular") return o.push_back({"ibl_specular", label(l_.textures, v_.scene.ibl_specular), ""}), true;
      if (f == "sky_kind") return o.push_back({"sky_kind", enum_text(v_.scene.sky_kind, {"color", "gradient", "environment"}), ""}), true;
      return false;
    });
    return out;
  }

  Entries camera(const pack::CameraRecord& r) const {
    Entries out;
    fields(r, "", "", out, [](std::string_view, Entries&) { return false; });
    return out;
  }

  Entries light(const pack::LightRecord& r) const {
    Entries out;
    fields(r, "", "", out, [&](std::string_view f, Entries& o) {
      if (f == "kind") return o.push_back({"kind", enum_text(r.kind, {"point", "directional", "spot"}), ""}), true;
      return false;
    });
    return out;
  }

  Entries texture(const pack::TextureRecord& r) const {
    Entries out;
    fields(r, "", "", out, [&](std::string_view f, Entries& o) {
      if (f == "kind") return o.push_back({"kind", enum_text(r.kind, {"2d", "cube"}), ""}), true;
      if (f == "color_space") return o.push_back({"color_space", enum_text(r.color_space, {"linear", "srgb"}), ""}), true;
      if (f == "data_offset") return true;  // where, not what: the content hash below says what
      if (f == "data_size") {
        o.push_back({"data_size", format_value(r.data_size), ""});
        o.push_back({"content", json_string(texel_hash(v_, r)), ""});
        return true;
      }
      return false;
    });
    return out;
  }

  Entries shader(const pack::ShaderRecord& r) const {
    Entries out;
    fields(r, "", "", out, [](std::string_view, Entries&) { return false; });
    return out;
  }

  Entries material(const pack::MaterialRecord& r) const {
    Entries out;
    fields(r, "", "", out, [&](std::string_view f, Entries& o) {
      if (f == "shading") return o.push_back({"shading", shading_text(r.shading), ""}), true;
      if (f == "diffuse_texture") return o.push_back({"diffuse_texture", label(l_.textures, r.diffuse_texture), ""}), true;
      if (f == "shader") return o.push_back({"shader", label(l_.shaders, r.shader), ""}), true;
      if (f == "alpha_mode") return o.push_back({"alpha_mode", enum_text(r.alpha_mode, {"opaque", "mask", "blend"}), ""}), true;
      if (f == "param_count") return true;
      if (f == "first_param") {
        sublist(std::span(v_.params), r.first_param, r.param_count, "params", "", true, o,
                [&](const pack::ParamRecord& p, const std::string& prefix, const std::string& owner, Entries& po) {
                  fields(p, prefix, owner, po, [&](std::string_view pf, Entries& ppo) {
                    if (pf == "texture") return ppo.push_back({prefix + "texture", label(l_.textures, p.texture), owner}), true;
                    if (pf == "type")
                      return ppo.push_back({prefix + "type",
                                            enum_text(p.type, {"float", "vec2", "vec3", "vec4", "color", "texture", "choice"}),
                                            owner}),
                             true;
                    return false;
                  });
                });
        return true;
      }
      return false;
    });
    return out;
  }

  Entries mesh(const pack::MeshRecord& r) const {
    Entries out;
    fields(r, "", "", out, [&](std::string_view f, Entries& o) {
      if (f == "index_offset") return true;
      if (f == "stream_count" || f == "morph_count" || f == "frame_count") return true;
      if (f == "first_stream") {
        sublist(std::span(v_.streams), r.first_stream, r.stream_count, "streams", "", false, o,
                [&](const pack::StreamRecord& s, const std::string& prefix, const std::string& owner, Entries& so) {
                  fields(s, prefix, owner, so, [&](std::string_view sf, Entries& sso) {
                    if (sf == "offset") return true;
                    if (sf == "semantic")
                      return sso.push_back({prefix + "semantic",
                                            enum_text(s.semantic, {"position", "normal", "tangent", "texcoord", "color",
                                                                   "joints", "weights"}),
                                            owner}),
                             true;
                    return false;
                  });
                });
        return true;
      }
      if (f == "first_morph") return o.push_back({"morph_targets", std::to_string(r.morph_count), ""}), true;
      if (f == "first_frame") return o.push_back({"vertex_frames", std::to_string(r.frame_count), ""}), true;
      return false;
    });
    return out;
  }

  Entries model(const pack::ModelRecord& r) const {
    Entries out;
    const std::uint32_t fn = r.first_node;
    fields(r, "", "", out, [&](std::string_view f, Entries& o) {
      if (f == "part_count" || f == "node_count" || f == "skin_count" || f == "clip_count" || f == "tag_count") return true;
      if (f == "first_part") {
        sublist(std::span(v_.parts), r.first_part, r.part_count, "parts", "", false, o,
                [&](const pack::PartRecord& p, const std::string& prefix, const std::string& owner, Entries& po) {
                  fields(p, prefix, owner, po, [&](std::string_view pf, Entries& ppo) {
                    if (pf == "mesh") return ppo.push_back({prefix + "mesh", label(l_.meshes, p.mesh), owner}), true;
                    if (pf == "material") return ppo.push_back({prefix + "material", label(l_.materials, p.material), owner}), true;
                    if (pf == "node") return ppo.push_back({prefix + "node", node_label(fn, p.node), owner}), true;
                    if (pf == "skin")
                      return ppo.push_back({prefix + "skin",
                                            p.skin == kNone ? "null" : json_string(v_.str(v_.skins[p.skin].name)), owner}),
                             true;
                    return false;
                  });
                });
        return true;
      }
      if (f == "first_node") {
        sublist(std::span(v_.nodes), r.first_node, r.node_count, "nodes", "", true, o,
                [&](const pack::NodeRecord& n, const std::string& prefix, const std::string& owner, Entries& no) {
                  fields(n, prefix, owner, no, [&](std::string_view nf, Entries& nno) {
                    if (nf == "parent") return nno.push_back({prefix + "parent", node_label(fn, n.parent), owner}), true;
                    if (nf == "weights_offset")
                      return nno.push_back({prefix + "weights", json_string(floats_hash(v_, n.weights_offset, n.weight_count)),
                                            owner}),
                             true;
                    return false;
                  });
                });
        return true;
      }
      if (f == "first_skin") {
        sublist(std::span(v_.skins), r.first_skin, r.skin_count, "skins", "", true, o,
                [&](const pack::SkinRecord& s, const std::string& prefix, const std::string& owner, Entries& so) {
                  fields(s, prefix, owner, so, [&](std::string_view sf, Entries& sso) {
                    if (sf == "skeleton") return sso.push_back({prefix + "skeleton", node_label(fn, s.skeleton), owner}), true;
                    if (sf == "joint_count") return true;
                    if (sf == "first_joint") {
                      sublist(std::span(v_.joints), s.first_joint, s.joint_count, prefix + "joints", owner, false, sso,
                              [&](const pack::JointRecord& j, const std::string& jp, const std::string& jo, Entries& jout) {
                                fields(j, jp, jo, jout, [&](std::string_view jf, Entries& jjo) {
                                  if (jf == "node") return jjo.push_back({jp + "node", node_label(fn, j.node), jo}), true;
                                  return false;
                                });
                              });
                      return true;
                    }
                    return false;
                  });
                });
        return true;
      }
      if (f == "first_clip") {
        sublist(std::span(v_.clips), r.first_clip, r.clip_count, "clips", "", true, o,
                [&](const pack::ClipRecord& c, const std::string& prefix, const std::string& owner, Entries& co) {
                  fields(c, prefix, owner, co, [&](std::string_view cf, Entries& cco) {
                    if (cf == "channel_count") return true;
                    if (cf == "first_channel") {
                      sublist(std::span(v_.channels), c.first_channel, c.channel_count, prefix + "channels", owner, false, cco,
                              [&](const pack::ChannelRecord& ch, const std::string& hp, const std::string& ho, Entries& hout) {
                                clip_channel(fn, ch, hp, ho, hout);
                              });
                      return true;
                    }
                    return false;
                  });
                });
        return true;
      }
      if (f == "first_tag") {
        sublist(std::span(v_.tags), r.first_tag, r.tag_count, "tags", "", true, o,
                [&](const pack::TagRecord& t, const std::string& prefix, const std::string& owner, Entries& to) {
                  fields(t, prefix, owner, to, [&](std::string_view tf, Entries& tto) {
                    if (tf == "data_offset")
                      return tto.push_back({prefix + "data",
                                            json_string(floats_hash(v_, t.data_offset, std::uint64_t(t.frame_count) * 12)),
                                            owner}),
                             true;
                    return false;
                  });
                });
        return true;
      }
      return false;
    });
    return out;
  }

  void clip_channel(std::uint32_t fn, const pack::ChannelRecord& ch, const std::string& prefix, const std::string& owner,
                    Entries& out) const {
    fields(ch, prefix, owner, out, [&](std::string_view f, Entries& o) {
      if (f == "node") return o.push_back({prefix + "node", node_label(fn, ch.node), owner}), true;
      if (f == "path")
        return o.push_back({prefix + "path",
                            enum_text(ch.path, {"translation", "rotation", "scale", "weights", "vertex_frame"}), owner}),
               true;
      if (f == "sampler") {
        const pack::SamplerRecord& s = v_.samplers[ch.sampler];
        const std::string sp = prefix + "sampler.";
        fields(s, sp, owner, o, [&](std::string_view sf, Entries& so) {
          if (sf == "interpolation")
            return so.push_back({sp + "interpolation", enum_text(s.interpolation, {"step", "linear", "cubic_spline"}), owner}),
                   true;
          if (sf == "input_offset")
            return so.push_back({sp + "times", json_string(floats_hash(v_, s.input_offset, s.key_count)), owner}), true;
          if (sf == "output_offset") {
            const std::uint64_t per_key = s.interpolation == static_cast<std::uint32_t>(pack::Interpolation::CubicSpline) ? 3 : 1;
            return so.push_back({sp + "values",
                                 json_string(floats_hash(v_, s.output_offset, per_key * s.key_count * s.components)),
                                 owner}),
                   true;
          }
          return false;
        });
        return true;
      }
      return false;
    });
  }

  Entries entity(const pack::EntityRecord& r) const {
    Entries out;
    const pack::ModelRecord* m = r.model == kNone ? nullptr : &v_.models[r.model];
    const pack::ModelRecord* parent_model = nullptr;
    if (r.parent != kNone && v_.entities[r.parent].model != kNone) parent_model = &v_.models[v_.entities[r.parent].model];
    auto clip_label = [&](std::uint32_t clip) {
      return clip == kNone || clip >= v_.clips.size() ? format_value(clip) : json_string(v_.str(v_.clips[clip].name));
    };
    fields(r, "", "", out, [&](std::string_view f, Entries& o) {
      if (f == "parent") return o.push_back({"parent", label(l_.entities, r.parent), ""}), true;
      if (f == "model") return o.push_back({"model", label(l_.models, r.model), ""}), true;
      if (f == "material") return o.push_back({"material", label(l_.materials, r.material), ""}), true;
      if (f == "clip") return o.push_back({"clip", m ? clip_label(r.clip) : format_value(r.clip), ""}), true;
      if (f == "fade_clip") return o.push_back({"fade_clip", m ? clip_label(r.fade_clip) : format_value(r.fade_clip), ""}), true;
      if (f == "attach_kind") return o.push_back({"attach_kind", enum_text(r.attach_kind, {"none", "tag", "node"}), ""}), true;
      if (f == "attach_index") {
        std::string value = format_value(r.attach_index);
        if (parent_model && r.attach_kind == static_cast<std::uint32_t>(pack::AttachKind::Tag) && r.attach_index < v_.tags.size())
          value = json_string(v_.str(v_.tags[r.attach_index].name));
        if (parent_model && r.attach_kind == static_cast<std::uint32_t>(pack::AttachKind::Node))
          value = node_label(parent_model->first_node, r.attach_index);
        return o.push_back({"attach_index", value, ""}), true;
      }
      if (f == "animator_count") return true;
      if (f == "first_animator") {
        sublist(std::span(v_.animators), r.first_animator, r.animator_count, "animators", "", false, o,
                [&](const pack::AnimatorRecord& a, const std::string& prefix, const std::string& owner, Entries& ao) {
                  animator(a, prefix, owner, ao);
                });
        return true;
      }
      return false;
    });
    return out;
  }

  void animator(const pack::AnimatorRecord& a, const std::string& prefix, const std::string& owner, Entries& out) const {
    fields(a, prefix, owner, out, [&](std::string_view f, Entries& o) {
      if (f == "kind")
        return o.push_back({prefix + "kind", enum_text(a.kind, {"oscillate", "spin", "path", "expression", "ballistic"}), owner}),
               true;
      if (f == "channel") return o.push_back({prefix + "channel", enum_text(a.channel, {"translate", "rotate", "scale"}), owner}), true;
      if (f == "track_count" || f == "expression_size") return true;
      if (f == "track_first") {
        static constexpr const char* kTracks[] = {"translate", "rotate", "scale"};
        for (std::uint32_t c = 0; c < 3; ++c) {
          sublist(std::span(v_.keyframes), a.track_first[c], a.track_count[c], prefix + "keys." + kTracks[c], owner, false,
                  o, [&](const pack::KeyframeRecord& k, const std::string& kp, const std::string& ko, Entries& kout) {
                    fields(k, kp, ko, kout, [](std::string_view, Entries&) { return false; });
                  });
        }
        return true;
      }
      if (f == "expression_offset") {
        std::string value = "null";
        if (a.expression_size > 0) {
          Hasher h;
          h.bytes(slice(v_.expression_data, a.expression_offset, a.expression_size));
          value = json_string(h.hex());
        }
        return o.push_back({prefix + "expression", value, owner}), true;
      }
      return false;
    });
  }

 private:
  const PackView& v_;
  const Labels& l_;
};

// ---------------------------------------------------------------------------------------------
// Comparing

std::vector<FieldChange> diff_entries(const Entries& a, const Entries& b) {
  std::unordered_map<std::string_view, const Entry*> in_a, in_b;
  for (const Entry& e : a) in_a.emplace(e.path, &e);
  for (const Entry& e : b) in_b.emplace(e.path, &e);
  std::vector<FieldChange> changes;
  for (const Entry& e : a) {
    const auto it = in_b.find(e.path);
    if (it != in_b.end()) {
      if (it->second->value != e.value) changes.push_back({e.path, e.value, it->second->value});
    } else if (e.owner.empty() || in_b.count(e.owner)) {
      changes.push_back({e.path, e.value, ""});  // a sub-record's own marker says it went
    }
  }
  for (const Entry& e : b) {
    if (in_a.count(e.path)) continue;
    if (e.owner.empty() || in_a.count(e.owner)) changes.push_back({e.path, "", e.value});
  }
  return changes;
}

struct Keyed {
  std::string key;
  Entries entries;
  std::string summary;
};

SectionDiff diff_section(std::string name, std::string record, std::string matched_by, const std::vector<Keyed>& a,
                         const std::vector<Keyed>& b) {
  SectionDiff s{std::move(name), std::move(record), std::move(matched_by), a.size(), b.size(), {}};
  std::unordered_map<std::string_view, const Keyed*> in_a, in_b;
  for (const Keyed& k : a) in_a.emplace(k.key, &k);
  for (const Keyed& k : b) in_b.emplace(k.key, &k);
  for (const Keyed& k : a) {
    const auto it = in_b.find(k.key);
    if (it == in_b.end()) {
      s.items.push_back({ItemDiff::Kind::Removed, k.key, k.summary, {}});
      continue;
    }
    auto changes = diff_entries(k.entries, it->second->entries);
    if (!changes.empty()) s.items.push_back({ItemDiff::Kind::Changed, k.key, "", std::move(changes)});
  }
  for (const Keyed& k : b)
    if (!in_a.count(k.key)) s.items.push_back({ItemDiff::Kind::Added, k.key, k.summary, {}});
  return s;
}

std::string plural(std::uint64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Where every name of a section is unique in both packs it is matched (and referred to) by
// name; else by index.
template <class R>
bool match_by_name(const PackView& a, const std::vector<R>& ra, const PackView& b, const std::vector<R>& rb) {
  return names_unique(a, std::span<const R>(ra)) && names_unique(b, std::span<const R>(rb));
}

struct Matching {
  bool cameras, lights, textures, materials, models, entities, shaders;
};

Labels labels_of(const PackView& v, const Matching& m) {
  Labels l;
  l.cameras = keys_of(v, std::span(v.cameras), m.cameras);
  l.materials = keys_of(v, std::span(v.materials), m.materials);
  l.models = keys_of(v, std::span(v.models), m.models);
  l.entities = keys_of(v, std::span(v.entities), m.entities);
  l.shaders = keys_of(v, std::span(v.shaders), m.shaders);
  if (m.textures) {
    l.textures = keys_of(v, std::span(v.textures), true);
  } else {
    for (const auto& t : v.textures) l.textures.push_back(texel_hash(v, t));
    l.textures = unique_keys(std::move(l.textures));
  }
  for (const auto& mesh : v.meshes) l.meshes.push_back(mesh_hash(v, mesh));
  l.meshes = unique_keys(std::move(l.meshes));
  return l;
}

template <class R, class Flatten, class Summary>
std::vector<Keyed> keyed(const std::vector<R>& recs, const std::vector<std::string>& keys, Flatten&& flatten,
                         Summary&& summary) {
  std::vector<Keyed> out;
  out.reserve(recs.size());
  for (std::size_t i = 0; i < recs.size(); ++i) out.push_back({keys[i], flatten(recs[i]), summary(recs[i])});
  return out;
}

std::string section_tag(std::uint32_t kind) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((kind >> (8 * i)) & 0xFF);
    s[static_cast<std::size_t>(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

}  // namespace

bool PackDiff::differs() const {
  if (old_bytes != new_bytes) return true;
  for (const auto& s : sections)
    if (!s.items.empty()) return true;
  for (const auto& z : sizes)
    if (z.in_old != z.in_new || z.old_bytes != z.new_bytes) return true;
  return false;
}

PackDiff diff_packs(const PackView& a, const PackView& b) {
  const Matching m{match_by_name(a, a.cameras, b, b.cameras),     match_by_name(a, a.lights, b, b.lights),
                   match_by_name(a, a.textures, b, b.textures),   match_by_name(a, a.materials, b, b.materials),
                   match_by_name(a, a.models, b, b.models),       match_by_name(a, a.entities, b, b.entities),
                   match_by_name(a, a.shaders, b, b.shaders)};
  const Labels la = labels_of(a, m), lb = labels_of(b, m);
  const Flattener fa(a, la), fb(b, lb);
  auto how = [](bool by_name) { return std::string(by_name ? "name" : "index"); };
  auto none = [](const auto&) { return std::string(); };

  PackDiff d;
  d.old_bytes = a.header.file_size;
  d.new_bytes = b.header.file_size;
  d.sections.push_back(diff_section("scene", "scene", "single", {{"scene", fa.scene(), ""}},
                                    {{"scene", fb.scene(), ""}}));
  d.sections.push_back(diff_section(
      "cameras", "camera", how(m.cameras),
      keyed(a.cameras, la.cameras, [&](const auto& r) { return fa.camera(r); }, none),
      keyed(b.cameras, lb.cameras, [&](const auto& r) { return fb.camera(r); }, none)));
  auto light_summary = [](const pack::LightRecord& r) {
    return std::string(r.kind == 0 ? "point" : r.kind == 1 ? "directional" : "spot");
  };
  d.sections.push_back(diff_section(
      "lights", "light", how(m.lights),
      keyed(a.lights, keys_of(a, std::span(a.lights), m.lights), [&](const auto& r) { return fa.light(r); }, light_summary),
      keyed(b.lights, keys_of(b, std::span(b.lights), m.lights), [&](const auto& r) { return fb.light(r); }, light_summary)));
  auto material_summary = [](const pack::MaterialRecord& r) {
    return r.shading < pack::kShadingCount ? std::string(shading::model(static_cast<pack::Shading>(r.shading)).name)
                                           : std::string();
  };
  d.sections.push_back(diff_section(
      "materials", "material", how(m.materials),
      keyed(a.materials, la.materials, [&](const auto& r) { return fa.material(r); }, material_summary),
      keyed(b.materials, lb.materials, [&](const auto& r) { return fb.material(r); }, material_summary)));
  d.sections.push_back(diff_section(
      "shaders", "shader", how(m.shaders),
      keyed(a.shaders, la.shaders, [&](const auto& r) { return fa.shader(r); }, none),
      keyed(b.shaders, lb.shaders, [&](const auto& r) { return fb.shader(r); }, none)));
  auto texture_summary = [](const pack::TextureRecord& r) {
    return std::to_string(r.width) + "x" + std::to_string(r.height) + (r.kind == 1 ? " cube" : "") + ", " +
           plural(r.mip_count, "level", "levels");
  };
  d.sections.push_back(diff_section(
      "textures", "texture", m.textures ? "name" : "content",
      keyed(a.textures, la.textures, [&](const auto& r) { return fa.texture(r); }, texture_summary),
      keyed(b.textures, lb.textures, [&](const auto& r) { return fb.texture(r); }, texture_summary)));
  auto mesh_summary = [](const pack::MeshRecord& r) {
    std::string s = plural(r.vertex_count, "vertex", "vertices") + ", " + plural(r.index_count / 3, "triangle", "triangles");
    if (r.morph_count) s += ", " + plural(r.morph_count, "morph target", "morph targets");
    if (r.frame_count) s += ", " + plural(r.frame_count, "vertex frame", "vertex frames");
    return s;
  };
  d.sections.push_back(diff_section(
      "meshes", "mesh", "content",
      keyed(a.meshes, la.meshes, [&](const auto& r) { return fa.mesh(r); }, mesh_summary),
      keyed(b.meshes, lb.meshes, [&](const auto& r) { return fb.mesh(r); }, mesh_summary)));
  auto model_summary = [](const pack::ModelRecord& r) {
    std::string s = plural(r.part_count, "part", "parts");
    if (r.clip_count) s += ", " + plural(r.clip_count, "clip", "clips");
    return s;
  };
  d.sections.push_back(diff_section(
      "models", "model", how(m.models),
      keyed(a.models, la.models, [&](const auto& r) { return fa.model(r); }, model_summary),
      keyed(b.models, lb.models, [&](const auto& r) { return fb.model(r); }, model_summary)));
  auto entity_summary = [](const Labels& l) {
    return [&l](const pack::EntityRecord& r) {
      std::string s = r.model == kNone ? "no model" : "model " + label(l.models, r.model);
      if (r.animator_count) s += ", " + plural(r.animator_count, "animator", "animators");
      return s;
    };
  };
  d.sections.push_back(diff_section(
      "entities", "entity", how(m.entities),
      keyed(a.entities, la.entities, [&](const auto& r) { return fa.entity(r); }, entity_summary(la)),
      keyed(b.entities, lb.entities, [&](const auto& r) { return fb.entity(r); }, entity_summary(lb))));

  std::map<std::string, SizeDiff> sizes;
  for (const auto& s : a.sections) {
    SizeDiff& z = sizes[section_tag(s.kind)];
    z.section = section_tag(s.kind);
    z.old_bytes = s.size;
    z.in_old = true;
  }
  for (const auto& s : b.sections) {
    SizeDiff& z = sizes[section_tag(s.kind)];
    z.section = section_tag(s.kind);
    z.new_bytes = s.size;
    z.in_new = true;
  }
  for (auto& [tag, z] : sizes) d.sizes.push_back(z);
  return d;
}

namespace {

std::string show(const std::string& value) { return value.empty() ? "(none)" : value; }

std::string signed_delta(std::uint64_t from, std::uint64_t to) {
  if (to >= from) return "+" + std::to_string(to - from);
  return "-" + std::to_string(from - to);
}

std::string item_label(const SectionDiff& s, const ItemDiff& item) {
  if (s.matched_by == "name") return s.record + " " + json_string(item.key);
  if (s.name == "scene") return "scene";
  return s.record + " " + item.key;
}

}  // namespace

std::string diff_text(const PackDiff& d, const std::string& old_name, const std::string& new_name) {
  std::string out = "--- " + old_name + "\n+++ " + new_name + "\n";
  for (const SectionDiff& s : d.sections) {
    if (s.items.empty()) continue;
    std::size_t added = 0, removed = 0, changed = 0;
    for (const auto& item : s.items) {
      added += item.kind == ItemDiff::Kind::Added;
      removed += item.kind == ItemDiff::Kind::Removed;
      changed += item.kind == ItemDiff::Kind::Changed;
    }
    std::string counts;
    for (const auto& [n, what] : {std::pair{added, "added"}, {removed, "removed"}, {changed, "changed"}})
      if (n) counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + what;
    out += s.name;
    if (s.name != "scene") out += " (matched by " + s.matched_by + ", " + std::to_string(s.old_count) + " -> " +
                                  std::to_string(s.new_count) + ")";
    out += ": " + counts + "\n";
    for (const auto& item : s.items) {
      const char mark = item.kind == ItemDiff::Kind::Added ? '+' : item.kind == ItemDiff::Kind::Removed ? '-' : '~';
      out += "  ";
      out += mark;
      out += " " + item_label(s, item);
      if (!item.summary.empty()) out += " (" + item.summary + ")";
      out += "\n";
      for (const auto& c : item.changes) out += "      " + c.field + ": " + show(c.old_value) + " -> " + show(c.new_value) + "\n";
    }
  }
  std::string size_lines;
  for (const SizeDiff& z : d.sizes) {
    if (z.in_old == z.in_new && z.old_bytes == z.new_bytes) continue;
    char line[160];
    std::snprintf(line, sizeof line, "  %s  %s -> %s", z.section.c_str(),
                  z.in_old ? std::to_string(z.old_bytes).c_str() : "(none)",
                  z.in_new ? std::to_string(z.new_bytes).c_str() : "(none)");
    size_lines += line;
    size_lines += " bytes (" + signed_delta(z.in_old ? z.old_bytes : 0, z.in_new ? z.new_bytes : 0) + ")\n";
  }
  if (!size_lines.empty() || d.old_bytes != d.new_bytes) {
    out += "sizes:\n" + size_lines;
    out += "  total " + std::to_string(d.old_bytes) + " -> " + std::to_string(d.new_bytes) + " bytes (" +
           signed_delta(d.old_bytes, d.new_bytes) + ")\n";
  }
  out += d.differs() ? "packs differ\n" : "no differences (" + std::to_string(d.new_bytes) + " bytes)\n";
  return out;
}

std::string diff_json(const PackDiff& d, const std::string& old_name, const std::string& new_name) {
  using json = nlohmann::ordered_json;
  auto value = [](const std::string& text) { return text.empty() ? json() : json::parse(text); };
  json j;
  j["old"] = {{"path", old_name}, {"bytes", d.old_bytes}};
  j["new"] = {{"path", new_name}, {"bytes", d.new_bytes}};
  j["differ"] = d.differs();
  json sections = json::array();
  for (const SectionDiff& s : d.sections) {
    json added = json::array(), removed = json::array(), changed = json::array();
    for (const auto& item : s.items) {
      if (item.kind == ItemDiff::Kind::Added) added.push_back({{"key", item.key}, {"summary", item.summary}});
      if (item.kind == ItemDiff::Kind::Removed) removed.push_back({{"key", item.key}, {"summary", item.summary}});
      if (item.kind == ItemDiff::Kind::Changed) {
        json fields = json::array();
        for (const auto& c : item.changes)
          fields.push_back({{"field", c.field}, {"old", value(c.old_value)}, {"new", value(c.new_value)}});
        changed.push_back({{"key", item.key}, {"fields", fields}});
      }
    }
    sections.push_back({{"name", s.name},
                        {"matched_by", s.matched_by},
                        {"old_count", s.old_count},
                        {"new_count", s.new_count},
                        {"added", added},
                        {"removed", removed},
                        {"changed", changed}});
  }
  j["sections"] = sections;
  json sizes = json::array();
  for (const SizeDiff& z : d.sizes)
    sizes.push_back({{"section", z.section},
                     {"old", z.in_old ? json(z.old_bytes) : json()},
                     {"new", z.in_new ? json(z.new_bytes) : json()}});
  j["sizes"] = sizes;
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace diorama
