// soilsweep spec show PRESET|FILE [--set path=value ...] [--json]
// soilsweep spec validate FILE [--set path=value ...]
#include <google/protobuf/util/json_util.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/expand.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::cli {
namespace {

struct SpecArgs {
  std::string source;
  std::vector<std::string> sets;
  bool json = false;
};

// Which message a file holds: the "# proto-message:" header if present, else whichever parses.
bool is_sweep_file(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (int i = 0; i < 20 && std::getline(in, line); ++i) {
    if (line.find("proto-message:") != std::string::npos) return line.find("SweepSpec") != std::string::npos;
  }
  v1::SimSpec sim;
  try {
    spec::load_message_file(path, sim);
    return false;
  } catch (const spec::SpecError&) {
  }
  v1::SweepSpec sweep;
  try {
    spec::load_message_file(path, sweep);
    return true;
  } catch (const spec::SpecError&) {
  }
  return false;  // report the SimSpec parse error
}

v1::SimSpec resolve(const SpecArgs& a) {
  v1::SimSpec s = spec::load_sim_spec(a.source);
  for (const auto& set : a.sets) spec::apply_set(s, set, "--set");
  return s;
}

}  // namespace

void register_spec(CLI::App& app) {
  auto* spec_cmd = app.add_subcommand("spec", "Show or validate a SimSpec (presets/*.textproto, or a file)");
  spec_cmd->require_subcommand(1);

  auto args = std::make_shared<SpecArgs>();
  auto* show = spec_cmd->add_subcommand("show", "Print the resolved SimSpec of a preset or file, after --set overrides");
  show->add_option("source", args->source, "Preset name (tiny, coarse, paper) or SimSpec file (.textproto or .json)")->required();
  show->add_option("--set", args->sets, "Override a field by path, e.g. --set material.static_friction=0.4")->take_all();
  show->add_flag("--json", args->json, "Print JSON instead of text format");
  show->callback([args] {
    try {
      v1::SimSpec s = resolve(*args);
      spec::validate(s, args->source);
      if (args->json) {
        std::string out;
        google::protobuf::util::JsonPrintOptions opt;
        opt.add_whitespace = true;
        opt.preserve_proto_field_names = true;
        (void)google::protobuf::util::MessageToJsonString(s, &out, opt);
        std::cout << out;
      } else {
        std::cout << spec::to_text(s);
      }
      std::printf("# time step: %.4g s (Rayleigh time %.4g s)\n", spec::effective_time_step_s(s), spec::rayleigh_time_s(s));
    } catch (const spec::SpecError& e) {
      throw ExitCode{fail(e.what())};
    }
  });

  auto vargs = std::make_shared<SpecArgs>();
  auto* val = spec_cmd->add_subcommand("validate", "Check a SimSpec or SweepSpec file; exit 1 with the field named if invalid");
  val->add_option("file", vargs->source, "SimSpec or SweepSpec file")->required();
  val->add_option("--set", vargs->sets, "Override a field by path before validating")->take_all();
  val->callback([vargs] {
    try {
      if (is_sweep_file(vargs->source)) {
        v1::SweepSpec sweep = spec::load_sweep_spec(vargs->source);
        for (const auto& set : vargs->sets) spec::apply_set(*sweep.mutable_base(), set, "--set");
        auto jobs = scheduler::expand_sweep(sweep, vargs->source, dem::engine_version(),
                                            std::filesystem::path(vargs->source).parent_path().string());
        std::printf("%s: valid SweepSpec '%s', %zu jobs\n", vargs->source.c_str(), sweep.name().c_str(), jobs.size());
      } else {
        v1::SimSpec s = resolve(*vargs);
        spec::validate(s, vargs->source);
        std::printf("%s: valid SimSpec '%s' (time step %.4g s)\n", vargs->source.c_str(), s.name().c_str(),
                    spec::effective_time_step_s(s));
      }
    } catch (const spec::SpecError& e) {
      throw ExitCode{fail(e.what())};
    }
  });
}

}  // namespace soilsweep::cli
