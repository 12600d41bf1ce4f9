#pragma once
// What eval's source files share beyond the public headers (private to eval/src).

#include <cstddef>

#include "riskplan/eval/campaign_config.h"
#include "riskplan/eval/campaign_episode.h"

namespace riskplan::campaign_detail {

// runCampaignEpisode on an episode already drawn (runCampaign draws them all up front).
CampaignRun runDrawnEpisode(const CampaignConfig& config, const EpisodeDraw& draw,
                            std::size_t variant);

}  // namespace riskplan::campaign_detail
