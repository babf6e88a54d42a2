#include "engram/sim/world.hpp"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <random>
#include <set>
#include <sstream>

namespace engram::sim {
namespace {

namespace fs = std::filesystem;
using Rgb = std::array<std::uint8_t, 3>;

Error bad(const std::string& file, const std::string& msg) { return make_error(fmt::format("world file {}: {}", file, msg), 2); }

Status check_keys(const YAML::Node& n, const std::set<std::string>& known, const std::string& where,
                  const std::string& file) {
  if (!n.IsMap()) return bad(file, where + " must be a mapping");
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (!known.count(k)) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      return bad(file, fmt::format("unknown key '{}' in {} (known: {})", k, where, list));
    }
  }
  return {};
}

Result<Rgb> color_of(const YAML::Node& n, const std::string& where, const std::string& file) {
  if (!n.IsSequence() || n.size() != 3) return bad(file, where + " must be [r, g, b]");
  Rgb c{};
  for (std::size_t i = 0; i < 3; ++i) {
    const int v = n[i].as<int>();
    if (v < 0 || v > 255) return bad(file, where + " components must be in [0, 255]");
    c[i] = static_cast<std::uint8_t>(v);
  }
  return c;
}

Result<Pose> pose_of(const YAML::Node& n, const std::string& where, const std::string& file) {
  if (auto st = check_keys(n, {"x", "y", "heading"}, where, file); !st) return st.error();
  if (!n["x"] || !n["y"]) return bad(file, where + " needs x and y");
  Pose p;
  p.x = n["x"].as<int>();
  p.y = n["y"].as<int>();
  p.heading = n["heading"] ? n["heading"].as<int>() : 0;
  if (p.heading < 0 || p.heading > 7) return bad(file, where + ".heading must be in [0, 7]");
  return p;
}

cv::Scalar sc(const Rgb& c, double f = 1.0) {
  return cv::Scalar(std::min(255.0, c[0] * f), std::min(255.0, c[1] * f), std::min(255.0, c[2] * f));
}

}  // namespace

int World::free_cells() const {
  int n = 0;
  for (char c : cells) n += c == '.';
  return n;
}

Result<cv::Mat> procedural_texture(const std::string& pattern, Rgb color, Rgb color2, std::uint64_t seed, int size) {
  cv::Mat t(size, size, CV_8UC3, sc(color));
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pos(0, size - 1), chan(0, 255);
  if (pattern == "bricks") {
    const int bh = size / 4, bw = size / 2;
    for (int row = 0; row < 4; ++row) {
      const int off = (row % 2) * bw / 2;
      for (int x = -bw; x < size + bw; x += bw) {
        const double shade = 0.8 + 0.4 * static_cast<double>(rng() % 100) / 100.0;
        cv::rectangle(t, cv::Rect(x + off + 1, row * bh + 1, bw - 2, bh - 2), sc(color, shade), cv::FILLED);
      }
    }
    for (int row = 0; row <= 4; ++row) cv::line(t, {0, row * bh}, {size, row * bh}, sc(color2), 1);
  } else if (pattern == "stripes") {
    const int w = std::max(2, size / (4 + static_cast<int>(rng() % 5)));
    for (int x = 0; x < size; x += 2 * w) cv::rectangle(t, cv::Rect(x, 0, w, size), sc(color2), cv::FILLED);
  } else if (pattern == "checker") {
    const int w = size / (2 + 2 * static_cast<int>(rng() % 3));
    for (int y = 0; y < size; y += w)
      for (int x = 0; x < size; x += w)
        if (((x / w) + (y / w)) % 2) cv::rectangle(t, cv::Rect(x, y, w, w), sc(color2), cv::FILLED);
  } else if (pattern == "noise") {
    for (int k = 0; k < 24; ++k) {
      const Rgb c{static_cast<std::uint8_t>((color[0] + color2[0]) / 2 + chan(rng) % 40 - 20),
                  static_cast<std::uint8_t>((color[1] + color2[1]) / 2 + chan(rng) % 40 - 20),
                  static_cast<std::uint8_t>((color[2] + color2[2]) / 2 + chan(rng) % 40 - 20)};
      cv::circle(t, {pos(rng), pos(rng)}, 3 + pos(rng) / 6, sc(c), cv::FILLED);
    }
  } else if (pattern == "poster") {
    // A landmark: a framed picture of seeded shapes and colours.
    const int m = size / 8;
    cv::rectangle(t, cv::Rect(m, m, size - 2 * m, size - 2 * m), sc(color2), cv::FILLED);
    for (int k = 0; k < 5; ++k) {
      const cv::Scalar c(chan(rng), chan(rng), chan(rng));
      const cv::Point a(m + pos(rng) * (size - 2 * m) / size, m + pos(rng) * (size - 2 * m) / size);
      if (k % 2) cv::circle(t, a, 4 + pos(rng) / 5, c, cv::FILLED);
      else cv::rectangle(t, cv::Rect(a.x, a.y, 6 + pos(rng) / 4, 6 + pos(rng) / 4) & cv::Rect(m, m, size - 2 * m, size - 2 * m), c, cv::FILLED);
    }
  } else {
    return make_error(fmt::format("unknown texture pattern '{}' (bricks, stripes, checker, noise, poster)", pattern), 2);
  }
  return t;
}

