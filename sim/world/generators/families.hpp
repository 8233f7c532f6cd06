// The scene families: one build function per FLYBO scene, each in the file of its family
// (maze.cpp, offices.cpp, facility.cpp, warehouse.cpp, platform.cpp, powerplant.cpp). The
// registry in sim/world/scene_generators.cpp gives each its box, start and parameters, checks
// the parameters and hands over a builder already sealed by the box and the seeded draws.
//
// Internal to sim/world: the public entry point is sim/world/scene_generators.hpp.
#pragma once

#include "sim/world/generators/kit.hpp"

namespace voxplore::sim::generators {

/// A scene generator: adds the scene to `b` (which holds the closed box), drawing from `rng`,
/// with every parameter of the scene present in `p`.
using BuildFn = void (*)(Builder& b, Rng& rng, const ParamValues& p);

void buildMaze(Builder& b, Rng& rng, const ParamValues& p);        // maze.cpp
void buildOfficesA(Builder& b, Rng& rng, const ParamValues& p);    // offices.cpp
void buildOfficesB(Builder& b, Rng& rng, const ParamValues& p);    // offices.cpp
void buildOfficesC(Builder& b, Rng& rng, const ParamValues& p);    // offices.cpp
void buildFacilityA(Builder& b, Rng& rng, const ParamValues& p);   // facility.cpp
void buildFacilityB(Builder& b, Rng& rng, const ParamValues& p);   // facility.cpp
void buildFacilityC(Builder& b, Rng& rng, const ParamValues& p);   // facility.cpp
void buildWarehouse(Builder& b, Rng& rng, const ParamValues& p);   // warehouse.cpp
void buildPlatformA(Builder& b, Rng& rng, const ParamValues& p);   // platform.cpp
void buildPlatformB(Builder& b, Rng& rng, const ParamValues& p);   // platform.cpp
void buildPowerplant(Builder& b, Rng& rng, const ParamValues& p);  // powerplant.cpp

}  // namespace voxplore::sim::generators
