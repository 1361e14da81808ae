// The hills scene's ground: a seeded sum of long sine waves written into the scene's
// MuJoCo heightfield, and the ground height under a point of any heightfield, so that
// falls, resets and the olive measure height above the ground rather than above z = 0.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>

namespace flocke {

struct HillsConfig {
  int waves = 4;                  // sine waves in random directions, summed
  float wavelength_min_m = 3.0f;  // each wave's wavelength is drawn from [min, max]
  float wavelength_max_m = 7.0f;
  // The steepest the sum can be anywhere (each wave takes an equal part, so the waves
  // reach it together only where their slopes align; most of the ground is gentler).
  float max_slope_deg = 12.0f;
  float flat_radius_m = 1.0f;  // level ground around the origin, where a run starts
  float ramp_m = 2.0f;         // ... rising to full relief over this distance
};

// Draws the hills of `seed` into heightfield `hfield` of `model`, around z = 0 for a
// geom placed size[2] / 2 below it (elevations are clamped to the heightfield's range).
void draw_hills(mjModel* model, int hfield, std::uint64_t seed, const HillsConfig& config = {});

// Whether (x, y) lies on heightfield geom `geom` at least `margin_m` from its edge.
bool on_heightfield(const mjModel* model, int geom, double x, double y, double margin_m);

// The first heightfield geom of the model, or -1 (flat scenes).
int find_heightfield_geom(const mjModel* model);

// World z of the ground of heightfield geom `geom` under (x, y): bilinear over the grid
// cell (for hills this long, within 2 mm of the triangles MuJoCo collides with: tested
// against mj_ray); 0 outside the field. The geom must not be rotated (scene files place
// it level).
double heightfield_ground_z(const mjModel* model, int geom, double x, double y);

}  // namespace flocke
