// Sweep files and their expansion into a plan of jobs (docs/sweeps.md).
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <random>
#include <set>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/seed.hpp"
#include "avsa/common/yaml_reader.hpp"
#include "avsa/experiment/parse.hpp"
#include "avsa/experiment/run.hpp"
#include "avsa/experiment/staged_output.hpp"
#include "avsa/experiment/sweep.hpp"
#include "avsa/robot/types.hpp"
#include "avsa/sim/scenario.hpp"

namespace avsa::experiment::sweep {
namespace {

using ojson = nlohmann::ordered_json;

/// The flags of avsa run a sweep may set, and their kinds.
enum class FlagKind { kSwitch, kText, kNumber };
const std::map<std::string, FlagKind>& knownFlags() {
  static const std::map<std::string, FlagKind> k = {
      {"size", FlagKind::kText},          {"frame_rate", FlagKind::kNumber},
      {"every_frame", FlagKind::kSwitch}, {"no_audio", FlagKind::kSwitch},
      {"no_vision", FlagKind::kSwitch},   {"no_cancellation", FlagKind::kSwitch},
      {"no_video", FlagKind::kSwitch},    {"until_key", FlagKind::kText}};
  return k;
}

/// A YAML value as JSON (numbers stay numbers, booleans booleans, the rest strings).
ojson toJson(const yaml::Reader& r, const YAML::Node& n, const std::string& field) {
  if (n.IsSequence()) {
    ojson a = ojson::array();
    for (std::size_t i = 0; i < n.size(); ++i)
      a.push_back(toJson(r, n[i], field + "[" + std::to_string(i) + "]"));
    return a;
  }
  if (n.IsMap()) {
    ojson o = ojson::object();
    for (const auto& kv : n) {
      const auto key = kv.first.as<std::string>();
      if (!yaml::isUtf8(key)) r.fail(kv.first, field, "keys of UTF-8 text");
      o[key] = toJson(r, kv.second, field + "." + key);
    }
    return o;
  }
  if (!n.IsScalar()) return nullptr;
  const auto s = n.as<std::string>();
  // An escape ("\xff") can give bytes that no JSON plan line or --set may hold.
  if (!yaml::isUtf8(s)) r.fail(n, field, "UTF-8 text (an escape gave other bytes)");
  if (n.Tag() != "!") {  // plain scalars may be numbers or booleans; quoted ones stay text
    if (const auto v = parseNumber<long long>(s)) return *v;
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
    }
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
  }
  return s;
}

/// A value as the YAML text of a --set (flow style: [-100, -39, 183]).
std::string yamlText(const ojson& v) {
  if (v.is_string()) {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << v.get<std::string>();
    return e.c_str();
  }
  if (v.is_number_float()) {
    char b[64];
    std::snprintf(b, sizeof(b), "%.12g", v.get<double>());
    return b;
  }
  return v.dump();  // integers, booleans, lists and mappings: JSON is flow YAML
}

/// Deterministic draws whatever the standard library: mt19937_64 is specified bit for bit,
/// the distributions on top of it are ours.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : gen_(seed) {}
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {                                                           // Box-Muller
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 gen_;
};

using yaml::Reader;

/// A flag's value, checked against its kind.
ojson flagValue(const Reader& r, const YAML::Node& n, const std::string& flag,
                const std::string& field) {
  const auto it = knownFlags().find(flag);
  if (it == knownFlags().end())
    r.fail(n, field,
           "a flag of avsa run: size, frame_rate, every_frame, no_audio, no_vision, "
           "no_cancellation, no_video or until_key");
  switch (it->second) {
    case FlagKind::kSwitch:
      try {
        if (n.IsScalar()) return n.as<bool>();
      } catch (const YAML::Exception&) {
      }
      r.fail(n, field, "true or false");
    case FlagKind::kNumber: {
      const double v = r.number(n, field);
      if (flag == "frame_rate" && !(v >= robot::kMinFrameRateHz && v <= robot::kMaxFrameRateHz))
        r.fail(n, field, "0.5 to 60 Hz");
      return v;
    }
    case FlagKind::kText: {
      const auto v = r.text(n, field);
      if (flag == "size") {
        const auto x = v.find('x');
        const auto w = x == std::string::npos ? std::nullopt : parseNumber<int>(v.substr(0, x));
        const auto h = x == std::string::npos ? std::nullopt : parseNumber<int>(v.substr(x + 1));
        if (!w || !h || *w < robot::kMinCameraSide || *h < robot::kMinCameraSide ||
            *w > robot::kMaxCameraSide || *h > robot::kMaxCameraSide)
          r.fail(n, field,
                 "WIDTHxHEIGHT, e.g. 320x240 (" + std::to_string(robot::kMinCameraSide) + " to " +
                     std::to_string(robot::kMaxCameraSide) + " each)");
      }
      return v;
    }
  }
  r.fail(n, field, "a flag value");
}

/// A parameter's values: `values`, `range` or `random`.
std::vector<ojson> parameterValues(const Reader& r, const YAML::Node& n, const std::string& w) {
  std::vector<ojson> out;
  const int kinds = (n["values"] ? 1 : 0) + (n["range"] ? 1 : 0) + (n["random"] ? 1 : 0);
  if (kinds != 1) r.fail(n, w, "exactly one of values, range or random");
  if (const auto v = n["values"]) {
    if (!v.IsSequence() || v.size() == 0) r.fail(v, w + ".values", "a non-empty list of values");
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(toJson(r, v[i], w + ".values[" + std::to_string(i) + "]"));
  } else if (const auto g = n["range"]) {
    r.keys(g, w + ".range", {"from", "to", "step"});
    const double from = r.number(g["from"], w + ".range.from");
    const double to = r.number(g["to"], w + ".range.to");
    const double step = g["step"] ? r.number(g["step"], w + ".range.step") : 1.0;
    if (!std::isfinite(from) || !std::isfinite(to) || !(step > 0) || !std::isfinite(step))
      r.fail(g, w + ".range", "finite from and to, and a positive step");
    if (to < from) r.fail(g["to"], w + ".range.to", "at least from");
    const double count = std::floor((to - from) / step + 1e-9) + 1;
    if (count > 100000) r.fail(g, w + ".range", "at most 100000 values");
    const bool integral = from == std::floor(from) && step == std::floor(step);
    for (int i = 0; i < static_cast<int>(count); ++i) {
      const double x = from + i * step;
      if (integral) {
        out.emplace_back(static_cast<long long>(std::llround(x)));
      } else {
        out.emplace_back(std::round(x * 1e9) / 1e9);  // 0.1 + 2 * 0.1 is 0.3
      }
    }
  } else {
    const auto d = n["random"];
    const std::string f = w + ".random";
    r.keys(d, f, {"uniform", "normal", "integer", "count", "seed"});
    const auto count = r.integer(d["count"], f + ".count");
    if (count < 1 || count > 100000) r.fail(d["count"], f + ".count", "an integer 1 to 100000");
    const auto seed = r.integer(d["seed"], f + ".seed");
    if (seed < 0) r.fail(d["seed"], f + ".seed", "a non-negative integer");
    Draws draws(static_cast<std::uint64_t>(seed));
    const int dists = (d["uniform"] ? 1 : 0) + (d["normal"] ? 1 : 0) + (d["integer"] ? 1 : 0);
    if (dists != 1)
      r.fail(d, f, "exactly one of uniform: [lo, hi], normal: [mean, sd], integer: [lo, hi]");
    const auto pair = [&](const char* key) {
      const auto p = d[key];
      if (!p.IsSequence() || p.size() != 2) r.fail(p, f + "." + key, "a list of two numbers");
      const double a = r.number(p[0], f + "." + key + "[0]");
      const double b = r.number(p[1], f + "." + key + "[1]");
      if (!std::isfinite(a) || !std::isfinite(b)) r.fail(p, f + "." + key, "finite numbers");
      return std::pair{a, b};
    };
    for (std::int64_t i = 0; i < count; ++i) {
      if (d["uniform"]) {
        const auto [lo, hi] = pair("uniform");
        if (!(hi > lo)) r.fail(d["uniform"], f + ".uniform", "lo < hi");
        out.emplace_back(std::round((lo + (hi - lo) * draws.uniform()) * 1e6) / 1e6);
      } else if (d["normal"]) {
        const auto [mean, sd] = pair("normal");
        if (!(sd > 0)) r.fail(d["normal"], f + ".normal", "a positive standard deviation");
        out.emplace_back(std::round((mean + sd * draws.normal()) * 1e6) / 1e6);
      } else {
        const auto [lo, hi] = pair("integer");
        // Within +-2^53 every integer is exact in a double, a YAML or JSON number and a seed;
        // the span (up to 2^54) then fits an int64 with room to spare.
        constexpr double kExact = static_cast<double>(kMaxSeed);
        if (lo != std::floor(lo) || hi != std::floor(hi) || hi < lo || std::abs(lo) > kExact ||
            std::abs(hi) > kExact)
          r.fail(d["integer"], f + ".integer", "integers lo <= hi, each within +-2^53");
        const auto first = static_cast<std::int64_t>(lo);
        const auto span = static_cast<std::int64_t>(hi) - first + 1;
        const auto offset = static_cast<std::int64_t>(draws.uniform() * static_cast<double>(span));
        out.emplace_back(first + std::min(span - 1, offset));
      }
    }
  }
  return out;
}

}  // namespace

