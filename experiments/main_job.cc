// main_job: the README's main experiment. For now the passive-walker demonstration:
// simulates the walker, writes its leg angles (CSV), a figure with the switch instants
// marked (PNG) and a summary into --output_dir, and prints where they are.
//
//   build/bin/main_job --output_dir=results
#include <iostream>
#include <string>

#include <gflags/gflags.h>

#include "experiments/common/program.h"
#include "experiments/common/walker_figures.h"

DEFINE_string(output_dir, "results", "Folder for the figures, tables and summaries.");
DEFINE_int32(walker_steps, 12, "Steps of the walker demonstration, >= 1.");
DEFINE_string(summary_json, "", "Summary JSON of the whole job.");

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Runs the main experiment and writes results/.", &argc, &argv);
  if (FLAGS_output_dir.empty()) slds::ExitWithFlagError("output_dir", "must not be empty");
  slds::PassiveWalkerOptions options;
  options.steps = FLAGS_walker_steps;
  std::string error;
  if (!options.IsValid(&error)) slds::ExitWithFlagError("walker_steps", error);
  std::cout << "== passive walker demonstration (slope " << options.slope << ", "
            << options.steps << " steps)" << std::endl;
  slds::WalkerDemoResult demo;
  slds::ExitIfError(slds::RunWalkerDemo(options, FLAGS_output_dir, &demo));
  std::cout << demo.summary.BriefReport() << "\n"
            << "walker leg angles: " << demo.csv_path << "\n"
            << "walker figure:     " << demo.png_path << "\n"
            << "walker summary:    " << demo.summary_path << std::endl;
  slds::WriteSummaryOrExit(FLAGS_summary_json,
                           {{"walker_csv", demo.csv_path},
                            {"walker_png", demo.png_path},
                            {"walker_summary", demo.summary_path},
                            {"switches", demo.data.switches},
                            {"frames", demo.summary.frames}});
  return 0;
}
