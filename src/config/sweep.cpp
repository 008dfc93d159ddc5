#include "config/sweep.hpp"

#include <sstream>
#include <utility>

#include <fmt/format.h>

namespace pevsched {
namespace {

using Axis = std::pair<std::string, std::vector<YAML::Node>>;

Axis ParseCliSweep(const std::string& item) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
    throw ConfigError("--sweep", 0, item, "expected key=v1,v2,...");
  Axis axis{item.substr(0, eq), {}};
  std::stringstream values(item.substr(eq + 1));
  for (std::string v; std::getline(values, v, ',');) {
    try {
      axis.second.push_back(YAML::Load(v));
    } catch (const YAML::Exception&) {
      throw ConfigError("--sweep", 0, axis.first, "value '" + v + "' is not valid YAML");
    }
  }
  return axis;
}

std::vector<Axis> RunAxes(const YAML::Node& run, const std::string& file, int index) {
  std::vector<Axis> axes;
  const YAML::Node sweep = run["sweep"];
  if (!sweep.IsDefined() || sweep.IsNull()) return axes;
  const std::string where = fmt::format("runs[{}].sweep", index);
  if (!sweep.IsMap()) throw ConfigError(file, sweep.Mark().line + 1, where, "expected a mapping of key: [values]");
  for (const auto& kv : sweep) {
    const std::string key = kv.first.as<std::string>();
    if (!kv.second.IsSequence() || kv.second.size() == 0)
      throw ConfigError(file, kv.second.Mark().line + 1, where + "." + key, "expected a non-empty list");
    Axis axis{key, {}};
    for (const auto& v : kv.second) axis.second.push_back(v);
    axes.push_back(axis);
  }
  return axes;
}

std::string Scalar(const YAML::Node& v) {
  return v.IsScalar() ? v.Scalar() : "?";
}

}  // namespace

void ExpandSweeps(const ConfigNode& root, const std::vector<std::string>& cli_sweeps) {
  YAML::Node runs = root.yaml()["runs"];
  if (!runs.IsDefined() || !runs.IsSequence()) return;  // ReadSimConfig reports it
  std::vector<Axis> cli;
  for (const std::string& s : cli_sweeps) cli.push_back(ParseCliSweep(s));
  YAML::Node expanded(YAML::NodeType::Sequence);
  for (size_t r = 0; r < runs.size(); ++r) {
    if (!runs[r].IsMap()) {
      expanded.push_back(runs[r]);
      continue;
    }
    std::vector<Axis> axes = RunAxes(runs[r], "config", static_cast<int>(r));
    axes.insert(axes.end(), cli.begin(), cli.end());
    size_t combinations = 1;
    for (const Axis& a : axes) combinations *= a.second.size();
    for (size_t c = 0; c < combinations; ++c) {
      YAML::Node run = YAML::Clone(runs[r]);
      run.remove("sweep");
      std::string suffix;
      size_t rest = c;
      for (const Axis& a : axes) {
        const YAML::Node& v = a.second[rest % a.second.size()];
        rest /= a.second.size();
        run[a.first] = v;
        suffix += fmt::format("{}{}={}", suffix.empty() ? "" : ",", a.first, Scalar(v));
      }
      if (!axes.empty()) {
        const std::string base = run["label"] ? run["label"].as<std::string>()
                                              : fmt::format("{}/{}", run["dynamics"] ? Scalar(run["dynamics"]) : "accel-sign",
                                                            run["mode"] ? Scalar(run["mode"]) : "edge");
        run["label"] = fmt::format("{} [{}]", base, suffix);
      }
      expanded.push_back(run);
    }
  }
  YAML::Node root_node = root.yaml();
  root_node["runs"] = expanded;
}

}  // namespace pevsched