ojson Job::toJson() const {
  ojson j;
  j["id"] = id;
  j["scenario"] = scenario.string();
  j["seed"] = seed ? ojson(*seed) : ojson(nullptr);
  j["set"] = set;
  j["flags"] = flags;
  j["params"] = params;
  return j;
}

Job Job::fromJson(const ojson& j, const fs::path& file, int line) {
  try {
    Job job;
    job.id = j.at("id").get<std::string>();
    job.scenario = j.at("scenario").get<std::string>();
    if (!j.at("seed").is_null()) job.seed = j.at("seed").get<std::uint64_t>();
    job.set = j.at("set").get<std::vector<std::string>>();
    job.flags = j.at("flags");
    // Plans of earlier versions wrote a sweep without parameters' params as null.
    job.params = j.at("params").is_null() ? ojson::object() : j.at("params");
    if (job.id.empty() || job.id.find('/') != std::string::npos || job.id[0] == '.')
      throw Error("an id that is a file name");
    if (!job.flags.is_object() || !job.params.is_object())
      throw Error("flags and params as objects");
    for (const auto& [flag, value] : job.flags.items())
      if (!(value.is_boolean() || value.is_string() || value.is_number()))
        throw Error("flag " + flag + " as true/false, text or a number");
    return job;
  } catch (const std::exception& e) {
    throw Error(file.string() + ":" + std::to_string(line) +
                ": expected a job {id, scenario, seed, set, flags, params} (" + e.what() + ")");
  }
}

