// Furniture and industrial props, each built in its own local frame (Frame2: `a` to the
// right, `b` forward, back at -b, on the floor at h = 0) from the kit's boxes and prisms. The
// trailing comment of each gives its footprint, width × depth.
//
// Internal to sim/world: the public entry point is sim/world/scene_generators.hpp.
#pragma once

#include <vector>

#include "sim/world/generators/kit.hpp"

namespace voxplore::sim::generators {

// ---------------------------------------------------------------------------------------------
// Office furniture (thesis §3.3: OFFICES A–C hold desks, chairs, computers, lockers, a printer,
// meeting tables, kitchens, changing rooms and showers).

void chair(Builder& b, const Frame2& f);  // 0.56 × 0.56
void workstation(Builder& b, Rng& rng, const Frame2& f);  // 1.4 × 1.5: desk at +b, chair at -b
void deskIsland(Builder& b, Rng& rng, const Frame2& f);  // 2.8 × 3.0: four desks face to face
void lockers(Builder& b, const Frame2& f, double w);  // w × 0.5
void printer(Builder& b, const Frame2& f);  // 0.6 × 0.5
void bookcase(Builder& b, Rng& rng, const Frame2& f, double w, double h);  // w × 0.36
void meetingTable(Builder& b, Rng& rng, const Frame2& f, double w);  // w × 2.6 with chairs
void kitchen(Builder& b, const Frame2& f, double w);  // w × 0.65, counter, wall units, fridge
void showers(Builder& b, const Frame2& f, int n);  // n × 1.0 wide, 1.0 deep: stalls
void sofa(Builder& b, const Frame2& f, double w);  // w × 0.85
void plant(Builder& b, Rng& rng, const Frame2& f);  // 0.7 × 0.7
void bench(Builder& b, const Frame2& f, double w);  // w × 0.4

// ---------------------------------------------------------------------------------------------
// Industrial equipment (thesis §3.3: FACILITY A–C, WAREHOUSE, PLATFORM A/B hold pipes, ducts,
// cable trays, tanks, pumps).

/// Vertical tank at (x, y) standing on z0; returns the height of its top nozzle.
double tankV(Builder& b, Rng& rng, double x, double y, double z0, double r, double h);
constexpr double kTankExtra = 0.95;  // legs + shoulder + nozzle above the body height

/// Horizontal tank on two saddles.
void tankH(Builder& b, const Frame2& f, double l, double r);  // l × 2r, height 0.3 + 2r

/// Pump skid, 1.2 × 0.7 × 0.8; returns the top of its outlet.
Vec3 pumpSkid(Builder& b, const Frame2& f);

void cabinetRow(Builder& b, const Frame2& f, double w);  // w × 0.6, electrical cabinets

/// Machine block w × d × h, by chance with a stack on top and a control panel in front.
void machine(Builder& b, Rng& rng, const Frame2& f, double w, double d, double h);
void palletStack(Builder& b, Rng& rng, const Frame2& f, double h_max);  // 1.2 × 0.8
void container(Builder& b, const Frame2& f);  // 20 ft ISO container, 2.44 × 6.06 × 2.59

/// Cable tray (U channel) along `axis` at height z, hung from the ceiling every 2.4 m.
void cableTray(Builder& b, int axis, double at, double c0, double c1, double z, double width, double ceiling);

/// Parallel pipes along `axis` at height z (spaced 0.4 m across around `at`) from c0 to c1,
/// on trapeze hangers from the ceiling every 3 m. Returns the across positions.
std::vector<double> pipeHeader(Builder& b, Rng& rng, int axis, double at, double c0, double c1, double z, int n,
                               double ceiling);

/// Pipe from `from` straight up to z_run, then horizontally to the header line (header along
/// `header_axis` at `header_at`), then up into the header at z_header.
void connectToHeader(Builder& b, const Vec3& from, double z_run, int header_axis, double header_at, double z_header,
                     double r);

}  // namespace voxplore::sim::generators
