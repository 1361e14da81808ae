// Hills terrain: drawing a heightfield and sampling it.
#include "models/hills_terrain.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/random.h"

namespace flocke {
namespace {

struct Wave {
  double kx, ky, phase, amplitude;
};

// 0 inside the flat disc, 1 beyond the ramp, smooth (C1) between.
double relief(const HillsConfig& config, double x, double y) {
  const double r = std::hypot(x, y);
  const double t = std::clamp((r - config.flat_radius_m) / config.ramp_m, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

void draw_hills(mjModel* model, int hfield, std::uint64_t seed, const HillsConfig& config) {
  Random random(seed ^ 0x68696C6C73ull);  // "hills": a stream apart from the brain's
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  std::vector<Wave> waves(static_cast<std::size_t>(std::max(1, config.waves)));
  const double slope_each =
      std::tan(config.max_slope_deg * std::numbers::pi / 180.0) / static_cast<double>(waves.size());
  for (Wave& wave : waves) {
    const double wavelength =
        config.wavelength_min_m +
        (config.wavelength_max_m - config.wavelength_min_m) * random.uniform();
    const double k = kTwoPi / wavelength;
    const double direction = kTwoPi * random.uniform();
    wave = {k * std::cos(direction), k * std::sin(direction), kTwoPi * random.uniform(),
            slope_each / k};  // amplitude x wavenumber is the wave's steepest slope
  }
  const int rows = model->hfield_nrow[hfield], cols = model->hfield_ncol[hfield];
  const mjtNum* size = model->hfield_size + 4 * hfield;
  float* data = model->hfield_data + model->hfield_adr[hfield];
  for (int r = 0; r < rows; ++r) {
    const double y = size[1] * (2.0 * r / (rows - 1) - 1.0);
    for (int c = 0; c < cols; ++c) {
      const double x = size[0] * (2.0 * c / (cols - 1) - 1.0);
      double height = 0.0;
      for (const Wave& wave : waves)
        height += wave.amplitude * std::sin(wave.kx * x + wave.ky * y + wave.phase);
      height *= relief(config, x, y);
      // Elevation 0..1 spans size[2] above the geom's z; the scene places the geom
      // size[2] / 2 below 0, so the mid elevation is z = 0.
      data[r * cols + c] = static_cast<float>(std::clamp(0.5 + height / size[2], 0.0, 1.0));
    }
  }
}

int find_heightfield_geom(const mjModel* model) {
  for (int g = 0; g < model->ngeom; ++g) {
    if (model->geom_type[g] == mjGEOM_HFIELD) return g;
  }
  return -1;
}

bool on_heightfield(const mjModel* model, int geom, double x, double y, double margin_m) {
  const mjtNum* size = model->hfield_size + 4 * model->geom_dataid[geom];
  const mjtNum* origin = model->geom_pos + 3 * geom;
  return std::abs(x - origin[0]) <= size[0] - margin_m &&
         std::abs(y - origin[1]) <= size[1] - margin_m;
}

double heightfield_ground_z(const mjModel* model, int geom, double x, double y) {
  const int hfield = model->geom_dataid[geom];
  const int rows = model->hfield_nrow[hfield], cols = model->hfield_ncol[hfield];
  const mjtNum* size = model->hfield_size + 4 * hfield;
  const mjtNum* origin = model->geom_pos + 3 * geom;
  const float* data = model->hfield_data + model->hfield_adr[hfield];
  // Grid coordinates: column along x, row along y, each from -size to +size.
  const double u = (x - origin[0] + size[0]) / (2.0 * size[0]) * (cols - 1);
  const double v = (y - origin[1] + size[1]) / (2.0 * size[1]) * (rows - 1);
  if (!(u >= 0.0 && v >= 0.0 && u <= cols - 1 && v <= rows - 1)) return 0.0;
  const int c = std::min(static_cast<int>(u), cols - 2),
            r = std::min(static_cast<int>(v), rows - 2);
  const double fu = u - c, fv = v - r;
  const double z00 = data[r * cols + c], z01 = data[r * cols + c + 1];
  const double z10 = data[(r + 1) * cols + c], z11 = data[(r + 1) * cols + c + 1];
  const double elevation =
      (1 - fv) * ((1 - fu) * z00 + fu * z01) + fv * ((1 - fu) * z10 + fu * z11);
  return origin[2] + size[2] * elevation;
}

}  // namespace flocke