std::vector<std::string> Job::runArguments(const fs::path& out) const {
  std::vector<std::string> a = {"run", scenario.string(), "--out", out.string()};
  if (seed) a.insert(a.end(), {"--seed", std::to_string(*seed)});
  for (const auto& s : set) a.insert(a.end(), {"--set", s});
  for (const auto& [flag, value] : flags.items()) {
    std::string option = "--" + flag;
    for (auto& c : option) c = c == '_' ? '-' : c;
    if (value.is_boolean()) {
      if (value.get<bool>()) a.push_back(option);
    } else if (value.is_string()) {
      a.insert(a.end(), {option, value.get<std::string>()});
    } else {
      char b[64];
      std::snprintf(b, sizeof(b), "%.12g", value.get<double>());
      a.insert(a.end(), {option, b});
    }
  }
  return a;
}

Sweep Sweep::load(const fs::path& file) {
  const Reader r(file);
  const YAML::Node root = yaml::load(file, "sweep file");
  r.keys(root, "sweep",
         {"name", "scenarios", "seeds", "combine", "flags", "parameters", "max_attempts"});
  Sweep s;
  s.file = file;
  s.name = root["name"] ? r.text(root["name"], "name") : file.stem().string();
  const auto sc = root["scenarios"];
  if (!sc || !(sc.IsSequence() || sc.IsScalar()) || (sc.IsSequence() && sc.size() == 0))
    r.fail(sc ? sc : root, "scenarios", "a scenario file or a non-empty list of them");
  const auto addScenario = [&](const YAML::Node& n, const std::string& field) {
    fs::path p = r.text(n, field);
    if (p.is_relative()) p = file.parent_path() / p;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) r.fail(n, field, "an existing scenario file: " + p.string());
    s.scenarios.push_back(fs::absolute(p).lexically_normal());
  };
  if (sc.IsScalar()) {
    addScenario(sc, "scenarios");
  } else {
    for (std::size_t i = 0; i < sc.size(); ++i)
      addScenario(sc[i], "scenarios[" + std::to_string(i) + "]");
  }
  if (const auto n = root["seeds"]) {
    const auto seed = [&](const YAML::Node& x, const std::string& field) {
      return r.seed(x, field);
    };
    if (n.IsSequence()) {
      if (n.size() == 0) r.fail(n, "seeds", "a non-empty list of seeds or {from, to}");
      for (std::size_t i = 0; i < n.size(); ++i)
        s.seeds.push_back(seed(n[i], "seeds[" + std::to_string(i) + "]"));
    } else if (n.IsMap()) {
      r.keys(n, "seeds", {"from", "to"});
      const auto from = seed(n["from"], "seeds.from");
      const auto to = seed(n["to"], "seeds.to");
      if (to < from || to - from >= 100000) r.fail(n, "seeds", "from <= to, at most 100000 seeds");
      for (auto x = from; x <= to; ++x) s.seeds.push_back(x);
    } else {
      s.seeds.push_back(seed(n, "seeds"));
    }
  }
  if (const auto n = root["combine"]) {
    const auto c = r.text(n, "combine");
    if (c != "grid" && c != "zip") r.fail(n, "combine", "grid or zip");
    s.zip = c == "zip";
  }
  s.flags = ojson::object();
  s.flags["no_video"] = true;  // a sweep's runs skip run.mp4 unless the file asks for it
  if (const auto n = root["flags"]) {
    r.keys(n, "flags",
           {"size", "frame_rate", "every_frame", "no_audio", "no_vision", "no_cancellation",
            "no_video", "until_key"});
    for (const auto& kv : n) {
      const auto flag = kv.first.as<std::string>();
      s.flags[flag] = flagValue(r, kv.second, flag, "flags." + flag);
    }
  }
  if (const auto n = root["max_attempts"]) {
    const auto m = r.integer(n, "max_attempts");
    if (m < 1 || m > 100) r.fail(n, "max_attempts", "an integer 1 to 100");
    s.max_attempts = static_cast<int>(m);
  }
  std::set<std::string> names;
  if (const auto ps = root["parameters"]) {
    if (!ps.IsSequence()) r.fail(ps, "parameters", "a list of {set|flag, values|range|random}");
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const auto& n = ps[i];
      const std::string w = "parameters[" + std::to_string(i) + "]";
      r.keys(n, w, {"set", "flag", "name", "values", "range", "random"});
      Parameter p;
      p.field = w;
      p.line = n.Mark().line + 1;
      if (n["set"] && !n["flag"]) {
        p.set = r.text(n["set"], w + ".set");
        (void)sim::ScenarioOverride::parse(p.set + "=0");  // the path's form
        for (std::size_t k = 0; k < s.parameters.size(); ++k)
          if (s.parameters[k].set == p.set)  // the second would win and the first column lie
            r.fail(n["set"], w + ".set",
                   "a field no other parameter sets (" + s.parameters[k].field + ", line " +
                       std::to_string(s.parameters[k].line) + ", sets " + p.set + ")");
        p.name = p.set;
      } else if (n["flag"] && !n["set"]) {
        p.flag = r.text(n["flag"], w + ".flag");
        if (knownFlags().count(p.flag) == 0)
          (void)flagValue(r, n["flag"], p.flag, w + ".flag");  // names the known flags
        p.name = p.flag;
      } else {
        r.fail(n, w, "one of set (a scenario field) or flag (an option of avsa run)");
      }
      if (n["name"]) p.name = r.text(n["name"], w + ".name");
      if (p.name == "seed" || p.name == "scenario" || !names.insert(p.name).second)
        r.fail(n, w + ".name", "a column name of its own (not seed, scenario or another's)");
      p.values = parameterValues(r, n, w);
      if (!p.flag.empty()) {  // each value must suit the flag
        const auto list = n["values"];
        for (std::size_t k = 0; list && k < list.size(); ++k)
          (void)flagValue(r, list[k], p.flag, w + ".values[" + std::to_string(k) + "]");
        if (!list && knownFlags().at(p.flag) != FlagKind::kNumber)
          r.fail(n, w, "values (a list) for the flag " + p.flag);
      }
      s.parameters.push_back(std::move(p));
    }
  }
  if (s.zip) {
    for (const auto& p : s.parameters)
      if (p.values.size() != s.parameters.front().values.size())
        r.fail(root["parameters"], "parameters",
               "lists of one length to zip (" + s.parameters.front().name + " has " +
                   std::to_string(s.parameters.front().values.size()) + ", " + p.name + " " +
                   std::to_string(p.values.size()) + ")");
  }
  return s;
}

