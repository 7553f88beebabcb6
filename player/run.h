// The player's run loop for each mode of PlayOptions: load and verify the pack, open a
// context, build the renderer, then draw frames on the scene clock into a window, PNG files or
// a video.
#pragma once

#include <cstdint>
#include <ostream>
#include <vector>

#include "pack/pack_format.h"

#include "player/options.h"
#include "player/play_error.h"

namespace diorama::play {

// The frames a headless mode draws: scene frame numbers (used to name sequence images) and
// the scene time of each, and the rate a video plays them at.
struct FrameSchedule {
  std::vector<std::int64_t> frames;
  std::vector<double> times;
  double video_fps = 0.0;
};

// StillFrame: one frame at --time. Sequence and Video with --frames: those frames, a video at
// the scene's rate divided by STEP. Video without --frames: frames at T, T + 1/fps, ... from
// T = --time, for round(D * fps) frames with --duration D, else up to the scene's last frame
// (frame round(duration * fps) - 1, as with no --time), so `--time 2` encodes the same
// pictures as `--frames 60:LAST` at 30 fps. A --time at or past the last frame without
// --duration is PlayCode::Usage naming --time; more than 1000000 frames is PlayCode::Usage
// naming --duration.
Result<FrameSchedule> schedule_frames(const PlayOptions& options, const pack::SceneRecord& scene);

// Checks the outputs before the pack is loaded or a context made, so a mistake costs nothing:
// each output's folder exists, is a folder and can be written into (PlayCode::Output), and no
// output is the pack itself under any name, by device and inode (PlayCode::OutputIsPack). For
// a sequence every frame's name is checked. `where` is the output path.
Status check_outputs(const PlayOptions& options);

// `log` receives what the player says besides errors: which backend it uses and, with
// --verbose, the GL renderer and the time spent in each step. `out` receives what the run
// prints as its result: the pose, for --dump-pose (written whole, once the pack has loaded
// and been posed, so a failed run prints nothing there). Returns the first error.
Status run_player(const PlayOptions& options, std::ostream& log, std::ostream& out);

}  // namespace diorama::play
