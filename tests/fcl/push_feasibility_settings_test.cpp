#include "clutterest/fcl/push_feasibility_settings.hpp"

#include <catch2/catch.hpp>

#include <type_traits>

#include "clutterest/fcl/push_feasibility.hpp"
#include "clutterest/interaction/choice.hpp"

using namespace clutterest;

TEST_CASE("FCL settings: PushFeasibility's settings, name and preset come from the FCL-free header", "[feasibility]") {
  STATIC_REQUIRE(std::is_same_v<PushFeasibility::Settings, PushFeasibilitySettings>);
  STATIC_REQUIRE(PushFeasibility::name == PushFeasibilitySettings::name);

  PushFeasibilitySettings s;
  CHECK(s.scene == PushFeasibilitySettings::Scene::height_map);
  s.use_estimated_shapes();
  CHECK(s.scene == PushFeasibilitySettings::Scene::estimated_shapes);

  // Through a choice: the preset's name selects the check with the estimated shapes.
  using Choice = CheckerChoice<PushFeasibility, WorkspaceClip>;
  const Choice plain("fcl"), shapes(std::string(PushFeasibilitySettings::shapes_name));
  CHECK(plain.get<PushFeasibility>().settings.scene == PushFeasibilitySettings::Scene::height_map);
  CHECK(shapes.get<PushFeasibility>().settings.scene == PushFeasibilitySettings::Scene::estimated_shapes);
  CHECK_THAT(Choice::help(), Catch::Contains(std::string(PushFeasibilitySettings::shapes_label)));
}