std::size_t Sweep::jobCount() const {
  std::size_t combos = 1;
  if (zip && !parameters.empty()) {
    combos = parameters.front().values.size();
  } else {
    for (const auto& p : parameters) {
      combos *= p.values.size();
      if (combos > 1000000) throw Error(file.string() + ": parameters: more than 10^6 jobs");
    }
  }
  const std::size_t n = scenarios.size() * combos * std::max<std::size_t>(1, seeds.size());
  if (n > 1000000) throw Error(file.string() + ": more than 10^6 jobs");
  return n;
}

namespace {

/// Where job i lies: its scenario, each parameter's value index and its seed.
struct JobIndex {
  std::size_t scenario = 0;
  std::vector<std::size_t> values;
  std::size_t seed = 0;
};

JobIndex decode(const Sweep& s, std::size_t i) {
  const std::size_t seeds = std::max<std::size_t>(1, s.seeds.size());
  std::size_t combos = 1;
  if (s.zip && !s.parameters.empty()) {
    combos = s.parameters.front().values.size();
  } else {
    for (const auto& p : s.parameters) combos *= p.values.size();
  }
  JobIndex x;
  x.seed = i % seeds;
  const std::size_t combo = (i / seeds) % combos;
  x.scenario = i / seeds / combos;
  x.values.resize(s.parameters.size());
  if (s.zip) {
    std::fill(x.values.begin(), x.values.end(), combo);
  } else {  // a grid: the last parameter varies fastest
    std::size_t rest = combo;
    for (std::size_t k = s.parameters.size(); k-- > 0;) {
      x.values[k] = rest % s.parameters[k].values.size();
      rest /= s.parameters[k].values.size();
    }
  }
  return x;
}

/// The run options of a job's flags that change the scenario (the rest are switches).
RunOptions scenarioFlags(const ojson& flags) {
  RunOptions o;
  if (const auto it = flags.find("size"); it != flags.end() && it->is_string())
    o.size = it->get<std::string>();
  if (const auto it = flags.find("frame_rate"); it != flags.end() && it->is_number()) {
    o.frame_rate = it->get<double>();
    // 0 is "not given" to avsa run's options, but given here: the run would refuse it.
    if (o.frame_rate == 0.0) checkFrameRate(0.0);
  }
  if (const auto it = flags.find("until_key"); it != flags.end() && it->is_string())
    o.until_key = it->get<std::string>();
  return o;
}

/// A flag's command-line option name (frame_rate: frame-rate).
std::string flagOption(std::string flag) {
  for (auto& c : flag) c = c == '_' ? '-' : c;
  return flag;
}

/// Checks jobs as avsa run will read them (kFullCheckJobs says which), each distinct scenario,
/// overrides and flags once.
class JobChecker {
 public:
  explicit JobChecker(const Sweep& sweep)
      : sweep_(sweep), every_job_(sweep.jobCount() <= kFullCheckJobs) {}

