// Quake 3 player animation.cfg files (next to lower.md3, upper.md3, head.md3): named frame
// ranges with their loop counts and rates. Internal to diorama_import.
//
// The format is Quake 3's (cgame's CG_ParseAnimationFile): optional keywords first (sex,
// footsteps, headoffset x y z, fixedlegs, fixedtorso), then one line of four numbers per
// animation, `first num looping fps`, in a FIXED order: the animation's name is its position,
// not the comment after it. The 25 animations of Quake 3 must all be there; the 6 of Team
// Arena (TORSO_GETFLAG ... TORSO_NEGATIVE) may follow. LEGS_* first frames count the TORSO_*
// frames before them, which lower.md3 does not have, so they are moved back by the distance
// from TORSO_GESTURE to LEGS_WALKCR, as Quake 3 does. A negative `num` plays the frames
// backwards; an fps of 0 is 1 (both as Quake 3).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace diorama::quake {

struct Md3Animation {
  std::string name;        // "LEGS_RUN"
  std::int64_t first = 0;  // frame of the part's model (LEGS_* already moved back)
  std::int64_t count = 0;  // > 0
  std::int64_t looping = 0;  // the last `looping` frames repeat; 0: plays once and holds
  float fps = 1.0f;
  bool reversed = false;
  int line = 0;  // in the file, for messages
};

struct Md3AnimationFile {
  std::vector<Md3Animation> animations;
};

// Parses `text`. On failure returns nullopt and sets `error` to "line N: why".
std::optional<Md3AnimationFile> parse_animation_cfg(std::string_view text, std::string& error);

}  // namespace diorama::quake
