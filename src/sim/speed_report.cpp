// naowalk::sim speed sweep: the outputs made from the cells' results (speedSweepReport, speed_sweep.hpp). Only
// the results and the sweep's parameters go in, so an unsharded run and a merge of shards write the same bytes.
#include "speed_sweep.hpp"

#include "json_metric.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace naowalk::sim {
namespace fs = std::filesystem;
namespace {

/// Other teams' Nao walks: the configured maximum speeds of their walking engines, the reference rows of the
/// table and the figure. The numbers and their sources: src/sim/model/README.md §8 (fact sheet keys BH-WE25 and
/// rUNSW-W14); a range where the source has two settings. −1: not stated there.
struct Anchor {
  const char* team;
  double forward_lo, forward_hi, backward_lo, backward_hi, sideways_lo, sideways_hi, turn_lo, turn_hi;
};
constexpr Anchor kAnchors[] = {
    {"B-Human 2025", 0.23, 0.23, 0.15, 0.25, 0.19, 0.20, 1.571, 1.745},
    {"rUNSWift 2022", 0.30, 0.30, 0.30, 0.30, 0.20, 0.20, 2.0, 2.0},
};

double anchorLo(const Anchor& a, WalkDirection d) {
  switch (d) {
    case WalkDirection::Forward: return a.forward_lo;
    case WalkDirection::Backward: return a.backward_lo;
    case WalkDirection::Left:
    case WalkDirection::Right: return a.sideways_lo;
    default: return a.turn_lo;
  }
}
double anchorHi(const Anchor& a, WalkDirection d) {
  switch (d) {
    case WalkDirection::Forward: return a.forward_hi;
    case WalkDirection::Backward: return a.backward_hi;
    case WalkDirection::Left:
    case WalkDirection::Right: return a.sideways_hi;
    default: return a.turn_hi;
  }
}

struct Cell {
  std::string configuration;
  WalkDirection direction = WalkDirection::Forward;
  double upper = 0.0, max_speed = 0.0, fall_speed = -1.0;
  bool at_box = false, measured = false;
  int trials = 0;
  double achieved[3] = {0.0, 0.0, 0.0};  // vx, vy, vtheta
};

std::vector<Cell> cellsOf(const std::vector<SweepResult>& results) {
  std::vector<Cell> cells;
  for (const SweepResult& r : results) {
    Cell c;
    c.configuration = r.text("configuration");
    if (!parseWalkDirection(r.text("direction"), c.direction))
      throw std::runtime_error("speed-sweep: unknown direction '" + r.text("direction") + "' in the results");
    c.upper = r.number("upper_bracket");
    c.max_speed = r.number("max_speed");
    c.fall_speed = r.number("fall_speed");
    c.at_box = r.text("at_box") == "true";
    c.measured = r.text("measured") == "true";
    c.trials = static_cast<int>(r.number("trials"));
    c.achieved[0] = r.number("achieved_vx");
    c.achieved[1] = r.number("achieved_vy");
    c.achieved[2] = r.number("achieved_vtheta");
    cells.push_back(c);
  }
  return cells;
}

/// The commanded axis (0 vx, 1 vy, 2 vθ) and its sign for `d`.
int axisOf(WalkDirection d) {
  return d == WalkDirection::Forward || d == WalkDirection::Backward ? 0 : (isTurn(d) ? 2 : 1);
}
double signOf(WalkDirection d) {
  return d == WalkDirection::Backward || d == WalkDirection::Right || d == WalkDirection::TurnRight ? -1.0 : 1.0;
}
const char* axisName(int a) { return a == 0 ? "vx" : (a == 1 ? "vy" : "vtheta"); }

/// A number of the sweep's parameters as the outputs show it (jsonMetric: %.6g).
std::string parameter(const Fields& p, const std::string& name) {
  for (const auto& [k, v] : p)
    if (k == name) return jsonMetric(std::strtod(v.c_str(), nullptr));
  throw std::runtime_error("speed-sweep: the sweep's parameters have no '" + name + "'");
}

template <class T>
std::vector<T> inOrder(const std::vector<Cell>& cells, T Cell::*field) {
  std::vector<T> out;
  for (const Cell& c : cells)
    if (std::find(out.begin(), out.end(), c.*field) == out.end()) out.push_back(c.*field);
  return out;
}

const Cell* find(const std::vector<Cell>& cells, const std::string& cfg, WalkDirection d) {
  for (const Cell& c : cells)
    if (c.configuration == cfg && c.direction == d) return &c;
  return nullptr;
}

std::string fixed(double v, int digits = 3) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string range(double lo, double hi) {
  if (lo < 0.0) return "–";
  return lo == hi ? fixed(lo, 2) : fixed(lo, 2) + "–" + fixed(hi, 2);
}

std::string speedsJson(const std::vector<Cell>& cells, const std::vector<std::string>& configs) {
  std::ostringstream s;
  s << "{";
  for (std::size_t i = 0; i < configs.size(); ++i) {
    s << (i ? ",\n " : "\n ") << jsonQuote(configs[i]) << ": {";
    int k = 0;
    for (const Cell& c : cells)
      if (c.configuration == configs[i])
        s << (k++ ? ", " : "") << jsonQuote(walkDirectionName(c.direction)) << ": " << jsonMetric(c.max_speed);
    s << "}";
  }
  s << "\n}\n";
  return s.str();
}

std::string detailJson(const std::vector<Cell>& cells, const std::vector<std::string>& configs, const Fields& p) {
  std::ostringstream s;
  s << "{\n \"units\": {\"translations\": \"m/s\", \"turns\": \"rad/s\"},\n \"hold_s\": " << parameter(p, "hold")
    << ",\n \"steady_from_s\": " << parameter(p, "steady_from") << ",\n \"resolution\": {\"linear_m_s\": "
    << parameter(p, "resolution_linear") << ", \"angular_rad_s\": " << parameter(p, "resolution_angular")
    << "},\n \"box_factor\": " << parameter(p, "box_factor") << ",\n \"configurations\": {";
  for (std::size_t i = 0; i < configs.size(); ++i) {
    s << (i ? "," : "") << "\n  " << jsonQuote(configs[i]) << ": {";
    int k = 0;
    for (const Cell& c : cells) {
      if (c.configuration != configs[i]) continue;
      const int axis = axisOf(c.direction);
      const double on = signOf(c.direction) * c.achieved[axis];
      s << (k++ ? "," : "") << "\n   " << jsonQuote(walkDirectionName(c.direction)) << ": {\"max_speed\": "
        << jsonMetric(c.max_speed) << ", \"fall_speed\": " << (c.fall_speed < 0 ? "null" : jsonMetric(c.fall_speed))
        << ", \"upper_bracket\": " << jsonMetric(c.upper) << ", \"at_box\": " << (c.at_box ? "true" : "false")
        << ", \"trials\": " << c.trials << ", \"achieved\": ";
      if (!c.measured) {
        s << "null, \"on_axis\": null, \"on_axis_ratio\": null, \"off_axis\": null}";
        continue;
      }
      s << "{\"vx\": " << jsonMetric(c.achieved[0]) << ", \"vy\": " << jsonMetric(c.achieved[1])
        << ", \"vtheta\": " << jsonMetric(c.achieved[2]) << "}, \"on_axis\": " << jsonMetric(on)
        << ", \"on_axis_ratio\": " << jsonMetric(c.max_speed > 0 ? on / c.max_speed : NAN) << ", \"off_axis\": {";
      int n = 0;
      for (int a = 0; a < 3; ++a)
        if (a != axis) s << (n++ ? ", " : "") << "\"" << axisName(a) << "\": " << jsonMetric(c.achieved[a]);
      s << "}}";
    }
    s << "}";
  }
  s << "\n }\n}\n";
  return s.str();
}

std::string markdown(const std::vector<Cell>& cells, const std::vector<std::string>& configs,
                     const std::vector<WalkDirection>& dirs, const Fields& p) {
  std::ostringstream s;
  s << "Largest commanded speed walked for " << parameter(p, "hold") << " s from standing without a fall (m/s; "
    << "turns rad/s; bisection to " << parameter(p, "resolution_linear") << " m/s / "
    << parameter(p, "resolution_angular") << " rad/s; \"= box\": the upper bracket, " << parameter(p, "box_factor")
    << " × the planner's speed box, survived)\n\n| configuration |";
  for (WalkDirection d : dirs) s << " " << walkDirectionName(d) << " |";
  s << "\n|---|";
  for (std::size_t i = 0; i < dirs.size(); ++i) s << "---|";
  s << "\n";
  for (const std::string& cfg : configs) {
    s << "| " << cfg << " |";
    for (WalkDirection d : dirs) {
      const Cell* c = find(cells, cfg, d);
      s << " " << (c ? fixed(c->max_speed) + (c->at_box ? " = box" : "") : "–") << " |";
    }
    s << "\n";
  }
  s << "| upper bracket |";
  for (WalkDirection d : dirs) {
    const Cell* c = nullptr;
    for (const Cell& x : cells)
      if (x.direction == d) c = &x;
    s << " " << (c ? fixed(c->upper) : "–") << " |";
  }
  s << "\n";
  for (const Anchor& a : kAnchors) {
    s << "| " << a.team << " (configured) |";
    for (WalkDirection d : dirs) s << " " << range(anchorLo(a, d), anchorHi(a, d)) << " |";
    s << "\n";
  }
  s << "\nThe reference rows are the other teams' configured maximum speeds (src/sim/model/README.md §8), not "
       "measured ones.\n\nAchieved at the limit (ground-truth feet once per stride, robot frame, from "
    << parameter(p, "steady_from") << " s to the end): along the commanded axis (ratio to the command) and the "
       "off-axis drift\n\n| configuration | direction | commanded | achieved | ratio | drift |\n|---|---|---|---|---|---|\n";
  for (const Cell& c : cells) {
    s << "| " << c.configuration << " | " << walkDirectionName(c.direction) << " | " << fixed(c.max_speed) << " | ";
    if (!c.measured) {
      s << "– | – | – |\n";
      continue;
    }
    const int axis = axisOf(c.direction);
    const double on = signOf(c.direction) * c.achieved[axis];
    s << fixed(on) << " | " << (c.max_speed > 0 ? fixed(on / c.max_speed, 2) : "–") << " | ";
    int n = 0;
    for (int a = 0; a < 3; ++a)
      if (a != axis) s << (n++ ? ", " : "") << axisName(a) << " " << fixed(c.achieved[a]);
    s << " |\n";
  }
  return s.str();
}

/// The figure's data: block 0 the translations (angle of the direction in degrees, forward 0, left 90, one column
/// per configuration, then the upper bracket and the references), closed back to the first direction; block 1
/// the turns (one row per configuration / bracket / reference: name, turn_left, turn_right).
std::string figureData(const std::vector<Cell>& cells, const std::vector<std::string>& configs,
                       const std::vector<WalkDirection>& dirs) {
  const WalkDirection round[] = {WalkDirection::Forward, WalkDirection::Left, WalkDirection::Backward,
                                 WalkDirection::Right};
  std::vector<WalkDirection> around;
  for (WalkDirection d : round)
    if (std::find(dirs.begin(), dirs.end(), d) != dirs.end()) around.push_back(d);
  std::ostringstream s;
  s << "angle";
  for (const std::string& c : configs) s << "," << c;
  s << ",upper bracket";
  for (const Anchor& a : kAnchors) s << "," << a.team;
  s << "\n";
  if (!around.empty()) around.push_back(around.front());
  for (WalkDirection d : around) {
    const double angle = d == WalkDirection::Forward ? 0 : d == WalkDirection::Left ? 90 : d == WalkDirection::Backward ? 180 : 270;
    s << angle;
    const Cell* any = nullptr;
    for (const std::string& cfg : configs) {
      const Cell* c = find(cells, cfg, d);
      if (c) any = c;
      s << "," << (c ? exactNumber(c->max_speed) : "NaN");
    }
    s << "," << (any ? exactNumber(any->upper) : "NaN");
    for (const Anchor& a : kAnchors) {
      const double v = anchorHi(a, d);
      s << "," << (v < 0 ? std::string("NaN") : exactNumber(v));
    }
    s << "\n";
  }
  s << "\n\nname,turn_left,turn_right\n";
  auto turnRow = [&](const std::string& name, double l, double r) {
    s << name << "," << (l < 0 ? std::string("NaN") : exactNumber(l)) << ","
      << (r < 0 ? std::string("NaN") : exactNumber(r)) << "\n";
  };
  double upper[2] = {-1, -1};
  for (const std::string& cfg : configs) {
    const Cell* l = find(cells, cfg, WalkDirection::TurnLeft);
    const Cell* r = find(cells, cfg, WalkDirection::TurnRight);
    if (l) upper[0] = l->upper;
    if (r) upper[1] = r->upper;
    turnRow(cfg, l ? l->max_speed : -1, r ? r->max_speed : -1);
  }
  turnRow("upper bracket", upper[0], upper[1]);
  for (const Anchor& a : kAnchors) turnRow(a.team, a.turn_hi, a.turn_hi);
  return s.str();
}

void drawFigure(const fs::path& out, std::size_t configs, bool translations, bool turns, double rmax) {
  const std::string csv = (out / "speeds.csv").string();
  const std::size_t cols = configs + 1 + std::size(kAnchors);
  std::string plot = "set terminal pngcairo size 1100,520 font ',10'\nset output '" + (out / "speeds.png").string() +
                     "'\nset multiplot layout 1," + std::to_string((translations ? 1 : 0) + (turns ? 1 : 0)) +
                     " title 'Largest commanded speed walked without a fall (references: other teams, configured maxima)'\n";
  if (translations) {
    // Polar: forward up, left to the left (counter-clockwise from the top), m/s as the radius.
    plot += "set polar\nset angles degrees\nset theta top counterclockwise\nset size square\nunset border\n"
            "unset xtics\nunset ytics\nset grid polar 45\nset rrange [0:" + exactNumber(rmax) +
            "]\nset rtics 0.1 format '%.1f'\n"
            "set ttics ('forward' 0, 'left' 90, 'backward' 180, 'right' 270)\nset key outside bottom center\n"
            "set title 'translations [m/s]'\nplot for [i=2:" + std::to_string(configs + 1) + "] '" + csv +
            "' index 0 using 1:i with linespoints lw 2 pt 7, '' index 0 using 1:" + std::to_string(configs + 2) +
            " with lines dt 2 lc rgb 'gray40', for [i=" + std::to_string(configs + 3) + ":" + std::to_string(cols + 1) +
            "] '' index 0 using 1:i with points pt 6 ps 1.5\nunset polar\nset border\nset size nosquare\n"
            "set xtics\nset ytics\nunset rtics\nunset ttics\nset grid\nset autoscale xy\n";
  }
  if (turns)
    plot += "set title 'turns [rad/s]'\nset style data histograms\nset style histogram clustered\nset style fill "
            "solid 0.6 border -1\nset yrange [0:*]\nset key outside bottom center horizontal\nset xtics rotate by -20\nplot '" + csv +
            "' index 1 using 2:xtic(1) title 'turn left', '' index 1 using 3 title 'turn right'\n";
  plot += "unset multiplot\n";
  if (!runGnuplot(out, "speeds", plot)) std::fprintf(stderr, "speed-sweep: no speeds.png (gnuplot missing or failed)\n");
}

}  // namespace