  void check(std::size_t i, const Job& j) {
    if (!every_job_ && !onAxis(i)) return;
    std::string key = j.scenario.string();
    for (const auto& s : j.set) key += "\n" + s;
    key += "\n" + j.flags.dump();
    if (!seen_.insert(std::move(key)).second) return;
    std::vector<sim::ScenarioOverride> overrides;
    for (const auto& s : j.set) overrides.push_back(sim::ScenarioOverride::parse(s));
    try {
      auto scenario = sim::Scenario::load(j.scenario, overrides);
      applyRunOptions(scenario, scenarioFlags(j.flags));  // the CLI's own checks of its flags
    } catch (const Error& e) {
      // Name the parameter whose value the scenario refused, where the sweep file gives it.
      const std::string what = e.what();
      for (const auto& p : sweep_.parameters) {
        const bool refused = !p.set.empty() ? what.find("--set " + p.set + "=") != std::string::npos
                                            : what.find("--" + flagOption(p.flag)) == 0;
        if (refused && p.line > 0)
          throw Error(sweep_.file.string() + ":" + std::to_string(p.line) + ": " + p.field +
                      (p.set.empty() ? ".flag " + p.flag : ".set " + p.set) + ", job " + j.id +
                      " " + j.params.dump() + ": " + what);
      }
      throw Error(sweep_.file.string() + ": job " + j.id + " " + j.params.dump() + ": " + what);
    }
  }

