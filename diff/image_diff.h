// Comparing a rendered image with its expected (golden) image: per-pixel channel deltas,
// a verdict under a tolerance, a heat map of where they differ, and the report that
// diorama-diff prints. Pure functions of their inputs; nothing here touches files.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "diff/diff_error.h"
#include "diff/image.h"

namespace diorama::diff {

// When two images of the same shape count as matching.
struct Tolerance {
  // 0..255. A pixel fails when any of its channels differs by MORE than this: a delta equal to
  // it is allowed. Alpha is a channel like the others.
  int max_channel_delta = 0;
  // 0..1. The images match when failing pixels / total pixels <= this; exactly at the limit
  // passes. See failing_within() for how the comparison avoids rounding surprises.
  double max_failing_fraction = 0.0;
};

// What failing_within() decides: failing / total <= max_fraction, with the quotient computed as
// one correctly rounded double division. Because both counts are exact in a double and the
// fraction was itself rounded once from its decimal text, a quotient that equals the decimal
// (29/100 against "0.29") rounds to the very same double and passes, where multiplying
// (0.29 * 100 = 28.999999999999996) would wrongly reject 29 failing pixels. total == 0 passes.
bool failing_within(std::int64_t failing, std::int64_t total, double max_fraction);

// The largest failing count in 0..total that failing_within() accepts; -1 when none does (a
// fraction below 0, or NaN).
std::int64_t max_failing_pixels(std::int64_t total, double max_fraction);

struct ImageShape {
  int width = 0;
  int height = 0;
  int channels = 0;
};

// `image` in RGBA: grey replicated into R, G and B, alpha 255 where the layout has none. An
// image that is not valid() comes back unchanged.
Image to_rgba(const Image& image);

struct DiffResult {
  ImageShape expected;  // as given, before any expansion
  ImageShape actual;
  Tolerance tolerance;
  // Same width and height (and both images valid()). When false, `reason` says why, `match`
  // is false, and the statistics below are all zero. Images of different channel layouts are
  // compared as the pictures they are: both are expanded to RGBA first (to_rgba), so an RGB
  // image and the same picture as opaque RGBA match, and grey matches grey-valued RGB.
  bool comparable = false;
  // comparable and failing_pixels <= the tolerance's fraction of total_pixels.
  bool match = false;
  // Empty exactly when match; otherwise one sentence, e.g.
  // "size differs: expected 256x144, actual 255x144" or
  // "47 of 36864 pixels differ by more than 3 in a channel; at most 0 may".
  std::string reason;

  int max_channel_delta = 0;        // the largest |expected - actual| over every channel, 0..255
  double mean_channel_delta = 0.0;  // the mean of |expected - actual| over every channel of every pixel
  std::int64_t failing_pixels = 0;  // pixels with a channel delta above tolerance.max_channel_delta
  std::int64_t total_pixels = 0;    // width * height
  std::int64_t allowed_failing_pixels = 0;  // max_failing_pixels(total_pixels, fraction), when comparable
  // Channels compared per pixel: the common channel count, or 4 when the layouts differed.
  int compared_channels = 0;
  // Alpha on its own, so a report can say when transparency (not colour) differs; a layout
  // without alpha counts as alpha 255. Both 0 when alpha is equal everywhere.
  std::int64_t alpha_differing_pixels = 0;  // pixels whose alpha differs at all
  int max_alpha_delta = 0;                  // the largest alpha difference, 0..255

  // failing_pixels / total_pixels; 0 when there are no pixels.
  double failing_fraction() const;
};

// Compares two images channel by channel. Never fails: images of different sizes (or not
// valid()) give comparable == false with the reason. The tolerance should be in range (see
// Tolerance); outside it the result is still well defined, just not useful.
DiffResult compare(const Image& expected, const Image& actual, const Tolerance& tolerance);

// A picture of where two comparable images differ, same width and height, 3 channels (RGB):
//   - pixels that are equal: the expected image as a dimmed greyscale (40..116), for context;
//   - pixels that differ within the tolerance: blue, from dark (delta 1) to light (delta N);
//   - failing pixels: saturated, from yellow (just over N) to red (255 off).
// The pixel's delta is its largest channel delta; a delta of exactly N is tolerated (blue),
// N + 1 fails (yellow). Grey uses the colour channels only (alpha still counts towards the
// delta). Layouts that differ are expanded to RGBA first, as compare() does. std::nullopt when
// compare() would say not comparable: there is no way to align the pixels.
std::optional<Image> heat_map(const Image& expected, const Image& actual, const Tolerance& tolerance);

// The paths a report names. heat_map is the --diff target, empty when none was asked for; the
// report says it was written only when the result is comparable (the caller writes it then).
struct ReportPaths {
  std::string expected;
  std::string actual;
  std::string heat_map;
};

// What each file held before it was decoded to RGBA, e.g. "8-bit RGB" or "8-bit palette (4
// entries)" (png::describe); empty when unknown (images built in memory), and the report then
// names the in-memory layout instead.
struct ReportFormats {
  std::string expected;
  std::string actual;
};

// The human-readable report: one "key: value" line per fact, ending with the verdict line
// "verdict: match" or "verdict: differ (REASON)". When comparable, an "alpha:" line says
// whether alpha is equal everywhere or in how many pixels and by how much it differs. Numbers
// are printed in the C locale.
std::string result_text(const DiffResult& result, const ReportPaths& paths, const ReportFormats& formats = {});

// The same facts as one JSON object (2-space indented, fixed key order, ending in a newline):
//   result ("match" or "differ"), match, comparable, reason (null when match), expected,
//   actual (paths), heat_map (path or null), width, height, channels (channels compared),
//   expected_image and actual_image ({width, height, channels, format}: channels as given,
//   format the file's own, null when unknown), max_channel_delta, mean_channel_delta,
//   failing_pixels, total_pixels, failing_fraction, allowed_failing_pixels, alpha_differs,
//   alpha_differing_pixels, max_alpha_delta, and tolerance {max_channel_delta,
//   max_failing_fraction}. Everything from width to max_alpha_delta except the two *_image
//   objects is null unless comparable, so an absent measurement never reads as 0.
// Paths are escaped for JSON; bytes that are not valid UTF-8 become U+FFFD, so the output is
// always valid JSON. Doubles are printed in their shortest round-trip form.
std::string result_json(const DiffResult& result, const ReportPaths& paths, const ReportFormats& formats = {});

// What diorama-diff --json prints when no verdict was reached: one object,
//   {"result": "error", "code": CODE, "where": W, "file": F, "message": M, "errors": [...]}
// where code, where, file and message are the first error's (where as in the text form:
// the file or flag, null when none; file the same as where for E0801/E0802 and null for
// E0800), and errors lists every error as {code, where, file, message}, first included (both
// images are read, so both can fail). `errors` must not be empty.
std::string errors_json(const std::vector<DiffError>& errors);

// A string as a JSON string literal, quotes included, with invalid UTF-8 as U+FFFD.
std::string json_quote(const std::string& text);

}  // namespace diorama::diff
