// The glTF importer against the glTF-Validator corpus: the validator's report on each file is
// the oracle for whether it must import.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "compiler/import/import.h"
#include "tests/gltf_test_util.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

using namespace gltf_test_util;
using Json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// The glTF-Validator corpus

std::vector<std::string> validator_files() {
  std::vector<std::string> out;
  const fs::path dir = kAssets / "gltf-validator";
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) {
      out.push_back(fs::relative(e.path(), dir).generic_string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Files the validator accepts that we refuse on purpose, with the codes we refuse them with.
const std::map<std::string, std::pair<std::vector<Code>, std::string>, std::less<>> kDeliberate = {
    {"buffer/non_relative_uri.gltf",
     {{Code::UriScheme}, "an http: buffer: the compiler never reaches the network"}},
    // Skinned meshes whose JOINTS/WEIGHTS accessors have no data, so every weight is 0: the
    // validator does not look at the values, but no vertex of them can be posed (E0309).
    {"node/valid.gltf", {{Code::SkinInvalid}, "skinned with all-zero weights"}},
    {"skin/ignored_animated_transform.gltf", {{Code::SkinInvalid}, "skinned with all-zero weights"}},
    {"skin/ignored_local_transform.gltf", {{Code::SkinInvalid}, "skinned with all-zero weights"}},
    {"skin/ignored_parent_transform.gltf", {{Code::SkinInvalid}, "skinned with all-zero weights"}},
};

// Without the corpus the parameterised test below has no instances: this says so.
TEST(GltfValidatorCorpus, IsPresent) {
  DIORAMA_NEED_SHARED_ASSETS("gltf-validator");
  EXPECT_GE(validator_files().size(), 150u) << kAssets;
}

class ValidatorFile : public ::testing::TestWithParam<std::string> {};

TEST_P(ValidatorFile, AgreesWithTheValidatorReport) {
  DIORAMA_NEED_SHARED_ASSETS("gltf-validator");
  const fs::path file = kAssets / "gltf-validator" / GetParam();
  std::ifstream report_in(file.string() + ".report.json");
  ASSERT_TRUE(report_in) << "no report for " << GetParam();
  const Json report = Json::parse(report_in);
  const int errors = report.at("issues").at("numErrors").get<int>();
  std::string expected;
  for (const Json& m : report["issues"]["messages"]) {
    if (m.value("severity", 9) == 0)
      expected += "  " + m.value("code", "") + " " + m.value("pointer", "") + "\n";
  }
  const Result r = import_file(file);
  EXPECT_FALSE(r.diags.contains(Code::Internal)) << GetParam() << "\n" << r.text();
  if (errors > 0) {
    EXPECT_FALSE(r.model.has_value())
        << GetParam() << " has " << errors << " validator errors but imported:\n"
        << expected << r.text();
    EXPECT_TRUE(r.diags.has_errors()) << GetParam() << "\n" << r.text();
    return;
  }
  if (r.model) return;
  const auto deliberate = kDeliberate.find(GetParam());
  bool allowed = true;
  for (const Diagnostic& d : r.diags.items()) {
    if (d.severity != Severity::Error) continue;
    const bool named =
        d.code == Code::ModelUnsupported || d.code == Code::ModelEmpty ||
        (deliberate != kDeliberate.end() &&
         std::count(deliberate->second.first.begin(), deliberate->second.first.end(), d.code));
    allowed = allowed && named;
  }
  EXPECT_TRUE(allowed) << GetParam() << " is valid but was refused:\n" << r.text();
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return s;
}

INSTANTIATE_TEST_SUITE_P(Corpus, ValidatorFile, ::testing::ValuesIn(validator_files()), test_name);
// Without the corpus there are no instances; GltfValidatorCorpus.IsPresent reports that (a skip
// with the reason, or a failure in CI), so gtest's own "uninstantiated" failure would only repeat it.
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ValidatorFile);

}  // namespace
}  // namespace diorama
