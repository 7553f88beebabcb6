// The player's run loop for each mode of PlayOptions: load and verify the pack, open a
// context, build the renderer, then draw frames on the scene clock into a window, PNG files or
// a video.
#pragma once

#include <ostream>

#include "player/options.h"
#include "player/play_error.h"

namespace diorama::play {

// `log` receives what the player says besides errors: which backend it uses and, with
// --verbose, the GL renderer and the time spent in each step. Returns the first error.
Status run_player(const PlayOptions& options, std::ostream& log);

}  // namespace diorama::play
