// Campaign loader. The base scenario a campaign names is resolved next to the input, where
// ../scenarios/ (the shipped scenarios, as the shipped campaigns expect) is linked in.

#include <filesystem>
#include <stdexcept>

#include "fuzz_input.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/eval/campaign.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const bool linked = [] {
    const fs::path root = riskplan_fuzz::workDirectory();
    fs::create_directories(root / "campaigns");
    std::error_code ignored;
    fs::create_directory_symlink(fs::path(RISKPLAN_SOURCE_DIR) / "data" / "scenarios",
                                 root / "scenarios", ignored);
    return true;
  }();
  (void)linked;
  const std::string path = riskplan_fuzz::writeInput("campaigns/campaign.yaml", data, size);
  try {
    (void)riskplan::loadCampaign(path);
  } catch (const riskplan::ScenarioError&) {
  } catch (const std::exception&) {
    // loadCampaign documents ScenarioError only; anything else is a finding.
    abort();
  }
  return 0;
}
