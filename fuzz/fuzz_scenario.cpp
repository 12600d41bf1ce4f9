// Scenario loader: any input either loads or throws ScenarioError; a crash, a sanitizer
// report, a leak or an out-of-memory (libFuzzer's -rss_limit_mb) is a finding.
// buildWorld is not called: a valid world may legitimately take 2.5e7 cells.

#include <stdexcept>

#include "fuzz_input.h"
#include "riskplan/scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = riskplan_fuzz::writeInput("scenario.yaml", data, size);
  try {
    const riskplan::Scenario scenario = riskplan::loadScenario(path);
    (void)riskplan::scenarioWarnings(scenario);
  } catch (const riskplan::ScenarioError&) {
  }
  return 0;
}
