#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "compiler/base/paths.h"

namespace diorama {
namespace {
namespace fs = std::filesystem;

class PathsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() / ("diorama_paths_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(base_);
    fs::create_directories(base_ / "scene" / "sub");
    fs::create_directories(base_ / "outside");
    write(base_ / "scene" / "a.png", "A");
    write(base_ / "scene" / "sub" / "b.png", "BB");
    write(base_ / "scene" / "with space.png", "C");
    write(base_ / "outside" / "secret.txt", "secret");
    policy_ = policy_for_scene(base_ / "scene" / "scene.yaml");
  }
  void TearDown() override { fs::remove_all(base_); }
  static void write(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

  std::optional<ResolvedFile> resolve(const std::string& ref, const fs::path& dir = {}) {
    return resolve_file(policy_, dir.empty() ? base_ / "scene" : dir, ref, {"scene.yaml", 3, 9}, "texture 't'", diags_);
  }

  fs::path base_;
  PathPolicy policy_;
  Diagnostics diags_;
};

TEST_F(PathsTest, ResolvesFilesUnderTheSceneFolder) {
  auto a = resolve("a.png");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->size, 1u);
  auto b = resolve("sub/../sub/b.png");
  ASSERT_TRUE(b);
  auto bytes = read_resolved(policy_, *b, {}, diags_);
  ASSERT_TRUE(bytes);
  EXPECT_EQ(std::string(bytes->begin(), bytes->end()), "BB");
  // Relative to a nested referrer (a model in sub/ naming its texture).
  EXPECT_TRUE(resolve("../a.png", base_ / "scene" / "sub"));
  EXPECT_FALSE(diags_.has_errors());
}

TEST_F(PathsTest, RefusesEscapes) {
  EXPECT_FALSE(resolve("../outside/secret.txt"));
  EXPECT_FALSE(resolve("sub/../../outside/secret.txt"));
  EXPECT_FALSE(resolve((base_ / "scene" / "a.png").string()));  // absolute, even though inside
  ASSERT_EQ(diags_.items().size(), 3u);
  for (const auto& d : diags_.items()) {
    EXPECT_EQ(d.code, Code::PathEscape);
    EXPECT_EQ(d.loc.line, 3);
    EXPECT_EQ(d.loc.column, 9);
  }
}

TEST_F(PathsTest, RefusesLinksLeadingOutside) {
  fs::create_symlink(base_ / "outside" / "secret.txt", base_ / "scene" / "link.png");
  fs::create_directory_symlink(base_ / "outside", base_ / "scene" / "linkdir");
  EXPECT_FALSE(resolve("link.png"));
  EXPECT_FALSE(resolve("linkdir/secret.txt"));
  ASSERT_EQ(diags_.items().size(), 2u);
  EXPECT_EQ(diags_.items()[0].code, Code::PathEscape);
  EXPECT_EQ(diags_.items()[1].code, Code::PathEscape);
}

TEST_F(PathsTest, FollowsLinksThatStayInside) {
  fs::create_symlink("a.png", base_ / "scene" / "alias.png");
  auto r = resolve("alias.png");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->path.filename(), "a.png");
}

TEST_F(PathsTest, RefusesUriSchemes) {
  EXPECT_FALSE(resolve("http://example.com/a.png"));
  EXPECT_FALSE(resolve("file:///etc/passwd"));
  ASSERT_EQ(diags_.items().size(), 2u);
  EXPECT_EQ(diags_.items()[0].code, Code::UriScheme);
  EXPECT_EQ(diags_.items()[1].code, Code::UriScheme);
  EXPECT_TRUE(has_uri_scheme("data:image/png;base64,AAAA"));
  EXPECT_FALSE(has_uri_scheme("textures/a.png"));
  EXPECT_FALSE(has_uri_scheme("with space.png"));
}

TEST_F(PathsTest, RefusesMissingAndNonRegularFilesWithoutOpeningThem) {
  ASSERT_EQ(::mkfifo((base_ / "scene" / "fifo.png").c_str(), 0600), 0);
  EXPECT_FALSE(resolve("missing.png"));
  EXPECT_FALSE(resolve("sub"));
  EXPECT_FALSE(resolve("fifo.png"));  // would block forever if it were opened
  ASSERT_EQ(diags_.items().size(), 3u);
  EXPECT_EQ(diags_.items()[0].code, Code::FileNotFound);
  EXPECT_EQ(diags_.items()[1].code, Code::NotRegularFile);
  EXPECT_EQ(diags_.items()[2].code, Code::NotRegularFile);
  EXPECT_NE(diags_.items()[2].message.find("FIFO"), std::string::npos);
}

TEST_F(PathsTest, CapsFileSize) {
  policy_.max_file_bytes = 1;
  EXPECT_TRUE(resolve("a.png"));
  EXPECT_FALSE(resolve("sub/b.png"));
  EXPECT_TRUE(diags_.contains(Code::FileTooLarge));
}

