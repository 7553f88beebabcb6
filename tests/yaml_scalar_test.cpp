#include <gtest/gtest.h>

#include <cmath>

#include "compiler/scene/yaml_scalar.h"

namespace diorama {
namespace {

TEST(YamlScalar, Numbers) {
  EXPECT_EQ(number_value("1.5"), 1.5);
  EXPECT_EQ(number_value("-2e3"), -2000.0);
  EXPECT_EQ(number_value("+.5"), 0.5);
  EXPECT_FALSE(number_value("0x10"));
  EXPECT_FALSE(number_value("inf"));
  EXPECT_FALSE(number_value("1.5m"));
  EXPECT_FALSE(number_value(""));
  EXPECT_TRUE(std::isnan(*number_value(".nan")));
  EXPECT_EQ(*number_value("-.inf"), -INFINITY);
}

TEST(YamlScalar, OutOfRangeIsInfiniteOnlyWhenTooLarge) {
  EXPECT_EQ(*number_value("1e400"), INFINITY);
  EXPECT_EQ(*number_value("-1e400"), -INFINITY);
  // Too small to represent is not "not finite": it reads as (nearly) zero.
  const auto tiny = number_value("1e-400");
  ASSERT_TRUE(tiny);
  EXPECT_TRUE(std::isfinite(*tiny));
  EXPECT_EQ(*tiny, 0.0);
  EXPECT_EQ(*number_value("-1e-400"), 0.0);
}

TEST(YamlScalar, BooleansAndIntegers) {
  EXPECT_EQ(bool_value("true"), true);
  EXPECT_EQ(bool_value("False"), false);
  EXPECT_FALSE(bool_value("yes"));  // YAML 1.1 spellings are not booleans in YAML 1.2
  EXPECT_TRUE(is_integer_text("-12"));
  EXPECT_FALSE(is_integer_text("1.0"));
  EXPECT_EQ(key_in_path("ball"), "ball");
  EXPECT_EQ(key_in_path("my ball"), "'my ball'");
}

}  // namespace
}  // namespace diorama