 private:
  /// At most one parameter off its first value (a zip's combinations are all on an axis).
  [[nodiscard]] bool onAxis(std::size_t i) const {
    if (sweep_.zip) return true;
    const auto x = decode(sweep_, i);
    return std::count_if(x.values.begin(), x.values.end(), [](std::size_t v) { return v != 0; }) <=
           1;
  }
  const Sweep& sweep_;
  bool every_job_;
  std::set<std::string> seen_;
};

void writeAll(int fd, const std::string& data, const fs::path& file) {
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::write(fd, data.data() + off, data.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw Error(file.string() + ": cannot write the plan (" + std::strerror(errno) + ")");
    off += static_cast<std::size_t>(n);
  }
}

Error anotherPlan(const Layout& layout) {
  return Error(layout.plan().string() +
               ": holds another plan (the sweep file changed, or another sweep); expected the "
               "same sweep to resume, or a new --out directory");
}

}  // namespace

Job Sweep::job(std::size_t i) const {
  const auto x = decode(*this, i);
  const std::size_t n = jobCount();
  const int width = std::max(4, static_cast<int>(std::to_string(n > 0 ? n - 1 : 0).size()));
  Job j;
  char id[32];
  std::snprintf(id, sizeof(id), "%0*zu", width, i);
  j.id = id;
  j.scenario = scenarios[x.scenario];
  if (!seeds.empty()) j.seed = seeds[x.seed];
  j.flags = flags;
  j.params = ojson::object();
  if (scenarios.size() > 1) j.params["scenario"] = j.scenario.stem().string();
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    const auto& p = parameters[k];
    const auto& v = p.values[x.values[k]];
    j.params[p.name] = v;
    if (!p.set.empty()) {
      j.set.push_back(p.set + "=" + yamlText(v));
    } else {
      j.flags[p.flag] = v;
    }
  }
  if (seeds.size() > 1) j.params["seed"] = *j.seed;
  return j;
}

std::vector<Job> Sweep::plan(const PlanProgress& progress) const {
  const std::size_t n = jobCount();
  JobChecker checker(*this);
  std::vector<Job> jobs;
  jobs.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 64 == 0) checkInterrupt("the planning of " + file.string());
    jobs.push_back(job(i));
    checker.check(i, jobs.back());
    if (progress && i % 256 == 0) progress(i, n);
  }
  if (progress) progress(n, n);
  return jobs;
}