void speedSweepReport(const std::vector<SweepResult>& results, const Fields& parameters, const fs::path& out,
                      bool figures) {
  const std::vector<Cell> cells = cellsOf(results);
  const std::vector<std::string> configs = inOrder(cells, &Cell::configuration);
  const std::vector<WalkDirection> dirs = inOrder(cells, &Cell::direction);
  writeTextFile(out / "speeds.json", speedsJson(cells, configs));
  writeTextFile(out / "speeds_detail.json", detailJson(cells, configs, parameters));
  const std::string md = markdown(cells, configs, dirs, parameters);
  writeTextFile(out / "speeds.md", md);
  std::printf("%s", md.c_str());
  writeTextFile(out / "speeds.csv", figureData(cells, configs, dirs));
  int trials = 0, at_box = 0;
  for (const Cell& c : cells) trials += c.trials, at_box += c.at_box;
  // No wall time: metrics.json is the same bytes for every run of the same sweep, sharded or not.
  std::ostringstream metrics;
  metrics << "{\"scenario\": \"speed-sweep\", \"cells\": " << cells.size() << ", \"trials\": " << trials
          << ", \"cells_at_box\": " << at_box << "}\n";
  writeTextFile(out / "metrics.json", metrics.str());
  std::printf("%d trials simulated\n  metrics: %s\n", trials, (out / "metrics.json").string().c_str());
  if (!figures) return;
  bool translations = false, turns = false;
  for (WalkDirection d : dirs) (isTurn(d) ? turns : translations) = true;
  // The polar radius: a fixed range (gnuplot draws the direction labels only on a fixed one) above every curve.
  double rmax = 0.0;
  for (const Cell& c : cells)
    if (!isTurn(c.direction)) rmax = std::max({rmax, c.upper, c.max_speed});
  for (const Anchor& a : kAnchors) rmax = std::max({rmax, a.forward_hi, a.backward_hi, a.sideways_hi});
  drawFigure(out, configs.size(), translations, turns, 0.05 * std::ceil(rmax / 0.05 + 1e-9));
}

}  // namespace naowalk::sim
