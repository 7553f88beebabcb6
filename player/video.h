// Encoding frames to a video file by piping raw RGBA frames into an ffmpeg child process.
// ffmpeg is optional: without it, opening fails with a clear PlayCode::Video error.
//
// The container follows the target's extension (case-insensitive): .mp4 and .mkv hold H.264
// (libx264, CRF 18, yuv420p), .webm holds VP9 (libvpx-vp9). Encoding is single-threaded with
// ffmpeg's bitexact flags, so the same frames give the same bytes with the same ffmpeg build
// (a different ffmpeg or x264 version may encode differently). Frames are tagged BT.709 with
// the sRGB transfer; an odd width or height is padded by one black column or row, since
// yuv420p needs even sizes.
//
// A write to an ffmpeg that has died never raises SIGPIPE in the process: the signal is
// blocked on the writing thread for the duration of the write and a pending one is consumed,
// so the failure comes back as an error with ffmpeg's last lines of stderr.
#pragma once

#include <memory>
#include <string>

#include "player/frame_output.h"
#include "player/play_error.h"

namespace diorama::play {

// Checks that the extension of `path` names a supported container; else a PlayCode::Usage
// error naming `path` that lists the supported extensions.
Status check_video_path(const std::string& path);

class VideoWriter {
 public:
  // Starts `ffmpeg` (found on PATH) writing `path` at `fps` frames per second from frames of
  // width x height. The file is written under a temporary name in the same folder and renamed
  // by finish(), so a failed or interrupted encode never leaves a half-written video at
  // `path`. Errors: PlayCode::Video when ffmpeg is missing or cannot start (or the extension
  // is unsupported, or the size or rate is unusable), PlayCode::Output when the folder is
  // not writable; `where` is `path`.
  //
  // `ffmpeg` is the program to run: a name looked up on PATH, or a path with a '/'. Only
  // tests change it (to simulate a missing or failing ffmpeg).
  static Result<std::unique_ptr<VideoWriter>> open(const std::string& path, int width, int height, double fps,
                                                   const std::string& ffmpeg = "ffmpeg");

  ~VideoWriter();  // without finish(): stops ffmpeg and removes the temporary file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Sends one frame (bottom-up RGBA, as read back); it must be width x height. Blocks while
  // ffmpeg catches up. After an error the writer is failed: later calls return that error.
  Status write(const Frame& frame);
  // Closes the pipe, waits for ffmpeg and renames the file into place; on failure nothing is
  // left at `path` (an existing file there is untouched) and the message ends with ffmpeg's
  // last lines of stderr. A video without frames is an error. Call at most once.
  Status finish();

 private:
  VideoWriter() = default;
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace diorama::play