std::size_t writePlan(const Layout& layout, const Sweep& sweep, const PlanProgress& progress) {
  const std::size_t n = sweep.jobCount();
  JobChecker checker(sweep);
  // A plan already there must be this one, line for line (the sweep resumes); else it is
  // written beside the target and renamed into place when complete.
  std::ifstream old;
  // A plan refused (a bad job, an interrupt) leaves no folder it made: declared before the
  // staging file, which goes first.
  std::optional<CreatedDirectory> created;
  std::optional<StagingFile> staging;
  if (fs::exists(layout.plan())) {
    old.open(layout.plan(), std::ios::binary);
    if (!old) throw Error(layout.plan().string() + ": cannot read the plan");
  } else {
    requireDirectoryPath(layout.dir, "--out");
    created.emplace(layout.dir);
    staging.emplace(layout.plan());
  }
  std::string buffer;
  std::string existing;
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 64 == 0) checkInterrupt("the planning of " + sweep.file.string());
    const Job j = sweep.job(i);
    checker.check(i, j);
    const std::string line = j.toJson().dump();
    if (staging) {
      buffer += line;
      buffer += '\n';
      if (buffer.size() >= (1u << 20)) {
        writeAll(staging->fd(), buffer, layout.plan());
        buffer.clear();
      }
    } else if (!std::getline(old, existing) || existing != line) {
      throw anotherPlan(layout);
    }
    if (progress && i % 256 == 0) progress(i, n);
  }
  if (staging) {
    writeAll(staging->fd(), buffer, layout.plan());
    staging->publish();
    created->keep();
  } else if (std::getline(old, existing)) {
    throw anotherPlan(layout);  // the old plan has more jobs
  }
  writeFileAtomically(
      layout.dir / "sweep.json",
      ojson({{"name", sweep.name}, {"file", fs::absolute(sweep.file).string()}, {"jobs", n}})
              .dump() +
          "\n");
  if (progress) progress(n, n);
  return n;
}

void writePlan(const Layout& layout, const std::vector<Job>& jobs) {
  std::string text;
  for (const auto& j : jobs) text += j.toJson().dump() + "\n";
  if (fs::exists(layout.plan())) {
    std::ifstream in(layout.plan(), std::ios::binary);
    const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (old != text) throw anotherPlan(layout);
    return;
  }
  fs::create_directories(layout.dir);
  writeFileAtomically(layout.plan(), text);
}

Plan Plan::read(const Layout& layout) {
  Plan plan;
  plan.file_ = layout.plan();
  std::ifstream in(layout.plan(), std::ios::binary);
  if (!in)
    throw Error(layout.plan().string() +
                ": cannot read the plan (expected a sweep directory made by avsa sweep plan or "
                "run)");
  int line_no = 0;
  std::uint64_t offset = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    ojson j;
    try {
      j = ojson::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw Error(layout.plan().string() + ":" + std::to_string(line_no) +
                  ": expected one JSON object per line (" + e.what() + ")");
    }
    plan.ids_.push_back(Job::fromJson(j, layout.plan(), line_no).id);
    plan.offsets_.push_back(offset);
    offset += line.size() + 1;
  }
  plan.offsets_.push_back(offset);
  if (plan.ids_.empty()) throw Error(layout.plan().string() + ": expected at least one job");
  plan.name_ = layout.dir.filename().string();
  if (plan.name_.empty() || plan.name_ == ".") plan.name_ = fs::absolute(layout.dir).filename();
  std::ifstream meta(layout.dir / "sweep.json");
  if (meta) {
    try {
      const auto m = nlohmann::json::parse(meta);
      if (m.contains("name") && m["name"].is_string()) plan.name_ = m["name"].get<std::string>();
    } catch (const nlohmann::json::exception&) {  // the name is only the report's title
    }
  }
  return plan;
}

Job Plan::at(std::size_t i) const {
  std::ifstream in(file_, std::ios::binary);
  const std::uint64_t length = offsets_[i + 1] - offsets_[i] - 1;
  std::string line(length, '\0');
  in.seekg(static_cast<std::streamoff>(offsets_[i]));
  if (!in.read(line.data(), static_cast<std::streamsize>(length)))
    throw Error(file_.string() + ": changed while it was in use (expected the plan it had)");
  try {
    return Job::fromJson(ojson::parse(line), file_, static_cast<int>(i + 1));
  } catch (const nlohmann::json::exception& e) {
    throw Error(file_.string() + ":" + std::to_string(i + 1) + ": " + e.what());
  }
}

std::optional<std::size_t> Plan::find(const std::string& id) const {
  const auto it = std::find(ids_.begin(), ids_.end(), id);
  if (it == ids_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - ids_.begin());
}

std::vector<Job> readPlan(const Layout& layout) {
  const Plan plan = Plan::read(layout);
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < plan.size(); ++i) jobs.push_back(plan.at(i));
  return jobs;
}

}  // namespace avsa::experiment::sweep
