#pragma once
// A simulated world: a grid map of free cells and walls, a texture for each
// wall id, lighting, a start pose and optional named places. Loaded from a
// YAML world file (config/worlds/*.yaml); a bad file is refused with a
// message naming the problem. Not real-time safe.
#include <opencv2/core.hpp>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::sim {

/// Pose on the grid: a cell and one of `headings` directions
/// (0 = east, counter-clockwise, as seen on the map with north up), plus the
/// body's continuous offset from that cell's centre and heading (jitter: a
/// real body never stops at exactly the same spot). Two poses are equal when
/// they round to the same cell and heading; the offsets only move the camera.
struct Pose {
  int x = 0, y = 0, heading = 0;
  float off_x = 0, off_y = 0;   // cells, |off| < 0.5
  float off_heading_deg = 0;    // degrees, counter-clockwise
  bool operator==(const Pose& o) const noexcept { return x == o.x && y == o.y && heading == o.heading; }
};

struct Lighting {
  float ambient = 0.35f;   // light that reaches every wall
  float falloff = 0.08f;   // distance attenuation: 1 / (1 + falloff * d^2)
  std::array<std::uint8_t, 3> floor{90, 80, 70};
  std::array<std::uint8_t, 3> ceiling{200, 200, 210};
};

struct World {
  std::string name;
  std::string file;
  int width = 0, height = 0;      // cells
  double cell_size = 1.0;         // metres per cell (display only)
  std::vector<char> cells;        // '.' free, anything else a wall id
  std::map<char, cv::Mat> textures;  // wall id -> square CV_8UC3 RGB texture
  // Per-cell variants (wall ids with `per_cell: true`), indexed by cell; empty
  // where the wall id's own texture applies.
  std::vector<cv::Mat> cell_textures;
  Lighting lighting;
  Pose start;
  std::map<std::string, Pose> places;

  bool in_bounds(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  char at(int x, int y) const { return in_bounds(x, y) ? cells[static_cast<std::size_t>(y * width + x)] : '#'; }
  bool free(int x, int y) const { return at(x, y) == '.'; }
  int free_cells() const;
};

/// Loads and checks a world file. Errors have code 2 and name the file and the problem.
Result<World> load_world(const std::string& path);
/// Same from YAML text; relative texture paths are taken from `base_dir`.
Result<World> load_world_text(const std::string& yaml, const std::string& name, const std::string& base_dir);

/// Seeded procedural texture: "bricks", "stripes", "checker", "noise" or "poster".
Result<cv::Mat> procedural_texture(const std::string& pattern, std::array<std::uint8_t, 3> color,
                                   std::array<std::uint8_t, 3> color2, std::uint64_t seed, int size = 64);

}  // namespace engram::sim