Result<World> load_world_text(const std::string& yaml, const std::string& file, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return bad(file, fmt::format("not valid YAML: {} (line {})", e.msg, e.mark.line + 1));
  }
  World w;
  w.file = file;
  try {
    if (auto st = check_keys(root, {"name", "cell_size", "map", "textures", "lighting", "start", "places"}, "the top level", file); !st)
      return st.error();
    w.name = root["name"] ? root["name"].as<std::string>() : fs::path(file).stem().string();
    if (root["cell_size"]) w.cell_size = root["cell_size"].as<double>();
    if (w.cell_size <= 0) return bad(file, "cell_size must be positive");
    if (!root["map"]) return bad(file, "'map' is missing");
    std::vector<std::string> rows;
    {
      std::stringstream ss(root["map"].as<std::string>());
      std::string line;
      while (std::getline(ss, line)) {
        while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
        if (!line.empty()) rows.push_back(line);
      }
    }
    if (rows.empty()) return bad(file, "'map' has no rows");
    w.height = static_cast<int>(rows.size());
    for (const auto& r : rows) w.width = std::max(w.width, static_cast<int>(r.size()));
    if (w.width > 256 || w.height > 256) return bad(file, "map larger than 256 x 256 cells");
    w.cells.assign(static_cast<std::size_t>(w.width * w.height), '#');
    std::set<char> ids;
    for (int y = 0; y < w.height; ++y)
      for (int x = 0; x < static_cast<int>(rows[static_cast<std::size_t>(y)].size()); ++x) {
        char c = rows[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)];
        if (c == ' ') c = '#';  // short rows and spaces are solid
        w.cells[static_cast<std::size_t>(y * w.width + x)] = c;
      }
    for (int y = 0; y < w.height; ++y)
      for (int x = 0; x < w.width; ++x) {
        const char c = w.at(x, y);
        const bool edge = x == 0 || y == 0 || x == w.width - 1 || y == w.height - 1;
        if (c == '.' && edge) return bad(file, fmt::format("free cell ({}, {}) on the map's edge: the map must be closed", x, y));
        if (c != '.') ids.insert(c);
      }
    if (w.free_cells() == 0) return bad(file, "the map has no free cell ('.')");

    // Textures: every wall id on the map needs one.
    struct Variant {
      Rgb c1, c2;
      std::uint64_t seed;
      std::string pattern;
    };
    std::map<char, Variant> per_cell;
    const YAML::Node tex = root["textures"];
    if (tex && !tex.IsMap()) return bad(file, "'textures' must map wall ids to textures");
    if (tex) {
      for (const auto& kv : tex) {
        const std::string id = kv.first.as<std::string>();
        if (id.size() != 1 || id[0] == '.') return bad(file, fmt::format("texture key '{}' must be one wall character", id));
        const std::string where = fmt::format("textures.{}", id);
        const YAML::Node t = kv.second;
        if (auto st = check_keys(t, {"pattern", "color", "color2", "seed", "image", "per_cell"}, where, file); !st) return st.error();
        cv::Mat m;
        if (t["image"]) {
          fs::path p = t["image"].as<std::string>();
          if (p.is_relative()) p = fs::path(base_dir) / p;
          if (!fs::exists(p)) return bad(file, fmt::format("{}: texture file {} does not exist", where, p.string()));
          cv::Mat bgr = cv::imread(p.string(), cv::IMREAD_COLOR);
          if (bgr.empty()) return bad(file, fmt::format("{}: texture file {} is not a readable image", where, p.string()));
          cv::Mat rgb;
          cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
          cv::resize(rgb, m, cv::Size(64, 64), 0, 0, cv::INTER_AREA);
        } else {
          Rgb c1{160, 160, 160}, c2{60, 60, 60};
          if (t["color"]) {
            auto c = color_of(t["color"], where + ".color", file);
            if (!c) return c.error();
            c1 = *c;
          }
          if (t["color2"]) {
            auto c = color_of(t["color2"], where + ".color2", file);
            if (!c) return c.error();
            c2 = *c;
          }
          const auto seed = t["seed"] ? t["seed"].as<std::uint64_t>() : static_cast<std::uint64_t>(id[0]);
          auto pt = procedural_texture(t["pattern"] ? t["pattern"].as<std::string>() : "bricks", c1, c2, seed);
          if (!pt) return bad(file, where + ": " + pt.error().message);
          m = *pt;
          if (t["per_cell"] && t["per_cell"].as<bool>()) per_cell[id[0]] = {c1, c2, seed, t["pattern"] ? t["pattern"].as<std::string>() : "bricks"};
        }
        w.textures[id[0]] = m;
      }
    }
    if (!per_cell.empty()) w.cell_textures.resize(w.cells.size() * 4);
    for (int y = 0; y < w.height; ++y)
      for (int x = 0; x < w.width; ++x) {
        auto it = per_cell.find(w.at(x, y));
        if (it == per_cell.end()) continue;
        // Same pattern, a seeded shade of the colours and marks of its own, per face.
        const Variant& v = it->second;
        for (int face = 0; face < 4; ++face) {
          std::mt19937_64 rng(v.seed * 1000003u + static_cast<std::uint64_t>((y * w.width + x) * 4 + face));
          std::uniform_real_distribution<double> shade(0.7, 1.3);
          const double f = shade(rng);
          Rgb c1{}, c2 = v.c2;
          for (std::size_t k = 0; k < 3; ++k) c1[k] = static_cast<std::uint8_t>(std::min(255.0, v.c1[k] * f));
          cv::Mat m = procedural_texture(v.pattern, c1, c2, rng()).value();
          std::uniform_int_distribution<int> pos(8, 56), size(3, 9), chan(0, 255);
          for (int k = 0; k < 2; ++k)
            cv::circle(m, {pos(rng), pos(rng)}, size(rng), cv::Scalar(chan(rng), chan(rng), chan(rng)), cv::FILLED);
          w.cell_textures[static_cast<std::size_t>((y * w.width + x) * 4 + face)] = m;
        }
      }
    for (char id : ids) {
      if (!w.textures.count(id)) {
        if (id == '#') {
          w.textures['#'] = procedural_texture("bricks", {150, 70, 50}, {200, 200, 190}, 1).value();
        } else {
          return bad(file, fmt::format("wall id '{}' is used on the map but has no texture", id));
        }
      }
    }

    if (const YAML::Node l = root["lighting"]) {
      if (auto st = check_keys(l, {"ambient", "falloff", "floor", "ceiling"}, "lighting", file); !st) return st.error();
      if (l["ambient"]) w.lighting.ambient = l["ambient"].as<float>();
      if (l["falloff"]) w.lighting.falloff = l["falloff"].as<float>();
      if (w.lighting.ambient < 0 || w.lighting.ambient > 1) return bad(file, "lighting.ambient must be in [0, 1]");
      if (w.lighting.falloff < 0) return bad(file, "lighting.falloff must be >= 0");
      if (l["floor"]) {
        auto c = color_of(l["floor"], "lighting.floor", file);
        if (!c) return c.error();
        w.lighting.floor = *c;
      }
      if (l["ceiling"]) {
        auto c = color_of(l["ceiling"], "lighting.ceiling", file);
        if (!c) return c.error();
        w.lighting.ceiling = *c;
      }
    }

    if (!root["start"]) return bad(file, "'start' is missing");
    auto start = pose_of(root["start"], "start", file);
    if (!start) return start.error();
    w.start = *start;
    if (!w.in_bounds(w.start.x, w.start.y)) return bad(file, fmt::format("start ({}, {}) is outside the map", w.start.x, w.start.y));
    if (!w.free(w.start.x, w.start.y)) return bad(file, fmt::format("start ({}, {}) is inside a wall", w.start.x, w.start.y));
    if (const YAML::Node pl = root["places"]) {
      if (!pl.IsMap()) return bad(file, "'places' must map names to poses");
      for (const auto& kv : pl) {
        const std::string name = kv.first.as<std::string>();
        auto p = pose_of(kv.second, "places." + name, file);
        if (!p) return p.error();
        if (!w.free(p->x, p->y)) return bad(file, fmt::format("place '{}' ({}, {}) is not a free cell", name, p->x, p->y));
        w.places[name] = *p;
      }
    }
  } catch (const YAML::Exception& e) {
    return bad(file, fmt::format("{} (line {})", e.msg, e.mark.line + 1));
  }

  // The start must reach at least one other free cell (4-connected flood fill).
  std::vector<char> seen(w.cells.size(), 0);
  std::queue<std::pair<int, int>> q;
  q.push({w.start.x, w.start.y});
  seen[static_cast<std::size_t>(w.start.y * w.width + w.start.x)] = 1;
  int reached = 0;
  while (!q.empty()) {
    auto [x, y] = q.front();
    q.pop();
    ++reached;
    const int d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (auto& dd : d) {
      const int nx = x + dd[0], ny = y + dd[1];
      if (w.free(nx, ny) && !seen[static_cast<std::size_t>(ny * w.width + nx)]) {
        seen[static_cast<std::size_t>(ny * w.width + nx)] = 1;
        q.push({nx, ny});
      }
    }
  }
  if (reached < 2) return bad(file, fmt::format("start ({}, {}) is boxed in: no other free cell can be reached", w.start.x, w.start.y));
  for (const auto& [name, p] : w.places) {
    if (!seen[static_cast<std::size_t>(p.y * w.width + p.x)]) {
      return bad(file, fmt::format("place '{}' cannot be reached from the start", name));
    }
  }
  return w;
}

Result<World> load_world(const std::string& path) {
  std::ifstream f(path);
  if (!f) return make_error(fmt::format("world file {} cannot be read", path), 2);
  std::stringstream ss;
  ss << f.rdbuf();
  return load_world_text(ss.str(), path, fs::path(path).parent_path().string());
}

}  // namespace engram::sim
