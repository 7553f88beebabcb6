// Encoding frames to a video file by piping raw RGBA frames into an ffmpeg child process.
// ffmpeg is optional: without it, opening fails with a clear PlayCode::Video error.
#pragma once

#include <memory>
#include <string>

#include "player/frame_output.h"
#include "player/play_error.h"

namespace diorama::play {

class VideoWriter {
 public:
  // Starts `ffmpeg` (found on PATH) writing `path` at `fps` frames per second from frames of
  // width x height. The file is written under a temporary name and renamed by finish(), so a
  // failed or interrupted encode never leaves a half-written video at `path`.
  static Result<std::unique_ptr<VideoWriter>> open(const std::string& path, int width, int height, double fps);

  ~VideoWriter();  // without finish(): stops ffmpeg and removes the temporary file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  Status write(const Frame& frame);  // frame must be width x height
  Status finish();                   // closes the pipe, waits for ffmpeg, renames into place

 private:
  VideoWriter() = default;
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace diorama::play
