// Relight requests: what the page may change, and the messages for what it may not.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "live/material_change.h"
#include "util/input_error.h"

namespace radiosity {
namespace {

std::vector<Material> materials() {
  Material wall{"white", glm::dvec3(0.7), glm::dvec3(0.0)};
  Material light{"light", glm::dvec3(0.78), glm::dvec3(40.0, 20.0, 10.0)};
  return {wall, light};
}

std::string error_of(const std::string& body) {
  try {
    parse_material_changes(body, materials());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MaterialChange, OneChangeByNameOrSeveralByIndex) {
  const std::vector<MaterialChange> one =
      parse_material_changes(R"({"material": "light", "intensity": 80, "on": false})", materials());
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].material, 1u);
  EXPECT_EQ(*one[0].intensity, 80.0);
  EXPECT_FALSE(*one[0].on);
  EXPECT_FALSE(one[0].colour);
  const std::vector<MaterialChange> two = parse_material_changes(
      R"({"changes": [{"material": 0, "reflectance": [0.1, 0.2, 0.3]},
                      {"material": 1, "colour": [2, 1, 0]}]})",
      materials());
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(*two[0].reflectance, glm::dvec3(0.1, 0.2, 0.3));
  EXPECT_EQ(*two[1].colour, glm::dvec3(1.0, 0.5, 0.0));  // largest channel 1
}

TEST(MaterialChange, LightStateSplitsEmissionIntoColourAndIntensity) {
  const LightState light = LightState::of(materials()[1]);
  EXPECT_EQ(light.intensity, 40.0);
  EXPECT_EQ(light.colour, glm::dvec3(1.0, 0.5, 0.25));
  EXPECT_EQ(light.emission(), materials()[1].emission);
  LightState off = light;
  off.on = false;
  EXPECT_EQ(off.emission(), glm::dvec3(0.0));
  EXPECT_EQ(LightState::of(materials()[0]).colour, glm::dvec3(0.0));
}

TEST(MaterialChange, BadRequestsSayWhatIsWrong) {
  EXPECT_NE(error_of("{not json").find("malformed JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"intensity": 2})").find("material: missing"), std::string::npos);
  EXPECT_NE(error_of(R"({"material": "lamp"})").find("no material \"lamp\""), std::string::npos);
  EXPECT_NE(error_of(R"({"material": 7})").find("no material 7"), std::string::npos);
  EXPECT_NE(error_of(R"({"material": 1, "intensity": -1})").find("intensity: expects"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"material": 1, "reflectance": [0.5, 1.5, 0]})").find("from 0 to 1"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"material": 1, "colour": [0, 0, 0]})").find("black"), std::string::npos);
  EXPECT_NE(error_of(R"({"material": 1, "on": "yes"})").find("true or false"), std::string::npos);
  EXPECT_NE(error_of(R"({"material": 1, "glow": 1})").find("glow: unknown key"), std::string::npos);
  EXPECT_NE(error_of(R"({"changes": {}})").find("changes: expects"), std::string::npos);
  EXPECT_NE(error_of(R"([1, 2])").find("change: expects an object"), std::string::npos);
  EXPECT_NE(error_of(R"({"material": 1, "intensity": 1e999})").find("malformed"),
            std::string::npos);
}

}  // namespace
}  // namespace radiosity
