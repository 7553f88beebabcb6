// common/progress.h: the compiler's progress line, driven by a fake clock.
#include <gtest/gtest.h>

#include "common/progress.h"

namespace diorama {
namespace {

using namespace std::chrono_literals;

struct Fake {
  std::chrono::steady_clock::time_point now{};
  std::string out;
  ProgressLine::Clock clock() {
    return [this] { return now; };
  }
  ProgressLine::Sink sink() {
    return [this](std::string_view s) { out += s; };
  }
};

TEST(ProgressLine, NothingBeforeTheDelay) {
  Fake f;
  ProgressLine p(true, f.clock(), f.sink());
  p.update("import", 1, 12);
  f.now += 999ms;
  p.update("import", 2, 12);
  p.clear();
  EXPECT_EQ(f.out, "");
}

TEST(ProgressLine, DrawsOverwritesAndClears) {
  Fake f;
  {
    ProgressLine p(true, f.clock(), f.sink());
    f.now += 1000ms;
    p.update("import", 3, 12);
    EXPECT_EQ(f.out, "\rimport 3/12 models\u2026\x1b[K");
    p.update("import", 3, 12);  // the same text is not redrawn
    EXPECT_EQ(f.out, "\rimport 3/12 models\u2026\x1b[K");
    p.update("bake", 0, 0);
    EXPECT_EQ(f.out, "\rimport 3/12 models\u2026\x1b[K\rbake\u2026\x1b[K");
    f.out.clear();
    p.clear();
    EXPECT_EQ(f.out, "\r\x1b[K");
    p.clear();  // nothing drawn any more: nothing to clear
    EXPECT_EQ(f.out, "\r\x1b[K");
    p.update("write", 0, 0);
    f.out.clear();
  }
  EXPECT_EQ(f.out, "\r\x1b[K") << "the destructor clears a line still drawn";
}

TEST(ProgressLine, DisabledNeverDraws) {
  Fake f;
  {
    ProgressLine p(false, f.clock(), f.sink());
    f.now += 10s;
    p.update("import", 1, 1);
    p.clear();
  }
  EXPECT_EQ(f.out, "");
}

TEST(ProgressLine, Text) {
  EXPECT_EQ(ProgressLine::text("import", 1, 1), "import 1/1 model\u2026");
  EXPECT_EQ(ProgressLine::text("import", 0, 2), "import 0/2 models\u2026");
  EXPECT_EQ(ProgressLine::text("load", 0, 0), "load\u2026");
}

}  // namespace
}  // namespace diorama
