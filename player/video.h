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
  // width x height. ffmpeg writes an unnamed temporary file in the same folder (a hidden
  // named one where the file system has no O_TMPFILE; common/atomic_write.h) that finish()
  // names `path`, so a failed or interrupted encode never leaves a half-written video or a
  // temporary file. While it runs, ffmpeg is registered with common/interrupt.h: a signal
  // kills and reaps it before the player dies. Errors: PlayCode::Video when ffmpeg is missing or cannot start (or the extension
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
  // Closes the pipe, waits for ffmpeg, checks its exit status and the file it wrote (an MP4
  // must be a complete sequence of boxes with an index, a Matroska file must start with its
  // header: ffmpeg has exited 0 with a truncated file on a full disk), then flushes it and
  // gives it its name. On failure nothing is left at `path` (an existing file there is
  // untouched) and a Video error's message ends with ffmpeg's last lines of stderr; a failed
  // flush or rename is PlayCode::Output. A video without frames is an error. Call at most once.
  Status finish();

 private:
  VideoWriter() = default;
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace diorama::play
