// The planner interface: context validation and the registry.
#include <gtest/gtest.h>

#include "voxplore/core/error.hpp"
#include "voxplore/planning/exploration_planner.hpp"

using namespace voxplore;

namespace {
class HoverPlanner : public ExplorationPlanner {
 public:
  explicit HoverPlanner(const PlannerParams& p) : params_(p) {}
  std::string name() const override { return "hover"; }
  PlanResult plan(const PlanningContext& ctx) override {
    ctx.validate();
    PlanResult r;
    r.status = PlanResult::Status::kExplorationComplete;
    r.reason = "test planner";
    return r;
  }
  PlannerParams params_;
};
}  // namespace

TEST(PlannerRegistry, CreatesByNameAndListsKnownNamesOnError) {
  PlannerRegistry reg;
  reg.add("hover", [](const PlannerParams& p) { return std::make_unique<HoverPlanner>(p); });
  EXPECT_EQ(reg.names(), std::vector<std::string>{"hover"});
  const auto p = reg.create("hover", {{"k", "v"}});
  EXPECT_EQ(p->name(), "hover");
  try {
    reg.create("hovr");
    FAIL();
  } catch (const InvalidArgument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("hovr"), std::string::npos);
    EXPECT_NE(msg.find("hover"), std::string::npos);
  }
  EXPECT_THROW(reg.add("hover", [](const PlannerParams& q) { return std::make_unique<HoverPlanner>(q); }),
               InvalidArgument);
  EXPECT_THROW(reg.add("", nullptr), InvalidArgument);
}

TEST(PlanningContext, ValidationNamesWhatIsWrong) {
  PlanningContext ctx;
  try {
    ctx.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("map"), std::string::npos);
  }
  MapConfig cfg;
  OccupancyMap map(cfg);
  DistanceField edf;
  ctx.map = &map;
  EXPECT_THROW(ctx.validate(), InvalidArgument);  // field not computed
  edf.computeFull(map);
  ctx.distance_field = &edf;
  EXPECT_NO_THROW(ctx.validate());
  ctx.budget.time_s = 0.0;
  EXPECT_THROW(ctx.validate(), InvalidArgument);
  ctx.budget.time_s = 0.5;
  ctx.budget.max_iterations = 100000001;
  EXPECT_THROW(ctx.validate(), InvalidArgument);
  ctx.budget.max_iterations = 1000;
  EXPECT_NO_THROW(ctx.validate());
  EXPECT_TRUE(ctx.budget.deterministic());
  ctx.p_W.x() = std::nan("");
  EXPECT_THROW(ctx.validate(), InvalidArgument);
}
