// diorama-play PACK --dump-pose T [--json]: the pose of a verified pack at one scene time, as
// text or JSON, for tests and for people checking an animation without pixels. No GL.
// The format is documented in docs/cli.md ("--dump-pose").
#pragma once

#include <string>

#include "pack/pack_contents.h"

namespace diorama::play {

// The pose of `pack` at scene time t (any finite t): per entity in pack order its world
// matrix, its vertex frames (a vertex-animated model), then the world matrix of every node of its model (with the node's morph weights
// when it has morphed parts), of every joint of each skin its parts use, and of every tag of
// its model. Matrices are column-major, 16 numbers printed with %.9g (a float read back
// from them is the float that was printed). Names are escaped for JSON in both forms; bytes
// that are not UTF-8 become U+FFFD. Deterministic: the same pack and t give the same text.
std::string format_pose(const pack::PackView& pack, double t, bool json);

}  // namespace diorama::play
