// Quake 3 animation.cfg parsing (see md3_animation_cfg.h).
#include "compiler/import/md3_animation_cfg.h"

#include <array>
#include <charconv>
#include <cmath>

namespace diorama::quake {
namespace {

constexpr std::array<std::string_view, 31> kNames = {
    "BOTH_DEATH1",   "BOTH_DEAD1",      "BOTH_DEATH2",  "BOTH_DEAD2",     "BOTH_DEATH3",       "BOTH_DEAD3",
    "TORSO_GESTURE", "TORSO_ATTACK",    "TORSO_ATTACK2", "TORSO_DROP",    "TORSO_RAISE",       "TORSO_STAND",
    "TORSO_STAND2",  "LEGS_WALKCR",     "LEGS_WALK",    "LEGS_RUN",       "LEGS_BACK",         "LEGS_SWIM",
    "LEGS_JUMP",     "LEGS_LAND",       "LEGS_JUMPB",   "LEGS_LANDB",     "LEGS_IDLE",         "LEGS_IDLECR",
    "LEGS_TURN",     "TORSO_GETFLAG",   "TORSO_GUARDBASE", "TORSO_PATROL", "TORSO_FOLLOWME",   "TORSO_AFFIRMATIVE",
    "TORSO_NEGATIVE"};
constexpr std::size_t kRequired = 25;
constexpr std::size_t kTorsoGesture = 6, kLegsWalkcr = 13, kTorsoGetflag = 25;

struct Token {
  std::string_view text;
  int line = 0;
};

// Whitespace-separated tokens with // and /* */ comments removed, as Quake's COM_Parse reads.
std::vector<Token> tokenize(std::string_view s) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    // As COM_Parse: every byte up to ' ' separates (a control byte too); bytes from 0x80 on
    // are word characters, compared unsigned (a plain char is signed here).
    if (c == '\n') {
      ++line;
      ++i;
    } else if (static_cast<unsigned char>(c) <= ' ') {
      ++i;
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      i += 2;
      while (i < s.size() && !(s[i] == '*' && i + 1 < s.size() && s[i + 1] == '/')) line += s[i++] == '\n';
      i = std::min(s.size(), i + 2);
    } else {
      const std::size_t start = i;
      while (i < s.size() && static_cast<unsigned char>(s[i]) > ' ' &&
             !(s[i] == '/' && i + 1 < s.size() && (s[i + 1] == '/' || s[i + 1] == '*')))
        ++i;
      out.push_back({s.substr(start, i - start), line});
    }
  }
  return out;
}

bool integer(std::string_view t, std::int64_t& v) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && p == t.data() + t.size() && v > -(1 << 20) && v < (1 << 20);
}

bool real(std::string_view t, float& v) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && p == t.data() + t.size() && std::isfinite(v);
}

}  // namespace

std::optional<Md3AnimationFile> parse_animation_cfg(std::string_view text, std::string& error) {
  const std::vector<Token> tokens = tokenize(text);
  std::size_t i = 0;
  const auto fail = [&](int line, const std::string& why) {
    error = "line " + std::to_string(line) + ": " + why;
    return std::nullopt;
  };
  // Keywords until the first number.
  while (i < tokens.size() && !(tokens[i].text[0] >= '0' && tokens[i].text[0] <= '9') && tokens[i].text[0] != '-') {
    const std::string_view k = tokens[i].text;
    std::size_t args = 0;
    if (k == "sex" || k == "footsteps") args = 1;
    else if (k == "headoffset") args = 3;
    else if (k == "fixedlegs" || k == "fixedtorso") args = 0;
    else return fail(tokens[i].line, "'" + std::string(k.substr(0, 32)) + "' is not an animation.cfg keyword");
    if (i + args >= tokens.size()) return fail(tokens[i].line, "'" + std::string(k) + "' needs " + std::to_string(args) + " values");
    i += 1 + args;
  }
  Md3AnimationFile file;
  std::int64_t skip = 0;
  for (std::size_t a = 0; a < kNames.size() && i < tokens.size(); ++a) {
    if (i + 4 > tokens.size())
      return fail(tokens[i].line, std::string(kNames[a]) + " needs four numbers: first frame, frame count, looping frames, fps");
    Md3Animation anim;
    anim.name = std::string(kNames[a]);
    anim.line = tokens[i].line;
    std::int64_t first = 0, num = 0, looping = 0;
    float fps = 0.0f;
    if (!integer(tokens[i].text, first) || !integer(tokens[i + 1].text, num) || !integer(tokens[i + 2].text, looping) ||
        !real(tokens[i + 3].text, fps))
      return fail(anim.line, std::string(kNames[a]) + ": '" + std::string(tokens[i].text.substr(0, 16)) + " " +
                                 std::string(tokens[i + 1].text.substr(0, 16)) + " " + std::string(tokens[i + 2].text.substr(0, 16)) +
                                 " " + std::string(tokens[i + 3].text.substr(0, 16)) +
                                 "' is not three whole numbers and a rate");
    i += 4;
    if (a == kLegsWalkcr) skip = first - file.animations[kTorsoGesture].first;
    if (a >= kLegsWalkcr && a < kTorsoGetflag) first -= skip;
    anim.reversed = num < 0;
    anim.count = num < 0 ? -num : num;
    anim.first = first;
    anim.looping = looping;
    anim.fps = fps == 0.0f ? 1.0f : fps;
    if (anim.first < 0) return fail(anim.line, anim.name + " starts at frame " + std::to_string(anim.first) + ", before the first frame");
    if (anim.count == 0) return fail(anim.line, anim.name + " has no frames");
    if (anim.looping < 0 || anim.looping > anim.count)
      return fail(anim.line, anim.name + ": " + std::to_string(anim.looping) + " looping frames, but it has " +
                                 std::to_string(anim.count) + " frames");
    if (anim.fps < 0.0f) return fail(anim.line, anim.name + ": the rate " + std::string(tokens[i - 1].text) + " is negative");
    file.animations.push_back(std::move(anim));
  }
  if (file.animations.size() < kRequired)
    return fail(tokens.empty() ? 1 : tokens.back().line,
                std::to_string(file.animations.size()) + " animations, but Quake 3's animation.cfg lists " +
                    std::to_string(kRequired) + " (BOTH_DEATH1 to LEGS_TURN)");
  if (i < tokens.size()) return fail(tokens[i].line, "more than the 31 animations Quake 3 and Team Arena define");
  return file;
}

}  // namespace diorama::quake