TEST_F(PathsTest, InputFilesMustBeRegular) {
  ASSERT_EQ(::mkfifo((base_ / "in.fifo").c_str(), 0600), 0);
  EXPECT_FALSE(read_input_file(base_ / "in.fifo", 100, Code::SceneRead, diags_));
  EXPECT_FALSE(read_input_file(base_ / "nope.yaml", 100, Code::SceneRead, diags_));
  EXPECT_FALSE(read_input_file(base_ / "outside" / "secret.txt", 3, Code::SceneRead, diags_));
  auto ok = read_input_file(base_ / "outside" / "secret.txt", 100, Code::SceneRead, diags_);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->size(), 6u);
  EXPECT_EQ(diags_.items()[0].code, Code::NotRegularFile);
  EXPECT_EQ(diags_.items()[1].code, Code::FileNotFound);
  EXPECT_EQ(diags_.items()[2].code, Code::FileTooLarge);
}

TEST(PercentDecode, DecodesAndRefusesMalformed) {
  EXPECT_EQ(percent_decode("with%20space.png"), "with space.png");
  EXPECT_EQ(percent_decode("%2E%2E/x"), "../x");
  EXPECT_EQ(percent_decode("plain"), "plain");
  EXPECT_FALSE(percent_decode("bad%2"));
  EXPECT_FALSE(percent_decode("bad%zz"));
  EXPECT_FALSE(percent_decode("nul%00"));
}

TEST_F(PathsTest, DecodedEscapeIsStillRefused) {
  const auto decoded = percent_decode("%2E%2E/outside/secret.txt");
  ASSERT_TRUE(decoded);
  EXPECT_FALSE(resolve(*decoded));
  EXPECT_TRUE(diags_.contains(Code::PathEscape));
}

TEST_F(PathsTest, AtomicWriteReplacesOrLeavesUntouched) {
  const fs::path target = base_ / "out.pack";
  ASSERT_TRUE(write_file_atomically(target, {1, 2, 3}, diags_));
  EXPECT_EQ(fs::file_size(target), 3u);
  ASSERT_TRUE(write_file_atomically(target, {4, 5}, diags_));
  EXPECT_EQ(fs::file_size(target), 2u);
  EXPECT_FALSE(write_file_atomically(base_ / "no_such_dir" / "x.pack", {1}, diags_));
  EXPECT_TRUE(diags_.contains(Code::OutputWrite));
  // No temporary files are left behind.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(base_)) entries += e.path().filename().string().find(".tmp") != std::string::npos;
  EXPECT_EQ(entries, 0);
}

// Files are told apart by device and inode: a hard link or a symbolic link to an input is the
// input, another file with the same content is not, and a file only resolved (never read) is
// not recorded.
TEST_F(PathsTest, InputFilesKnowsAFileByAnyName) {
  InputFiles inputs;
  policy_.inputs = &inputs;
  const auto a = resolve("a.png");
  const auto b = resolve("sub/b.png");
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(read_resolved(policy_, *a, {}, diags_));
  EXPECT_EQ(inputs.size(), 1u);
  ASSERT_TRUE(read_resolved(policy_, *a, {}, diags_));
  EXPECT_EQ(inputs.size(), 1u);  // once, however often it is read
  fs::create_hard_link(base_ / "scene" / "a.png", base_ / "hard.png");
  fs::create_symlink(base_ / "scene" / "a.png", base_ / "soft.pack");
  write(base_ / "copy.png", "A");
  EXPECT_EQ(inputs.same_file(base_ / "scene" / "a.png"), a->path);
  EXPECT_EQ(inputs.same_file(base_ / "scene" / "sub" / ".." / "a.png"), a->path);
  EXPECT_EQ(inputs.same_file(base_ / "hard.png"), a->path);
  EXPECT_EQ(inputs.same_file(base_ / "soft.pack"), a->path);
  EXPECT_FALSE(inputs.same_file(base_ / "copy.png"));
  EXPECT_FALSE(inputs.same_file(base_ / "scene" / "sub" / "b.png"));  // resolved, not read
  EXPECT_FALSE(inputs.same_file(base_ / "nothing.pack"));

  Diagnostics diags;
  EXPECT_TRUE(check_output_is_not_input(base_ / "copy.png", inputs, diags));
  EXPECT_FALSE(check_output_is_not_input(base_ / "hard.png", inputs, diags));
  ASSERT_EQ(diags.items().size(), 1u);
  EXPECT_EQ(diags.items()[0].code, Code::OutputIsInput);
  EXPECT_NE(diags.items()[0].message.find("hard.png"), std::string::npos) << diags.items()[0].message;
  EXPECT_NE(diags.items()[0].message.find(a->path.string()), std::string::npos) << diags.items()[0].message;
}

}  // namespace
}  // namespace diorama
